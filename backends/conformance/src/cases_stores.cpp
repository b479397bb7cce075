// Storage writes and atomics from the vertex and fragment stages: atomicAdd counting a known
// triangle's fragments, plain stores and imageStore at the fragment's pixel (helper lanes and
// discarded fragments writing nothing), and vertex-shader stores indexed by gl_VertexIndex.
// All results are integers: exact.
#include <algorithm>
#include <utility>

#include "helpers.h"

namespace squall::conformance {

namespace {

using Tri = std::array<std::array<double, 2>, 3>;
using V = std::array<double, 4>;

// Whether the pixel centre (px, py) is covered by the triangle under the top-left rule (Vulkan
// spec, "Polygon Rasterization": a centre on an edge is covered only where the edge is a top
// edge, horizontal with the triangle below, or a left edge), in framebuffer coordinates (y
// down). The same rule as cases_raster.cpp's; exact for vertices on multiples of 1/4 pixel,
// where every edge function here is exact in double.
bool covered(Tri t, double px, double py) {
  auto cross = [](std::array<double, 2> a, std::array<double, 2> b, double x, double y) {
    return (b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0]);
  };
  const double area = cross(t[0], t[1], t[2][0], t[2][1]);
  if (area == 0) return false;
  if (area < 0) std::swap(t[1], t[2]);
  for (int i = 0; i < 3; ++i) {
    const auto& a = t[i];
    const auto& b = t[(i + 1) % 3];
    const double e = cross(a, b, px, py);
    if (e > 0) continue;
    if (e < 0) return false;
    const double dx = b[0] - a[0], dy = b[1] - a[1];
    if (!(dy == 0 && dx > 0) && !(dy < 0)) return false;  // neither a top nor a left edge
  }
  return true;
}

// A triangle with pixel centres on each of its edges: a horizontal top edge on the row y = 0.5
// (covered), a left edge of slope 3 through (1.5, 3.5), (2.5, 6.5)... (covered) and a right
// edge of slope -1 through (15.5, 1.5), (14.5, 2.5)... (not covered).
constexpr Tri kTriangle{{{0.5, 0.5}, {16.5, 0.5}, {4.5, 12.5}}};

// Draws kTriangle on a w x h RGBA8 target with fragment shader fs and the bindings bind sets.
template <class Bind>
void drawTriangle(Context& ctx, uint32_t w, uint32_t h, std::string_view fs, Bind&& bind) {
  const std::string name = ctx.caseName();
  std::vector<ColorVertex> verts;
  appendTriangle(verts, kTriangle, w, h, {1, 1, 1, 1});
  rhi::Texture target = renderTarget(ctx, Format::RGBA8Unorm, w, h, name + "-target");
  rhi::Buffer vb = vertexBuffer(ctx, verts, name + "-vertices");
  rhi::Pipeline p = ctx.pipeline(rhi::GraphicsPipelineDesc{.vertex = ctx.shader("pos_color.vert"),
                                                           .fragment = ctx.shader(fs),
                                                           .vertexLayout = colorVertexLayout(),
                                                           .colorTargets = {{.format = Format::RGBA8Unorm}},
                                                           .name = name});
  rhi::CommandList cmd = ctx.device().commands(name);
  cmd.beginRenderPass({.name = name, .colors = {{.texture = target, .clear = {0, 0, 0, 0}}}});
  cmd.setPipeline(p);
  cmd.setVertexBuffer(0, vb);
  bind(cmd);
  cmd.draw(3);
  cmd.endRenderPass();
  ctx.submitAndWait(std::move(cmd));
}

// fragment_atomics.frag over kTriangle on 20x16: every fragment that is covered and not
// discarded ((x + 2y) % 5 == 0 are) adds 1 to a total and to its pixel's counter, and stores
// its index + 1 in marks. Expected from the top-left rule: the total is the count of such
// pixels exactly (helper lanes, which the shader's derivative brings in, add nothing); each
// pixel's counter is 1 there and 0 elsewhere; marks likewise.
Result fragmentAtomics(Context& ctx) {
  ctx.require(ctx.caps().fragmentStores, "storage writes from fragment shaders");
  ctx.requireFormat(Format::RGBA8Unorm, rhi::kFormatRenderTarget, "a colour attachment");
  const uint32_t w = 20, h = 16;
  const uint64_t countBytes = 4 * (1 + uint64_t(w) * h), markBytes = 4 * uint64_t(w) * h;
  rhi::Buffer counts = ctx.buffer({.size = countBytes, .usage = rhi::kBufferStorage, .name = "counts"});
  rhi::Buffer marks = ctx.buffer({.size = markBytes, .usage = rhi::kBufferStorage, .name = "marks"});
  {
    rhi::CommandList fill = ctx.device().commands("fill");
    fill.fillBuffer(counts, 0, countBytes, 0);
    fill.fillBuffer(marks, 0, markBytes, 0);
    ctx.submitAndWait(std::move(fill));
  }
  drawTriangle(ctx, w, h, "fragment_atomics.frag", [&](rhi::CommandList& cmd) {
    cmd.bindBuffer("Counts", counts);
    cmd.bindBuffer("Marks", marks);
    cmd.pushConstants(w);
  });
  std::vector<uint32_t> expectedCounts(1 + w * h, 0), expectedMarks(w * h, 0);
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x)
      if (covered(kTriangle, x + 0.5, y + 0.5) && (x + 2 * y) % 5 != 0) {
        const uint32_t i = y * w + x;
        ++expectedCounts[0];
        expectedCounts[1 + i] = 1;
        expectedMarks[i] = i + 1;
      }
  const std::vector<uint32_t> got = readWords(ctx, counts);
  ctx.expectEqual(got[0], expectedCounts[0], "atomicAdd total of the fragments");
  ctx.expectBytes(rhi::bytesOf(got), rhi::bytesOf(expectedCounts), "total and per-pixel atomic counters");
  ctx.expectBytes(ctx.device().readBuffer(marks), rhi::bytesOf(expectedMarks), "plain stores per pixel");
  return ctx.result();
}

// fragment_image_store.frag over kTriangle on 20x16: an R32Uint storage image, first all
// 0xFFFFFFFF, gets x * 1000 + y + 1 at every covered pixel (top-left rule) and keeps the
// sentinel elsewhere (helper lanes store nothing).
Result fragmentImageStore(Context& ctx) {
  ctx.require(ctx.caps().fragmentStores, "storage writes from fragment shaders");
  ctx.requireFormat(Format::RGBA8Unorm, rhi::kFormatRenderTarget, "a colour attachment");
  ctx.requireFormat(Format::R32Uint, rhi::kFormatStorage, "a storage image");
  const uint32_t w = 20, h = 16;
  rhi::Texture img = ctx.texture(
      {.format = Format::R32Uint, .width = w, .height = h, .usage = rhi::kTextureStorage, .name = "fragment-image"});
  ctx.device().writeTexture(img, rhi::bytesOf(std::vector<uint32_t>(w * h, 0xFFFFFFFFu)));
  drawTriangle(ctx, w, h, "fragment_image_store.frag",
               [&](rhi::CommandList& cmd) { cmd.bindStorageTexture("image", img); });
  ctx.compareExact(
      ctx.device().readTexture(img),
      makeImage(Format::R32Uint, w, h,
                [](uint32_t x, uint32_t y) {
                  return V{covered(kTriangle, x + 0.5, y + 0.5) ? double(x * 1000 + y + 1) : 4294967295.0, 0, 0, 0};
                }),
      "image stored at gl_FragCoord");
  return ctx.result();
}

// vertex_stores.vert: a draw of 30 vertices from 5 and an indexed draw of 6 indices (40, 41,
// 42, 42, 41, 43) with vertex offset 20 record v = gl_VertexIndex (5..34 and 60..63):
// values[v] = 7v + 3 and bit v of seen; every other value keeps its 0xFFFFFFFF and every other
// bit stays 0. Nothing is rasterized (the positions are outside the clip volume).
Result vertexStores(Context& ctx) {
  ctx.require(ctx.caps().vertexStores, "storage writes from vertex shaders");
  ctx.requireFormat(Format::RGBA8Unorm, rhi::kFormatRenderTarget, "a colour attachment");
  const uint32_t values = 128;
  const uint64_t bytes = 4 * (4 + uint64_t(values));
  rhi::Buffer record = ctx.buffer({.size = bytes, .usage = rhi::kBufferStorage, .name = "vertex-record"});
  const std::vector<uint32_t> indices{40, 41, 42, 42, 41, 43};
  rhi::Buffer ib =
      ctx.buffer({.size = 24, .usage = rhi::kBufferIndex, .name = "vertex-indices"}, rhi::bytesOf(indices));
  rhi::Texture target = renderTarget(ctx, Format::RGBA8Unorm, 8, 8, "vertex-stores-target");
  rhi::Pipeline p = ctx.pipeline(rhi::GraphicsPipelineDesc{.vertex = ctx.shader("vertex_stores.vert"),
                                                           .fragment = ctx.shader("discard.frag"),
                                                           .colorTargets = {{.format = Format::RGBA8Unorm}},
                                                           .name = "vertex_stores"});
  rhi::CommandList cmd = ctx.device().commands("vertex_stores");
  cmd.fillBuffer(record, 0, 16, 0);
  cmd.fillBuffer(record, 16, bytes - 16, 0xFFFFFFFFu);
  cmd.beginRenderPass({.name = "vertex_stores", .colors = {{.texture = target, .clear = {0, 0, 0, 0}}}});
  cmd.setPipeline(p);
  cmd.bindBuffer("VertexRecord", record);
  cmd.draw(30, 1, 5);
  cmd.setIndexBuffer(ib, rhi::IndexType::Uint32);
  cmd.drawIndexed(6, 1, 0, 20);
  cmd.endRenderPass();
  ctx.submitAndWait(std::move(cmd));
  std::vector<uint32_t> expected(4 + values, 0xFFFFFFFFu);
  std::fill(expected.begin(), expected.begin() + 4, 0u);
  auto record1 = [&](uint32_t v) {
    expected[v / 32] |= 1u << (v % 32);
    expected[4 + v] = 7 * v + 3;
  };
  for (uint32_t v = 5; v < 35; ++v) record1(v);
  for (uint32_t i : indices) record1(i + 20);
  ctx.expectBytes(ctx.device().readBuffer(record), rhi::bytesOf(expected), "seen bits and values by gl_VertexIndex");
  ctx.compareExact(ctx.device().readTexture(target),
                   makeImage(Format::RGBA8Unorm, 8, 8,
                             [](uint32_t, uint32_t) {
                               return V{0, 0, 0, 0};
                             }),
                   "nothing rasterized");
  return ctx.result();
}

}  // namespace

void registerStoreCases(std::vector<Case>& out) {
  out.push_back({"fragment_atomics",
                 "fragment atomicAdd and stores count a triangle's pixels exactly (no helper lanes, no discarded)",
                 fragmentAtomics});
  out.push_back({"fragment_image_store", "fragment imageStore at gl_FragCoord over a triangle", fragmentImageStore});
  out.push_back({"vertex_stores", "vertex-shader stores and atomicOr indexed by gl_VertexIndex", vertexStores});
}

}  // namespace squall::conformance
