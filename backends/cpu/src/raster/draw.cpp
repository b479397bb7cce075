// A draw: resolves its render area, then runs the rasterizer's stages (raster/raster.h) for
// each instance: vertex shading, the geometry shader or primitive assembly, binning, which
// rasterizes and shades full batches as they fill, and a last flush.
#include <algorithm>
#include <cmath>

#include "raster/raster.h"

namespace squall::backends::cpu {

namespace raster {

Draw::Draw(const DrawState& s, const DrawCall& c, Device& device)
    : pipeline(*s.pipeline),
      resolved(s.pipeline->raster),
      state(s),
      call(c),
      bindings(*s.bindings),
      vs(*s.pipeline->vs->module),
      gs(s.pipeline->gs ? s.pipeline->gs->module : nullptr),
      fs(s.pipeline->fs ? s.pipeline->fs->module : nullptr),
      diagnostics(device.diagnostics),
      pool(device.pool),
      vx(s.viewport.x),
      vy(s.viewport.y),
      vw(s.viewport.width),
      vh(s.viewport.height),
      zmin(s.viewport.minDepth),
      zmax(s.viewport.maxDepth),
      primitives(primitiveCount(s.pipeline->desc.topology, c.count)) {
  x0 = std::max<int32_t>(0, s.scissor.x);
  y0 = std::max<int32_t>(0, s.scissor.y);
  x1 = std::min<int32_t>(int32_t(s.width), s.scissor.x + int32_t(s.scissor.width));
  y1 = std::min<int32_t>(int32_t(s.height), s.scissor.y + int32_t(s.scissor.height));
  x0 = std::max(x0, int32_t(std::floor(vx)));
  y0 = std::max(y0, int32_t(std::floor(vy)));
  x1 = std::min(x1, int32_t(std::ceil(vx + vw)));
  y1 = std::min(y1, int32_t(std::ceil(vy + vh)));
}

}  // namespace raster

void CpuEncoder::runDraw(const DrawState& s, const DrawCall& call) {
  const raster::Draw d(s, call, device_);
  // Before the render area is looked at: an unbound vertex buffer fails, and an index past the
  // end of its buffer is reported, whatever the draw covers.
  const raster::VertexShading vertices(d);
  if (d.empty()) return;
  const rhi::Topology topology = d.pipeline.desc.topology;
  const bool linesOrPoints = topology != rhi::Topology::Triangles && topology != rhi::Topology::TriangleStrip;

  const raster::SampleOps samples(d);
  raster::Binner binner(d, samples);
  for (uint32_t instance = call.firstInstance; instance < call.firstInstance + call.instanceCount; ++instance) {
    raster::VertexArray shaded = vertices.shade(instance);
    if (d.gs)
      raster::shadeGeometry(d, vertices, shaded, binner);
    else if (linesOrPoints)
      raster::assembleLinesAndPoints(d, vertices, shaded, binner);
    else
      raster::assembleTriangles(d, vertices, shaded, binner);
    binner.retain(std::move(shaded));
  }
  binner.flush();
}

}  // namespace squall::backends::cpu
