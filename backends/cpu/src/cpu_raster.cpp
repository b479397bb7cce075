// Draws: vertex fetch and shading, primitive assembly, clipping, the viewport transform,
// culling, rasterization (fixed point with 8 sub-pixel bits, pixel-centre samples, Vulkan's
// top-left rule), perspective-correct and flat interpolation, fragment shading in 2x2 quads
// (in lockstep when the shader takes derivatives), depth test/write and blending per target.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <deque>
#include <mutex>

#include "cpu_internal.h"

namespace squall::backends::cpu {

namespace {

using squall::cpu::Discard;
using squall::cpu::FragmentInvocation;
using squall::cpu::VertexInvocation;

constexpr uint32_t kMaxVaryings = 16;
constexpr int kSubpixelBits = 8;
constexpr int64_t kOne = int64_t(1) << kSubpixelBits;
constexpr float kGuardBand = 16.0f;  // x and y are clipped at +-16 w: fixed point never overflows
constexpr int32_t kTile = 32;            // pixels (even: 2x2 quads never straddle tiles)
constexpr size_t kTriangleBatch = 4096;    // triangles set up before a batch is rasterized
constexpr uint32_t kGeometryWave = 16384;  // geometry-shader primitives run in parallel at a time

// A vertex is a run of vec4s: its clip position, then its varyings by location. Vertices the
// draw shades are stored compactly, 1 + varyings vec4s each (VertexArray); code reads a vertex
// through its first vec4's address and never past the draw's varyings. A Vertex holds one of
// any draw (clipping, geometry-shader output).
using VertexRef = const glm::vec4*;

struct Vertex {
  std::array<glm::vec4, 1 + kMaxVaryings> w{};
  glm::vec4& clip() { return w[0]; }
};

class VertexArray {
 public:
  VertexArray() = default;
  VertexArray(size_t count, uint32_t varyings) : stride_(1 + varyings), data_(count * stride_) {}
  glm::vec4* operator[](size_t i) { return data_.data() + i * stride_; }
  size_t size() const { return data_.size() / stride_; }
  void append(VertexRef v) { data_.insert(data_.end(), v, v + stride_); }

 private:
  size_t stride_ = 1;
  std::vector<glm::vec4> data_;
};

// An invocation's storage, constructed in place (aligned for any translated shader).
struct InvocationStorage {
  explicit InvocationStorage(const ShaderModule& m) : module(m), memory(m.invocationBytes + m.invocationAlign) {
    at = memory.data();
  }
  const ShaderModule& module;
  Memory memory;
  std::byte* at;
};

float readFloat(const std::byte* p) {
  float f;
  std::memcpy(&f, p, 4);
  return f;
}

// A vertex attribute as 4 words: floats for float formats, integers as their bits.
std::array<uint32_t, 4> fetchAttribute(rhi::VertexFormat f, const std::byte* p) {
  std::array<uint32_t, 4> w{0, 0, 0, 0};
  auto setf = [&](int i, float v) { std::memcpy(&w[i], &v, 4); };
  setf(3, 1.0f);
  switch (f) {
    case rhi::VertexFormat::Float4: setf(3, readFloat(p + 12)); [[fallthrough]];
    case rhi::VertexFormat::Float3: setf(2, readFloat(p + 8)); [[fallthrough]];
    case rhi::VertexFormat::Float2: setf(1, readFloat(p + 4)); [[fallthrough]];
    case rhi::VertexFormat::Float: setf(0, readFloat(p)); break;
    case rhi::VertexFormat::UByte4Norm:
      for (int i = 0; i < 4; ++i) setf(i, float(uint8_t(p[i])) / 255.0f);
      break;
    case rhi::VertexFormat::Uint4:
    case rhi::VertexFormat::Int4: std::memcpy(w.data(), p, 16); break;
    case rhi::VertexFormat::Uint2: std::memcpy(w.data(), p, 8); w[3] = 1; break;
    case rhi::VertexFormat::Uint:
    case rhi::VertexFormat::Int:
      std::memcpy(w.data(), p, 4);
      w[3] = 1;
      break;
  }
  return w;
}

uint32_t vertexFormatBytes(rhi::VertexFormat f) {
  switch (f) {
    case rhi::VertexFormat::Float: return 4;
    case rhi::VertexFormat::Float2: return 8;
    case rhi::VertexFormat::Float3: return 12;
    case rhi::VertexFormat::Float4: return 16;
    case rhi::VertexFormat::UByte4Norm: return 4;
    case rhi::VertexFormat::Uint: return 4;
    case rhi::VertexFormat::Uint2: return 8;
    case rhi::VertexFormat::Uint4: return 16;
    case rhi::VertexFormat::Int: return 4;
    case rhi::VertexFormat::Int4: return 16;
  }
  return 4;
}

bool compare(rhi::CompareOp op, float a, float b) {
  switch (op) {
    case rhi::CompareOp::Never: return false;
    case rhi::CompareOp::Less: return a < b;
    case rhi::CompareOp::Equal: return a == b;
    case rhi::CompareOp::LessEqual: return a <= b;
    case rhi::CompareOp::Greater: return a > b;
    case rhi::CompareOp::NotEqual: return a != b;
    case rhi::CompareOp::GreaterEqual: return a >= b;
    case rhi::CompareOp::Always: return true;
  }
  return false;
}

glm::vec4 factor(rhi::BlendFactor f, const glm::vec4& s, const glm::vec4& d) {
  switch (f) {
    case rhi::BlendFactor::Zero: return glm::vec4(0);
    case rhi::BlendFactor::One: return glm::vec4(1);
    case rhi::BlendFactor::SrcColor: return s;
    case rhi::BlendFactor::OneMinusSrcColor: return glm::vec4(1) - s;
    case rhi::BlendFactor::DstColor: return d;
    case rhi::BlendFactor::OneMinusDstColor: return glm::vec4(1) - d;
    case rhi::BlendFactor::SrcAlpha: return glm::vec4(s.a);
    case rhi::BlendFactor::OneMinusSrcAlpha: return glm::vec4(1 - s.a);
    case rhi::BlendFactor::DstAlpha: return glm::vec4(d.a);
    case rhi::BlendFactor::OneMinusDstAlpha: return glm::vec4(1 - d.a);
  }
  return glm::vec4(0);
}

glm::vec4 blendOp(rhi::BlendOp op, const glm::vec4& s, const glm::vec4& sf, const glm::vec4& d, const glm::vec4& df) {
  switch (op) {
    case rhi::BlendOp::Add: return s * sf + d * df;
    case rhi::BlendOp::Subtract: return s * sf - d * df;
    case rhi::BlendOp::ReverseSubtract: return d * df - s * sf;
    case rhi::BlendOp::Min: return glm::min(s, d);
    case rhi::BlendOp::Max: return glm::max(s, d);
  }
  return s;
}

// Clips a polygon against a*x + b*y + c*z + d*w >= 0 (Sutherland-Hodgman in clip space, where
// every attribute is linear).
std::vector<Vertex> clipPlane(const std::vector<Vertex>& in, glm::vec4 plane, uint32_t varyings) {
  std::vector<Vertex> out;
  const size_t n = in.size();
  for (size_t i = 0; i < n; ++i) {
    const Vertex& a = in[i];
    const Vertex& b = in[(i + 1) % n];
    const float da = glm::dot(plane, a.w[0]), db = glm::dot(plane, b.w[0]);
    if (da >= 0) out.push_back(a);
    if ((da >= 0) != (db >= 0)) {
      // Always interpolate from the inside vertex: both triangles sharing an edge get the same point.
      const Vertex& p = da >= 0 ? a : b;
      const Vertex& q = da >= 0 ? b : a;
      const float dp = da >= 0 ? da : db, dq = da >= 0 ? db : da;
      const float t = dp / (dp - dq);
      Vertex r;
      for (uint32_t k = 0; k <= varyings; ++k) r.w[k] = glm::mix(p.w[k], q.w[k], t);
      out.push_back(r);
    }
  }
  return out;
}

// Where a translated shader keeps one location of its inputs or outputs: a byte offset into
// its invocation struct, the same for every invocation (found once per draw, not per vertex
// or fragment).
struct Slot {
  uint32_t location;
  uint32_t bytes;
  ptrdiff_t offset;
  bool flat;
};

std::vector<Slot> slotsOf(const ShaderModule& m, const std::vector<rhi::InterfaceVariable>& vars, bool outputs) {
  InvocationStorage probe(m);  // never constructed: only member addresses are taken
  std::vector<Slot> slots;
  for (const auto& v : vars)
    for (uint32_t k = 0; k < v.locations && v.location + k < kMaxVaryings; ++k) {
      void* p = outputs ? m.output(probe.at, v.location + k) : m.input(probe.at, v.location + k);
      if (p)
        slots.push_back({v.location + k, v.components * 4, static_cast<std::byte*>(p) - probe.at,
                         v.flat || v.type != rhi::ScalarType::Float});
    }
  return slots;
}

// The varyings a stage's outputs fill: locations [0, count).
uint32_t varyingCount(const std::vector<Slot>& outputs) {
  uint32_t n = 0;
  for (const Slot& s : outputs) n = std::max(n, s.location + 1);
  return n;
}

struct Lane {
  int32_t x, y;
  bool covered;
  float l0, l1, l2;  // screen-space barycentrics of the triangle's vertices
};

struct ScreenVertex {
  int64_t x, y;  // fixed point
  float z;       // framebuffer depth
  float invW;
  VertexRef src;
};

// A triangle after clipping and culling, waiting for its batch to be rasterized. Its vertices
// live in the draw's vertex storage until the batch is flushed.
struct SetupTriangle {
  VertexRef v[3];
  VertexRef provoking;
  bool front;
  int32_t bx0, by0, bx1, by1;  // pixel bounds (inclusive, one pixel of margin)
};

// A colour target's per-sample operations, resolved once per draw.
struct TargetOp {
  const DrawState::Target* target;
  rhi::Format format;
  squall::cpu::TexelLoader load;
  bool integer, clampUnorm, clampSnorm;
  rhi::BlendState blend;
  ptrdiff_t source;  // the fragment shader's output, or -1: none writes this target
  uint32_t bytes;
  bool readsDestination;  // blending or a partial write mask
};

}  // namespace

// ---------------------------------------------------------------------------------------------
void CpuEncoder::runDraw(const DrawState& s, const DrawCall& call) {
  const CpuPipeline& p = *s.pipeline;
  const ShaderModule& vsm = *p.vs->module;
  const ShaderModule* fsm = p.fs ? p.fs->module : nullptr;
  const ShaderModule* gsm = p.gs ? p.gs->module : nullptr;
  const Bindings& b = *s.bindings;
  Diagnostics& diag = device_.diagnostics;
  WorkerPool& pool = device_.pool;

  // ---- interfaces, resolved once
  const std::vector<Slot> vsOut = slotsOf(vsm, p.vs->reflection.outputs, true);
  const std::vector<Slot> gsIn = gsm ? slotsOf(*gsm, p.gs->reflection.inputs, false) : std::vector<Slot>{};
  const std::vector<Slot> gsOut = gsm ? slotsOf(*gsm, p.gs->reflection.outputs, true) : std::vector<Slot>{};
  const std::vector<Slot> fsIn = fsm ? slotsOf(*fsm, p.fs->reflection.inputs, false) : std::vector<Slot>{};
  // Locations a vertex carries: what the last geometry stage writes and the next stage reads
  // (the rhi has checked that they match).
  const uint32_t varyings = std::max({varyingCount(gsm ? gsOut : vsOut), varyingCount(gsm ? gsIn : fsIn),
                                      gsm ? varyingCount(fsIn) : 0u});

  struct Attribute {
    const rhi::VertexAttribute* a;
    const CpuBuffer* buffer;
    uint64_t base, stride;
    bool perInstance;
    uint32_t bytes;
    ptrdiff_t dst;  // -1: the shader does not read it
    uint32_t dstBytes;
  };
  std::vector<Attribute> attributes;
  {
    InvocationStorage probe(vsm);
    for (const auto& a : p.desc.vertexLayout.attributes) {
      const auto& layout = p.desc.vertexLayout.buffers[a.buffer];
      const auto& vb = s.vertexBuffers[a.buffer];
      if (!vb.buffer) throw Error("cpu backend: draw with vertex buffer slot " + std::to_string(a.buffer) + " unbound");
      uint32_t comps = 4;
      for (const auto& in : p.vs->reflection.inputs)
        if (in.location == a.location) comps = in.components;
      void* dst = vsm.input(probe.at, a.location);
      attributes.push_back({&a, vb.buffer, vb.offset + a.offset, layout.stride, layout.perInstance,
                            vertexFormatBytes(a.format), dst ? static_cast<std::byte*>(dst) - probe.at : -1, comps * 4});
    }
  }

  // ---- vertex shading
  auto shadeVertex = [&](InvocationStorage& vsInv, uint32_t vertexIndex, uint32_t instance, glm::vec4* out) {
    vsm.construct(vsInv.at, b, nullptr);
    VertexInvocation& vi = *vsm.vertex(vsInv.at);
    vi.gl_VertexID = int32_t(vertexIndex);
    vi.gl_InstanceID = int32_t(instance - call.firstInstance);
    vi.SPIRV_Cross_BaseInstance = int32_t(call.firstInstance);
    vi.SPIRV_Cross_BaseVertex = call.vertexOffset;
    for (const Attribute& a : attributes) {
      const uint64_t at = a.base + uint64_t(a.perInstance ? instance : vertexIndex) * a.stride;
      std::array<uint32_t, 4> w{};
      if (at + a.bytes > a.buffer->memory.size) {
        if (diag.enabled)
          diag.report("squall-cpu-out-of-bounds: vertex attribute " + std::to_string(a.a->location) + " of vertex " +
                      std::to_string(vertexIndex) + " reads past the end of buffer '" + a.buffer->name + "'");
      } else {
        w = fetchAttribute(a.a->format, a.buffer->memory.data() + at);
      }
      if (a.dst >= 0) std::memcpy(vsInv.at + a.dst, w.data(), a.dstBytes);
    }
    squall::cpu::setInvocation("vertex", glm::ivec3(int32_t(vertexIndex), int32_t(instance), 0));
    vsm.main(vsInv.at);
    out[0] = vi.gl_Position;
    for (const Slot& o : vsOut) std::memcpy(static_cast<void*>(&out[1 + o.location]), vsInv.at + o.offset, o.bytes);
    vsm.destroy(vsInv.at);
  };

  // ---- indices: the vertex index of each position of the draw
  std::vector<uint32_t> indices(call.count);
  if (!call.indexed) {
    for (uint32_t i = 0; i < call.count; ++i) indices[i] = call.first + i;
  } else {
    const auto& ib = s.indexBuffer;
    const uint32_t size = ib.type == rhi::IndexType::Uint16 ? 2 : 4;
    const std::byte* data = ib.buffer->memory.data();
    for (uint32_t i = 0; i < call.count; ++i) {
      const uint64_t at = ib.offset + uint64_t(call.first + i) * size;
      uint32_t index = 0;
      if (at + size > ib.buffer->memory.size) {
        if (diag.enabled)
          diag.report("squall-cpu-out-of-bounds: index " + std::to_string(call.first + i) +
                      " past the end of index buffer '" + ib.buffer->name + "'");
      } else {
        std::memcpy(&index, data + at, size);
      }
      indices[i] = uint32_t(int64_t(index) + call.vertexOffset);
    }
  }
  // Post-transform cache: each distinct vertex of an indexed draw is shaded once (slot[i]: the
  // position's shaded vertex). Where the indices span too wide a range for a dense table, every
  // position is shaded (a vertex shader has no side effects the result could depend on).
  std::vector<uint32_t> unique, slot;
  if (call.indexed && call.count > 0) {
    const auto [lo, hi] = std::minmax_element(indices.begin(), indices.end());
    const uint64_t range = uint64_t(*hi) - *lo + 1;
    if (range <= 4ull * call.count + 1024) {
      std::vector<uint32_t> table(range, ~0u);
      slot.resize(call.count);
      for (uint32_t i = 0; i < call.count; ++i) {
        uint32_t& t = table[indices[i] - *lo];
        if (t == ~0u) {
          t = uint32_t(unique.size());
          unique.push_back(indices[i]);
        }
        slot[i] = t;
      }
    }
  }
  const std::vector<uint32_t>& shadeList = slot.empty() ? indices : unique;

  // ---- render state
  const float vx = s.viewport.x, vy = s.viewport.y, vw = s.viewport.width, vh = s.viewport.height;
  const float zmin = s.viewport.minDepth, zmax = s.viewport.maxDepth;
  int32_t x0 = std::max<int32_t>(0, s.scissor.x), y0 = std::max<int32_t>(0, s.scissor.y);
  int32_t x1 = std::min<int32_t>(int32_t(s.width), s.scissor.x + int32_t(s.scissor.width));
  int32_t y1 = std::min<int32_t>(int32_t(s.height), s.scissor.y + int32_t(s.scissor.height));
  x0 = std::max(x0, int32_t(std::floor(vx)));
  y0 = std::max(y0, int32_t(std::floor(vy)));
  x1 = std::min(x1, int32_t(std::ceil(vx + vw)));
  y1 = std::min(y1, int32_t(std::ceil(vy + vh)));
  if (x0 >= x1 || y0 >= y1) return;

  std::vector<TargetOp> targets;
  if (fsm) {
    InvocationStorage probe(*fsm);
    for (size_t t = 0; t < s.colors.size(); ++t) {
      const auto& target = s.colors[t];
      if (!target.texture) continue;
      const void* src = fsm->output(probe.at, uint32_t(t));
      if (!src) continue;
      uint32_t comps = 4;
      for (const auto& o : p.fs->reflection.outputs)
        if (o.location == t) comps = o.components;
      const rhi::Format f = target.texture->data.format;
      const auto kind = rhi::formatInfo(f).kind;
      const auto& blend = p.desc.colorTargets[t].blend;
      targets.push_back({&target, f, squall::cpu::texelLoader(f), rhi::isIntegerFormat(f),
                         kind == rhi::FormatKind::Unorm || kind == rhi::FormatKind::Srgb, kind == rhi::FormatKind::Snorm,
                         blend, static_cast<const std::byte*>(src) - probe.at, comps * 4,
                         blend.enabled || (blend.writeMask & 0xF) != 0xF});
    }
  }
  const squall::cpu::TexelLoader loadDepth =
      s.depth ? squall::cpu::texelLoader(s.depthFormat) : nullptr;

  // ---- one triangle in screen space
  // Rasterizes a triangle inside the tile [x0, x1) x [y0, y1) (even-aligned: quads never straddle).
  auto rasterTriangle = [&](const SetupTriangle& tri, int32_t x0, int32_t y0, int32_t x1, int32_t y1,
                            InvocationStorage* fsStore) {
    ScreenVertex sv[3];
    for (int i = 0; i < 3; ++i) {
      const glm::vec4& cl = tri.v[i][0];
      const float iw = 1.0f / cl.w;
      const float xf = vx + (cl.x * iw + 1.0f) * 0.5f * vw;
      const float yf = vy + (cl.y * iw + 1.0f) * 0.5f * vh;
      sv[i] = {int64_t(std::llround(double(xf) * kOne)), int64_t(std::llround(double(yf) * kOne)),
               zmin + cl.z * iw * (zmax - zmin), iw, tri.v[i]};
    }
    int64_t area = (sv[1].x - sv[0].x) * (sv[2].y - sv[0].y) - (sv[1].y - sv[0].y) * (sv[2].x - sv[0].x);
    if (area == 0) return;
    if (area < 0) {
      std::swap(sv[1], sv[2]);
      area = -area;
    }
    const double invArea = 1.0 / double(area);
    // Edge e: from vertex e+1 to e+2 (opposite vertex e); positive inside.
    struct Edge {
      int64_t a, b, c;  // E(x, y) = a*x + b*y + c
      int64_t bias;     // 0 on top-left edges, -1 otherwise
    } edges[3];
    for (int e = 0; e < 3; ++e) {
      const ScreenVertex& p0 = sv[(e + 1) % 3];
      const ScreenVertex& p1 = sv[(e + 2) % 3];
      const int64_t dx = p1.x - p0.x, dy = p1.y - p0.y;
      // E(p) = dx*(p.y - p0.y) - dy*(p.x - p0.x)
      edges[e] = {-dy, dx, dy * p0.x - dx * p0.y, (dy < 0 || (dy == 0 && dx > 0)) ? 0 : -1};
    }
    const int64_t minX = std::min({sv[0].x, sv[1].x, sv[2].x}), maxX = std::max({sv[0].x, sv[1].x, sv[2].x});
    const int64_t minY = std::min({sv[0].y, sv[1].y, sv[2].y}), maxY = std::max({sv[0].y, sv[1].y, sv[2].y});
    int32_t bx0 = std::max<int32_t>(x0, int32_t((minX - kOne / 2) >> kSubpixelBits));
    int32_t by0 = std::max<int32_t>(y0, int32_t((minY - kOne / 2) >> kSubpixelBits));
    const int32_t bx1 = std::min<int32_t>(x1 - 1, int32_t((maxX + kOne / 2) >> kSubpixelBits));
    const int32_t by1 = std::min<int32_t>(y1 - 1, int32_t((maxY + kOne / 2) >> kSubpixelBits));
    if (bx0 > bx1 || by0 > by1) return;
    bx0 &= ~1;
    by0 &= ~1;

    // Depth bias (constant in units of the format's resolution, slope by max |dz/dx|, |dz/dy|).
    float bias = 0.0f;
    if (p.desc.depth.biasConstant != 0 || p.desc.depth.biasSlope != 0) {
      const double fa = double(area) / double(kOne * kOne);
      const double dzdx = ((sv[1].z - sv[0].z) * double(sv[2].y - sv[0].y) - (sv[2].z - sv[0].z) * double(sv[1].y - sv[0].y)) /
                          (fa * kOne * kOne) * kOne;
      const double dzdy = ((sv[2].z - sv[0].z) * double(sv[1].x - sv[0].x) - (sv[1].z - sv[0].z) * double(sv[2].x - sv[0].x)) /
                          (fa * kOne * kOne) * kOne;
      const double r = s.depthFormat == rhi::Format::D16Unorm ? 1.0 / 65535.0 : std::pow(2.0, -23);
      bias = float(p.desc.depth.biasConstant * r + p.desc.depth.biasSlope * std::max(std::abs(dzdx), std::abs(dzdy)));
    }

    // A lane from its edge values at its pixel centre (e: the quad's top-left lane's, plus the
    // steps to this lane).
    auto laneAt = [&](int32_t px, int32_t py, const int64_t* e) {
      bool in = px >= x0 && px < x1 && py >= y0 && py < y1;
      for (int k = 0; k < 3; ++k)
        if (e[k] + edges[k].bias < 0) in = false;
      return Lane{px, py, in, float(double(e[0]) * invArea), float(double(e[1]) * invArea),
                  float(double(e[2]) * invArea)};
    };
    // Edge values step by a (b) per pixel in x (y); a quad is skipped on its integer coverage
    // before any lane is built.
    int64_t stepX[3], stepY[3], rowStart[3];
    for (int k = 0; k < 3; ++k) {
      stepX[k] = edges[k].a * kOne;
      stepY[k] = edges[k].b * kOne;
      rowStart[k] = edges[k].a * (int64_t(bx0) * kOne + kOne / 2) + edges[k].b * (int64_t(by0) * kOne + kOne / 2) +
                    edges[k].c;
    }

    // Depth as a plane through the vertices (exact when they share a depth).
    auto planeZ = [&](const Lane& l) {
      return sv[0].z + l.l1 * (sv[1].z - sv[0].z) + l.l2 * (sv[2].z - sv[0].z) + bias;
    };

    auto fillInputs = [&](std::byte* at, const Lane& l) {
      FragmentInvocation& fi = *fsm->fragment(at);
      const float w0 = l.l0 * sv[0].invW, w1 = l.l1 * sv[1].invW, w2 = l.l2 * sv[2].invW;
      const float invW = w0 + w1 + w2;
      const float z = planeZ(l);
      fi.gl_FragCoord = glm::vec4(float(l.x) + 0.5f, float(l.y) + 0.5f, z, invW);
      fi.gl_FrontFacing = tri.front;
      fi.gl_FragDepth = z;
      fi.gl_HelperInvocation = !l.covered;
      const float p0 = w0 / invW, p1 = w1 / invW, p2 = w2 / invW;
      for (const Slot& in : fsIn) {
        const uint32_t loc = in.location;
        const glm::vec4 v = in.flat ? tri.provoking[1 + loc]
                                    : p0 * sv[0].src[1 + loc] + p1 * sv[1].src[1 + loc] + p2 * sv[2].src[1 + loc];
        std::memcpy(at + in.offset, &v, in.bytes);
      }
    };

    // Per-sample operations of a covered lane after its shader ran (or without one).
    auto output = [&](const std::byte* at, const Lane& l) {
      float z = at ? fsm->fragment(const_cast<std::byte*>(at))->gl_FragDepth : planeZ(l);
      if (s.depth) {
        z = glm::clamp(z, std::min(zmin, zmax), std::max(zmin, zmax));
        std::byte* dp = s.depth->data.texel(s.depthMip, s.depthLayer, uint32_t(l.x), uint32_t(l.y));
        const float stored = loadDepth(dp).x;
        if (p.desc.depth.test && !compare(p.desc.depth.compare, z, stored)) return;
        if (p.desc.depth.write) squall::cpu::storeTexelFloat(s.depthFormat, dp, glm::vec4(z));
      }
      if (!at) return;
      for (const TargetOp& t : targets) {
        std::byte* cp = t.target->texture->data.texel(t.target->mip, t.target->layer, uint32_t(l.x), uint32_t(l.y));
        const auto& state = t.blend;
        if (t.integer) {
          glm::uvec4 v(0, 0, 0, 1);
          std::memcpy(static_cast<void*>(&v), at + t.source, t.bytes);
          if (t.readsDestination) {
            const glm::uvec4 d = squall::cpu::loadTexelUint(t.format, cp);
            for (int c = 0; c < 4; ++c)
              if (!(state.writeMask & (1u << c))) v[c] = d[c];
          }
          squall::cpu::storeTexelUint(t.format, cp, v);
          continue;
        }
        glm::vec4 sc(0, 0, 0, 1);
        std::memcpy(static_cast<void*>(&sc), at + t.source, t.bytes);
        if (t.clampUnorm) sc = glm::clamp(sc, 0.0f, 1.0f);
        if (t.clampSnorm) sc = glm::clamp(sc, -1.0f, 1.0f);
        glm::vec4 r = sc;
        if (t.readsDestination) {
          const glm::vec4 d = t.load(cp);
          if (state.enabled) {
            const glm::vec4 sf(factor(state.srcColor, sc, d)), df(factor(state.dstColor, sc, d));
            const glm::vec4 sfa(factor(state.srcAlpha, sc, d)), dfa(factor(state.dstAlpha, sc, d));
            const glm::vec4 rc = blendOp(state.colorOp, sc, sf, d, df);
            const glm::vec4 ra = blendOp(state.alphaOp, sc, sfa, d, dfa);
            r = glm::vec4(glm::vec3(rc), ra.a);
          }
          for (int c = 0; c < 4; ++c)
            if (!(state.writeMask & (1u << c))) r[c] = d[c];
        }
        squall::cpu::storeTexelFloat(t.format, cp, r);
      }
    };

    // One lane: its inputs, its shader, and (unless it discarded) its per-sample operations.
    struct Quad {
      decltype(fillInputs)* fill;
      const ShaderModule* fsm;
      const Bindings* b;
      InvocationStorage* store;
      Lane lanes[4];
      bool discarded[4];
    };
    auto runLane = [](Quad& q, uint32_t i) {
      std::byte* at = q.store[i].at;
      q.fsm->construct(at, *q.b, nullptr);
      (*q.fill)(at, q.lanes[i]);
      squall::cpu::setInvocation("fragment", glm::ivec3(q.lanes[i].x, q.lanes[i].y, 0), !q.lanes[i].covered);
      try {
        q.fsm->main(at);
      } catch (const Discard&) {
        q.discarded[i] = true;
      }
    };

    for (int32_t qy = by0; qy <= by1; qy += 2) {
      int64_t e00[3] = {rowStart[0], rowStart[1], rowStart[2]};
      for (int k = 0; k < 3; ++k) rowStart[k] += 2 * stepY[k];
      for (int32_t qx = bx0; qx <= bx1; qx += 2) {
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
        Quad q{&fillInputs, fsm, &b, fsStore,
               {laneAt(qx, qy, e00), laneAt(qx + 1, qy, e10), laneAt(qx, qy + 1, e01), laneAt(qx + 1, qy + 1, e11)},
               {false, false, false, false}};
        for (int k = 0; k < 3; ++k) e00[k] += 2 * stepX[k];
        if (!(q.lanes[0].covered || q.lanes[1].covered || q.lanes[2].covered || q.lanes[3].covered)) continue;
        if (!fsm) {
          for (const Lane& l : q.lanes)
            if (l.covered) output(nullptr, l);
          continue;
        }
        if (fsm->usesDerivatives) {
          squall::cpu::runLockstep(
              4, [](void* c, uint32_t i) { decltype(runLane)()(*static_cast<Quad*>(c), i); }, &q, false);
          for (uint32_t i = 0; i < 4; ++i) {
            if (q.lanes[i].covered && !q.discarded[i]) output(fsStore[i].at, q.lanes[i]);
            fsm->destroy(fsStore[i].at);
          }
        } else {
          for (uint32_t i = 0; i < 4; ++i) {
            if (!q.lanes[i].covered) continue;
            runLane(q, i);
            if (!q.discarded[i]) output(fsStore[i].at, q.lanes[i]);
            fsm->destroy(fsStore[i].at);
          }
        }
      }
    }
  };

  // ---- fragments: triangles are set up in order, in batches; each batch is rasterized tile by
  // tile over the workers, every tile taking the batch's triangles in order. A pixel belongs to
  // one tile, so its result does not depend on the thread count.
  // Triangles are assembled (clipped, culled, set up) in parallel, in chunks of consecutive
  // primitives; a chunk owns the vertices its triangles point at (clipped polygons, geometry-
  // shader output) until the batch that holds them is rasterized.
  struct Assembly {
    std::vector<SetupTriangle> tris;
    std::deque<Vertex> clipped;  // stable addresses
    VertexArray generated;       // geometry-shader output, 3 vertices per triangle
  };
  std::vector<SetupTriangle> tris;
  std::vector<std::unique_ptr<Assembly>> retired;  // the chunks of the batch
  std::vector<VertexArray> retiredVertices;        // shaded vertices of the batch's instances
  const int32_t tilesX = (x1 - (x0 & ~1) + kTile - 1) / kTile, tilesY = (y1 - (y0 & ~1) + kTile - 1) / kTile;
  std::vector<std::vector<uint32_t>> bins(size_t(tilesX) * size_t(tilesY));
  auto flush = [&] {
    if (!tris.empty()) {
      // Bin the batch: each tile's triangles, in order.
      for (auto& bin : bins) bin.clear();
      const int32_t ox = x0 & ~1, oy = y0 & ~1;
      for (uint32_t i = 0; i < tris.size(); ++i) {
        const SetupTriangle& tr = tris[i];
        const int32_t tx0 = std::max(0, (std::max(tr.bx0, x0) - ox) / kTile);
        const int32_t ty0 = std::max(0, (std::max(tr.by0, y0) - oy) / kTile);
        const int32_t tx1 = std::min(tilesX - 1, (std::min(tr.bx1, x1 - 1) - ox) / kTile);
        const int32_t ty1 = std::min(tilesY - 1, (std::min(tr.by1, y1 - 1) - oy) / kTile);
        for (int32_t ty = ty0; ty <= ty1; ++ty)
          for (int32_t tx = tx0; tx <= tx1; ++tx) bins[size_t(ty) * size_t(tilesX) + size_t(tx)].push_back(i);
      }
      pool.parallelFor(uint32_t(tilesX * tilesY), [&](uint32_t first, uint32_t count) {
        InvocationStorage* fsStore = nullptr;
        std::vector<InvocationStorage> lanes;
        if (fsm) {
          lanes.reserve(4);
          for (int i = 0; i < 4; ++i) lanes.emplace_back(*fsm);
          fsStore = lanes.data();
        }
        const std::unique_ptr<squall::cpu::ExecutionScope> scope =
            fsm ? std::make_unique<squall::cpu::ExecutionScope>(*fsm, b, diag) : nullptr;
        for (uint32_t t = first; t < first + count; ++t) {
          const int32_t tx0 = (x0 & ~1) + int32_t(t % uint32_t(tilesX)) * kTile;
          const int32_t ty0 = (y0 & ~1) + int32_t(t / uint32_t(tilesX)) * kTile;
          const int32_t cx0 = std::max(tx0, x0), cy0 = std::max(ty0, y0);
          const int32_t cx1 = std::min(tx0 + kTile, x1), cy1 = std::min(ty0 + kTile, y1);
          for (uint32_t i : bins[t]) rasterTriangle(tris[i], cx0, cy0, cx1, cy1, fsStore);
        }
      });
      tris.clear();
    }
    retired.clear();
    retiredVertices.clear();
  };
  // Queues a chunk's triangles (chunks in primitive order), rasterizing full batches.
  auto submit = [&](std::unique_ptr<Assembly> chunk) {
    tris.insert(tris.end(), chunk->tris.begin(), chunk->tris.end());
    retired.push_back(std::move(chunk));
    if (tris.size() >= kTriangleBatch) flush();
  };

  // ---- assembly, clipping, culling
  const glm::vec4 planes[6] = {{0, 0, 1, 0}, {0, 0, -1, 1}, {1, 0, 0, kGuardBand}, {-1, 0, 0, kGuardBand},
                               {0, 1, 0, kGuardBand}, {0, -1, 0, kGuardBand}};
  auto toScreen = [&](const glm::vec4& c) {
    return glm::dvec2(vx + (double(c.x) / c.w + 1) * 0.5 * vw, vy + (double(c.y) / c.w + 1) * 0.5 * vh);
  };
  // A triangle in clip space (a provoking): clipped, culled, set up, and added to the chunk.
  auto triangle = [&](VertexRef a, VertexRef bv, VertexRef c, Assembly& out) {
    const VertexRef in[3] = {a, bv, c};
    uint32_t outside = 0;  // planes some vertex is outside of
    for (uint32_t k = 0; k < 6; ++k)
      for (VertexRef v : in)
        if (glm::dot(planes[k], v[0]) < 0) outside |= 1u << k;
    const VertexRef* poly = in;
    size_t n = 3;
    std::vector<VertexRef> clippedPoly;
    if (outside) {
      std::vector<Vertex> verts(3);
      for (int i = 0; i < 3; ++i) std::copy(in[i], in[i] + 1 + varyings, verts[size_t(i)].w.begin());
      for (uint32_t k = 0; k < 6; ++k) {
        if (!(outside & (1u << k))) continue;
        verts = clipPlane(verts, planes[k], varyings);
        if (verts.size() < 3) return;
      }
      for (const Vertex& v : verts) clippedPoly.push_back(out.clipped.emplace_back(v).w.data());
      poly = clippedPoly.data();
      n = clippedPoly.size();
    }
    // Facing from the whole (clipped) polygon's area in framebuffer space.
    double area2 = 0;
    glm::dvec2 lo(1e300), hi(-1e300);
    for (size_t i = 0; i < n; ++i) {
      const glm::dvec2 p0 = toScreen(poly[i][0]), p1 = toScreen(poly[(i + 1) % n][0]);
      area2 += p0.x * p1.y - p1.x * p0.y;
      lo = glm::min(lo, p0);
      hi = glm::max(hi, p0);
    }
    // Vulkan: a = -area2 / 2; a > 0 is counter-clockwise.
    const bool ccw = area2 < 0;
    const bool front = ccw == (p.desc.frontFace == rhi::FrontFace::CounterClockwise);
    if (p.desc.cull == rhi::CullMode::Back && !front) return;
    if (p.desc.cull == rhi::CullMode::Front && front) return;
    const int32_t bx0 = int32_t(std::floor(lo.x)) - 1, by0 = int32_t(std::floor(lo.y)) - 1;
    const int32_t bx1 = int32_t(std::ceil(hi.x)) + 1, by1 = int32_t(std::ceil(hi.y)) + 1;
    if (bx1 < x0 || by1 < y0 || bx0 >= x1 || by0 >= y1) return;  // outside the scissor
    for (size_t i = 1; i + 1 < n; ++i)
      out.tris.push_back({{poly[0], poly[i], poly[i + 1]}, a, front, bx0, by0, bx1, by1});
  };
  // Runs assembleRange(first, count, chunk) over [0, items) in chunks on the workers (inline
  // when there are too few to pay for waking them), then submits the chunks in order: the
  // same triangle sequence however the pool splits the range.
  auto assembleAll = [&](uint32_t items, auto&& assembleRange) {
    if (items < 256) {
      auto chunk = std::make_unique<Assembly>();
      assembleRange(0, items, *chunk);
      submit(std::move(chunk));
      return;
    }
    std::vector<std::pair<uint32_t, std::unique_ptr<Assembly>>> chunks;
    std::mutex chunksMutex;
    pool.parallelFor(items, [&](uint32_t first, uint32_t count) {
      auto chunk = std::make_unique<Assembly>();
      assembleRange(first, count, *chunk);
      std::lock_guard lock(chunksMutex);
      chunks.emplace_back(first, std::move(chunk));
    });
    std::sort(chunks.begin(), chunks.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    for (auto& c : chunks) submit(std::move(c.second));
  };

  // ---- geometry shader: primitives in waves, each wave's invocations spread over the workers
  // (each writing its primitives' triangles apart), then the triangles assembled in order.
  const rhi::ShaderReflection* gsRefl = gsm ? &p.gs->reflection : nullptr;
  struct GeometryOut {
    const ShaderModule* gsm;
    const std::vector<Slot>* out;
    std::byte* at;
    std::vector<Vertex> strip;
    VertexArray* vertices;  // the primitives' triangles, 3 vertices each
  };
  auto runGeometry = [&](InvocationStorage& gsInv, const VertexRef* in, uint32_t n, uint32_t primitive,
                         VertexArray& triangles) {
    GeometryOut g{gsm, &gsOut, gsInv.at, {}, &triangles};
    const squall::cpu::GeometrySink sink{
        [](void* c) {
          auto& g = *static_cast<GeometryOut*>(c);
          Vertex v;
          v.w[0] = g.gsm->geometry(g.at)->gl_Position;
          for (const Slot& o : *g.out) std::memcpy(static_cast<void*>(&v.w[1 + o.location]), g.at + o.offset, o.bytes);
          g.strip.push_back(v);
          const size_t k = g.strip.size();
          if (k >= 3) {
            // Strip triangle i: (i, i+1, i+2), odd ones (i, i+2, i+1); provoking vertex i.
            const size_t i = k - 3;
            g.vertices->append(g.strip[i].w.data());
            g.vertices->append(g.strip[i % 2 ? i + 2 : i + 1].w.data());
            g.vertices->append(g.strip[i % 2 ? i + 1 : i + 2].w.data());
          }
        },
        [](void* c) { static_cast<GeometryOut*>(c)->strip.clear(); }, &g};
    for (uint32_t inv = 0; inv < gsRefl->geometryInvocations; ++inv) {
      gsm->construct(gsInv.at, b, nullptr);
      auto& gi = *gsm->geometry(gsInv.at);
      gi.gl_PrimitiveIDIn = int32_t(primitive);
      gi.gl_InvocationID = int32_t(inv);
      for (uint32_t k = 0; k < n; ++k) gi.gl_in[k].gl_Position = in[k][0];
      for (const Slot& i : gsIn)  // arrays of n vertices, one element per vertex
        for (uint32_t k = 0; k < n; ++k) std::memcpy(gsInv.at + i.offset + k * i.bytes, &in[k][1 + i.location], i.bytes);
      squall::cpu::setInvocation("geometry primitive", glm::ivec3(int32_t(primitive), int32_t(inv), 0));
      g.strip.clear();
      squall::cpu::setGeometrySink(&sink);
      try {
        gsm->main(gsInv.at);
      } catch (...) {
        squall::cpu::setGeometrySink(nullptr);
        gsm->destroy(gsInv.at);
        throw;
      }
      squall::cpu::setGeometrySink(nullptr);
      gsm->destroy(gsInv.at);
    }
  };

  // The vertices (at most 3) of input primitive `prim`, by draw position.
  auto primitiveCount = [&]() -> uint32_t {
    switch (p.desc.topology) {
      case rhi::Topology::Points: return call.count;
      case rhi::Topology::Lines: return call.count / 2;
      case rhi::Topology::LineStrip: return call.count > 1 ? call.count - 1 : 0;
      case rhi::Topology::Triangles: return call.count / 3;
      case rhi::Topology::TriangleStrip: return call.count > 2 ? call.count - 2 : 0;
    }
    return 0;
  };
  auto primitive = [&](uint32_t i, uint32_t pos[3]) -> uint32_t {
    switch (p.desc.topology) {
      case rhi::Topology::Points: pos[0] = i; return 1;
      case rhi::Topology::Lines: pos[0] = 2 * i, pos[1] = 2 * i + 1; return 2;
      case rhi::Topology::LineStrip: pos[0] = i, pos[1] = i + 1; return 2;
      case rhi::Topology::Triangles: pos[0] = 3 * i, pos[1] = 3 * i + 1, pos[2] = 3 * i + 2; return 3;
      case rhi::Topology::TriangleStrip: pos[0] = i, pos[1] = i + 1 + i % 2, pos[2] = i + 2 - i % 2; return 3;
    }
    return 0;
  };
  if (!gsm && p.desc.topology != rhi::Topology::Triangles && p.desc.topology != rhi::Topology::TriangleStrip)
    throw Error("cpu backend: pipeline '" + p.name + "': only triangle topologies are rasterized yet");
  const uint32_t primitives = primitiveCount();

  for (uint32_t inst = call.firstInstance; inst < call.firstInstance + call.instanceCount; ++inst) {
    VertexArray verts(shadeList.size(), varyings);
    // Vertices in parallel only when there are enough to pay for waking the workers.
    auto shadeRange = [&](uint32_t first, uint32_t count) {
      InvocationStorage vsInv(vsm);
      squall::cpu::ExecutionScope scope(vsm, b, diag);
      for (uint32_t i = first; i < first + count; ++i) shadeVertex(vsInv, shadeList[i], inst, verts[i]);
    };
    if (verts.size() >= 256)
      pool.parallelFor(uint32_t(verts.size()), shadeRange);
    else
      shadeRange(0, uint32_t(verts.size()));
    auto vertexAt = [&](uint32_t position) -> VertexRef { return verts[slot.empty() ? position : slot[position]]; };

    if (gsm) {
      // In waves: a wave's geometry-shader output is held until its batch is rasterized.
      for (uint32_t wave = 0; wave < primitives; wave += kGeometryWave) {
        assembleAll(std::min(kGeometryWave, primitives - wave), [&](uint32_t first, uint32_t count, Assembly& out) {
          InvocationStorage gsInv(*gsm);
          squall::cpu::ExecutionScope scope(*gsm, b, diag);
          out.generated = VertexArray(0, varyings);
          for (uint32_t i = wave + first; i < wave + first + count; ++i) {
            uint32_t pos[3] = {0, 0, 0};
            VertexRef in[3];
            const uint32_t k = primitive(i, pos);
            for (uint32_t j = 0; j < k; ++j) in[j] = vertexAt(pos[j]);
            runGeometry(gsInv, in, k, i, out.generated);
          }
          VertexArray& g = out.generated;
          for (size_t j = 0; j + 2 < g.size(); j += 3) triangle(g[j], g[j + 1], g[j + 2], out);
        });
      }
    } else {
      assembleAll(primitives, [&](uint32_t first, uint32_t count, Assembly& out) {
        for (uint32_t i = first; i < first + count; ++i) {
          uint32_t pos[3] = {0, 0, 0};
          primitive(i, pos);
          triangle(vertexAt(pos[0]), vertexAt(pos[1]), vertexAt(pos[2]), out);
        }
      });
    }
    retiredVertices.push_back(std::move(verts));
  }
  flush();
}

}  // namespace squall::backends::cpu
