// Rasterization and output merging: coverage rules, depth test/readback/sampling, MRT,
// blending, viewport and scissor.
#include <algorithm>
#include <cmath>
#include <utility>

#include "helpers.h"

namespace squall::conformance {

namespace {

using Tri = std::array<std::array<double, 2>, 3>;

// Whether the pixel centre (px, py) is covered by a triangle under the top-left rule, in
// framebuffer coordinates (y down): a centre on an edge is covered only if the edge is a top edge
// (horizontal, the triangle below it) or a left edge (the triangle to its right). Exact: the cases
// put vertices on multiples of 1/4 pixel, where every edge function below is exact in double.
bool coveredTopLeft(Tri t, double px, double py) {
  auto cross = [](std::array<double, 2> a, std::array<double, 2> b, double x, double y) {
    return (b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0]);
  };
  const double area = cross(t[0], t[1], t[2][0], t[2][1]);
  if (area == 0) return false;
  if (area < 0) std::swap(t[1], t[2]);  // orient so that the inside is where every edge function > 0
  for (int i = 0; i < 3; ++i) {
    const auto& a = t[i];
    const auto& b = t[(i + 1) % 3];
    const double e = cross(a, b, px, py);
    if (e > 0) continue;
    if (e < 0) return false;
    const double dx = b[0] - a[0], dy = b[1] - a[1];
    const bool top = dy == 0 && dx > 0;  // with this orientation: inside below the edge
    const bool left = dy < 0;            // inside to the right of the edge
    if (!top && !left) return false;
  }
  return true;
}

// Draws the triangles with additive blending of 64/255 each, so that a pixel's code counts the
// triangles covering it (a gap reads 0, a double hit 128), and compares with the host's count.
// Exact: 64 and 128 are exact codes and the blend of exact codes is exact.
Result coverageCase(Context& ctx, uint32_t w, uint32_t h, const std::vector<Tri>& tris,
                    const std::function<uint32_t(uint32_t, uint32_t)>& expectedCount) {
  ctx.requireFormat(Format::RGBA8Unorm, rhi::kFormatRenderTarget | rhi::kFormatBlend, "a blended colour attachment");
  std::vector<ColorVertex> verts;
  for (const Tri& t : tris) appendTriangle(verts, t, w, h, {unorm8(64), 0, 0, 0});
  const rhi::BlendState add{.enabled = true,
                            .srcColor = rhi::BlendFactor::One,
                            .dstColor = rhi::BlendFactor::One,
                            .srcAlpha = rhi::BlendFactor::One,
                            .dstAlpha = rhi::BlendFactor::One};
  const auto got = drawColored(ctx, Format::RGBA8Unorm, w, h, verts, add);
  const auto expected = makeImage(Format::RGBA8Unorm, w, h, [&](uint32_t x, uint32_t y) {
    return std::array<double, 4>{expectedCount(x, y) * 64 / 255.0, 0, 0, 0};
  });
  ctx.compareExact(got, expected, "coverage");  // R = 64 x the triangles covering the pixel
  return ctx.result();
}

// Vulkan (and GL) require that a sample on an edge shared by two triangles is covered by exactly
// one of them, whatever tie rule they use. Two regions are tiled by triangles whose shared edges
// run through pixel centres (a fan of 8 around a pixel centre: vertical, horizontal and diagonal
// edges) or at odd slopes (quarter-pixel vertices); the outer edges lie on pixel edges, so every
// pixel inside is covered exactly once under any rule. Exact, no pixel budget.
Result rasterSharedEdges(Context& ctx) {
  const double c = 8.5;
  const std::array<std::array<double, 2>, 8> ring{{{2, 2}, {c, 2}, {15, 2}, {15, c}, {15, 15}, {c, 15}, {2, 15}, {2, c}}};
  std::vector<Tri> tris;
  for (size_t i = 0; i < ring.size(); ++i) tris.push_back({{{c, c}, ring[i], ring[(i + 1) % ring.size()]}});
  tris.push_back({{{17, 1}, {20.25, 1}, {27.75, 15}}});
  tris.push_back({{{17, 1}, {27.75, 15}, {17, 15}}});
  tris.push_back({{{20.25, 1}, {31, 1}, {31, 15}}});
  tris.push_back({{{20.25, 1}, {31, 15}, {27.75, 15}}});
  return coverageCase(ctx, 32, 16, tris, [](uint32_t x, uint32_t y) -> uint32_t {
    const bool fan = x >= 2 && x < 15 && y >= 2 && y < 15;
    const bool quad = x >= 17 && x < 31 && y >= 1 && y < 15;
    return fan || quad ? 1 : 0;
  });
}

// squall's rule for every backend (DESIGN: the CPU rasterizer implements it, Vulkan and GL
// hardware uses it): top-left, in framebuffer coordinates with y down. Triangles whose own edges
// run through rows and columns of pixel centres: top and left edges cover them, bottom and right
// edges do not. Expected from coveredTopLeft; exact, no budget (the rule decides every centre).
Result rasterTopLeftRule(Context& ctx) {
  const std::vector<Tri> tris{
      {{{1.5, 1.5}, {7.5, 1.5}, {1.5, 7.5}}},      // top and left edges on centres; hypotenuse too
      {{{14.5, 8.5}, {14.5, 14.5}, {8.5, 14.5}}},  // right and bottom edges on centres
      {{{9, 1.5}, {15, 1.5}, {12, 5.5}}},          // a top edge
      {{{2, 13.5}, {8, 13.5}, {5, 9.5}}},          // a bottom edge
  };
  return coverageCase(ctx, 16, 16, tris, [&](uint32_t x, uint32_t y) {
    uint32_t n = 0;
    for (const Tri& t : tris) n += coveredTopLeft(t, x + 0.5, y + 0.5) ? 1 : 0;
    return n;
  });
}

// ---------------------------------------------------------------------------------------------
// Depth.

// A quad over the whole w x h target whose depth is the plane z = 0.5 x / w + 0.5 y / h
// (framebuffer coordinates), so a pixel centre's depth is known exactly.
std::vector<ColorVertex> depthPlane(uint32_t w, uint32_t h) {
  std::vector<ColorVertex> v;
  auto vert = [&](double x, double y) {
    v.push_back({ndcX(x, w), ndcY(y, h), float(0.5 * x / w + 0.5 * y / h), 1, 1, 1, 1, 1});
  };
  const std::pair<uint32_t, uint32_t> corners[] = {{0, 0}, {w, 0}, {0, h}, {w, 0}, {w, h}, {0, h}};
  for (auto [x, y] : corners) vert(x, y);
  return v;
}
double depthPlaneAt(uint32_t x, uint32_t y, uint32_t w, uint32_t h) {
  return 0.5 * (x + 0.5) / w + 0.5 * (y + 0.5) / h;
}

// Renders depthPlane into a new D32F texture with a depth-only pipeline (no fragment shader).
rhi::Texture renderDepthPlane(Context& ctx, uint32_t w, uint32_t h, uint32_t extraUsage) {
  rhi::Texture depth = renderTarget(ctx, Format::D32F, w, h, ctx.caseName() + "-depth", extraUsage);
  rhi::Buffer vb = vertexBuffer(ctx, depthPlane(w, h), ctx.caseName() + "-plane");
  rhi::Pipeline p = ctx.pipeline(rhi::GraphicsPipelineDesc{
      .vertex = ctx.shader("position.vert"),
      .vertexLayout = {.buffers = {{.stride = sizeof(ColorVertex)}},
                       .attributes = {{.location = 0, .format = rhi::VertexFormat::Float4}}},
      .depth = {.format = Format::D32F, .test = true, .write = true, .compare = rhi::CompareOp::Always},
      .name = ctx.caseName() + "-depth-only"});
  rhi::CommandList cmd = ctx.device().commands(ctx.caseName());
  cmd.beginRenderPass({.name = "depth plane", .depth = {.texture = depth, .clear = 1.0f}});
  cmd.setPipeline(p);
  cmd.setVertexBuffer(0, vb);
  cmd.draw(6);
  cmd.endRenderPass();
  ctx.submitAndWait(std::move(cmd));
  return depth;
}

// The depth of a plane at a pixel centre: rasterizers evaluate it from snapped vertices as a
// plane or from barycentrics in fp32, and Vulkan leaves that rounding to the implementation. The
// values here are multiples of 1/64, so a careful rasterizer is exact; allow 1e-6 absolute
// (about 16 ulp at 0.5) for a different order of evaluation.
constexpr double kDepthTolerance = 1e-6;

// Four rects drawn in order with depth test Less: near, far (hidden where near is), middle
// (hidden behind near, visible over far), and one at exactly the middle's depth (Less rejects
// equality). Colour: exact codes. Depth: constant-z rects are z exactly under plane evaluation;
// allow 2 ulp for barycentric evaluation.
Result depthTest(Context& ctx) {
  ctx.requireFormat(Format::D32F, rhi::kFormatDepthTarget, "a depth attachment");
  const uint32_t w = 16, h = 16;
  std::vector<ColorVertex> v;
  appendRect(v, 0, 2, 12, 14, w, h, {0, 1, 0, 1}, 0.25f);  // green, near
  appendRect(v, 4, 2, 16, 14, w, h, {1, 0, 0, 1}, 0.75f);  // red, far
  appendRect(v, 8, 2, 16, 14, w, h, {0, 0, 1, 1}, 0.5f);   // blue, middle
  appendRect(v, 12, 2, 16, 14, w, h, {1, 1, 0, 1}, 0.5f);  // yellow, equal to blue: rejected
  rhi::Texture color = renderTarget(ctx, Format::RGBA8Unorm, w, h, "depth_test-color");
  rhi::Texture depth = renderTarget(ctx, Format::D32F, w, h, "depth_test-depth");
  rhi::Buffer vb = vertexBuffer(ctx, v, "depth_test-rects");
  rhi::Pipeline p = ctx.pipeline(rhi::GraphicsPipelineDesc{
      .vertex = ctx.shader("pos_color.vert"),
      .fragment = ctx.shader("color.frag"),
      .vertexLayout = colorVertexLayout(),
      .colorTargets = {{.format = Format::RGBA8Unorm}},
      .depth = {.format = Format::D32F, .test = true, .write = true, .compare = rhi::CompareOp::Less},
      .name = "depth_test"});
  rhi::CommandList cmd = ctx.device().commands("depth_test");
  cmd.beginRenderPass({.name = "depth_test",
                       .colors = {{.texture = color, .clear = {0, 0, 0, 0}}},
                       .depth = {.texture = depth, .clear = 1.0f}});
  cmd.setPipeline(p);
  cmd.setVertexBuffer(0, vb);
  cmd.draw(uint32_t(v.size()));
  cmd.endRenderPass();
  ctx.submitAndWait(std::move(cmd));

  auto inside = [](uint32_t y) { return y >= 2 && y < 14; };
  ctx.compareExact(ctx.device().readTexture(color),
                   makeImage(Format::RGBA8Unorm, w, h,
                             [&](uint32_t x, uint32_t y) -> std::array<double, 4> {
                               if (!inside(y)) return {0, 0, 0, 0};
                               return x < 12 ? std::array<double, 4>{0, 1, 0, 1} : std::array<double, 4>{0, 0, 1, 1};
                             }),
                   "colour");
  ctx.compareImage(ctx.device().readTexture(depth), makeExpected(w, h, 1, [&](uint32_t x, uint32_t y) {
                     return std::array<double, 4>{!inside(y) ? 1.0 : x < 12 ? 0.25 : 0.5, 0, 0, 0};
                   }),
                   {.threshold = 2, .unit = Unit::Ulp}, "depth");
  return ctx.result();
}

// A sloped plane written by a depth-only pipeline, read back. Tolerance: kDepthTolerance.
Result depthReadback(Context& ctx) {
  ctx.requireFormat(Format::D32F, rhi::kFormatDepthTarget, "a depth attachment");
  const uint32_t w = 16, h = 8;
  rhi::Texture depth = renderDepthPlane(ctx, w, h, 0);
  ctx.compareImage(ctx.device().readTexture(depth), makeExpected(w, h, 1, [&](uint32_t x, uint32_t y) {
                     return std::array<double, 4>{depthPlaneAt(x, y, w, h), 0, 0, 0};
                   }),
                   {.threshold = kDepthTolerance, .unit = Unit::Abs}, "depth");
  return ctx.result();
}

// The plane's depth sampled as a float texture (sampler2D, nearest, at texel centres) into an
// R32F target. Sampling returns the stored float, so the tolerance is kDepthTolerance again.
Result depthSample(Context& ctx) {
  ctx.requireFormat(Format::D32F, rhi::kFormatDepthTarget | rhi::kFormatSampled, "a sampled depth attachment");
  ctx.requireFormat(Format::R32F, rhi::kFormatRenderTarget, "a colour attachment");
  const uint32_t w = 16, h = 8;
  rhi::Texture depth = renderDepthPlane(ctx, w, h, rhi::kTextureSampled);
  rhi::Texture out = renderTarget(ctx, Format::R32F, w, h, "depth_sample-out");
  rhi::Sampler s = ctx.sampler({.name = "nearest"});
  rhi::Pipeline p = fullscreenPipeline(ctx, "sample_depth.frag", {{.format = Format::R32F}}, "depth_sample");
  rhi::CommandList cmd = ctx.device().commands("depth_sample");
  cmd.beginRenderPass({.name = "sample depth", .colors = {{.texture = out}}});
  cmd.setPipeline(p);
  cmd.bindTexture("depthTexture", depth, s);
  cmd.draw(3);
  cmd.endRenderPass();
  ctx.submitAndWait(std::move(cmd));
  ctx.compareImage(ctx.device().readTexture(out), makeExpected(w, h, 1, [&](uint32_t x, uint32_t y) {
                     return std::array<double, 4>{depthPlaneAt(x, y, w, h), 0, 0, 0};
                   }),
                   {.threshold = kDepthTolerance, .unit = Unit::Abs}, "sampled depth");
  return ctx.result();
}

// The plane sampled through a compare sampler (sampler2DShadow, LessEqual, nearest): the shader's
// reference is the plane's depth +1/256 on even pixels (x + y) and -1/256 on odd ones, so the
// comparison ref <= depth fails (0) on even and passes (1) on odd pixels: a checkerboard. The
// margin is far beyond depth precision; the results 0 and 1 are exact.
Result depthCompareSample(Context& ctx) {
  ctx.requireFormat(Format::D32F, rhi::kFormatDepthTarget | rhi::kFormatSampled, "a sampled depth attachment");
  ctx.requireFormat(Format::R32F, rhi::kFormatRenderTarget, "a colour attachment");
  const uint32_t w = 16, h = 8;
  rhi::Texture depth = renderDepthPlane(ctx, w, h, rhi::kTextureSampled);
  rhi::Texture out = renderTarget(ctx, Format::R32F, w, h, "depth_compare-out");
  rhi::Sampler s = ctx.sampler({.compare = true, .compareOp = rhi::CompareOp::LessEqual, .name = "compare"});
  rhi::Pipeline p =
      fullscreenPipeline(ctx, "sample_depth_compare.frag", {{.format = Format::R32F}}, "depth_compare_sample");
  rhi::CommandList cmd = ctx.device().commands("depth_compare_sample");
  cmd.beginRenderPass({.name = "compare depth", .colors = {{.texture = out}}});
  cmd.setPipeline(p);
  cmd.bindTexture("shadowMap", depth, s);
  cmd.draw(3);
  cmd.endRenderPass();
  ctx.submitAndWait(std::move(cmd));
  ctx.compareExact(ctx.device().readTexture(out), makeImage(Format::R32F, w, h, [](uint32_t x, uint32_t y) {
                     return std::array<double, 4>{(x + y) % 2 ? 1.0 : 0.0, 0, 0, 0};
                   }),
                   "compare result");
  return ctx.result();
}

// ---------------------------------------------------------------------------------------------
// Four colour targets of four formats, each written a function of the pixel. Exact: RGBA8 gets
// codes k/255 (float -> unorm conversion rounds to nearest: Vulkan's recommendation and what
// every squall backend does); halves, floats and uints get exactly representable values.
Result mrtFourTargets(Context& ctx) {
  ctx.require(ctx.caps().limits.maxColorTargets >= 4, "4 colour targets");
  const std::array<Format, 4> formats{Format::RGBA8Unorm, Format::RGBA16F, Format::R32F, Format::R32Uint};
  for (Format f : formats) ctx.requireFormat(f, rhi::kFormatRenderTarget, "a colour attachment");
  const uint32_t w = 16, h = 8;
  std::vector<rhi::Texture> targets;
  rhi::RenderPassDesc pass{.name = "mrt"};
  std::vector<rhi::ColorTargetState> states;
  for (size_t i = 0; i < formats.size(); ++i) {
    targets.push_back(renderTarget(ctx, formats[i], w, h, "mrt-" + std::to_string(i)));
    pass.colors.push_back({.texture = targets.back()});
    states.push_back({.format = formats[i]});
  }
  rhi::Pipeline p = fullscreenPipeline(ctx, "mrt.frag", states, "mrt");
  rhi::CommandList cmd = ctx.device().commands("mrt");
  cmd.beginRenderPass(pass);
  cmd.setPipeline(p);
  cmd.draw(3);
  cmd.endRenderPass();
  ctx.submitAndWait(std::move(cmd));

  using V = std::array<double, 4>;
  ctx.compareExact(ctx.device().readTexture(targets[0]), makeImage(formats[0], w, h, [](uint32_t x, uint32_t y) {
                     return V{17.0 * x / 255, 17.0 * y / 255, (255 - 17.0 * x) / 255, 51 / 255.0};
                   }),
                   "target 0 (RGBA8Unorm)");
  ctx.compareExact(ctx.device().readTexture(targets[1]), makeImage(formats[1], w, h, [](uint32_t x, uint32_t y) {
                     return V{double(x), double(y), x * 0.25, -1.0};
                   }),
                   "target 1 (RGBA16F)");
  ctx.compareExact(ctx.device().readTexture(targets[2]), makeImage(formats[2], w, h, [](uint32_t x, uint32_t y) {
                     return V{x * 16.0 + y + 0.5, 0, 0, 0};
                   }),
                   "target 2 (R32F)");
  ctx.compareExact(ctx.device().readTexture(targets[3]), makeImage(formats[3], w, h, [](uint32_t x, uint32_t y) {
                     return V{double(y * 16u + x + 0xABC00000u), 0, 0, 0};
                   }),
                   "target 3 (R32Uint)");
  return ctx.result();
}

// ---------------------------------------------------------------------------------------------
// Blending: blend_source.frag writes exact 8-bit codes (17x, 17y, 255 - 17x, 17 floor((x+y)/2))
// over a target cleared to the codes (51, 102, 204, 255). Expected: the blend equation in real
// numbers on those codes, clamped to [0, 1]. Tolerance: 1 level of the 8-bit result. The inputs
// are exact codes, but blend units may compute the products in 8-bit fixed point with their
// own rounding ((a * b + 128) / 255 approximations), so the stored code may be the neighbour of
// the correctly rounded one.
constexpr std::array<float, 4> kBlendDst{unorm8(51), unorm8(102), unorm8(204), 1.0f};

std::array<double, 4> blendSource(uint32_t x, uint32_t y) {
  return {17.0 * x / 255, 17.0 * y / 255, (255 - 17.0 * x) / 255, 17.0 * ((x + y) / 2) / 255};
}

Result blendCase(Context& ctx, const rhi::BlendState& blend,
                 std::array<double, 4> (*equation)(std::array<double, 4> src, std::array<double, 4> dst)) {
  ctx.requireFormat(Format::RGBA8Unorm, rhi::kFormatRenderTarget | rhi::kFormatBlend, "a blended colour attachment");
  const uint32_t w = 16, h = 16;
  rhi::Texture t = renderTarget(ctx, Format::RGBA8Unorm, w, h, ctx.caseName());
  rhi::Pipeline p = fullscreenPipeline(ctx, "blend_source.frag", {{.format = Format::RGBA8Unorm, .blend = blend}},
                                       ctx.caseName());
  rhi::CommandList cmd = ctx.device().commands(ctx.caseName());
  cmd.beginRenderPass({.name = ctx.caseName(), .colors = {{.texture = t, .clear = kBlendDst}}});
  cmd.setPipeline(p);
  cmd.draw(3);
  cmd.endRenderPass();
  ctx.submitAndWait(std::move(cmd));
  const std::array<double, 4> dst{51 / 255.0, 102 / 255.0, 204 / 255.0, 1.0};
  ctx.compareImage(ctx.device().readTexture(t), makeExpected(w, h, 4, [&](uint32_t x, uint32_t y) {
                     auto r = equation(blendSource(x, y), dst);
                     for (double& c : r) c = std::clamp(c, 0.0, 1.0);
                     return r;
                   }),
                   {.threshold = 1.0}, "blend");
  return ctx.result();
}

Result blendAdditive(Context& ctx) {
  const rhi::BlendState add{.enabled = true,
                            .srcColor = rhi::BlendFactor::One,
                            .dstColor = rhi::BlendFactor::One,
                            .srcAlpha = rhi::BlendFactor::One,
                            .dstAlpha = rhi::BlendFactor::One};
  return blendCase(ctx, add, [](std::array<double, 4> s, std::array<double, 4> d) {
    return std::array<double, 4>{s[0] + d[0], s[1] + d[1], s[2] + d[2], s[3] + d[3]};
  });
}

Result blendAlpha(Context& ctx) {
  const rhi::BlendState over{.enabled = true,
                             .srcColor = rhi::BlendFactor::SrcAlpha,
                             .dstColor = rhi::BlendFactor::OneMinusSrcAlpha,
                             .srcAlpha = rhi::BlendFactor::One,
                             .dstAlpha = rhi::BlendFactor::OneMinusSrcAlpha};
  return blendCase(ctx, over, [](std::array<double, 4> s, std::array<double, 4> d) {
    const double a = s[3];
    return std::array<double, 4>{s[0] * a + d[0] * (1 - a), s[1] * a + d[1] * (1 - a), s[2] * a + d[2] * (1 - a),
                                 a + d[3] * (1 - a)};
  });
}

// ---------------------------------------------------------------------------------------------
// Viewport and scissor: three draws into a 32x32 target, each rect's edges on pixel edges, so
// coverage is exact.
//  1. viewport (8, 4, 16x8): a rect over NDC [-1, 0]^2 -> the viewport's top-left quarter,
//     pixels [8, 16) x [4, 8) (the viewport maps NDC y = -1 to its top row);
//  2. full viewport, scissor (20, 16, 8x12): a fullscreen rect -> pixels [20, 28) x [16, 28);
//  3. viewport (0, 24, 8x8) and scissor (2, 26, 4x4): a fullscreen rect -> [2, 6) x [26, 30).
Result viewportScissor(Context& ctx) {
  const uint32_t w = 32, h = 32;
  std::vector<ColorVertex> v;
  appendRect(v, 0, 0, 8, 4, 16, 8, {1, 0, 0, 1});  // in the 16x8 viewport's pixels
  appendRect(v, 0, 0, 32, 32, 32, 32, {0, 1, 0, 1});
  appendRect(v, 0, 0, 8, 8, 8, 8, {0, 0, 1, 1});
  rhi::Texture t = renderTarget(ctx, Format::RGBA8Unorm, w, h, "viewport_scissor");
  rhi::Buffer vb = vertexBuffer(ctx, v, "viewport_scissor-rects");
  rhi::Pipeline p = ctx.pipeline(rhi::GraphicsPipelineDesc{.vertex = ctx.shader("pos_color.vert"),
                                                           .fragment = ctx.shader("color.frag"),
                                                           .vertexLayout = colorVertexLayout(),
                                                           .colorTargets = {{.format = Format::RGBA8Unorm}},
                                                           .name = "viewport_scissor"});
  rhi::CommandList cmd = ctx.device().commands("viewport_scissor");
  cmd.beginRenderPass({.name = "viewport_scissor", .colors = {{.texture = t}}});
  cmd.setPipeline(p);
  cmd.setVertexBuffer(0, vb);
  cmd.setViewport({.x = 8, .y = 4, .width = 16, .height = 8});
  cmd.draw(6, 1, 0);
  cmd.setViewport({.x = 0, .y = 0, .width = 32, .height = 32});
  cmd.setScissor({.x = 20, .y = 16, .width = 8, .height = 12});
  cmd.draw(6, 1, 6);
  cmd.setViewport({.x = 0, .y = 24, .width = 8, .height = 8});
  cmd.setScissor({.x = 2, .y = 26, .width = 4, .height = 4});
  cmd.draw(6, 1, 12);
  cmd.endRenderPass();
  ctx.submitAndWait(std::move(cmd));
  auto in = [](uint32_t x, uint32_t y, uint32_t x0, uint32_t y0, uint32_t x1, uint32_t y1) {
    return x >= x0 && x < x1 && y >= y0 && y < y1;
  };
  ctx.compareExact(ctx.device().readTexture(t),
                   makeImage(Format::RGBA8Unorm, w, h,
                             [&](uint32_t x, uint32_t y) -> std::array<double, 4> {
                               if (in(x, y, 8, 4, 16, 8)) return {1, 0, 0, 1};
                               if (in(x, y, 20, 16, 28, 28)) return {0, 1, 0, 1};
                               if (in(x, y, 2, 26, 6, 30)) return {0, 0, 1, 1};
                               return {0, 0, 0, 0};
                             }),
                   "viewport/scissor");
  return ctx.result();
}

// discard.frag on a 16x8 target cleared to (0, 0, 0.2, 1): a pixel keeps the clear colour where
// main discards it (x + y even) or a function main calls does (x a multiple of 3), and gets the
// shader's exact codes (17x, 17y, 255, 255) elsewhere. Exact.
Result discardFragments(Context& ctx) {
  ctx.requireFormat(Format::RGBA8Unorm, rhi::kFormatRenderTarget, "a colour attachment");
  const uint32_t w = 16, h = 8;
  rhi::Texture out = renderTarget(ctx, Format::RGBA8Unorm, w, h, "discard");
  rhi::Pipeline p = fullscreenPipeline(ctx, "discard.frag", {{.format = Format::RGBA8Unorm}}, "discard");
  rhi::CommandList cmd = ctx.device().commands("discard");
  cmd.beginRenderPass({.name = "discard", .colors = {{.texture = out, .clear = {0, 0, unorm8(51), 1}}}});
  cmd.setPipeline(p);
  cmd.draw(3);
  cmd.endRenderPass();
  ctx.submitAndWait(std::move(cmd));
  using V = std::array<double, 4>;
  ctx.compareExact(ctx.device().readTexture(out), makeImage(Format::RGBA8Unorm, w, h, [](uint32_t x, uint32_t y) {
                     if ((x + y) % 2 == 0 || x % 3 == 0) return V{0, 0, 51 / 255.0, 1};
                     return V{17.0 * x / 255, 17.0 * y / 255, 1, 1};
                   }),
                   "discarded and kept pixels");
  return ctx.result();
}

}  // namespace

void registerRasterCases(std::vector<Case>& out) {
  out.push_back({"raster_shared_edges", "edges shared by triangles cover each pixel exactly once", rasterSharedEdges});
  out.push_back({"raster_top_left_rule", "pixel centres on triangle edges follow the top-left rule", rasterTopLeftRule});
  out.push_back({"depth_test", "depth test Less: near hides far, equal is rejected", depthTest});
  out.push_back({"depth_readback", "D32F written by a sloped plane, read back", depthReadback});
  out.push_back({"depth_sample", "a D32F attachment sampled as a float texture", depthSample});
  out.push_back({"depth_compare_sample", "a D32F attachment sampled with a compare sampler", depthCompareSample});
  out.push_back({"mrt_four_targets", "four colour targets of four formats in one pass", mrtFourTargets});
  out.push_back({"blend_additive", "additive blending (One, One) on RGBA8", blendAdditive});
  out.push_back({"blend_alpha", "alpha blending (SrcAlpha, OneMinusSrcAlpha) on RGBA8", blendAlpha});
  out.push_back({"viewport_scissor", "viewport mapping and scissor rects", viewportScissor});
  out.push_back({"discard", "discard from main and from a function main calls", discardFragments});
}

}  // namespace squall::conformance
