// The rasterization stage: triangles, and their fragments shaded in quads. Takes a set-up
// triangle and a tile and gives the tile's covered samples, shaded: the triangle is snapped to
// fixed point (8 sub-pixel bits), pixel centres are tested against its edge functions with the
// top-left rule, fragments are shaded in 2x2 quads (in lockstep when the shader takes
// derivatives, with helper lanes where a quad's pixel is not covered), with perspective-correct
// or flat inputs, and each surviving sample goes to the per-sample operations (per_sample.cpp).
#include <algorithm>
#include <cmath>
#include <cstring>

#include "raster/raster.h"

namespace squall::backends::cpu::raster {

namespace {

using squall::cpu::Discard;
using squall::cpu::FragmentInvocation;

constexpr int kSubpixelBits = 8;
constexpr int64_t kOne = int64_t(1) << kSubpixelBits;

// A pixel of a quad: its coverage and its screen-space barycentrics.
struct Lane {
  int32_t x, y;
  bool covered;
  float l0, l1, l2;  // of the triangle's vertices
};

struct ScreenVertex {
  int64_t x, y;  // fixed point
  float z;       // framebuffer depth
  float invW;
  VertexRef src;
};

// Edge e of a triangle: from vertex e+1 to e+2 (opposite vertex e), positive inside.
struct Edge {
  int64_t a, b, c;  // E(x, y) = a*x + b*y + c
  int64_t bias;     // 0 on top-left edges, -1 otherwise
};

// A triangle in screen space, clipped to a tile: what its quads are tested and interpolated by.
struct ScreenTriangle {
  const SetupTriangle* tri;
  ScreenVertex sv[3];  // counter-clockwise on screen (positive area)
  Edge edges[3];
  double invArea;
  float bias;                  // depth bias
  int32_t bx0, by0, bx1, by1;  // pixel bounds in the tile (bx0, by0 even: quad-aligned)

  // Depth as a plane through the vertices (exact when they share a depth).
  float planeZ(const Lane& l) const { return sv[0].z + l.l1 * (sv[1].z - sv[0].z) + l.l2 * (sv[2].z - sv[0].z) + bias; }
};

// Snaps the triangle to fixed point and sets up its edges, its bounds in the tile and its depth
// bias; false: nothing of it is in the tile, or it has no area.
bool setup(const Draw& d, const SetupTriangle& tri, int32_t x0, int32_t y0, int32_t x1, int32_t y1, ScreenTriangle& t) {
  t.tri = &tri;
  ScreenVertex* sv = t.sv;
  for (int i = 0; i < 3; ++i) {
    const glm::vec4& cl = tri.v[i][0];
    const float iw = 1.0f / cl.w;
    const float xf = d.vx + (cl.x * iw + 1.0f) * 0.5f * d.vw;
    const float yf = d.vy + (cl.y * iw + 1.0f) * 0.5f * d.vh;
    sv[i] = {int64_t(std::llround(double(xf) * kOne)), int64_t(std::llround(double(yf) * kOne)),
             d.zmin + cl.z * iw * (d.zmax - d.zmin), iw, tri.v[i]};
  }
  int64_t area = (sv[1].x - sv[0].x) * (sv[2].y - sv[0].y) - (sv[1].y - sv[0].y) * (sv[2].x - sv[0].x);
  if (area == 0) return false;
  if (area < 0) {
    std::swap(sv[1], sv[2]);
    area = -area;
  }
  t.invArea = 1.0 / double(area);
  for (int e = 0; e < 3; ++e) {
    const ScreenVertex& p0 = sv[(e + 1) % 3];
    const ScreenVertex& p1 = sv[(e + 2) % 3];
    const int64_t dx = p1.x - p0.x, dy = p1.y - p0.y;
    // E(p) = dx*(p.y - p0.y) - dy*(p.x - p0.x). The top-left rule (Vulkan spec, "Polygon
    // Rasterization"): a sample exactly on an edge is covered only if the edge is a top one
    // (horizontal, the triangle below it: here dy == 0, dx > 0) or a left one (here dy < 0).
    t.edges[e] = {-dy, dx, dy * p0.x - dx * p0.y, (dy < 0 || (dy == 0 && dx > 0)) ? 0 : -1};
  }
  const int64_t minX = std::min({sv[0].x, sv[1].x, sv[2].x}), maxX = std::max({sv[0].x, sv[1].x, sv[2].x});
  const int64_t minY = std::min({sv[0].y, sv[1].y, sv[2].y}), maxY = std::max({sv[0].y, sv[1].y, sv[2].y});
  t.bx0 = std::max<int32_t>(x0, int32_t((minX - kOne / 2) >> kSubpixelBits));
  t.by0 = std::max<int32_t>(y0, int32_t((minY - kOne / 2) >> kSubpixelBits));
  t.bx1 = std::min<int32_t>(x1 - 1, int32_t((maxX + kOne / 2) >> kSubpixelBits));
  t.by1 = std::min<int32_t>(y1 - 1, int32_t((maxY + kOne / 2) >> kSubpixelBits));
  if (t.bx0 > t.bx1 || t.by0 > t.by1) return false;
  t.bx0 &= ~1;
  t.by0 &= ~1;

  // Depth bias (Vulkan spec, "Depth Bias"): constant in units of the format's resolution r,
  // slope by the larger of |dz/dx| and |dz/dy| (the implementation's choice of m).
  t.bias = 0.0f;
  const rhi::DepthState& depth = d.pipeline.desc.depth;
  if (depth.biasConstant != 0 || depth.biasSlope != 0) {
    const double fa = double(area) / double(kOne * kOne);
    const double dzdx =
        ((sv[1].z - sv[0].z) * double(sv[2].y - sv[0].y) - (sv[2].z - sv[0].z) * double(sv[1].y - sv[0].y)) /
        (fa * kOne * kOne) * kOne;
    const double dzdy =
        ((sv[2].z - sv[0].z) * double(sv[1].x - sv[0].x) - (sv[1].z - sv[0].z) * double(sv[2].x - sv[0].x)) /
        (fa * kOne * kOne) * kOne;
    const double r = d.resolved.depth.resolution;
    t.bias = float(depth.biasConstant * r + depth.biasSlope * std::max(std::abs(dzdx), std::abs(dzdy)));
  }
  return true;
}

// One quad in flight: what its lanes' invocations run with (runLockstep passes a context
// pointer, not a closure).
struct Quad {
  const Draw* d;
  const ScreenTriangle* t;
  InvocationStorage* store;
  Lane lanes[4];
  bool discarded[4];
};

// A fragment invocation's inputs: built-ins, and its varyings, perspective-correct (Vulkan
// spec, "Barycentric Interpolation": the screen barycentrics weighted by 1 / w, renormalized)
// or the provoking vertex's where flat.
void fillInputs(const Draw& d, const ScreenTriangle& t, std::byte* at, const Lane& l) {
  const ScreenVertex* sv = t.sv;
  FragmentInvocation& fi = *d.fs->fragment(at);
  const float w0 = l.l0 * sv[0].invW, w1 = l.l1 * sv[1].invW, w2 = l.l2 * sv[2].invW;
  const float invW = w0 + w1 + w2;
  const float z = t.planeZ(l);
  fi.gl_FragCoord = glm::vec4(float(l.x) + 0.5f, float(l.y) + 0.5f, z, invW);
  fi.gl_FrontFacing = t.tri->front;
  fi.gl_FragDepth = z;
  fi.gl_HelperInvocation = !l.covered;
  const float p0 = w0 / invW, p1 = w1 / invW, p2 = w2 / invW;
  for (const Slot& in : d.resolved.fsIn) {
    const uint32_t loc = in.location;
    const glm::vec4 v = in.flat ? t.tri->provoking[1 + loc]
                                : p0 * sv[0].src[1 + loc] + p1 * sv[1].src[1 + loc] + p2 * sv[2].src[1 + loc];
    std::memcpy(at + in.offset, &v, in.bytes);
  }
}

// One lane: its inputs and its shader (a discard ends it).
void runLane(Quad& q, uint32_t i) {
  const ShaderModule& fsm = *q.d->fs;
  std::byte* at = q.store[i].at;
  fsm.construct(at, q.d->bindings, nullptr);
  fillInputs(*q.d, *q.t, at, q.lanes[i]);
  squall::cpu::setInvocation("fragment", glm::ivec3(q.lanes[i].x, q.lanes[i].y, 0), !q.lanes[i].covered);
  try {
    fsm.main(at);
    if (fsm.fragment(at)->gl_SquallDiscarded) q.discarded[i] = true;  // discard in main
  } catch (const Discard&) {  // discard in a function main calls
    q.discarded[i] = true;
  }
}

}  // namespace

TileRasterizer::TileRasterizer(const Draw& d, const SampleOps& samples) : d_(d), samples_(samples) {
  if (!d.fs) return;
  lanes_.reserve(4);
  for (int i = 0; i < 4; ++i) lanes_.emplace_back(*d.fs);
  scope_ = std::make_unique<squall::cpu::ExecutionScope>(*d.fs, d.bindings, d.diagnostics);
}

TileRasterizer::~TileRasterizer() = default;

void TileRasterizer::rasterize(const SetupTriangle& tri, int32_t x0, int32_t y0, int32_t x1, int32_t y1) {
  if (tri.kind != PrimitiveKind::Triangle) return rasterizeLineOrPoint(tri, x0, y0, x1, y1);  // lines_points.cpp
  ScreenTriangle t;
  if (!setup(d_, tri, x0, y0, x1, y1, t)) return;
  const Edge* edges = t.edges;
  const ShaderModule* fsm = d_.fs;

  // A lane from its edge values at its pixel centre (e: the quad's top-left lane's, plus the
  // steps to this lane).
  auto laneAt = [&](int32_t px, int32_t py, const int64_t* e) {
    bool in = px >= x0 && px < x1 && py >= y0 && py < y1;
    for (int k = 0; k < 3; ++k)
      if (e[k] + edges[k].bias < 0) in = false;
    return Lane{
        px, py, in, float(double(e[0]) * t.invArea), float(double(e[1]) * t.invArea), float(double(e[2]) * t.invArea)};
  };
  // Edge values step by a (b) per pixel in x (y); a quad is skipped on its integer coverage
  // before any lane is built.
  int64_t stepX[3], stepY[3], rowStart[3];
  for (int k = 0; k < 3; ++k) {
    stepX[k] = edges[k].a * kOne;
    stepY[k] = edges[k].b * kOne;
    rowStart[k] =
        edges[k].a * (int64_t(t.bx0) * kOne + kOne / 2) + edges[k].b * (int64_t(t.by0) * kOne + kOne / 2) + edges[k].c;
  }

  for (int32_t qy = t.by0; qy <= t.by1; qy += 2) {
    int64_t e00[3] = {rowStart[0], rowStart[1], rowStart[2]};
    for (int k = 0; k < 3; ++k) rowStart[k] += 2 * stepY[k];
    for (int32_t qx = t.bx0; qx <= t.bx1; qx += 2) {
      int64_t e10[3], e01[3], e11[3];
      bool any = false;
      for (int k = 0; k < 3; ++k) {
        e10[k] = e00[k] + stepX[k];
        e01[k] = e00[k] + stepY[k];
        e11[k] = e10[k] + stepY[k];
      }
      for (const int64_t* e : {e00, e10, e01, e11})
        any = any || (e[0] + edges[0].bias >= 0 && e[1] + edges[1].bias >= 0 && e[2] + edges[2].bias >= 0);
      if (!any) {
        for (int k = 0; k < 3; ++k) e00[k] += 2 * stepX[k];
        continue;
      }
      Quad q{&d_,
             &t,
             lanes_.data(),
             {laneAt(qx, qy, e00), laneAt(qx + 1, qy, e10), laneAt(qx, qy + 1, e01), laneAt(qx + 1, qy + 1, e11)},
             {false, false, false, false}};
      for (int k = 0; k < 3; ++k) e00[k] += 2 * stepX[k];
      if (!(q.lanes[0].covered || q.lanes[1].covered || q.lanes[2].covered || q.lanes[3].covered)) continue;
      if (!fsm) {
        for (const Lane& l : q.lanes)
          if (l.covered) samples_.write(l.x, l.y, t.planeZ(l), nullptr);
        continue;
      }
      shadeQuad<Quad, runLane>(q, *fsm);
    }
  }
}

}  // namespace squall::backends::cpu::raster
