// Full-screen passes: half-resolution depth, deferred lighting, depth-aware upsample, tone
// mapping. A half-resolution pass covers ceil(size / 2) pixels.
#include "frame_context.h"

namespace squall::techniques::passes {
namespace {

constexpr uint32_t kScreenUsage = rhi::kTextureSampled | rhi::kTextureRenderTarget;

uint32_t halfOf(uint32_t v) { return (v + 1) / 2; }

void fullscreen(PassContext& p, const std::string& name, rhi::Texture target, rhi::Pipeline pipeline) {
  p.cmd.beginRenderPass({.name = name, .colors = {{.texture = target, .load = rhi::LoadOp::DontCare}}});
  p.cmd.setPipeline(pipeline);
}

}  // namespace

GraphTexture addDepthDownsamplePass(FrameGraph& graph, FrameContext& ctx, GraphTexture depth) {
  GraphTexture half;
  graph.addPass("depth_downsample", [&](PassBuilder& b) {
    b.read(depth);
    half = b.create({.format = rhi::Format::R32F,
                     .width = halfOf(ctx.size.width),
                     .height = halfOf(ctx.size.height),
                     .usage = kScreenUsage,
                     .name = "depth.half"});
    return [&ctx, depth, half](PassContext& p) {
      fullscreen(p, "depth_downsample", p.texture(half), ctx.depthDownsample);
      p.cmd.bindTexture("fullDepth", p.texture(depth), ctx.pointClamp);
      p.cmd.draw(3);
      p.cmd.endRenderPass();
    };
  });
  return half;
}

GraphTexture addLightingPass(FrameGraph& graph, FrameContext& ctx, const GBuffer& g, GraphTexture shadowMap,
                             bool half) {
  GraphTexture radiance;
  graph.addPass("lighting", [&](PassBuilder& b) {
    b.read(g.albedo);
    b.read(g.normal);
    b.read(g.depth);
    if (shadowMap) b.read(shadowMap);
    const uint32_t w = half ? halfOf(ctx.size.width) : ctx.size.width;
    const uint32_t h = half ? halfOf(ctx.size.height) : ctx.size.height;
    radiance = b.create({.format = rhi::Format::RGBA16F,
                         .width = w,
                         .height = h,
                         .usage = kScreenUsage,
                         .name = half ? "radiance.half" : "radiance"});
    return [&ctx, g, shadowMap, radiance, half](PassContext& p) {
      fullscreen(p, "lighting", p.texture(radiance), ctx.lighting);
      p.cmd.setUniforms("FrameUniforms", ctx.uniforms);
      p.cmd.pushConstants(glm::vec4(half ? 2.0f : 1.0f, 0, 0, 0));
      p.cmd.bindTexture("gbufferAlbedo", p.texture(g.albedo), ctx.pointClamp);
      p.cmd.bindTexture("gbufferNormal", p.texture(g.normal), ctx.pointClamp);
      p.cmd.bindTexture("gbufferDepth", p.texture(g.depth), ctx.pointClamp);
      p.cmd.bindTexture("shadowMap", shadowMap ? p.texture(shadowMap) : ctx.noShadow, ctx.shadowCompare);
      p.cmd.draw(3);
      p.cmd.endRenderPass();
    };
  });
  return radiance;
}

GraphTexture addUpsamplePass(FrameGraph& graph, FrameContext& ctx, const std::string& name, GraphTexture halfColor,
                             GraphTexture halfDepth, GraphTexture fullDepth) {
  GraphTexture full;
  graph.addPass(name, [&](PassBuilder& b) {
    b.read(halfColor);
    b.read(halfDepth);
    b.read(fullDepth);
    full = b.create({.format = rhi::Format::RGBA16F,
                     .width = ctx.size.width,
                     .height = ctx.size.height,
                     .usage = kScreenUsage,
                     .name = name + ".out"});
    return [&ctx, name, halfColor, halfDepth, fullDepth, full](PassContext& p) {
      fullscreen(p, name, p.texture(full), ctx.upsample);
      p.cmd.setUniforms("FrameUniforms", ctx.uniforms);
      p.cmd.bindTexture("halfColor", p.texture(halfColor), ctx.pointClamp);
      p.cmd.bindTexture("halfDepth", p.texture(halfDepth), ctx.pointClamp);
      p.cmd.bindTexture("fullDepth", p.texture(fullDepth), ctx.pointClamp);
      p.cmd.draw(3);
      p.cmd.endRenderPass();
    };
  });
  return full;
}

void addTonemapPass(FrameGraph& graph, FrameContext& ctx, GraphTexture radiance, GraphTexture output) {
  graph.addPass("tonemap", [&](PassBuilder& b) {
    b.read(radiance);
    b.write(output);
    return [&ctx, radiance, output](PassContext& p) {
      fullscreen(p, "tonemap", p.texture(output), ctx.tonemap);
      p.cmd.setUniforms("FrameUniforms", ctx.uniforms);
      p.cmd.bindTexture("radiance", p.texture(radiance), ctx.pointClamp);
      p.cmd.draw(3);
      p.cmd.endRenderPass();
    };
  });
}

}  // namespace squall::techniques::passes
