// Lines and points: the line-list, line-strip and point-list topologies from primitive assembly
// to shaded fragments. Takes shaded vertices and gives covered pixels, shaded in 2x2 quads and
// passed to the per-sample operations (per_sample.cpp), in primitive order with the triangles
// (they share the binner: raster/raster.h's SetupTriangle::kind).
//
// The rules (Vulkan spec, chapter "Rasterization"):
//  - Lines are one pixel wide and follow the diamond-exit rule of "Bresenham Line Segment
//    Rasterization" (which, as "Basic Line Segment Rasterization" says, non-strict lines may
//    follow; GL 4.6 section 14.5.1 defines the same rule): a pixel is produced if the segment
//    meets the inside of the diamond |x - x_c| + |y - y_c| < 1/2 around its centre and its end
//    point p_b is not inside that diamond. Tested exactly in the rasterizer's fixed point.
//  - A line's attributes: t = ((p_r - p_a) . (p_b - p_a)) / |p_b - p_a|^2 at the pixel centre p_r,
//    perspective-correct ((1 - t) f_a / w_a + t f_b / w_b) / ((1 - t) / w_a + t / w_b), depth
//    linear (1 - t) z_a + t z_b ("Basic Line Segment Rasterization"); flat ones from v[0].
//  - Points are squares of side gl_PointSize (clamped to Limits::pointSizeRange) centred on the
//    vertex; a pixel is covered if its centre is inside, a centre on the square's left or top
//    edge counting as inside and on its right or bottom edge as outside (the spec leaves the
//    edges to the implementation). gl_PointCoord = (1/2 + (x_p - x_f) / size, 1/2 + (y_p - y_f)
//    / size) at the pixel centre (x_p, y_p), the point at (x_f, y_f) ("Basic Point
//    Rasterization"); every attribute is the vertex's.
//  - Clipping ("Primitive Clipping"): lines are clipped in clip space (near and far planes, x
//    and y at the guard band as triangles are), a point is discarded when its vertex is outside
//    the clip volume. Lines and points are front-facing and never culled.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "raster/raster.h"

namespace squall::backends::cpu::raster {

namespace {

using squall::cpu::Discard;
using squall::cpu::FragmentInvocation;

constexpr int kSubpixelBits = 8;  // as the triangles' (rasterization.cpp)
constexpr int64_t kOne = int64_t(1) << kSubpixelBits;
constexpr int64_t kHalf = kOne / 2;
constexpr float kGuardBand = 16.0f;  // as assembly.cpp's

// The clip volume as planes a*x + b*y + c*z + d*w >= 0 (assembly.cpp's).
constexpr glm::vec4 kPlanes[6] = {{0, 0, 1, 0},           {0, 0, -1, 1},         {1, 0, 0, kGuardBand},
                                  {-1, 0, 0, kGuardBand}, {0, 1, 0, kGuardBand}, {0, -1, 0, kGuardBand}};

// A vertex in framebuffer space: fixed-point position, depth, 1 / w.
struct ScreenPoint {
  int64_t x, y;
  float z, invW;
  VertexRef src;
};

ScreenPoint toScreen(const Draw& d, VertexRef v) {
  const glm::vec4& cl = v[0];
  const float iw = 1.0f / cl.w;
  const float xf = d.vx + (cl.x * iw + 1.0f) * 0.5f * d.vw;
  const float yf = d.vy + (cl.y * iw + 1.0f) * 0.5f * d.vh;
  return {int64_t(std::llround(double(xf) * kOne)), int64_t(std::llround(double(yf) * kOne)),
          d.zmin + cl.z * iw * (d.zmax - d.zmin), iw, v};
}

// A fraction num / den with den > 0.
struct Fraction {
  int64_t num, den;
  bool operator<(const Fraction& o) const { return __int128(num) * o.den < __int128(o.num) * den; }
};

// The diamond-exit rule for the pixel whose centre is (cx, cy), all in fixed point: whether the
// segment a -> b meets the open diamond |x - cx| + |y - cy| < 1/2 (its four half-planes
// n . (p - c) < 1/2 clip the segment's parameter t in [0, 1], Liang-Barsky, exactly), and b is
// not inside it.
bool diamondExit(int64_t ax, int64_t ay, int64_t bx, int64_t by, int64_t cx, int64_t cy) {
  if (std::abs(bx - cx) + std::abs(by - cy) < kHalf) return false;  // ends inside: not this pixel
  Fraction lo{0, 1}, hi{1, 1};                                      // t in [lo, hi]; the planes' bounds are strict
  const int64_t dx = bx - ax, dy = by - ay;
  for (const auto& [nx, ny] : {std::pair{1, 1}, std::pair{1, -1}, std::pair{-1, 1}, std::pair{-1, -1}}) {
    const int64_t a = kHalf - (nx * (ax - cx) + ny * (ay - cy));  // inside: t * b < a
    const int64_t b = nx * dx + ny * dy;
    if (b == 0) {
      if (a <= 0) return false;
    } else if (b > 0) {
      const Fraction f{a, b};
      if (f < hi) hi = f;
    } else {
      const Fraction f{-a, -b};
      if (lo < f) lo = f;
    }
  }
  // Empty also where lo == hi: one point, on a plane's strict bound (the segment has length).
  return lo < hi;
}

// Clips a segment in clip space against the planes (every attribute is linear there); false:
// nothing is left.
bool clipSegment(const Draw& d, VertexRef a, VertexRef b, Vertex& ca, Vertex& cb) {
  const uint32_t n = 1 + d.resolved.varyings;
  std::copy(a, a + n, ca.w.begin());
  std::copy(b, b + n, cb.w.begin());
  float t0 = 0, t1 = 1;
  for (const glm::vec4& plane : kPlanes) {
    const float da = glm::dot(plane, a[0]), db = glm::dot(plane, b[0]);
    if (da < 0 && db < 0) return false;
    if (da < 0) t0 = std::max(t0, da / (da - db));
    if (db < 0) t1 = std::min(t1, da / (da - db));
  }
  if (t0 >= t1) return false;
  // From the original end points, so that strips' shared vertices stay where they are.
  if (t0 > 0)
    for (uint32_t k = 0; k < n; ++k) ca.w[k] = glm::mix(a[k], b[k], t0);
  if (t1 < 1)
    for (uint32_t k = 0; k < n; ++k) cb.w[k] = glm::mix(a[k], b[k], t1);
  return true;
}

// What a lane of a quad runs with.
struct LaneState {
  int32_t x, y;
  bool covered;
};

// One quad of a line or a point in flight (runLockstep takes a context pointer).
struct PrimQuad {
  const Draw* d;
  const SetupTriangle* prim;
  const ScreenPoint* sp;  // 2 (line) or 1 (point)
  double lineLength2;     // |p_b - p_a|^2, fixed point
  InvocationStorage* store;
  LaneState lanes[4];
  bool discarded[4];
};

// A fragment invocation's inputs (see the rules at the top of the file).
void fillInputs(const PrimQuad& q, std::byte* at, uint32_t i) {
  const Draw& d = *q.d;
  const LaneState& l = q.lanes[i];
  FragmentInvocation& fi = *d.fs->fragment(at);
  const double px = (double(l.x) + 0.5) * kOne, py = (double(l.y) + 0.5) * kOne;
  float z, invW;
  if (q.prim->kind == PrimitiveKind::Line) {
    const ScreenPoint& a = q.sp[0];
    const ScreenPoint& b = q.sp[1];
    const double t = ((px - double(a.x)) * double(b.x - a.x) + (py - double(a.y)) * double(b.y - a.y)) / q.lineLength2;
    const float wa = float((1 - t) * a.invW), wb = float(t * b.invW);
    invW = wa + wb;
    z = float((1 - t) * a.z + t * b.z);
    const float pa = wa / invW, pb = wb / invW;
    for (const Slot& in : d.resolved.fsIn) {
      const uint32_t loc = in.location;
      const glm::vec4 v = in.flat ? q.prim->provoking[1 + loc] : pa * a.src[1 + loc] + pb * b.src[1 + loc];
      std::memcpy(at + in.offset, &v, in.bytes);
    }
  } else {
    const ScreenPoint& p = q.sp[0];
    invW = p.invW;
    z = p.z;
    const double size = q.prim->pointSize;
    fi.gl_PointCoord =
        glm::vec2(float(0.5 + (px - double(p.x)) / (size * kOne)), float(0.5 + (py - double(p.y)) / (size * kOne)));
    for (const Slot& in : d.resolved.fsIn) std::memcpy(at + in.offset, &p.src[1 + in.location], in.bytes);
  }
  fi.gl_FragCoord = glm::vec4(float(l.x) + 0.5f, float(l.y) + 0.5f, z, invW);
  fi.gl_FrontFacing = true;  // lines and points are front-facing
  fi.gl_FragDepth = z;
  fi.gl_HelperInvocation = !l.covered;
}

// One lane: its inputs and its shader (a discard ends it), as rasterization.cpp's runLane.
void runLane(PrimQuad& q, uint32_t i) {
  const ShaderModule& fsm = *q.d->fs;
  std::byte* at = q.store[i].at;
  fsm.construct(at, q.d->bindings, nullptr);
  fillInputs(q, at, i);
  squall::cpu::setInvocation("fragment", glm::ivec3(q.lanes[i].x, q.lanes[i].y, 0), !q.lanes[i].covered);
  try {
    fsm.main(at);
    if (fsm.fragment(at)->gl_SquallDiscarded) q.discarded[i] = true;
  } catch (const Discard&) {
    q.discarded[i] = true;
  }
}

// The line's or point's depth at a pixel without a fragment shader.
float depthAt(const PrimQuad& q, const LaneState& l) {
  if (q.prim->kind == PrimitiveKind::Point) return q.sp[0].z;
  const ScreenPoint& a = q.sp[0];
  const ScreenPoint& b = q.sp[1];
  const double px = (double(l.x) + 0.5) * kOne, py = (double(l.y) + 0.5) * kOne;
  const double t = ((px - double(a.x)) * double(b.x - a.x) + (py - double(a.y)) * double(b.y - a.y)) / q.lineLength2;
  return float((1 - t) * a.z + t * b.z);
}

// Pixel bounds with a pixel of margin, from fixed-point extremes.
void setBounds(SetupTriangle& s, int64_t minX, int64_t minY, int64_t maxX, int64_t maxY) {
  s.bx0 = int32_t(minX >> kSubpixelBits) - 1;
  s.by0 = int32_t(minY >> kSubpixelBits) - 1;
  s.bx1 = int32_t(maxX >> kSubpixelBits) + 1;
  s.by1 = int32_t(maxY >> kSubpixelBits) + 1;
}

}  // namespace

void assembleLine(const Draw& d, VertexRef a, VertexRef b, Assembly& out) {
  bool inside = true;
  for (const glm::vec4& plane : kPlanes)
    if (glm::dot(plane, a[0]) < 0 || glm::dot(plane, b[0]) < 0) inside = false;
  VertexRef pa = a, pb = b;
  if (!inside) {
    Vertex ca, cb;
    if (!clipSegment(d, a, b, ca, cb)) return;
    pa = out.clipped.emplace_back(ca).w.data();
    pb = out.clipped.emplace_back(cb).w.data();
  }
  const ScreenPoint sa = toScreen(d, pa), sb = toScreen(d, pb);
  if (sa.x == sb.x && sa.y == sb.y) return;  // no length: no pixel exits a diamond
  SetupTriangle s{{pa, pb, pb}, a, true, 0, 0, 0, 0, PrimitiveKind::Line, 1};
  setBounds(s, std::min(sa.x, sb.x), std::min(sa.y, sb.y), std::max(sa.x, sb.x), std::max(sa.y, sb.y));
  if (s.bx1 < d.x0 || s.by1 < d.y0 || s.bx0 >= d.x1 || s.by0 >= d.y1) return;
  out.tris.push_back(s);
}

void assemblePoint(const Draw& d, VertexRef p, Assembly& out) {
  const glm::vec4& c = p[0];
  // Outside the clip volume (0 <= z <= w, |x|, |y| <= w): discarded.
  if (!(c.w > 0) || c.z < 0 || c.z > c.w || std::abs(c.x) > c.w || std::abs(c.y) > c.w) return;
  const float size = std::clamp(p[d.resolved.pointSizeSlot].x, kMinPointSize, kMaxPointSize);
  if (!(size == size)) return;  // NaN
  const ScreenPoint sp = toScreen(d, p);
  const int64_t half = int64_t(std::llround(double(size) * kHalf));
  SetupTriangle s{{p, p, p}, p, true, 0, 0, 0, 0, PrimitiveKind::Point, size};
  setBounds(s, sp.x - half, sp.y - half, sp.x + half, sp.y + half);
  if (s.bx1 < d.x0 || s.by1 < d.y0 || s.bx0 >= d.x1 || s.by0 >= d.y1) return;
  out.tris.push_back(s);
}

void assembleLinesAndPoints(const Draw& d, const VertexShading& vertices, const VertexArray& shaded, Binner& binner) {
  const rhi::Topology topology = d.pipeline.desc.topology;
  auto range = [&](uint32_t first, uint32_t count, Assembly& out) {
    for (uint32_t i = first; i < first + count; ++i) {
      uint32_t pos[3] = {0, 0, 0};
      const uint32_t n = primitivePositions(topology, i, pos);
      if (n == 1)
        assemblePoint(d, vertices.at(shaded, pos[0]), out);
      else
        assembleLine(d, vertices.at(shaded, pos[0]), vertices.at(shaded, pos[1]), out);
    }
  };
  assembleInChunks(d, binner, d.primitives, range);
}

void TileRasterizer::rasterizeLineOrPoint(const SetupTriangle& prim, int32_t x0, int32_t y0, int32_t x1, int32_t y1) {
  // The quad-aligned region of the tile this primitive may touch, and its covered pixels.
  const int32_t rx0 = std::max(x0, prim.bx0) & ~1, ry0 = std::max(y0, prim.by0) & ~1;
  const int32_t rx1 = std::min(x1, prim.bx1 + 1), ry1 = std::min(y1, prim.by1 + 1);
  if (rx0 >= rx1 || ry0 >= ry1) return;
  const int32_t w = rx1 - rx0 + 1, h = ry1 - ry0 + 1;  // + 1: a quad's odd column / row
  std::vector<uint8_t> covered(size_t(w) * size_t(h), 0);
  auto cover = [&](int32_t px, int32_t py) {
    if (px >= std::max(x0, rx0) && px < rx1 && py >= std::max(y0, ry0) && py < ry1)
      covered[size_t(py - ry0) * size_t(w) + size_t(px - rx0)] = 1;
  };

  ScreenPoint sp[2];
  double lineLength2 = 1;
  if (prim.kind == PrimitiveKind::Line) {
    sp[0] = toScreen(d_, prim.v[0]);
    sp[1] = toScreen(d_, prim.v[1]);
    const int64_t ax = sp[0].x, ay = sp[0].y, bx = sp[1].x, by = sp[1].y;
    const int64_t dx = bx - ax, dy = by - ay;
    lineLength2 = double(dx) * double(dx) + double(dy) * double(dy);
    // Along the major axis, each column (row) of the region: the line meets the diamonds of at
    // most the row (column) nearest to it there and its neighbours; the rule decides exactly.
    const bool xMajor = std::abs(dx) >= std::abs(dy);
    const int32_t m0 = xMajor ? rx0 : ry0, m1 = xMajor ? rx1 : ry1;
    for (int32_t m = m0; m < m1; ++m) {
      const double c = (double(m) + 0.5) * kOne;
      const double minor = xMajor ? double(ay) + (c - double(ax)) * double(dy) / double(dx)
                                  : double(ax) + (c - double(ay)) * double(dx) / double(dy);
      const int32_t n = int32_t(std::floor(minor / kOne));
      for (int32_t k = n - 1; k <= n + 1; ++k) {
        const int32_t px = xMajor ? m : k, py = xMajor ? k : m;
        if (diamondExit(ax, ay, bx, by, int64_t(px) * kOne + kHalf, int64_t(py) * kOne + kHalf)) cover(px, py);
      }
    }
  } else {
    sp[0] = toScreen(d_, prim.v[0]);
    const int64_t half = int64_t(std::llround(double(prim.pointSize) * kHalf));
    // Centres c with x_f - size/2 <= c < x_f + size/2 (and in y).
    for (int32_t py = ry0; py < ry1; ++py) {
      const int64_t cy = int64_t(py) * kOne + kHalf;
      if (cy < sp[0].y - half || cy >= sp[0].y + half) continue;
      for (int32_t px = rx0; px < rx1; ++px) {
        const int64_t cx = int64_t(px) * kOne + kHalf;
        if (cx >= sp[0].x - half && cx < sp[0].x + half) cover(px, py);
      }
    }
  }

  const ShaderModule* fsm = d_.fs;
  for (int32_t qy = ry0; qy < ry1; qy += 2)
    for (int32_t qx = rx0; qx < rx1; qx += 2) {
      PrimQuad q{&d_, &prim, sp, lineLength2, lanes_.data(), {}, {false, false, false, false}};
      bool any = false;
      for (uint32_t i = 0; i < 4; ++i) {
        const int32_t px = qx + int32_t(i & 1), py = qy + int32_t(i >> 1);
        const bool c = covered[size_t(py - ry0) * size_t(w) + size_t(px - rx0)] != 0;
        q.lanes[i] = {px, py, c};
        any = any || c;
      }
      if (!any) continue;
      if (!fsm) {
        for (const LaneState& l : q.lanes)
          if (l.covered) samples_.write(l.x, l.y, depthAt(q, l), nullptr);
        continue;
      }
      shadeQuad<PrimQuad, runLane>(q, *fsm);
    }
}

}  // namespace squall::backends::cpu::raster
