// Draws: vertex fetch and shading, primitive assembly, clipping, the viewport transform,
// culling, rasterization (fixed point with 8 sub-pixel bits, pixel-centre samples, Vulkan's
// top-left rule), perspective-correct and flat interpolation, fragment shading in 2x2 quads
// (in lockstep when the shader takes derivatives), depth test/write and blending per target.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "cpu_internal.h"

namespace squall::backends::cpu {

namespace {

using squall::cpu::Discard;
using squall::cpu::FragmentInvocation;
using squall::cpu::VertexInvocation;

constexpr uint32_t kMaxVaryings = 16;
constexpr int kSubpixelBits = 8;
constexpr int64_t kOne = int64_t(1) << kSubpixelBits;
constexpr float kGuardBand = 16.0f;
constexpr int32_t kTile = 32;            // pixels (even: 2x2 quads never straddle tiles)
constexpr size_t kTriangleBatch = 1024;  // triangles set up before a batch is rasterized  // x and y are clipped at +-16 w: fixed point never overflows

struct Vertex {
  glm::vec4 clip{0};
  std::array<glm::vec4, kMaxVaryings> v{};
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
std::vector<Vertex> clipPlane(const std::vector<Vertex>& in, glm::vec4 plane) {
  std::vector<Vertex> out;
  const size_t n = in.size();
  for (size_t i = 0; i < n; ++i) {
    const Vertex& a = in[i];
    const Vertex& b = in[(i + 1) % n];
    const float da = glm::dot(plane, a.clip), db = glm::dot(plane, b.clip);
    if (da >= 0) out.push_back(a);
    if ((da >= 0) != (db >= 0)) {
      // Always interpolate from the inside vertex: both triangles sharing an edge get the same point.
      const Vertex& p = da >= 0 ? a : b;
      const Vertex& q = da >= 0 ? b : a;
      const float dp = da >= 0 ? da : db, dq = da >= 0 ? db : da;
      const float t = dp / (dp - dq);
      Vertex r;
      r.clip = glm::mix(p.clip, q.clip, t);
      for (uint32_t k = 0; k < kMaxVaryings; ++k) r.v[k] = glm::mix(p.v[k], q.v[k], t);
      out.push_back(r);
    }
  }
  return out;
}

struct Lane {
  int32_t x, y;
  bool covered;
  float l0, l1, l2;  // screen-space barycentrics of the triangle's vertices
};

struct QuadContext {
  const ShaderModule* fsm;
  const Bindings* b;
  InvocationStorage* store;
  Lane lanes[4];
  bool discarded[4];
  void (*fill)(void* self, void* at, const Lane& l);
  void* fillSelf;
};

void runQuadLane(QuadContext& qc, uint32_t i) {
  void* at = qc.store[i].at;
  qc.fsm->construct(at, *qc.b, nullptr);
  qc.fill(qc.fillSelf, at, qc.lanes[i]);
  squall::cpu::setInvocation("fragment", glm::ivec3(qc.lanes[i].x, qc.lanes[i].y, 0), !qc.lanes[i].covered);
  try {
    qc.fsm->main(at);
  } catch (const Discard&) {
    qc.discarded[i] = true;
  }
}

struct ScreenVertex {
  int64_t x, y;     // fixed point
  float z;          // framebuffer depth
  float invW;
  const Vertex* src;
};

}  // namespace

// ---------------------------------------------------------------------------------------------
void CpuEncoder::runDraw(const DrawState& s, const DrawCall& call) {
  const CpuPipeline& p = *s.pipeline;
  const ShaderModule& vsm = *p.vs->module;
  const ShaderModule* fsm = p.fs ? p.fs->module : nullptr;
  const Bindings& b = *s.bindings;
  Diagnostics& diag = device_.diagnostics;
  const auto& vsRefl = p.vs->reflection;

  // ---- vertex shading: every vertex of the draw, in order (no post-transform cache yet).
  auto shadeVertex = [&](InvocationStorage& vsInv, uint32_t vertexIndex, uint32_t instance) {
    Vertex out;
    vsm.construct(vsInv.at, b, nullptr);
    VertexInvocation& vi = *vsm.vertex(vsInv.at);
    vi.gl_VertexID = int32_t(vertexIndex);
    vi.gl_InstanceID = int32_t(instance - call.firstInstance);
    vi.SPIRV_Cross_BaseInstance = int32_t(call.firstInstance);
    vi.SPIRV_Cross_BaseVertex = call.vertexOffset;
    for (const auto& a : p.desc.vertexLayout.attributes) {
      const auto& layout = p.desc.vertexLayout.buffers[a.buffer];
      const auto& vb = s.vertexBuffers[a.buffer];
      if (!vb.buffer) throw Error("cpu backend: draw with vertex buffer slot " + std::to_string(a.buffer) + " unbound");
      const uint64_t element = layout.perInstance ? instance : vertexIndex;
      const uint64_t at = vb.offset + element * layout.stride + a.offset;
      std::array<uint32_t, 4> w{};
      if (at + vertexFormatBytes(a.format) > vb.buffer->memory.size) {
        if (diag.enabled)
          diag.report("squall-cpu-out-of-bounds: vertex attribute " + std::to_string(a.location) + " of vertex " +
                      std::to_string(vertexIndex) + " reads past the end of buffer '" + vb.buffer->name + "'");
      } else {
        w = fetchAttribute(a.format, vb.buffer->memory.data() + at);
      }
      if (void* dst = vsm.input(vsInv.at, a.location)) {
        uint32_t comps = 4;
        for (const auto& in : vsRefl.inputs)
          if (in.location == a.location) comps = in.components;
        std::memcpy(dst, w.data(), comps * 4);
      }
    }
    squall::cpu::setInvocation("vertex", glm::ivec3(int32_t(vertexIndex), int32_t(instance), 0));
    vsm.main(vsInv.at);
    out.clip = vi.gl_Position;
    for (const auto& o : vsRefl.outputs)
      for (uint32_t k = 0; k < o.locations && o.location + k < kMaxVaryings; ++k)
        if (const void* src = vsm.output(vsInv.at, o.location + k)) std::memcpy(static_cast<void*>(&out.v[o.location + k]), src, o.components * 4);
    vsm.destroy(vsInv.at);
    return out;
  };

  // ---- indices
  auto vertexIndex = [&](uint32_t i) -> uint32_t {
    if (!call.indexed) return call.first + i;
    const auto& ib = s.indexBuffer;
    const uint32_t size = ib.type == rhi::IndexType::Uint16 ? 2 : 4;
    const uint64_t at = ib.offset + uint64_t(call.first + i) * size;
    uint32_t index = 0;
    if (at + size > ib.buffer->memory.size) {
      if (diag.enabled) diag.report("squall-cpu-out-of-bounds: index " + std::to_string(call.first + i) +
                                    " past the end of index buffer '" + ib.buffer->name + "'");
    } else {
      std::memcpy(&index, ib.buffer->memory.data() + at, size);
    }
    return uint32_t(int64_t(index) + call.vertexOffset);
  };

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

  // Which FS inputs are flat; VS outputs arrive by location.
  std::array<bool, kMaxVaryings> flat{};
  std::vector<const rhi::InterfaceVariable*> fsInputs;
  if (fsm)
    for (const auto& in : p.fs->reflection.inputs) {
      fsInputs.push_back(&in);
      for (uint32_t k = 0; k < in.locations && in.location + k < kMaxVaryings; ++k)
        flat[in.location + k] = in.flat || in.type != rhi::ScalarType::Float;
    }


  // ---- one triangle in screen space
  // Rasterizes a triangle inside the tile [x0, x1) x [y0, y1) (even-aligned: quads never straddle).
  auto rasterTriangle = [&](const Vertex& a, const Vertex& bv, const Vertex& c, const Vertex& provoking, bool frontFacing,
                            int32_t x0, int32_t y0, int32_t x1, int32_t y1, InvocationStorage* fsStore) {
    ScreenVertex sv[3];
    const Vertex* src[3] = {&a, &bv, &c};
    for (int i = 0; i < 3; ++i) {
      const glm::vec4& cl = src[i]->clip;
      const float iw = 1.0f / cl.w;
      const float xf = vx + (cl.x * iw + 1.0f) * 0.5f * vw;
      const float yf = vy + (cl.y * iw + 1.0f) * 0.5f * vh;
      sv[i] = {int64_t(std::llround(double(xf) * kOne)), int64_t(std::llround(double(yf) * kOne)),
               zmin + cl.z * iw * (zmax - zmin), iw, src[i]};
    }
    int64_t area = (sv[1].x - sv[0].x) * (sv[2].y - sv[0].y) - (sv[1].y - sv[0].y) * (sv[2].x - sv[0].x);
    if (area == 0) return;
    if (area < 0) {
      std::swap(sv[1], sv[2]);
      area = -area;
    }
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

    auto laneAt = [&](int32_t px, int32_t py) {
      const int64_t sx = int64_t(px) * kOne + kOne / 2, sy = int64_t(py) * kOne + kOne / 2;
      int64_t e[3];
      bool in = px >= x0 && px < x1 && py >= y0 && py < y1;
      for (int k = 0; k < 3; ++k) {
        e[k] = edges[k].a * sx + edges[k].b * sy + edges[k].c;
        if (e[k] + edges[k].bias < 0) in = false;
      }
      return Lane{px, py, in, float(double(e[0]) / double(area)), float(double(e[1]) / double(area)),
                  float(double(e[2]) / double(area))};
    };

    // Depth as a plane through the vertices (exact when they share a depth).
    auto planeZ = [&](const Lane& l) {
      return sv[0].z + l.l1 * (sv[1].z - sv[0].z) + l.l2 * (sv[2].z - sv[0].z) + bias;
    };

    auto fillInputs = [&](void* at, const Lane& l) {
      FragmentInvocation& fi = *fsm->fragment(at);
      const float w0 = l.l0 * sv[0].invW, w1 = l.l1 * sv[1].invW, w2 = l.l2 * sv[2].invW;
      const float invW = w0 + w1 + w2;
      const float z = planeZ(l);
      fi.gl_FragCoord = glm::vec4(float(l.x) + 0.5f, float(l.y) + 0.5f, z, invW);
      fi.gl_FrontFacing = frontFacing;
      fi.gl_FragDepth = z;
      fi.gl_HelperInvocation = !l.covered;
      for (const auto* in : fsInputs)
        for (uint32_t k = 0; k < in->locations && in->location + k < kMaxVaryings; ++k) {
          const uint32_t loc = in->location + k;
          void* dst = fsm->input(at, loc);
          if (!dst) continue;
          glm::vec4 v;
          if (flat[loc]) {
            v = provoking.v[loc];
          } else {
            v = (w0 * sv[0].src->v[loc] + w1 * sv[1].src->v[loc] + w2 * sv[2].src->v[loc]) / invW;
          }
          std::memcpy(dst, &v, in->components * 4);
        }
    };

    // Per-sample operations of a covered lane after its shader ran (or without one).
    auto output = [&](void* at, const Lane& l, bool discarded) {
      if (!l.covered || discarded) return;
      float z = at ? fsm->fragment(at)->gl_FragDepth : planeZ(l);
      if (s.depth) {
        z = glm::clamp(z, std::min(zmin, zmax), std::max(zmin, zmax));
        std::byte* dp = s.depth->data.texel(s.depthMip, s.depthLayer, uint32_t(l.x), uint32_t(l.y));
        const float stored = squall::cpu::loadTexelFloat(s.depthFormat, dp).x;
        if (p.desc.depth.test && !compare(p.desc.depth.compare, z, stored)) return;
        if (p.desc.depth.write) squall::cpu::storeTexelFloat(s.depthFormat, dp, glm::vec4(z));
      }
      if (!at) return;
      for (size_t t = 0; t < s.colors.size(); ++t) {
        const auto& target = s.colors[t];
        if (!target.texture) continue;
        const void* srcp = fsm->output(at, uint32_t(t));
        if (!srcp) continue;
        const auto& state = p.desc.colorTargets[t].blend;
        std::byte* cp = target.texture->data.texel(target.mip, target.layer, uint32_t(l.x), uint32_t(l.y));
        const rhi::Format f = target.texture->data.format;
        uint32_t comps = 4;
        for (const auto& o : p.fs->reflection.outputs)
          if (o.location == t) comps = o.components;
        if (rhi::isIntegerFormat(f)) {
          glm::uvec4 v(0, 0, 0, 1), d = squall::cpu::loadTexelUint(f, cp);
          std::memcpy(static_cast<void*>(&v), srcp, comps * 4);
          for (int c = 0; c < 4; ++c)
            if (!(state.writeMask & (1u << c))) v[c] = d[c];
          squall::cpu::storeTexelUint(f, cp, v);
          continue;
        }
        glm::vec4 sc(0, 0, 0, 1);
        std::memcpy(static_cast<void*>(&sc), srcp, comps * 4);
        const glm::vec4 d = squall::cpu::loadTexelFloat(f, cp);
        const auto kind = rhi::formatInfo(f).kind;
        if (kind == rhi::FormatKind::Unorm || kind == rhi::FormatKind::Srgb) sc = glm::clamp(sc, 0.0f, 1.0f);
        if (kind == rhi::FormatKind::Snorm) sc = glm::clamp(sc, -1.0f, 1.0f);
        glm::vec4 r = sc;
        if (state.enabled) {
          const glm::vec4 sf(factor(state.srcColor, sc, d)), df(factor(state.dstColor, sc, d));
          const glm::vec4 sfa(factor(state.srcAlpha, sc, d)), dfa(factor(state.dstAlpha, sc, d));
          const glm::vec4 rc = blendOp(state.colorOp, sc, sf, d, df);
          const glm::vec4 ra = blendOp(state.alphaOp, sc, sfa, d, dfa);
          r = glm::vec4(glm::vec3(rc), ra.a);
        }
        for (int c = 0; c < 4; ++c)
          if (!(state.writeMask & (1u << c))) r[c] = d[c];
        squall::cpu::storeTexelFloat(f, cp, r);
      }
    };

    auto fillTrampoline = [](void* self, void* at, const Lane& l) { (*static_cast<decltype(fillInputs)*>(self))(at, l); };

    for (int32_t qy = by0; qy <= by1; qy += 2)
      for (int32_t qx = bx0; qx <= bx1; qx += 2) {
        QuadContext q{fsm, &b, fsStore, {laneAt(qx, qy), laneAt(qx + 1, qy), laneAt(qx, qy + 1), laneAt(qx + 1, qy + 1)},
                      {false, false, false, false}, fillTrampoline, &fillInputs};
        if (!(q.lanes[0].covered || q.lanes[1].covered || q.lanes[2].covered || q.lanes[3].covered)) continue;
        if (!fsm) {
          for (const Lane& l : q.lanes) output(nullptr, l, false);
          continue;
        }
        if (fsm->usesDerivatives) {
          squall::cpu::runLockstep(4, [](void* c, uint32_t i) { runQuadLane(*static_cast<QuadContext*>(c), i); }, &q,
                                   false);
          for (uint32_t i = 0; i < 4; ++i) {
            output(fsStore[i].at, q.lanes[i], q.discarded[i]);
            fsm->destroy(fsStore[i].at);
          }
        } else {
          for (uint32_t i = 0; i < 4; ++i) {
            if (!q.lanes[i].covered) continue;
            runQuadLane(q, i);
            output(fsStore[i].at, q.lanes[i], q.discarded[i]);
            fsm->destroy(fsStore[i].at);
          }
        }
      }
  };

  // ---- fragments: triangles are set up in order, in batches; each batch is rasterized tile by
  // tile over the workers, every tile taking the batch's triangles in order. A pixel belongs to
  // one tile, so its result does not depend on the thread count.
  struct SetupTriangle {
    Vertex a, b, c, provoking;
    bool front;
    int32_t bx0, by0, bx1, by1;  // pixel bounds (inclusive, one pixel of margin)
  };
  std::vector<SetupTriangle> tris;
  const int32_t tilesX = (x1 - (x0 & ~1) + kTile - 1) / kTile, tilesY = (y1 - (y0 & ~1) + kTile - 1) / kTile;
  std::vector<std::vector<uint32_t>> bins(size_t(tilesX) * size_t(tilesY));
  auto flush = [&] {
    if (tris.empty()) return;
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
    device_.pool.parallelFor(uint32_t(tilesX * tilesY), [&](uint32_t first, uint32_t count) {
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
        for (uint32_t i : bins[t]) {
          const SetupTriangle& tr = tris[i];
          rasterTriangle(tr.a, tr.b, tr.c, tr.provoking, tr.front, cx0, cy0, cx1, cy1, fsStore);
        }
      }
    });
    tris.clear();
  };

  // ---- assembly, clipping, culling
  const glm::vec4 planes[6] = {{0, 0, 1, 0}, {0, 0, -1, 1}, {1, 0, 0, kGuardBand}, {-1, 0, 0, kGuardBand},
                               {0, 1, 0, kGuardBand}, {0, -1, 0, kGuardBand}};
  auto triangle = [&](const Vertex& a, const Vertex& bv, const Vertex& c) {
    std::vector<Vertex> poly{a, bv, c};
    for (const auto& pl : planes) {
      bool allIn = true;
      for (const auto& v : poly) allIn = allIn && glm::dot(pl, v.clip) >= 0;
      if (!allIn) poly = clipPlane(poly, pl);
      if (poly.size() < 3) return;
    }
    // Facing from the whole (clipped) polygon's area in framebuffer space.
    double area2 = 0;
    for (size_t i = 0; i < poly.size(); ++i) {
      const auto& p0 = poly[i].clip;
      const auto& p1 = poly[(i + 1) % poly.size()].clip;
      const double ax = vx + (p0.x / p0.w + 1) * 0.5 * vw, ay = vy + (p0.y / p0.w + 1) * 0.5 * vh;
      const double bx = vx + (p1.x / p1.w + 1) * 0.5 * vw, by = vy + (p1.y / p1.w + 1) * 0.5 * vh;
      area2 += ax * by - bx * ay;
    }
    // Vulkan: a = -area2 / 2; a > 0 is counter-clockwise.
    const bool ccw = area2 < 0;
    const bool front = ccw == (p.desc.frontFace == rhi::FrontFace::CounterClockwise);
    if (p.desc.cull == rhi::CullMode::Back && !front) return;
    if (p.desc.cull == rhi::CullMode::Front && front) return;
    float fx0 = 1e30f, fy0 = 1e30f, fx1 = -1e30f, fy1 = -1e30f;
    for (const auto& v : poly) {
      const float xf = vx + (v.clip.x / v.clip.w + 1.0f) * 0.5f * vw, yf = vy + (v.clip.y / v.clip.w + 1.0f) * 0.5f * vh;
      fx0 = std::min(fx0, xf), fx1 = std::max(fx1, xf), fy0 = std::min(fy0, yf), fy1 = std::max(fy1, yf);
    }
    const int32_t bx0 = int32_t(std::floor(fx0)) - 1, by0 = int32_t(std::floor(fy0)) - 1;
    const int32_t bx1 = int32_t(std::ceil(fx1)) + 1, by1 = int32_t(std::ceil(fy1)) + 1;
    for (size_t i = 1; i + 1 < poly.size(); ++i) {
      tris.push_back({poly[0], poly[i], poly[i + 1], a, front, bx0, by0, bx1, by1});
      if (tris.size() >= kTriangleBatch) flush();
    }
  };

  // ---- geometry shader: each input primitive, its output strips cut into triangles.
  struct GeometryRun {
    const ShaderModule* gsm = nullptr;
    void* at = nullptr;
    const rhi::ShaderReflection* refl = nullptr;
    std::vector<Vertex> strip;
    std::vector<std::array<Vertex, 3>> triangles;
  } geo;
  std::unique_ptr<InvocationStorage> gsInv;
  if (p.gs) {
    geo.gsm = p.gs->module;
    geo.refl = &p.gs->reflection;
    gsInv = std::make_unique<InvocationStorage>(*geo.gsm);
    geo.at = gsInv->at;
  }
  const squall::cpu::GeometrySink sink{
      [](void* c) {
        auto& g = *static_cast<GeometryRun*>(c);
        Vertex v;
        v.clip = g.gsm->geometry(g.at)->gl_Position;
        for (const auto& o : g.refl->outputs)
          for (uint32_t k = 0; k < o.locations && o.location + k < kMaxVaryings; ++k)
            if (const void* src = g.gsm->output(g.at, o.location + k))
              std::memcpy(static_cast<void*>(&v.v[o.location + k]), src, o.components * 4);
        g.strip.push_back(v);
        const size_t n = g.strip.size();
        if (n >= 3) {
          // Strip triangle i: (i, i+1, i+2), odd ones (i, i+2, i+1); provoking vertex i.
          const size_t i = n - 3;
          if (i % 2 == 0)
            g.triangles.push_back({g.strip[i], g.strip[i + 1], g.strip[i + 2]});
          else
            g.triangles.push_back({g.strip[i], g.strip[i + 2], g.strip[i + 1]});
        }
      },
      [](void* c) { static_cast<GeometryRun*>(c)->strip.clear(); }, &geo};
  auto runGeometry = [&](const Vertex* const* in, uint32_t n, uint32_t primitive) {
    const ShaderModule& gsm = *geo.gsm;
    for (uint32_t inv = 0; inv < geo.refl->geometryInvocations; ++inv) {
      squall::cpu::ExecutionScope scope(gsm, b, diag);
      gsm.construct(geo.at, b, nullptr);
      auto& gi = *gsm.geometry(geo.at);
      gi.gl_PrimitiveIDIn = int32_t(primitive);
      gi.gl_InvocationID = int32_t(inv);
      for (uint32_t k = 0; k < n; ++k) gi.gl_in[k].gl_Position = in[k]->clip;
      for (const auto& i : geo.refl->inputs) {
        auto* dst = static_cast<std::byte*>(gsm.input(geo.at, i.location));
        if (!dst) continue;
        for (uint32_t k = 0; k < n; ++k) std::memcpy(dst + k * i.components * 4, &in[k]->v[i.location], i.components * 4);
      }
      squall::cpu::setInvocation("geometry primitive", glm::ivec3(int32_t(primitive), int32_t(inv), 0));
      geo.strip.clear();
      geo.triangles.clear();
      squall::cpu::setGeometrySink(&sink);
      try {
        gsm.main(geo.at);
      } catch (...) {
        squall::cpu::setGeometrySink(nullptr);
        gsm.destroy(geo.at);
        throw;
      }
      squall::cpu::setGeometrySink(nullptr);
      gsm.destroy(geo.at);
      for (const auto& t : geo.triangles) triangle(t[0], t[1], t[2]);
    }
  };

  for (uint32_t inst = call.firstInstance; inst < call.firstInstance + call.instanceCount; ++inst) {
    std::vector<Vertex> verts(call.count);
    // Vertices in parallel only when there are enough to pay for waking the workers.
    auto shadeRange = [&](uint32_t first, uint32_t count) {
      InvocationStorage vsInv(vsm);
      squall::cpu::ExecutionScope scope(vsm, b, diag);
      for (uint32_t i = first; i < first + count; ++i) verts[i] = shadeVertex(vsInv, vertexIndex(i), inst);
    };
    if (call.count >= 256)
      device_.pool.parallelFor(call.count, shadeRange);
    else
      shadeRange(0, call.count);
    if (p.gs) {
      const Vertex* in[3];
      uint32_t primitive = 0;
      switch (p.desc.topology) {
        case rhi::Topology::Points:
          for (uint32_t i = 0; i < call.count; ++i, ++primitive) {
            in[0] = &verts[i];
            runGeometry(in, 1, primitive);
          }
          break;
        case rhi::Topology::Lines:
          for (uint32_t i = 0; i + 1 < call.count; i += 2, ++primitive) {
            in[0] = &verts[i];
            in[1] = &verts[i + 1];
            runGeometry(in, 2, primitive);
          }
          break;
        case rhi::Topology::LineStrip:
          for (uint32_t i = 0; i + 1 < call.count; ++i, ++primitive) {
            in[0] = &verts[i];
            in[1] = &verts[i + 1];
            runGeometry(in, 2, primitive);
          }
          break;
        case rhi::Topology::Triangles:
          for (uint32_t i = 0; i + 2 < call.count; i += 3, ++primitive) {
            in[0] = &verts[i];
            in[1] = &verts[i + 1];
            in[2] = &verts[i + 2];
            runGeometry(in, 3, primitive);
          }
          break;
        case rhi::Topology::TriangleStrip:
          for (uint32_t i = 0; i + 2 < call.count; ++i, ++primitive) {
            in[0] = &verts[i];
            in[1] = &verts[i + 1 + i % 2];
            in[2] = &verts[i + 2 - i % 2];
            runGeometry(in, 3, primitive);
          }
          break;
      }
      continue;
    }
    switch (p.desc.topology) {
      case rhi::Topology::Triangles:
        for (uint32_t i = 0; i + 2 < call.count; i += 3) triangle(verts[i], verts[i + 1], verts[i + 2]);
        break;
      case rhi::Topology::TriangleStrip:
        for (uint32_t i = 0; i + 2 < call.count; ++i) {
          if (i % 2 == 0)
            triangle(verts[i], verts[i + 1], verts[i + 2]);
          else
            triangle(verts[i], verts[i + 2], verts[i + 1]);
        }
        break;
      default: throw Error("cpu backend: pipeline '" + p.name + "': only triangle topologies are rasterized yet");
    }
  }
  flush();
}

}  // namespace squall::backends::cpu
