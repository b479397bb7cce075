// A graphics pipeline's raster state, resolved once at creation (raster/pipeline.h): takes the
// pipeline's description and its shaders' translations and reflection, and gives the byte
// offsets of every stage's inputs and outputs in its invocation struct, the vertex attributes'
// fetch and the per-sample operations of each target.
#include <algorithm>
#include <cmath>

#include "raster/raster.h"

namespace squall::backends::cpu::raster {

namespace {

uint32_t vertexFormatBytes(rhi::VertexFormat f) {
  switch (f) {
    case rhi::VertexFormat::Float:
      return 4;
    case rhi::VertexFormat::Float2:
      return 8;
    case rhi::VertexFormat::Float3:
      return 12;
    case rhi::VertexFormat::Float4:
      return 16;
    case rhi::VertexFormat::UByte4Norm:
      return 4;
    case rhi::VertexFormat::Uint:
      return 4;
    case rhi::VertexFormat::Uint2:
      return 8;
    case rhi::VertexFormat::Uint4:
      return 16;
    case rhi::VertexFormat::Int:
      return 4;
    case rhi::VertexFormat::Int4:
      return 16;
  }
  return 4;
}

// The components of the interface variable at a location (4 when none is declared there).
uint32_t componentsAt(const std::vector<rhi::InterfaceVariable>& vars, uint32_t location) {
  uint32_t comps = 4;
  for (const auto& v : vars)
    if (v.location == location) comps = v.components;
  return comps;
}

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
uint32_t varyingCount(const std::vector<Slot>& slots) {
  uint32_t n = 0;
  for (const Slot& s : slots) n = std::max(n, s.location + 1);
  return n;
}

}  // namespace

ResolvedPipeline resolvePipeline(const rhi::GraphicsPipelineDesc& desc, const CpuShader& vs, const CpuShader* gs,
                                 const CpuShader* fs) {
  ResolvedPipeline r;
  const ShaderModule& vsm = *vs.module;
  r.vsOut = slotsOf(vsm, vs.reflection.outputs, true);
  if (gs) {
    r.gsIn = slotsOf(*gs->module, gs->reflection.inputs, false);
    r.gsOut = slotsOf(*gs->module, gs->reflection.outputs, true);
  }
  if (fs) r.fsIn = slotsOf(*fs->module, fs->reflection.inputs, false);
  r.varyings = std::max(
      {varyingCount(gs ? r.gsOut : r.vsOut), varyingCount(gs ? r.gsIn : r.fsIn), gs ? varyingCount(r.fsIn) : 0u});
  // Points carry their gl_PointSize to the rasterizer in one more vec4 (lines_points.cpp).
  if (gs ? gs->reflection.geometryOutput == rhi::GeometryOutput::Points : desc.topology == rhi::Topology::Points)
    r.pointSizeSlot = int32_t(1 + r.varyings++);

  {
    InvocationStorage probe(vsm);
    for (const auto& a : desc.vertexLayout.attributes) {
      const auto& layout = desc.vertexLayout.buffers[a.buffer];
      void* dst = vsm.input(probe.at, a.location);
      r.attributes.push_back({a.location, a.format, a.buffer, a.offset, layout.stride, layout.perInstance,
                              vertexFormatBytes(a.format), dst ? static_cast<std::byte*>(dst) - probe.at : -1,
                              componentsAt(vs.reflection.inputs, a.location) * 4});
    }
  }

  if (fs) {
    const ShaderModule& fsm = *fs->module;
    InvocationStorage probe(fsm);
    for (uint32_t t = 0; t < desc.colorTargets.size(); ++t) {
      const void* src = fsm.output(probe.at, t);
      if (!src) continue;
      const rhi::Format f = desc.colorTargets[t].format;
      const auto kind = rhi::formatInfo(f).kind;
      const rhi::BlendState& blend = desc.colorTargets[t].blend;
      r.targets.push_back({t, f, squall::cpu::texelLoader(f), rhi::isIntegerFormat(f),
                           kind == rhi::FormatKind::Unorm || kind == rhi::FormatKind::Srgb,
                           kind == rhi::FormatKind::Snorm, blend, static_cast<const std::byte*>(src) - probe.at,
                           componentsAt(fs->reflection.outputs, t) * 4,
                           blend.enabled || (blend.writeMask & 0xF) != 0xF});
    }
  }

  r.depth.format = desc.depth.format;
  if (desc.depth.format != rhi::Format::Undefined) r.depth.load = squall::cpu::texelLoader(desc.depth.format);
  r.depth.resolution = desc.depth.format == rhi::Format::D16Unorm ? 1.0 / 65535.0 : std::pow(2.0, -23);
  return r;
}

}  // namespace squall::backends::cpu::raster
