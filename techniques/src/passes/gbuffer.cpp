// The G-buffer: every instance in the view frustum, drawn once.
#include "frame_context.h"

namespace squall::techniques::passes {

GBuffer addGBufferPass(FrameGraph& graph, FrameContext& ctx) {
  GBuffer g;
  const uint32_t w = ctx.size.width, h = ctx.size.height;
  const uint32_t usage = rhi::kTextureSampled | rhi::kTextureRenderTarget;
  graph.addPass("gbuffer", [&](PassBuilder& b) {
    g.albedo =
        b.create({.format = rhi::Format::RGBA8Srgb, .width = w, .height = h, .usage = usage, .name = "gbuffer.albedo"});
    g.normal =
        b.create({.format = rhi::Format::RGBA16F, .width = w, .height = h, .usage = usage, .name = "gbuffer.normal"});
    g.depth = b.create({.format = rhi::Format::D32F, .width = w, .height = h, .usage = usage, .name = "gbuffer.depth"});
    return [&ctx, g](PassContext& p) {
      p.cmd.beginRenderPass({.name = "gbuffer",
                             .colors = {{.texture = p.texture(g.albedo)}, {.texture = p.texture(g.normal)}},
                             .depth = {.texture = p.texture(g.depth), .clear = 1.0f}});
      p.cmd.setPipeline(ctx.gbuffer);
      p.cmd.setUniforms("FrameUniforms", ctx.uniforms);
      for (const GpuDraw& d : ctx.draws) {
        if (!inFrustum(ctx.uniforms.viewProj, d.worldMin, d.worldMax)) continue;
        const GpuMaterial& mat = ctx.materials[d.material];
        DrawConstants constants = mat.constants;
        constants.model = d.transform;
        p.cmd.pushConstants(constants);
        p.cmd.bindTexture("baseColorTexture", mat.baseColor, ctx.materialSampler);
        p.cmd.bindTexture("metallicRoughnessTexture", mat.metallicRoughness, ctx.materialSampler);
        drawMesh(p.cmd, ctx.meshes[d.mesh]);
      }
      p.cmd.endRenderPass();
    };
  });
  return g;
}

}  // namespace squall::techniques::passes
