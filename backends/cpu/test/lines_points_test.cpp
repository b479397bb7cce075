// The CPU backend's lines and points beyond the conformance cases' few: many random lines over
// several tiles against the diamond-exit rule computed here another way (separating axes), and
// points of random sizes and positions against the point-square rule, with their clamping to
// the reported size range.
#include <gtest/gtest.h>
#include <squall/backends.h>
#include <squall/rhi/device.h>
#include <squall/shaders.h>
#include <squall/test/device.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <random>

SQUALL_DECLARE_SHADER_LIBRARY(squall_conformance_shaders)

namespace squall::rhi {
namespace {

Shader shader(Device& d, const char* name) {
  return d.createShader(shaders::find(shaders::squall_conformance_shaders(), name).spirv(), name);
}

// Coordinates in 1/256 pixel (the grid every backend here snaps to), so everything below is
// exact integer arithmetic.
constexpr int64_t kOne = 256;

// The diamond-exit rule (Vulkan spec, "Bresenham Line Segment Rasterization"): pixel (x, y) is
// produced when the segment a -> b meets the open diamond |p - c|_1 < 1/2 around its centre c
// and b is not inside it. Whether a closed segment and an open convex polygon meet, by the
// separating axis theorem: they are disjoint exactly when their projections on one of the
// diamond's edge normals (1, 1), (1, -1) or on the segment's normal do not overlap (the
// diamond's projection an open interval, the segment's a closed one). Doubled coordinates keep
// the half-pixel radius an integer.
bool producedBySat(int64_t ax, int64_t ay, int64_t bx, int64_t by, int64_t px, int64_t py) {
  const int64_t cx = 2 * (px * kOne + kOne / 2), cy = 2 * (py * kOne + kOne / 2);
  ax *= 2, ay *= 2, bx *= 2, by *= 2;
  const int64_t r = kOne;  // the radius 1/2 pixel, doubled
  if (std::abs(bx - cx) + std::abs(by - cy) < r) return false;
  auto separated = [&](int64_t nx, int64_t ny, int64_t support) {
    const int64_t c = nx * cx + ny * cy;
    const int64_t sa = nx * ax + ny * ay, sb = nx * bx + ny * by;
    return std::max(sa, sb) <= c - support || std::min(sa, sb) >= c + support;
  };
  if (separated(1, 1, r) || separated(1, -1, r)) return false;
  const int64_t mx = -(by - ay), my = bx - ax;  // the segment's normal; the diamond's support on it: r * |m|_inf
  return !separated(mx, my, r * std::max(std::abs(mx), std::abs(my)));
}

// 300 random lines (end points anywhere on the 1/256 grid in and around a 100x72 target, so
// lines cross the 32-pixel tiles, get clipped by the render area and end in every sub-pixel
// position) drawn with additive blending of one 8-bit level each: every pixel's red code is the
// count of lines that produced it, compared with the rule above. Exact.
TEST(CpuLines, RandomLinesFollowTheDiamondExitRule) {
  auto d = test::validatedDevice("cpu");
  const uint32_t w = 100, h = 72;
  struct V {
    float p[4], c[4];
  };
  struct L {
    int64_t ax, ay, bx, by;
  };
  std::mt19937 rng(18);
  std::uniform_int_distribution<int64_t> ux(-8 * kOne, (w + 8) * kOne), uy(-8 * kOne, (h + 8) * kOne);
  std::vector<L> lines;
  std::vector<V> verts;
  for (int i = 0; i < 300; ++i) {
    L l{ux(rng), uy(rng), ux(rng), uy(rng)};
    if (i % 4 == 0) l.by = l.ay + (l.bx - l.ax) / 3;  // some shallow and some axis-aligned ones too
    if (i % 7 == 0) l.bx = l.ax;
    lines.push_back(l);
    for (const auto& [x, y] : {std::pair{l.ax, l.ay}, std::pair{l.bx, l.by}})
      verts.push_back(
          {{float(double(x) / kOne / w * 2 - 1), float(double(y) / kOne / h * 2 - 1), 0, 1}, {1.0f / 255, 0, 0, 0}});
  }
  Buffer vb =
      d->createBuffer({.size = verts.size() * sizeof(V), .usage = kBufferVertex, .name = "lines"}, bytesOf(verts));
  Texture t = d->createTexture(
      {.format = Format::RGBA8Unorm, .width = w, .height = h, .usage = kTextureRenderTarget, .name = "lines"});
  const BlendState add{.enabled = true,
                       .srcColor = BlendFactor::One,
                       .dstColor = BlendFactor::One,
                       .srcAlpha = BlendFactor::One,
                       .dstAlpha = BlendFactor::One};
  Pipeline p = d->createPipeline(GraphicsPipelineDesc{
      .vertex = shader(*d, "pos_color.vert"),
      .fragment = shader(*d, "color.frag"),
      .vertexLayout = {.buffers = {{.stride = sizeof(V)}},
                       .attributes = {{.location = 0, .format = VertexFormat::Float4, .offset = 0},
                                      {.location = 1, .format = VertexFormat::Float4, .offset = 16}}},
      .topology = Topology::Lines,
      .colorTargets = {{.format = Format::RGBA8Unorm, .blend = add}},
      .name = "random-lines"});
  CommandList cmd = d->commands("lines");
  cmd.beginRenderPass({.name = "lines", .colors = {{.texture = t, .clear = {0, 0, 0, 0}}}});
  cmd.setPipeline(p);
  cmd.setVertexBuffer(0, vb);
  cmd.draw(uint32_t(verts.size()));
  cmd.endRenderPass();
  d->submit(std::move(cmd));
  const ImageData img = d->readTexture(t);
  size_t wrong = 0, produced = 0;
  std::string first;
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      uint32_t n = 0;
      for (const L& l : lines) n += producedBySat(l.ax, l.ay, l.bx, l.by, x, y) ? 1 : 0;
      const uint32_t got = uint32_t(img.bytes[(size_t(y) * w + x) * 4]);
      produced += n;
      if (got != n && wrong++ == 0)
        first = "pixel (" + std::to_string(x) + ", " + std::to_string(y) + "): " + std::to_string(got) +
                " lines, the rule gives " + std::to_string(n);
    }
  EXPECT_EQ(wrong, 0u) << first;
  EXPECT_GT(produced, 5000u) << "too few pixels produced for the comparison to mean much";
}

// 120 points of random sizes (quarters from 0.5 to 12, and one of 0.25, which the reported
// range's minimum of 1 clamps) at random positions on the 1/256 grid of a 96x64 target, with
// additive blending: sprite.frag writes its id, 1/255 here, to blue, so a pixel's blue code
// counts the points covering it. The rule (Vulkan spec, "Basic Point Rasterization"; the edges
// as lines_points.cpp says): pixel centres inside the square of the clamped size, left and top
// edges inside, right and bottom ones outside. Exact.
TEST(CpuPoints, RandomPointsCoverTheirClampedSquares) {
  auto d = test::validatedDevice("cpu");
  const std::array<float, 2> range = d->caps().limits.pointSizeRange;
  ASSERT_EQ(range[0], 1.0f);
  ASSERT_GE(range[1], 64.0f);  // Vulkan's minimum for pointSizeRange's maximum
  const uint32_t w = 96, h = 64;
  struct V {
    float p[4], size, id;
  };
  struct P {
    int64_t x, y;
    double size;
  };
  std::mt19937 rng(4);
  std::uniform_int_distribution<int64_t> ux(0, w * kOne - 1), uy(0, h * kOne - 1);
  std::uniform_real_distribution<float> us(0.5f, 12.0f);
  std::vector<P> pts;
  std::vector<V> verts;
  for (int i = 0; i < 120; ++i) {
    const float size = i == 0 ? 0.25f : std::round(us(rng) * 4) / 4;
    const P q{ux(rng), uy(rng), std::clamp(double(size), double(range[0]), double(range[1]))};
    pts.push_back(q);
    verts.push_back(
        {{float(double(q.x) / kOne / w * 2 - 1), float(double(q.y) / kOne / h * 2 - 1), 0.5f, 1}, size, 1.0f / 255});
  }
  Buffer vb =
      d->createBuffer({.size = verts.size() * sizeof(V), .usage = kBufferVertex, .name = "points"}, bytesOf(verts));
  Texture t = d->createTexture(
      {.format = Format::RGBA8Unorm, .width = w, .height = h, .usage = kTextureRenderTarget, .name = "points"});
  const BlendState add{.enabled = true,
                       .srcColor = BlendFactor::One,
                       .dstColor = BlendFactor::One,
                       .srcAlpha = BlendFactor::One,
                       .dstAlpha = BlendFactor::One};
  Pipeline p = d->createPipeline(GraphicsPipelineDesc{
      .vertex = shader(*d, "sprite.vert"),
      .fragment = shader(*d, "sprite.frag"),
      .vertexLayout = {.buffers = {{.stride = sizeof(V)}},
                       .attributes = {{.location = 0, .format = VertexFormat::Float4, .offset = 0},
                                      {.location = 1, .format = VertexFormat::Float, .offset = 16},
                                      {.location = 2, .format = VertexFormat::Float, .offset = 20}}},
      .topology = Topology::Points,
      .colorTargets = {{.format = Format::RGBA8Unorm, .blend = add}},
      .name = "random-points"});
  CommandList cmd = d->commands("points");
  cmd.beginRenderPass({.name = "points", .colors = {{.texture = t, .clear = {0, 0, 0, 0}}}});
  cmd.setPipeline(p);
  cmd.setVertexBuffer(0, vb);
  cmd.draw(uint32_t(verts.size()));
  cmd.endRenderPass();
  d->submit(std::move(cmd));
  const ImageData img = d->readTexture(t);
  size_t wrong = 0, covered = 0;
  std::string first;
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      const int64_t cx = int64_t(x) * kOne + kOne / 2, cy = int64_t(y) * kOne + kOne / 2;
      uint32_t n = 0;
      for (const P& q : pts) {
        const int64_t half = std::llround(q.size * kOne / 2);
        n += cx >= q.x - half && cx < q.x + half && cy >= q.y - half && cy < q.y + half;
      }
      covered += n;
      const uint32_t blue = uint32_t(img.bytes[(size_t(y) * w + x) * 4 + 2]);
      if (blue != n && wrong++ == 0)
        first = "pixel (" + std::to_string(x) + ", " + std::to_string(y) + "): " + std::to_string(blue) +
                " points, the rule gives " + std::to_string(n);
    }
  EXPECT_EQ(wrong, 0u) << first;
  EXPECT_GT(covered, 3000u) << "too few pixels covered for the comparison to mean much";
}

// Lines crossing the near plane (z from -1 to 1, w = 1: z >= 0 kept) and the far plane (z from 0
// to 2: z <= w kept) are clipped halfway (Vulkan spec, "Primitive Clipping"): each keeps the
// pixels of its inside half, by the rule, and a line wholly behind the near plane draws nothing.
TEST(CpuLines, LinesAreClippedAtTheNearAndFarPlanes) {
  auto d = test::validatedDevice("cpu");
  const uint32_t w = 24, h = 8;
  struct V {
    float p[4], c[4];
  };
  auto at = [&](double x, double y, float z) {
    return V{{float(x / w * 2 - 1), float(y / h * 2 - 1), z, 1}, {1.0f / 255, 0, 0, 0}};
  };
  const std::vector<V> verts{at(2, 2.5, -1), at(18, 2.5, 1), at(2, 5.5, 0),
                             at(18, 5.5, 2), at(2, 6.5, -2), at(18, 6.5, -1)};
  Buffer vb =
      d->createBuffer({.size = verts.size() * sizeof(V), .usage = kBufferVertex, .name = "clip"}, bytesOf(verts));
  Texture t = d->createTexture(
      {.format = Format::RGBA8Unorm, .width = w, .height = h, .usage = kTextureRenderTarget, .name = "clip"});
  Pipeline p = d->createPipeline(GraphicsPipelineDesc{
      .vertex = shader(*d, "pos_color.vert"),
      .fragment = shader(*d, "color.frag"),
      .vertexLayout = {.buffers = {{.stride = sizeof(V)}},
                       .attributes = {{.location = 0, .format = VertexFormat::Float4, .offset = 0},
                                      {.location = 1, .format = VertexFormat::Float4, .offset = 16}}},
      .topology = Topology::Lines,
      .colorTargets = {{.format = Format::RGBA8Unorm}},
      .name = "clip"});
  CommandList cmd = d->commands("clip");
  cmd.beginRenderPass({.name = "clip", .colors = {{.texture = t, .clear = {0, 0, 0, 0}}}});
  cmd.setPipeline(p);
  cmd.setVertexBuffer(0, vb);
  cmd.draw(uint32_t(verts.size()));
  cmd.endRenderPass();
  d->submit(std::move(cmd));
  const ImageData img = d->readTexture(t);
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      // Near: (10, 2.5) -> (18, 2.5); far: (2, 5.5) -> (10, 5.5).
      const bool near = producedBySat(10 * kOne, 2 * kOne + kOne / 2, 18 * kOne, 2 * kOne + kOne / 2, x, y);
      const bool far = producedBySat(2 * kOne, 5 * kOne + kOne / 2, 10 * kOne, 5 * kOne + kOne / 2, x, y);
      EXPECT_EQ(uint32_t(img.bytes[(size_t(y) * w + x) * 4]), near || far ? 1u : 0u)
          << "pixel (" << x << ", " << y << ")";
    }
}

// A geometry shader's points (sized_points.geom: each input point becomes one of gl_PointSize 3
// where it is and one of size 2, 8.5 pixels right and 0.5 down): the sizes the geometry shader
// writes reach the rasterizer, and gl_PointCoord and the flat id are the emitted vertex's.
// Within 1e-6 of the rule's values (float arithmetic of exact inputs).
TEST(CpuPoints, GeometryShaderPointsTakeTheirOwnSizes) {
  auto d = test::validatedDevice("cpu");
  const uint32_t w = 24, h = 12;
  struct V {
    float p[4], size, id;
  };
  const std::vector<V> verts{{{5.5f / w * 2 - 1, 5.5f / h * 2 - 1, 0.5f, 1}, 1, 1}};
  Buffer vb = d->createBuffer({.size = sizeof(V), .usage = kBufferVertex, .name = "gs-points"}, bytesOf(verts));
  Texture t = d->createTexture(
      {.format = Format::RGBA32F, .width = w, .height = h, .usage = kTextureRenderTarget, .name = "gs-points"});
  Pipeline p = d->createPipeline(GraphicsPipelineDesc{
      .vertex = shader(*d, "sprite.vert"),
      .geometry = shader(*d, "sized_points.geom"),
      .fragment = shader(*d, "sprite.frag"),
      .vertexLayout = {.buffers = {{.stride = sizeof(V)}},
                       .attributes = {{.location = 0, .format = VertexFormat::Float4, .offset = 0},
                                      {.location = 1, .format = VertexFormat::Float, .offset = 16},
                                      {.location = 2, .format = VertexFormat::Float, .offset = 20}}},
      .topology = Topology::Points,
      .colorTargets = {{.format = Format::RGBA32F}},
      .name = "gs-points"});
  const std::array<float, 2> offset{8.5f * 2 / w, 0.5f * 2 / h};
  CommandList cmd = d->commands("gs-points");
  cmd.beginRenderPass({.name = "gs-points", .colors = {{.texture = t, .clear = {0, 0, 0, 0}}}});
  cmd.setPipeline(p);
  cmd.setVertexBuffer(0, vb);
  cmd.pushConstants(offset);
  cmd.draw(1);
  cmd.endRenderPass();
  d->submit(std::move(cmd));
  const ImageData img = d->readTexture(t);
  struct P {
    double x, y, size, id;
  };
  const P pts[2] = {{5.5, 5.5, 3, 1}, {14, 6, 2, 2}};
  size_t covered = 0;
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      std::array<double, 4> expected{0, 0, 0, 0};
      for (const P& q : pts)
        if (std::abs(x + 0.5 - q.x) < q.size / 2 && std::abs(y + 0.5 - q.y) < q.size / 2)
          expected = {0.5 + (x + 0.5 - q.x) / q.size, 0.5 + (y + 0.5 - q.y) / q.size, q.id, 1}, ++covered;
      float got[4];
      std::memcpy(got, &img.bytes[(size_t(y) * w + x) * 16], 16);
      for (int c = 0; c < 4; ++c) EXPECT_NEAR(got[c], expected[size_t(c)], 1e-6) << "pixel (" << x << ", " << y << ")";
    }
  EXPECT_EQ(covered, 9u + 4u);
}

}  // namespace
}  // namespace squall::rhi
