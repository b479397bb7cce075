// Rasterized lines and points: line lists and strips of every direction against the
// diamond-exit rule, attributes along a line (perspective-correct) with a depth test, and point
// lists of several gl_PointSize with their gl_PointCoord.
//
// Vulkan lets lines be rasterized as width-1 rectangles (strict lines: lavapipe's default) or by
// the diamond-exit rule ("Bresenham Line Segment Rasterization", which non-strict lines may
// follow; GL's rule for aliased lines, llvmpipe's on OpenGL). The lines here are placed where
// both rules give the same pixels, so that every backend is held to one exact expectation: end
// points on pixel edges of the major axis (x = integer for x-major lines), and the line passing
// at most 1/3 pixel from the centre of the pixel it covers in each column (row) — the rectangle
// of an x-major line of slope 1/3 spans 0.527 pixels above and below it per column, so it takes
// the nearest centre only, as the diamonds do. The expected pixels are the diamond-exit rule's,
// computed from its definition below.
#include <algorithm>
#include <cmath>

#include "helpers.h"

namespace squall::conformance {

namespace {

using V = std::array<double, 4>;

struct Segment {
  double ax, ay, bx, by;  // framebuffer coordinates (pixels, y down)
};

// The diamond-exit rule (Vulkan spec, "Bresenham Line Segment Rasterization"; GL 4.6 section
// 14.5.1): pixel (x, y) is produced if the segment meets the open diamond |p - c|_1 < 1/2 around
// its centre c and does not end inside it. The segment's parameter t in [0, 1] is clipped by the
// diamond's four half-planes n . (p - c) < 1/2 (Liang-Barsky).
bool diamondExit(const Segment& s, uint32_t x, uint32_t y) {
  const double cx = x + 0.5, cy = y + 0.5;
  if (std::abs(s.bx - cx) + std::abs(s.by - cy) < 0.5) return false;
  double lo = 0, hi = 1;
  const double dx = s.bx - s.ax, dy = s.by - s.ay;
  for (const auto& [nx, ny] :
       {std::pair{1.0, 1.0}, std::pair{1.0, -1.0}, std::pair{-1.0, 1.0}, std::pair{-1.0, -1.0}}) {
    const double a = 0.5 - (nx * (s.ax - cx) + ny * (s.ay - cy));
    const double b = nx * dx + ny * dy;
    if (b == 0) {
      if (a <= 0) return false;
    } else if (b > 0) {
      hi = std::min(hi, a / b);
    } else {
      lo = std::max(lo, a / b);
    }
  }
  return lo < hi;
}

ColorVertex vertexAt(double px, double py, uint32_t w, uint32_t h, std::array<float, 4> color, float z = 0,
                     float clipW = 1) {
  return {ndcX(px, w) * clipW, ndcY(py, h) * clipW, z * clipW, clipW, color[0], color[1], color[2], color[3]};
}

rhi::Pipeline colorPipeline(Context& ctx, rhi::Topology topology, const rhi::BlendState& blend, rhi::DepthState depth,
                            std::string name) {
  return ctx.pipeline(rhi::GraphicsPipelineDesc{.vertex = ctx.shader("pos_color.vert"),
                                                .fragment = ctx.shader("color.frag"),
                                                .vertexLayout = colorVertexLayout(),
                                                .topology = topology,
                                                .colorTargets = {{.format = Format::RGBA8Unorm, .blend = blend}},
                                                .depth = depth,
                                                .name = std::move(name)});
}

const rhi::BlendState kAdd{.enabled = true,
                           .srcColor = rhi::BlendFactor::One,
                           .dstColor = rhi::BlendFactor::One,
                           .srcAlpha = rhi::BlendFactor::One,
                           .dstAlpha = rhi::BlendFactor::One};

// A line list (Topology::Lines) and a line strip on 32x24 with additive blending of 64/255 in
// red, so a pixel's code counts the lines that produced it (a pixel produced twice reads 128):
// horizontal, vertical, 45-degree diagonal, x-major of slope 1/3 and y-major of slope 3 lines,
// and a two-segment strip whose shared vertex must produce its pixel once. Exact.
Result lines(Context& ctx) {
  ctx.require(ctx.caps().linesAndPoints, "rasterized lines and points");
  ctx.requireFormat(Format::RGBA8Unorm, rhi::kFormatRenderTarget | rhi::kFormatBlend, "a blended colour attachment");
  const uint32_t w = 32, h = 24;
  const double third = 1.0 / 3.0;
  const std::vector<Segment> list{
      {2, 3.5, 14, 3.5},                 // horizontal, through the centres of row 3
      {20.5, 2, 20.5, 12},               // vertical (y-major)
      {2.25, 6.25, 10.25, 14.25},        // 45 degrees, through the centres
      {12, 14 + third, 21, 17 + third},  // x-major, slope 1/3
      {30 - third, 13, 27 - third, 22},  // y-major, slope -1/3 in x per row
      {22.5, 9.5, 28.5, 9.5},            // ends on pixel centres: the first pixel's, not the last's
  };
  const std::vector<std::array<double, 2>> strip{{2, 18 + third}, {12, 18 + third}, {21, 21 + third}};
  std::vector<ColorVertex> verts;
  const std::array<float, 4> c{unorm8(64), 0, 0, 0};
  for (const Segment& s : list) {
    verts.push_back(vertexAt(s.ax, s.ay, w, h, c));
    verts.push_back(vertexAt(s.bx, s.by, w, h, c));
  }
  const uint32_t stripFirst = uint32_t(verts.size());
  for (const auto& p : strip) verts.push_back(vertexAt(p[0], p[1], w, h, c));
  // Drawn on its own target: the line above right to left. By the diamond-exit rule its first
  // pixel is 28 and 22 is not produced (p_b is inside 22's diamond); a width-1 rectangle (strict
  // lines: lavapipe) has its centre-on-edge ties at both ends decided by the polygon rule instead,
  // giving 22..27 in either direction. Both rules are Vulkan's ("Basic Line Segment
  // Rasterization" allows non-strict lines to follow the Bresenham rule): tolerance 2 pixels,
  // the two end pixels.
  const Segment reversed{28.5, 10.5, 22.5, 10.5};
  const uint32_t reversedFirst = uint32_t(verts.size());
  verts.push_back(vertexAt(reversed.ax, reversed.ay, w, h, c));
  verts.push_back(vertexAt(reversed.bx, reversed.by, w, h, c));

  rhi::Texture target = renderTarget(ctx, Format::RGBA8Unorm, w, h, "lines-target");
  rhi::Texture reversedTarget = renderTarget(ctx, Format::RGBA8Unorm, w, h, "lines-reversed");
  rhi::Buffer vb = vertexBuffer(ctx, verts, "lines-vertices");
  rhi::Pipeline listPipeline = colorPipeline(ctx, rhi::Topology::Lines, kAdd, {}, "lines-list");
  rhi::Pipeline stripPipeline = colorPipeline(ctx, rhi::Topology::LineStrip, kAdd, {}, "lines-strip");
  rhi::CommandList cmd = ctx.device().commands("lines");
  cmd.beginRenderPass({.name = "lines", .colors = {{.texture = target, .clear = {0, 0, 0, 0}}}});
  cmd.setPipeline(listPipeline);
  cmd.setVertexBuffer(0, vb);
  cmd.draw(stripFirst);
  cmd.setPipeline(stripPipeline);
  cmd.draw(uint32_t(strip.size()), 1, stripFirst);
  cmd.endRenderPass();
  cmd.beginRenderPass({.name = "lines-reversed", .colors = {{.texture = reversedTarget, .clear = {0, 0, 0, 0}}}});
  cmd.setPipeline(listPipeline);
  cmd.setVertexBuffer(0, vb);
  cmd.draw(2, 1, reversedFirst);
  cmd.endRenderPass();
  ctx.submitAndWait(std::move(cmd));

  std::vector<Segment> all = list;
  for (size_t i = 0; i + 1 < strip.size(); ++i)
    all.push_back({strip[i][0], strip[i][1], strip[i + 1][0], strip[i + 1][1]});
  ctx.compareExact(ctx.device().readTexture(target),
                   makeImage(Format::RGBA8Unorm, w, h,
                             [&](uint32_t x, uint32_t y) {
                               uint32_t n = 0;
                               for (const Segment& s : all) n += diamondExit(s, x, y) ? 1 : 0;
                               return V{n * 64 / 255.0, 0, 0, 0};
                             }),
                   "line pixels (R = 64 x the lines producing the pixel)");
  const Image expectedReversed = makeExpected(w, h, 4, [&](uint32_t x, uint32_t y) {
    return V{diamondExit(reversed, x, y) ? 64 / 255.0 : 0, 0, 0, 0};
  });
  ctx.compareImage(ctx.device().readTexture(reversedTarget), expectedReversed,
                   {.threshold = 0, .budget = 2, .unit = Unit::Native},
                   "a line ending on pixel centres, right to left");
  return ctx.result();
}

// Attributes along lines and the depth test, on 24x16 with a D32F target cleared to 1 (Less):
// a horizontal line at depth 0.5 from x = 2 (colour 0, clip w 1) to x = 22 (colour (1, 0.5,
// 0.25), clip w 4) through row 8's centres, then vertical lines through its pixels (10, 8) at
// depth 0.75 (hidden there) and (16, 8) at depth 0.25 (in front), white. The gradient's expected
// values: t = (x + 0.5 - 2) / 20 at the pixel centre, perspective-correct (Vulkan spec, "Basic
// Line Segment Rasterization"): f = t f_b / w_b / ((1 - t) / w_a + t / w_b). Tolerance: 1
// 8-bit level (the 8-bit rounding of an inexact value); otherwise exact.
Result lineAttributes(Context& ctx) {
  ctx.require(ctx.caps().linesAndPoints, "rasterized lines and points");
  ctx.requireFormat(Format::RGBA8Unorm, rhi::kFormatRenderTarget, "a colour attachment");
  ctx.requireFormat(Format::D32F, rhi::kFormatDepthTarget, "a depth attachment");
  const uint32_t w = 24, h = 16;
  const std::array<float, 4> white{1, 1, 1, 1};
  const std::vector<ColorVertex> verts{
      vertexAt(2, 8.5, w, h, {0, 0, 0, 1}, 0.5f, 1), vertexAt(22, 8.5, w, h, {1, 0.5f, 0.25f, 1}, 0.5f, 4),
      vertexAt(10.5, 4, w, h, white, 0.75f),         vertexAt(10.5, 13, w, h, white, 0.75f),
      vertexAt(16.5, 4, w, h, white, 0.25f),         vertexAt(16.5, 13, w, h, white, 0.25f)};
  rhi::Texture target = renderTarget(ctx, Format::RGBA8Unorm, w, h, "line-attributes-target");
  rhi::Texture depth = renderTarget(ctx, Format::D32F, w, h, "line-attributes-depth");
  rhi::Buffer vb = vertexBuffer(ctx, verts, "line-attributes-vertices");
  rhi::Pipeline p = colorPipeline(
      ctx, rhi::Topology::Lines, {},
      {.format = Format::D32F, .test = true, .write = true, .compare = rhi::CompareOp::Less}, "line-attributes");
  rhi::CommandList cmd = ctx.device().commands("line_attributes");
  cmd.beginRenderPass({.name = "line_attributes",
                       .colors = {{.texture = target, .clear = {0, 0, 0, 0}}},
                       .depth = {.texture = depth, .clear = 1.0f}});
  cmd.setPipeline(p);
  cmd.setVertexBuffer(0, vb);
  cmd.draw(uint32_t(verts.size()));
  cmd.endRenderPass();
  ctx.submitAndWait(std::move(cmd));
  const Image expected = makeExpected(w, h, 4, [&](uint32_t x, uint32_t y) {
    if (x == 16 && y >= 4 && y < 13) return V{1, 1, 1, 1};
    if (y == 8 && x >= 2 && x < 22) {
      const double t = (x + 0.5 - 2) / 20, wa = 1, wb = 4;
      const double f = (t / wb) / ((1 - t) / wa + t / wb);
      return V{f, f * 0.5, f * 0.25, 1};
    }
    if (x == 10 && y >= 4 && y < 13) return V{1, 1, 1, 1};
    return V{0, 0, 0, 0};
  });
  ctx.compareImage(ctx.device().readTexture(target), expected, {.threshold = 1, .budget = 0, .unit = Unit::Native},
                   "gradient line and depth-tested lines");
  return ctx.result();
}

// A point list on 24x16 RGBA32F: sprite.vert/frag write (gl_PointCoord, id, 1). Points of
// gl_PointSize 1 and 3 centred on pixel centres, 4 and 2 on pixel corners (so that no pixel
// centre lies on a square's edge, where the spec leaves coverage to the implementation): a
// pixel is covered where its centre is inside the square of side size around the point (Vulkan
// spec, "Basic Point Rasterization"), and gets s = 1/2 + (x_p - x_f) / size, t = 1/2 + (y_p -
// y_f) / size at its centre (x_p, y_p). Tolerance 1e-5 absolute: the coordinates are float
// expressions of exact inputs (llvmpipe interpolates them across the point's square).
Result points(Context& ctx) {
  ctx.require(ctx.caps().linesAndPoints, "rasterized lines and points");
  ctx.requireFormat(Format::RGBA32F, rhi::kFormatRenderTarget, "an RGBA32F colour attachment");
  const uint32_t w = 24, h = 16;
  struct Point {
    double x, y, size;
  };
  const std::vector<Point> pts{{3.5, 3.5, 1}, {8.5, 4.5, 3}, {15, 5, 4}, {20, 11, 2}, {5.5, 11.5, 3}};
  for (const Point& p : pts)
    ctx.check(p.size <= ctx.caps().limits.pointSizeRange[1] && p.size >= ctx.caps().limits.pointSizeRange[0],
              "the point sizes are in the device's range");
  struct SpriteVertex {
    float x, y, z, w, size, id;
  };
  std::vector<SpriteVertex> verts;
  for (size_t i = 0; i < pts.size(); ++i)
    verts.push_back({ndcX(pts[i].x, w), ndcY(pts[i].y, h), 0.5f, 1, float(pts[i].size), float(i + 1)});
  rhi::Texture target = renderTarget(ctx, Format::RGBA32F, w, h, "points-target");
  rhi::Buffer vb =
      ctx.buffer({.size = verts.size() * sizeof(SpriteVertex), .usage = rhi::kBufferVertex, .name = "points"},
                 rhi::bytesOf(verts));
  rhi::Pipeline p = ctx.pipeline(rhi::GraphicsPipelineDesc{
      .vertex = ctx.shader("sprite.vert"),
      .fragment = ctx.shader("sprite.frag"),
      .vertexLayout = {.buffers = {{.stride = sizeof(SpriteVertex)}},
                       .attributes = {{.location = 0, .format = rhi::VertexFormat::Float4, .offset = 0},
                                      {.location = 1, .format = rhi::VertexFormat::Float, .offset = 16},
                                      {.location = 2, .format = rhi::VertexFormat::Float, .offset = 20}}},
      .topology = rhi::Topology::Points,
      .colorTargets = {{.format = Format::RGBA32F}},
      .name = "points"});
  rhi::CommandList cmd = ctx.device().commands("points");
  cmd.beginRenderPass({.name = "points", .colors = {{.texture = target, .clear = {0, 0, 0, 0}}}});
  cmd.setPipeline(p);
  cmd.setVertexBuffer(0, vb);
  cmd.draw(uint32_t(verts.size()));
  cmd.endRenderPass();
  ctx.submitAndWait(std::move(cmd));
  const Image expected = makeExpected(w, h, 4, [&](uint32_t x, uint32_t y) {
    const double cx = x + 0.5, cy = y + 0.5;
    for (size_t i = 0; i < pts.size(); ++i) {
      const Point& p = pts[i];
      if (std::abs(cx - p.x) < p.size / 2 && std::abs(cy - p.y) < p.size / 2)
        return V{0.5 + (cx - p.x) / p.size, 0.5 + (cy - p.y) / p.size, double(i + 1), 1};
    }
    return V{0, 0, 0, 0};
  });
  ctx.compareImage(ctx.device().readTexture(target), expected, {.threshold = 1e-5, .budget = 0, .unit = Unit::Abs},
                   "point squares and gl_PointCoord");
  return ctx.result();
}

// strip_lines.geom turns each of two points into a two-segment line strip (10 pixels right,
// then 9 right and 3 down), on 32x16 with additive blending of 64/255 as in `lines`: a
// geometry shader's line strips rasterize by the same rule (the points placed as `lines` places
// its strip, where strict rectangles give the same pixels). Exact.
Result geometryLineStrips(Context& ctx) {
  ctx.require(ctx.caps().geometryShader, "geometry shaders");
  ctx.require(ctx.caps().linesAndPoints, "rasterized lines and points");
  ctx.requireFormat(Format::RGBA8Unorm, rhi::kFormatRenderTarget | rhi::kFormatBlend, "a blended colour attachment");
  const uint32_t w = 32, h = 16;
  const double third = 1.0 / 3.0;
  const std::vector<std::array<double, 2>> starts{{2, 3 + third}, {4, 10 + third}};
  std::vector<ColorVertex> verts;
  for (const auto& p : starts) verts.push_back(vertexAt(p[0], p[1], w, h, {unorm8(64), 0, 0, 0}));
  rhi::Texture target = renderTarget(ctx, Format::RGBA8Unorm, w, h, "geometry-lines-target");
  rhi::Buffer vb = vertexBuffer(ctx, verts, "geometry-lines-points");
  rhi::Pipeline p =
      ctx.pipeline(rhi::GraphicsPipelineDesc{.vertex = ctx.shader("points.vert"),
                                             .geometry = ctx.shader("strip_lines.geom"),
                                             .fragment = ctx.shader("color.frag"),
                                             .vertexLayout = colorVertexLayout(),
                                             .topology = rhi::Topology::Points,
                                             .colorTargets = {{.format = Format::RGBA8Unorm, .blend = kAdd}},
                                             .name = "geometry-lines"});
  const std::array<float, 2> pixel{2.0f / w, 2.0f / h};
  rhi::CommandList cmd = ctx.device().commands("geometry_line_strips");
  cmd.beginRenderPass({.name = "geometry_line_strips", .colors = {{.texture = target, .clear = {0, 0, 0, 0}}}});
  cmd.setPipeline(p);
  cmd.setVertexBuffer(0, vb);
  cmd.pushConstants(pixel);
  cmd.draw(uint32_t(verts.size()));
  cmd.endRenderPass();
  ctx.submitAndWait(std::move(cmd));
  std::vector<Segment> segments;
  for (const auto& q : starts) {
    segments.push_back({q[0], q[1], q[0] + 10, q[1]});
    segments.push_back({q[0] + 10, q[1], q[0] + 19, q[1] + 3});
  }
  ctx.compareExact(ctx.device().readTexture(target),
                   makeImage(Format::RGBA8Unorm, w, h,
                             [&](uint32_t x, uint32_t y) {
                               uint32_t n = 0;
                               for (const Segment& sg : segments) n += diamondExit(sg, x, y) ? 1 : 0;
                               return V{n * 64 / 255.0, 0, 0, 0};
                             }),
                   "geometry-shader line strip pixels");
  return ctx.result();
}

}  // namespace

void registerLinePointCases(std::vector<Case>& out) {
  out.push_back({"lines", "line lists and strips of every direction by the diamond-exit rule", lines});
  out.push_back({"line_attributes", "perspective-correct attributes along a line, depth-tested lines", lineAttributes});
  out.push_back({"points", "point lists of gl_PointSize 1 to 4 and their gl_PointCoord", points});
  out.push_back(
      {"geometry_line_strips", "a geometry shader's line strips by the diamond-exit rule", geometryLineStrips});
}

}  // namespace squall::conformance
