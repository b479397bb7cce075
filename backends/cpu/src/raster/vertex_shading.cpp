// The vertex-shading stage. Takes a draw (its indices, vertex buffers and instances) and gives,
// per instance, the shaded vertices (clip position and varyings, raster/raster.h's layout) and
// for each draw position the vertex it uses. Each distinct vertex of an indexed draw is shaded
// once (the post-transform cache); vertices are shaded in parallel, each on its own.
#include <algorithm>
#include <cstring>

#include "raster/raster.h"

namespace squall::backends::cpu::raster {

namespace {

using squall::cpu::VertexInvocation;

float readFloat(const std::byte* p) {
  float f;
  std::memcpy(&f, p, 4);
  return f;
}

// A vertex attribute as 4 words: floats for float formats, integers as their bits; missing
// components are (0, 0, 0, 1) (Vulkan spec, "Vertex Input Extraction").
std::array<uint32_t, 4> fetchAttribute(rhi::VertexFormat f, const std::byte* p) {
  std::array<uint32_t, 4> w{0, 0, 0, 0};
  auto setf = [&](int i, float v) { std::memcpy(&w[i], &v, 4); };
  setf(3, 1.0f);
  switch (f) {
    case rhi::VertexFormat::Float4:
      setf(3, readFloat(p + 12));
      [[fallthrough]];
    case rhi::VertexFormat::Float3:
      setf(2, readFloat(p + 8));
      [[fallthrough]];
    case rhi::VertexFormat::Float2:
      setf(1, readFloat(p + 4));
      [[fallthrough]];
    case rhi::VertexFormat::Float:
      setf(0, readFloat(p));
      break;
    case rhi::VertexFormat::UByte4Norm:
      for (int i = 0; i < 4; ++i) setf(i, float(uint8_t(p[i])) / 255.0f);
      break;
    case rhi::VertexFormat::Uint4:
    case rhi::VertexFormat::Int4:
      std::memcpy(w.data(), p, 16);
      break;
    case rhi::VertexFormat::Uint2:
      std::memcpy(w.data(), p, 8);
      w[3] = 1;
      break;
    case rhi::VertexFormat::Uint:
    case rhi::VertexFormat::Int:
      std::memcpy(w.data(), p, 4);
      w[3] = 1;
      break;
  }
  return w;
}

// Positions shaded on the calling thread alone: fewer do not pay for waking the workers.
constexpr size_t kParallelVertices = 256;

}  // namespace

VertexShading::VertexShading(const Draw& d) : d_(d) {
  for (const Attribute& a : d.resolved.attributes) {
    const auto& vb = d.state.vertexBuffers[a.buffer];
    if (!vb.buffer) throw Error("cpu backend: draw with vertex buffer slot " + std::to_string(a.buffer) + " unbound");
    attributes_.push_back({&a, vb.buffer, vb.offset + a.offset});
  }

  const DrawCall& call = d.call;
  indices_.resize(call.count);
  if (!call.indexed) {
    for (uint32_t i = 0; i < call.count; ++i) indices_[i] = call.first + i;
  } else {
    const auto& ib = d.state.indexBuffer;
    const uint32_t size = ib.type == rhi::IndexType::Uint16 ? 2 : 4;
    const std::byte* data = ib.buffer->memory.data();
    for (uint32_t i = 0; i < call.count; ++i) {
      const uint64_t at = ib.offset + uint64_t(call.first + i) * size;
      uint32_t index = 0;
      if (at + size > ib.buffer->memory.size) {
        if (d.diagnostics.enabled)
          d.diagnostics.report("squall-cpu-out-of-bounds: index " + std::to_string(call.first + i) +
                               " past the end of index buffer '" + ib.buffer->name + "'");
      } else {
        std::memcpy(&index, data + at, size);
      }
      indices_[i] = uint32_t(int64_t(index) + call.vertexOffset);
    }
  }

  // The post-transform cache: a dense table over the draw's index range. Where the indices
  // span too wide a range for one, every position is shaded (a vertex shader's stores and
  // atomics may run any number of times per vertex: Vulkan spec, "Vertex Shaders", "may be
  // invoked more than once" for a vertex; vertex_stores.vert's are idempotent).
  if (call.indexed && call.count > 0) {
    const auto [lo, hi] = std::minmax_element(indices_.begin(), indices_.end());
    const uint64_t range = uint64_t(*hi) - *lo + 1;
    if (range <= 4ull * call.count + 1024) {
      std::vector<uint32_t> table(range, ~0u);
      slot_.resize(call.count);
      for (uint32_t i = 0; i < call.count; ++i) {
        uint32_t& t = table[indices_[i] - *lo];
        if (t == ~0u) {
          t = uint32_t(unique_.size());
          unique_.push_back(indices_[i]);
        }
        slot_[i] = t;
      }
    }
  }
}

void VertexShading::shadeVertex(InvocationStorage& inv, uint32_t vertexIndex, uint32_t instance, glm::vec4* out) const {
  const ShaderModule& vsm = d_.vs;
  vsm.construct(inv.at, d_.bindings, nullptr);
  VertexInvocation& vi = *vsm.vertex(inv.at);
  vi.gl_VertexID = int32_t(vertexIndex);
  vi.gl_InstanceID = int32_t(instance - d_.call.firstInstance);
  vi.SPIRV_Cross_BaseInstance = int32_t(d_.call.firstInstance);
  vi.SPIRV_Cross_BaseVertex = d_.call.vertexOffset;
  for (const BoundAttribute& b : attributes_) {
    const Attribute& a = *b.attribute;
    const uint64_t at = b.base + uint64_t(a.perInstance ? instance : vertexIndex) * a.stride;
    std::array<uint32_t, 4> w{};
    if (at + a.bytes > b.buffer->memory.size) {
      if (d_.diagnostics.enabled)
        d_.diagnostics.report("squall-cpu-out-of-bounds: vertex attribute " + std::to_string(a.location) +
                              " of vertex " + std::to_string(vertexIndex) + " reads past the end of buffer '" +
                              b.buffer->name + "'");
    } else {
      w = fetchAttribute(a.format, b.buffer->memory.data() + at);
    }
    if (a.dst >= 0) std::memcpy(inv.at + a.dst, w.data(), a.dstBytes);
  }
  squall::cpu::setInvocation("vertex", glm::ivec3(int32_t(vertexIndex), int32_t(instance), 0));
  vsm.main(inv.at);
  out[0] = vi.gl_Position;
  for (const Slot& o : d_.resolved.vsOut)
    std::memcpy(static_cast<void*>(&out[1 + o.location]), inv.at + o.offset, o.bytes);
  if (d_.resolved.pointSizeSlot >= 0) out[d_.resolved.pointSizeSlot] = glm::vec4(vi.gl_PointSize, 0, 0, 0);
  vsm.destroy(inv.at);
}

VertexArray VertexShading::shade(uint32_t instance) const {
  const std::vector<uint32_t>& shadeList = slot_.empty() ? indices_ : unique_;
  VertexArray verts(shadeList.size(), d_.resolved.varyings);
  auto shadeRange = [&](uint32_t first, uint32_t count) {
    InvocationStorage inv(d_.vs);
    squall::cpu::ExecutionScope scope(d_.vs, d_.bindings, d_.diagnostics);
    for (uint32_t i = first; i < first + count; ++i) shadeVertex(inv, shadeList[i], instance, verts[i]);
  };
  if (verts.size() >= kParallelVertices)
    d_.pool.parallelFor(uint32_t(verts.size()), shadeRange);
  else
    shadeRange(0, uint32_t(verts.size()));
  return verts;
}

}  // namespace squall::backends::cpu::raster
