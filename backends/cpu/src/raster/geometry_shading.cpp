// The geometry-shading stage (pipelines with a geometry shader). Takes an instance's shaded
// vertices and gives set-up triangles: the input primitives run through the geometry shader in
// waves; a wave's invocations are spread over the workers in chunks, each chunk collecting its
// primitives' output strips as triangles, which it then assembles (raster/assembly.cpp). A
// wave's output is held until the batch that holds its triangles is rasterized.
#include <algorithm>
#include <cstring>

#include "raster/raster.h"

namespace squall::backends::cpu::raster {

namespace {

constexpr uint32_t kGeometryWave = 16384;  // input primitives whose output is held at a time

// Where EmitVertex() puts a vertex: the current strip, and the triangles it has completed (line
// strips: the lines, as (a, b, b); points: each point, as (p, p, p); lines_points.cpp).
struct StripSink {
  const ShaderModule& gsm;
  const std::vector<Slot>& outputs;
  std::byte* at;
  std::vector<Vertex> strip;
  VertexArray& triangles;  // 3 vertices each
  rhi::GeometryOutput kind;
  int32_t pointSizeSlot;

  void emit() {
    Vertex v;
    v.w[0] = gsm.geometry(at)->gl_Position;
    for (const Slot& o : outputs) std::memcpy(static_cast<void*>(&v.w[1 + o.location]), at + o.offset, o.bytes);
    if (pointSizeSlot >= 0) v.w[size_t(pointSizeSlot)] = glm::vec4(gsm.geometry(at)->gl_PointSize, 0, 0, 0);
    strip.push_back(v);
    const size_t k = strip.size();
    if (kind == rhi::GeometryOutput::Points) {
      for (int i = 0; i < 3; ++i) triangles.append(strip[k - 1].w.data());
    } else if (kind == rhi::GeometryOutput::LineStrip) {
      if (k >= 2) {
        triangles.append(strip[k - 2].w.data());
        triangles.append(strip[k - 1].w.data());
        triangles.append(strip[k - 1].w.data());
      }
    } else if (k >= 3) {
      // Strip triangle i: (i, i+1, i+2), odd ones (i, i+2, i+1); provoking vertex i.
      const size_t i = k - 3;
      triangles.append(strip[i].w.data());
      triangles.append(strip[i % 2 ? i + 2 : i + 1].w.data());
      triangles.append(strip[i % 2 ? i + 1 : i + 2].w.data());
    }
  }
};

// Runs every invocation of the geometry shader on one input primitive of n vertices.
void runGeometry(const Draw& d, InvocationStorage& gsInv, const VertexRef* in, uint32_t n, uint32_t primitive,
                 VertexArray& triangles) {
  const ShaderModule& gsm = *d.gs;
  StripSink g{gsm, d.resolved.gsOut, gsInv.at, {}, triangles, d.pipeline.gs->reflection.geometryOutput,
              d.resolved.pointSizeSlot};
  const squall::cpu::GeometrySink sink{[](void* c) { static_cast<StripSink*>(c)->emit(); },
                                       [](void* c) { static_cast<StripSink*>(c)->strip.clear(); }, &g};
  for (uint32_t inv = 0; inv < d.pipeline.gs->reflection.geometryInvocations; ++inv) {
    gsm.construct(gsInv.at, d.bindings, nullptr);
    auto& gi = *gsm.geometry(gsInv.at);
    gi.gl_PrimitiveIDIn = int32_t(primitive);
    gi.gl_InvocationID = int32_t(inv);
    for (uint32_t k = 0; k < n; ++k) gi.gl_in[k].gl_Position = in[k][0];
    for (const Slot& i : d.resolved.gsIn)  // arrays of n vertices, one element per vertex
      for (uint32_t k = 0; k < n; ++k) std::memcpy(gsInv.at + i.offset + k * i.bytes, &in[k][1 + i.location], i.bytes);
    squall::cpu::setInvocation("geometry primitive", glm::ivec3(int32_t(primitive), int32_t(inv), 0));
    g.strip.clear();
    squall::cpu::setGeometrySink(&sink);
    try {
      gsm.main(gsInv.at);
    } catch (...) {
      squall::cpu::setGeometrySink(nullptr);
      gsm.destroy(gsInv.at);
      throw;
    }
    squall::cpu::setGeometrySink(nullptr);
    gsm.destroy(gsInv.at);
  }
}

}  // namespace

void shadeGeometry(const Draw& d, const VertexShading& vertices, const VertexArray& shaded, Binner& binner) {
  const rhi::Topology topology = d.pipeline.desc.topology;
  const uint32_t primitives = d.primitives;
  for (uint32_t wave = 0; wave < primitives; wave += kGeometryWave) {
    const uint32_t count = std::min(kGeometryWave, primitives - wave);
    assembleInChunks(d, binner, count, [&](uint32_t first, uint32_t n, Assembly& out) {
      InvocationStorage gsInv(*d.gs);
      squall::cpu::ExecutionScope scope(*d.gs, d.bindings, d.diagnostics);
      out.generated = VertexArray(0, d.resolved.varyings);
      for (uint32_t i = wave + first; i < wave + first + n; ++i) {
        uint32_t pos[3] = {0, 0, 0};
        VertexRef in[3];
        const uint32_t k = primitivePositions(topology, i, pos);
        for (uint32_t j = 0; j < k; ++j) in[j] = vertices.at(shaded, pos[j]);
        runGeometry(d, gsInv, in, k, i, out.generated);
      }
      // The chunk's triangles, then, in the order the shader emitted them.
      const VertexArray& g = out.generated;
      const rhi::GeometryOutput kind = d.pipeline.gs->reflection.geometryOutput;
      for (size_t j = 0; j + 2 < g.size(); j += 3) {
        if (kind == rhi::GeometryOutput::Points)
          assemblePoint(d, g[j], out);
        else if (kind == rhi::GeometryOutput::LineStrip)
          assembleLine(d, g[j], g[j + 1], out);
        else
          assembleTriangle(d, g[j], g[j + 1], g[j + 2], out);
      }
    });
  }
}

}  // namespace squall::backends::cpu::raster
