// The tonemap module: exposure and tone mapping of the radiance into the output image. Reads
// "radiance", writes "output".
#include <squall/techniques/technique.h>

#include <algorithm>
#include <cmath>

SQUALL_DECLARE_SHADER_LIBRARY(squall_pass_shaders)

namespace squall::techniques::tonemap {
namespace {

class Tonemap final : public Technique {
 public:
  Tonemap(FrameContext& ctx, float exposureBias, bool reinhard) : ctx_(ctx) {
    // Exposure: a grey card lying in this hour's light maps to mid-grey (times the tier's bias);
    // the floor keeps night dark rather than lifting it to day.
    const SunSky& sky = ctx.sky;
    const float horizontalIlluminance =
        sky.sunLuminance * std::max(sky.sunDirection.y, 0.0f) + 3.14159265f * sky.skyLuminance;
    ctx.uniforms.toneParams.x = exposureBias * 3.14159265f / std::max(horizontalIlluminance, 0.15f);
    ctx.uniforms.toneParams.y = reinhard ? 1 : 0;
    fragment_ = loadShader(ctx.device, shaders::squall_pass_shaders(), "tonemap/tonemap.frag");
    pipeline_ = createScreenPipeline(ctx, fragment_, rhi::Format::RGBA8Srgb, "tonemap");
  }

  void addPasses(Phase phase, FrameGraph& graph, FrameResources& resources) override {
    if (phase != Phase::Output) return;
    const GraphTexture radiance = resources.get(product::kRadiance, "tonemap");
    const GraphTexture output = resources.get(product::kOutput, "tonemap");
    graph.addPass("tonemap", [&](PassBuilder& b) {
      b.read(radiance);
      b.write(output);
      return [this, radiance, output](PassContext& p) {
        p.cmd.beginRenderPass(
            {.name = "tonemap", .colors = {{.texture = p.texture(output), .load = rhi::LoadOp::DontCare}}});
        p.cmd.setPipeline(pipeline_);
        p.cmd.setUniforms("FrameUniforms", ctx_.uniforms);
        p.cmd.bindTexture("radiance", p.texture(radiance), ctx_.pointClamp);
        p.cmd.draw(3);
        p.cmd.endRenderPass();
      };
    });
  }

  std::vector<PlannedPass> passes() const override { return {{Phase::Output, "tonemap"}}; }

 private:
  FrameContext& ctx_;
  rhi::Owned<rhi::Shader> fragment_;
  rhi::Owned<rhi::Pipeline> pipeline_;
};

void declareKeys(TierSchema& s) {
  s.addFloat("output", "exposure", -16, 16, "exposure in stops (EV) before tone mapping: the scale is 2^exposure");
  s.addEnum("tonemap", "operator", {{.name = "aces"}, {.name = "reinhard"}}, "the curve from HDR to the output");
}

std::unique_ptr<Technique> create(FrameContext& ctx, const Scene&, std::vector<std::string>&) {
  const float bias = std::exp2(float(ctx.tier.getFloat("output", "exposure")));  // the tier gives stops
  return std::make_unique<Tonemap>(ctx, bias, ctx.tier.getEnum("tonemap", "operator") == "reinhard");
}

}  // namespace

TechniqueEntry entry() { return {.name = "tonemap", .declareKeys = declareKeys, .create = create}; }

}  // namespace squall::techniques::tonemap
