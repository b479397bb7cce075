// The rasterization stage: triangles, and their fragments shaded in quads. Takes a set-up
// triangle and a tile and gives the tile's covered samples, shaded: the triangle is snapped to
// fixed point (8 sub-pixel bits), pixel centres are tested against its edge functions with the
// top-left rule, fragments are shaded in 2x2 quads (in lockstep when the shader takes
// derivatives, with helper lanes where a quad's pixel is not covered), with perspective-correct
// or flat inputs, and each surviving sample goes to the per-sample operations (per_sample.cpp).
// Where the fragment shader has a lane-wide variant (translate/lanes.cpp) at the configured width
// (SQUALL_CPU_LANES: 8 or 16), a triangle's quads go through it N / 4 at a time instead, in the
// order the quad loop finds them, with the scalar path's inputs and sample writes (LaneQuads).
#include <algorithm>
#include <cmath>
#include <cstring>

#include "raster/raster.h"

// 16-float lane vectors on a baseline x86-64 build: GCC's -Wpsabi notes that AVX-512 code
// would pass them differently; every lane op is inlined (lanes.h).
#pragma GCC diagnostic ignored "-Wpsabi"
#include <squall/cpu/lanes.h>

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

template <int N>
struct LaneBatch {
  using Entry = void (*)(const squall::cpu::Bindings&, squall::cpu::lanes::FragmentBatch<N>&);
  Entry entry = nullptr;
  std::unique_ptr<squall::cpu::lanes::FragmentBatch<N>> b;  // value-initialised: zeroed
};

}  // namespace

// The lane path: quads of one triangle collected in the order the quad loop finds them, shaded
// N / 4 at a time by the module's lane entry, then their samples written in that same order.
struct TileRasterizer::LaneQuads {
  const Draw& d;
  const SampleOps& samples;
  uint32_t width;     // lanes per batch: 8 or 16
  bool derivatives;   // the shader takes derivatives: helper lanes run (as shadeQuad's lockstep)
  LaneBatch<8> b8;
  LaneBatch<16> b16;
  std::vector<std::byte> stage;  // a lane's outputs where SampleOps reads them (TargetOp::source)
  Lane pending[16];
  uint32_t count = 0;
  const ScreenTriangle* t = nullptr;

  LaneQuads(const Draw& draw, const SampleOps& s, uint32_t w)
      : d(draw), samples(s), width(w), derivatives(draw.fs->usesDerivatives), stage(draw.fs->invocationBytes + 64) {
    if (w == 8) {
      b8.entry = draw.fs->lanes->fragment8;
      b8.b = std::make_unique<squall::cpu::lanes::FragmentBatch<8>>();
    } else {
      b16.entry = draw.fs->lanes->fragment16;
      b16.b = std::make_unique<squall::cpu::lanes::FragmentBatch<16>>();
    }
  }
  void add(const ScreenTriangle& tri, const Lane (&q)[4]) {
    t = &tri;
    for (int i = 0; i < 4; ++i) pending[count + uint32_t(i)] = q[i];
    count += 4;
    if (count == width) flush();
  }
  void flush() {
    if (count == 0) return;
    if (width == 8)
      run(b8);
    else
      run(b16);
    count = 0;
  }

  // Lane l's inputs: fillInputs's arithmetic, expression for expression (the same bits).
  template <int N>
  void fill(squall::cpu::lanes::FragmentBatch<N>& B, int l, const Lane& ln) const {
    const ScreenVertex* sv = t->sv;
    const float w0 = ln.l0 * sv[0].invW, w1 = ln.l1 * sv[1].invW, w2 = ln.l2 * sv[2].invW;
    const float invW = w0 + w1 + w2;
    const float z = t->planeZ(ln);
    const glm::vec4 coord(float(ln.x) + 0.5f, float(ln.y) + 0.5f, z, invW);
    for (int c = 0; c < 4; ++c) B.fragCoord[c][l] = coord[c];
    B.front[l] = t->tri->front ? -1 : 0;
    B.helper[l] = ln.covered ? 0 : -1;
    B.live[l] = (ln.covered || derivatives) ? -1 : 0;
    B.depth[l] = z;
    B.discarded[l] = 0;
    B.x[l] = ln.x;
    B.y[l] = ln.y;
    const float p0 = w0 / invW, p1 = w1 / invW, p2 = w2 / invW;
    for (const Slot& in : d.resolved.fsIn) {
      const uint32_t loc = in.location;
      const glm::vec4 v = in.flat ? t->tri->provoking[1 + loc]
                                  : p0 * sv[0].src[1 + loc] + p1 * sv[1].src[1 + loc] + p2 * sv[2].src[1 + loc];
      for (int c = 0; c < 4; ++c) std::memcpy(reinterpret_cast<float*>(&B.in[loc][c]) + l, &v[c], 4);  // bits
    }
  }

  template <int N>
  void run(LaneBatch<N>& lb) {
    auto& B = *lb.b;
    // The outputs the targets read start zeroed, as the scalar struct's (the others are never read).
    for (const TargetOp& op : d.resolved.targets)
      std::memset(static_cast<void*>(B.out[op.location]), 0, sizeof B.out[0]);
    for (int l = 0; l < N; ++l) {
      if (uint32_t(l) < count) {
        fill(B, l, pending[l]);
      } else {  // past the batch's quads: never run, never written
        B.live[l] = 0;
        B.helper[l] = -1;
        B.discarded[l] = 0;
      }
    }
    lb.entry(d.bindings, B);
    if (samples.lanesWritable()) {
      // The common target (one RGBA8 UNORM, no blending; D32F depth or none): the batch's
      // samples lane-wide (SampleOps::writeLanes: write()'s operations; a batch's pixels are
      // distinct, so their order within it does not matter).
      alignas(64) int32_t write[N];
      for (int l = 0; l < N; ++l)
        write[l] = uint32_t(l) < count && pending[l].covered && !B.discarded[l] ? -1 : 0;
      const TargetOp* op = samples.lanesTarget();
      const uint32_t loc = op ? op->location : 0;
      const float* const colour[4] = {reinterpret_cast<const float*>(&B.out[loc][0]),
                                      reinterpret_cast<const float*>(&B.out[loc][1]),
                                      reinterpret_cast<const float*>(&B.out[loc][2]),
                                      reinterpret_cast<const float*>(&B.out[loc][3])};
      samples.writeLanes(N, B.x, B.y, reinterpret_cast<const float*>(&B.depth), colour, write);
      return;
    }
    for (uint32_t l = 0; l < count; ++l) {
      const Lane& ln = pending[l];
      if (!ln.covered || B.discarded[l]) continue;
      for (const TargetOp& op : d.resolved.targets) {
        float v[4];
        for (int c = 0; c < 4; ++c) v[c] = B.out[op.location][c][l];
        std::memcpy(stage.data() + op.source, v, std::min<uint32_t>(op.bytes, 16));
      }
      samples.write(ln.x, ln.y, B.depth[l], stage.data());
    }
  }
};

TileRasterizer::TileRasterizer(const Draw& d, const SampleOps& samples) : d_(d), samples_(samples) {
  if (!d.fs) return;
  lanes_.reserve(4);
  for (int i = 0; i < 4; ++i) lanes_.emplace_back(*d.fs);
  scope_ = std::make_unique<squall::cpu::ExecutionScope>(*d.fs, d.bindings, d.diagnostics);
  // The lane path where the module has a lane-wide fragment entry at this width and every
  // colour output is one the batch holds (locations 0-7).
  const uint32_t width = squall::cpu::laneWidth();
  const squall::cpu::LaneEntries* entries = d.fs->lanes;
  bool lanes = entries && ((width == 8 && entries->fragment8) || (width == 16 && entries->fragment16));
  for (const TargetOp& op : d.resolved.targets)
    if (op.location >= squall::cpu::lanes::FragmentBatch<8>::kOutputs || op.source < 0 ||
        size_t(op.source) + op.bytes > d.fs->invocationBytes)
      lanes = false;
  for (const Slot& in : d.resolved.fsIn)
    if (in.location >= squall::cpu::lanes::FragmentBatch<8>::kInputs) lanes = false;
  if (lanes) laneQuads_ = std::make_unique<LaneQuads>(d, samples, width);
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
      if (laneQuads_)
        laneQuads_->add(t, q.lanes);
      else
        shadeQuad<Quad, runLane>(q, *fsm);
    }
  }
  if (laneQuads_) laneQuads_->flush();  // before t goes
}

}  // namespace squall::backends::cpu::raster
