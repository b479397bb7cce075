// Rain: the top-down rain map, and drawing the drops by geometry shader (current-gen) or by
// indexed manual instancing (next-gen). Both read the same simulation buffers.
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

#include "frame_context.h"

namespace squall::techniques::passes {

GraphTexture addRainMapPass(FrameGraph& graph, FrameContext& ctx) {
  GraphTexture map;
  graph.addPass("rain_map", [&](PassBuilder& b) {
    map = b.create({.format = rhi::Format::D32F,
                    .width = 128,
                    .height = 128,
                    .usage = rhi::kTextureSampled | rhi::kTextureRenderTarget,
                    .name = "rain.map"});
    return [&ctx, map](PassContext& p) {
      p.cmd.beginRenderPass({.name = "rain_map", .depth = {.texture = p.texture(map), .clear = 1.0f}});
      p.cmd.setPipeline(ctx.shadow);
      for (const GpuDraw& d : ctx.draws) {
        if (!inFrustum(ctx.rainMapViewProj, d.worldMin, d.worldMax)) continue;
        p.cmd.pushConstants(ctx.rainMapViewProj * d.transform);
        drawMesh(p.cmd, ctx.meshes[d.mesh]);
      }
      p.cmd.endRenderPass();
    };
  });
  return map;
}

void addRainDrawPass(FrameGraph& graph, FrameContext& ctx, const rain::RainSimulation& sim, const rain::RainGraph& rg,
                     GraphTexture radiance, GraphTexture depth) {
  graph.addPass("rain_draw", [&](PassBuilder& b) {
    b.read(rg.drops);
    b.read(rg.bounces);
    b.read(depth);
    b.modify(radiance);
    return [&ctx, &sim, rg, radiance, depth](PassContext& p) {
      const rain::RainSettings& s = sim.settings();
      const uint32_t perCluster = sim.dropsPerCluster();
      const bool instanced = bool(ctx.rainInstanced);
      p.cmd.beginRenderPass({.name = "rain_draw",
                             .colors = {{.texture = p.texture(radiance), .load = rhi::LoadOp::Load}},
                             .depth = {.texture = p.texture(depth), .load = rhi::LoadOp::Load}});
      p.cmd.setPipeline(instanced ? ctx.rainInstanced : ctx.rainGeometry);
      p.cmd.setUniforms("FrameUniforms", ctx.uniforms);
      auto drawRange = [&](rhi::Buffer buffer, uint32_t first, uint32_t count, bool bounce) {
        if (count == 0) return;
        p.cmd.pushConstants(RainDrawConstants{glm::vec4(1.0f / 30, ctx.pixelAngle, 1.0f, bounce ? 1 : 0)});
        if (instanced) {
          p.cmd.bindBuffer("DropBuffer", buffer);
          p.cmd.setIndexBuffer(ctx.rainQuadIndices, rhi::IndexType::Uint32);
          p.cmd.drawIndexed(6 * count, 1, 6 * first);
        } else {
          p.cmd.setVertexBuffer(0, buffer);
          p.cmd.draw(count, 1, first);
        }
      };
      // The clusters in the view: each is a cell of the 3x3 grid, from the kill depth below the
      // camera to the spawn height above it (CPU culling, as in the talk).
      const glm::vec3 cam = glm::vec3(ctx.uniforms.cameraPosition);
      const glm::ivec2 camCell(int(std::floor(cam.x / s.clusterSize)), int(std::floor(cam.z / s.clusterSize)));
      ctx.rainClustersDrawn = 0;
      for (uint32_t k = 0; k < 9; ++k) {
        const glm::ivec2 slot(int(k % 3), int(k / 3)), first = camCell - 1;
        const glm::ivec2 cell = first + ((slot - first) % 3 + 3) % 3;
        // Drops leave their cell by up to a streak and the wind's drift inside a frame.
        const glm::vec3 mn(cell.x * s.clusterSize - 1, cam.y - s.killDepth - 1, cell.y * s.clusterSize - 1);
        const glm::vec3 mx = mn + glm::vec3(s.clusterSize + 2, s.killDepth + s.spawnHeight + 2, s.clusterSize + 2);
        if (!inFrustum(ctx.uniforms.viewProj, mn, mx)) continue;
        drawRange(p.buffer(rg.drops), k * perCluster, perCluster, false);
        ++ctx.rainClustersDrawn;
      }
      drawRange(p.buffer(rg.bounces), 0, s.bounceCapacity, true);
      p.cmd.endRenderPass();
    };
  });
}

}  // namespace squall::techniques::passes
