// The sun's shadow map: one depth layer per cascade, the scene drawn into each from the light.
#include <string>

#include "frame_context.h"

namespace squall::techniques::passes {

GraphTexture addShadowPass(FrameGraph& graph, FrameContext& ctx) {
  GraphTexture map;
  graph.addPass("shadow", [&](PassBuilder& b) {
    map = b.create({.type = rhi::TextureType::Tex2DArray,
                    .format = rhi::Format::D32F,
                    .width = ctx.settings.shadowSize,
                    .height = ctx.settings.shadowSize,
                    .layers = ctx.settings.cascades,
                    .usage = rhi::kTextureSampled | rhi::kTextureRenderTarget,
                    .name = "shadow.map"});
    return [&ctx, map](PassContext& p) {
      for (uint32_t c = 0; c < ctx.settings.cascades; ++c) {
        p.cmd.beginRenderPass({.name = "shadow/cascade" + std::to_string(c),
                               .depth = {.texture = p.texture(map), .layer = c, .clear = 1.0f}});
        p.cmd.setPipeline(ctx.shadow);
        const glm::mat4& lightViewProj = ctx.uniforms.cascadeViewProj[c];
        for (const GpuDraw& d : ctx.draws) {
          if (!inFrustum(lightViewProj, d.worldMin, d.worldMax)) continue;
          p.cmd.pushConstants(lightViewProj * d.transform);
          drawMesh(p.cmd, ctx.meshes[d.mesh]);
        }
        p.cmd.endRenderPass();
      }
    };
  });
  return map;
}

}  // namespace squall::techniques::passes
