// Draw calls: indexed, instanced, vertex pulling from a storage buffer, geometry shaders.
// Every quad has its edges on pixel edges, so coverage and colours (exact codes) are exact.
#include <cstring>

#include "helpers.h"

namespace squall::conformance {

namespace {

using V = std::array<double, 4>;

bool inRect(uint32_t x, uint32_t y, uint32_t x0, uint32_t y0, uint32_t x1, uint32_t y1) {
  return x >= x0 && x < x1 && y >= y0 && y < y1;
}

// Four vertices of the rect [x0, x1) x [y0, y1): top-left, top-right, bottom-left, bottom-right.
void appendQuadCorners(std::vector<ColorVertex>& out, double x0, double y0, double x1, double y1, uint32_t w,
                       uint32_t h, std::array<float, 4> c) {
  for (int i = 0; i < 4; ++i)
    out.push_back({ndcX(i & 1 ? x1 : x0, w), ndcY(i & 2 ? y1 : y0, h), 0, 1, c[0], c[1], c[2], c[3]});
}

rhi::Pipeline colorPipeline(Context& ctx, rhi::Topology topology = rhi::Topology::Triangles) {
  return ctx.pipeline(rhi::GraphicsPipelineDesc{.vertex = ctx.shader("pos_color.vert"),
                                                .fragment = ctx.shader("color.frag"),
                                                .vertexLayout = colorVertexLayout(),
                                                .topology = topology,
                                                .colorTargets = {{.format = Format::RGBA8Unorm}},
                                                .name = ctx.caseName()});
}

// Quads of 4 vertices each in one vertex buffer: Q1 at vertices 4..7 (green, top right), Q2 at
// 8..11 (blue, bottom left) drawn with 16-bit indices 0 1 2 2 1 3 through vertexOffset 4 and 8
// after firstIndex 3; Q3 at vertices 70000..70003 (yellow, bottom right), which need 32-bit
// indices, drawn from an index buffer bound at offset 4. Q0 (vertices 0..3, red, top left) is
// never drawn: a vertexOffset or index offset that is ignored draws it.
Result drawIndexed(Context& ctx) {
  const uint32_t w = 16, h = 16;
  std::vector<ColorVertex> v;
  appendQuadCorners(v, 0, 0, 8, 8, w, h, {1, 0, 0, 1});
  appendQuadCorners(v, 8, 0, 16, 8, w, h, {0, 1, 0, 1});
  appendQuadCorners(v, 0, 8, 8, 16, w, h, {0, 0, 1, 1});
  v.resize(70000, v[0]);
  appendQuadCorners(v, 8, 8, 16, 16, w, h, {1, 1, 0, 1});
  const std::vector<uint16_t> idx16{7, 7, 7, 0, 1, 2, 2, 1, 3, 0};  // even count: 4-byte size
  const std::vector<uint32_t> idx32{0xFFFFFFFFu, 70000, 70001, 70002, 70002, 70001, 70003};
  rhi::Buffer vb = vertexBuffer(ctx, v, "draw_indexed-vertices");
  rhi::Buffer ib16 = ctx.buffer({.size = idx16.size() * 2, .usage = rhi::kBufferIndex, .name = "draw_indexed-u16"},
                                rhi::bytesOf(idx16));
  rhi::Buffer ib32 = ctx.buffer({.size = idx32.size() * 4, .usage = rhi::kBufferIndex, .name = "draw_indexed-u32"},
                                rhi::bytesOf(idx32));
  rhi::Texture t = renderTarget(ctx, Format::RGBA8Unorm, w, h, "draw_indexed");
  rhi::Pipeline p = colorPipeline(ctx);
  rhi::CommandList cmd = ctx.device().commands("draw_indexed");
  cmd.beginRenderPass({.name = "draw_indexed", .colors = {{.texture = t}}});
  cmd.setPipeline(p);
  cmd.setVertexBuffer(0, vb);
  cmd.setIndexBuffer(ib16, rhi::IndexType::Uint16);
  cmd.drawIndexed(6, 1, 3, 4);
  cmd.drawIndexed(6, 1, 3, 8);
  cmd.setIndexBuffer(ib32, rhi::IndexType::Uint32, 4);
  cmd.drawIndexed(6);
  cmd.endRenderPass();
  ctx.submitAndWait(std::move(cmd));
  ctx.compareExact(ctx.device().readTexture(t), makeImage(Format::RGBA8Unorm, w, h, [](uint32_t x, uint32_t y) -> V {
                     if (x >= 8 && y < 8) return {0, 1, 0, 1};
                     if (x < 8 && y >= 8) return {0, 0, 1, 1};
                     if (x >= 8 && y >= 8) return {1, 1, 0, 1};
                     return {0, 0, 0, 0};
                   }),
                   "indexed quads");
  return ctx.result();
}

// draw(6, 4, 0, firstInstance = 1): instance k places a 4x4 quad at pixel (4k, 0) from a
// per-instance attribute and takes kPalette[gl_InstanceIndex]: Vulkan's gl_InstanceIndex counts
// from firstInstance, so instance k (1..4) is coloured kPalette[k] and pixels [0, 4) stay clear.
Result drawInstanced(Context& ctx) {
  const uint32_t w = 20, h = 4;
  const std::vector<float> corners{0, 0, 1, 0, 0, 1, 1, 0, 1, 1, 0, 1};
  std::vector<float> origins;
  for (int k = 0; k < 5; ++k) origins.insert(origins.end(), {ndcX(4.0 * k, w), ndcY(0, h)});
  rhi::Buffer cb = ctx.buffer({.size = corners.size() * 4, .usage = rhi::kBufferVertex, .name = "instanced-corners"},
                              rhi::bytesOf(corners));
  rhi::Buffer ob = ctx.buffer({.size = origins.size() * 4, .usage = rhi::kBufferVertex, .name = "instanced-origins"},
                              rhi::bytesOf(origins));
  rhi::Texture t = renderTarget(ctx, Format::RGBA8Unorm, w, h, "draw_instanced");
  rhi::Pipeline p = ctx.pipeline(rhi::GraphicsPipelineDesc{
      .vertex = ctx.shader("instanced.vert"),
      .fragment = ctx.shader("color.frag"),
      .vertexLayout = {.buffers = {{.stride = 8, .perInstance = false}, {.stride = 8, .perInstance = true}},
                       .attributes = {{.location = 0, .format = rhi::VertexFormat::Float2, .offset = 0, .buffer = 0},
                                      {.location = 1, .format = rhi::VertexFormat::Float2, .offset = 0, .buffer = 1}}},
      .colorTargets = {{.format = Format::RGBA8Unorm}},
      .name = "draw_instanced"});
  const std::array<float, 2> size{4.0f / w * 2, 4.0f / h * 2};
  rhi::CommandList cmd = ctx.device().commands("draw_instanced");
  cmd.beginRenderPass({.name = "draw_instanced", .colors = {{.texture = t}}});
  cmd.setPipeline(p);
  cmd.setVertexBuffer(0, cb);
  cmd.setVertexBuffer(1, ob);
  cmd.pushConstants(size);
  cmd.draw(6, 4, 0, 1);
  cmd.endRenderPass();
  ctx.submitAndWait(std::move(cmd));
  ctx.compareExact(ctx.device().readTexture(t), makeImage(Format::RGBA8Unorm, w, h, [](uint32_t x, uint32_t) -> V {
                     return x < 4 ? V{0, 0, 0, 0} : kPalette[x / 4];
                   }),
                   "instances");
  return ctx.result();
}

// Manual instancing as the rain of AC4 does it: drawIndexed with no vertex buffer; the vertex
// shader fetches quad i / 4 from a storage buffer. Ten 3x3 quads on a 5x2 grid of 4x4 cells.
Result vertexPulling(Context& ctx) {
  ctx.require(ctx.caps().storageBuffers, "storage buffers");
  const uint32_t w = 20, h = 8, n = 10;
  struct Quad {
    float rect[4];
    float color[4];
  };
  std::vector<Quad> quads;
  std::vector<uint32_t> indices;
  for (uint32_t k = 0; k < n; ++k) {
    const double x0 = 4.0 * (k % 5), y0 = 4.0 * (k / 5);
    const V& c = kPalette[k % 8];
    quads.push_back({{ndcX(x0, w), ndcY(y0, h), ndcX(x0 + 3, w), ndcY(y0 + 3, h)},
                     {float(c[0]), float(c[1]), float(c[2]), float(c[3])}});
    for (uint32_t i : {0u, 1u, 2u, 2u, 1u, 3u}) indices.push_back(4 * k + i);
  }
  rhi::Buffer qb = ctx.buffer({.size = quads.size() * sizeof(Quad), .usage = rhi::kBufferStorage, .name = "pulled-quads"},
                              rhi::bytesOf(quads));
  rhi::Buffer ib = ctx.buffer({.size = indices.size() * 4, .usage = rhi::kBufferIndex, .name = "pulled-indices"},
                              rhi::bytesOf(indices));
  rhi::Texture t = renderTarget(ctx, Format::RGBA8Unorm, w, h, "vertex_pulling");
  rhi::Pipeline p = ctx.pipeline(rhi::GraphicsPipelineDesc{.vertex = ctx.shader("pulled_quads.vert"),
                                                           .fragment = ctx.shader("color.frag"),
                                                           .colorTargets = {{.format = Format::RGBA8Unorm}},
                                                           .name = "vertex_pulling"});
  rhi::CommandList cmd = ctx.device().commands("vertex_pulling");
  cmd.beginRenderPass({.name = "vertex_pulling", .colors = {{.texture = t}}});
  cmd.setPipeline(p);
  cmd.bindBuffer("Quads", qb);
  cmd.setIndexBuffer(ib, rhi::IndexType::Uint32);
  cmd.drawIndexed(uint32_t(indices.size()));
  cmd.endRenderPass();
  ctx.submitAndWait(std::move(cmd));
  ctx.compareExact(ctx.device().readTexture(t), makeImage(Format::RGBA8Unorm, w, h, [](uint32_t x, uint32_t y) -> V {
                     if (x % 4 == 3 || y % 4 == 3) return {0, 0, 0, 0};
                     return kPalette[((y / 4) * 5 + x / 4) % 8];
                   }),
                   "pulled quads");
  return ctx.result();
}

// Six points at pixel corners (4k + 2, 4) expanded by a geometry shader into 2x2-pixel quads:
// pixels [4k + 1, 4k + 3) x [3, 5) in the point's colour.
Result geometryPointsToQuads(Context& ctx) {
  ctx.require(ctx.caps().geometryShader, "geometry shaders");
  const uint32_t w = 24, h = 8;
  std::vector<ColorVertex> points;
  for (uint32_t k = 0; k < 6; ++k) {
    const V& c = kPalette[k];
    points.push_back({ndcX(4.0 * k + 2, w), ndcY(4, h), 0, 1, float(c[0]), float(c[1]), float(c[2]), float(c[3])});
  }
  rhi::Buffer vb = vertexBuffer(ctx, points, "points");
  rhi::Texture t = renderTarget(ctx, Format::RGBA8Unorm, w, h, "geometry_points_to_quads");
  rhi::Pipeline p = ctx.pipeline(rhi::GraphicsPipelineDesc{.vertex = ctx.shader("points.vert"),
                                                           .geometry = ctx.shader("point_quads.geom"),
                                                           .fragment = ctx.shader("color.frag"),
                                                           .vertexLayout = colorVertexLayout(),
                                                           .topology = rhi::Topology::Points,
                                                           .colorTargets = {{.format = Format::RGBA8Unorm}},
                                                           .name = "geometry_points_to_quads"});
  const std::array<float, 2> halfSize{2.0f / w, 2.0f / h};  // one pixel
  rhi::CommandList cmd = ctx.device().commands("geometry_points_to_quads");
  cmd.beginRenderPass({.name = "geometry_points_to_quads", .colors = {{.texture = t}}});
  cmd.setPipeline(p);
  cmd.setVertexBuffer(0, vb);
  cmd.pushConstants(halfSize);
  cmd.draw(uint32_t(points.size()));
  cmd.endRenderPass();
  ctx.submitAndWait(std::move(cmd));
  ctx.compareExact(ctx.device().readTexture(t), makeImage(Format::RGBA8Unorm, w, h, [](uint32_t x, uint32_t y) -> V {
                     const uint32_t k = x / 4;
                     return inRect(x, y, 4 * k + 1, 3, 4 * k + 3, 5) ? kPalette[k] : V{0, 0, 0, 0};
                   }),
                   "point quads");
  return ctx.result();
}

}  // namespace

void registerDrawCases(std::vector<Case>& out) {
  out.push_back({"draw_indexed", "16- and 32-bit indices, firstIndex, vertexOffset, index buffer offset", drawIndexed});
  out.push_back({"draw_instanced", "per-instance attributes and gl_InstanceIndex with firstInstance", drawInstanced});
  out.push_back({"vertex_pulling", "drawIndexed fetching quads from a storage buffer by gl_VertexIndex", vertexPulling});
  out.push_back({"geometry_points_to_quads", "a geometry shader expanding points to quads", geometryPointsToQuads});
}

}  // namespace squall::conformance
