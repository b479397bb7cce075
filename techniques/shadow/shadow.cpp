// The shadow module: the sun's cascaded shadow map, one depth layer per cascade, the scene drawn
// into each from the light (cascades.cpp fits them to the view). Reads nothing; produces
// "shadow.map". No pass while the sun is down: the lighting module then samples no shadow.
#include <string>

#include "shadow/shadow.h"

namespace squall::techniques::shadow {
namespace {

class Shadow final : public Technique {
 public:
  Shadow(FrameContext& ctx, const Settings& s) : ctx_(ctx), s_(s) {
    ctx.uniforms.shadowParams = glm::vec4(s.cascades, s.pcfTaps, s.pcf ? 1 : 0, ctx.sunUp ? 1 : 0);
  }

  void beginFrame() override {
    if (!ctx_.sunUp) return;
    const View& v = ctx_.view;
    fitCascades(s_, ctx_.uniforms, v.view, v.fovY, v.aspect, v.camera.nearPlane, ctx_.scene.boundsMin,
                ctx_.scene.boundsMax);
  }

  void addPasses(Phase phase, FrameGraph& graph, FrameResources& resources) override {
    if (phase != Phase::Shadows || !ctx_.sunUp) return;
    GraphTexture map;
    graph.addPass("shadow", [&](PassBuilder& b) {
      map = b.create({.type = rhi::TextureType::Tex2DArray,
                      .format = rhi::Format::D32F,
                      .width = s_.size,
                      .height = s_.size,
                      .layers = s_.cascades,
                      .usage = rhi::kTextureSampled | rhi::kTextureRenderTarget,
                      .name = "shadow.map"});
      return [this, map](PassContext& p) {
        for (uint32_t c = 0; c < s_.cascades; ++c) {
          p.cmd.beginRenderPass({.name = "shadow/cascade" + std::to_string(c),
                                 .depth = {.texture = p.texture(map), .layer = c, .clear = 1.0f}});
          ctx_.drawSceneDepth(p.cmd, ctx_.uniforms.cascadeViewProj[c]);
          p.cmd.endRenderPass();
        }
      };
    });
    resources.put(product::kShadowMap, map);
  }

  std::vector<PlannedPass> passes() const override {
    if (!ctx_.sunUp) return {};
    return {{Phase::Shadows, "shadow"}};
  }

 private:
  FrameContext& ctx_;
  const Settings s_;
};

void declareKeys(TierSchema& s) {
  s.addInt("shadow", "size", 256, 8192, "texels along each side of a shadow cascade");
  s.addInt("shadow", "cascades", 1, 4, "sun shadow cascades");
  s.addFloat("shadow", "distance", 10, 2000, "metres from the camera that the last cascade reaches");
  s.addEnum("shadow", "filter", {{.name = "hard"}, {.name = "pcf"}},
            "hard: one depth comparison; pcf: percentage-closer filtering over shadow.pcf_taps samples");
  // Up to 256: `squall report`'s ground truth for the filter (the shader's Vogel disc takes any count).
  s.addInt("shadow", "pcf_taps", 1, 256, "depth comparisons per pixel when shadow.filter is pcf");
}

std::unique_ptr<Technique> create(FrameContext& ctx, const Scene&, std::vector<std::string>&) {
  const ResolvedTier& tier = ctx.tier;
  Settings s;
  s.size = uint32_t(tier.getInt("shadow", "size"));
  s.cascades = uint32_t(tier.getInt("shadow", "cascades"));
  s.distance = float(tier.getFloat("shadow", "distance"));
  s.pcf = tier.getEnum("shadow", "filter") == "pcf";
  s.pcfTaps = uint32_t(tier.getInt("shadow", "pcf_taps"));
  const uint32_t limit = ctx.device.caps().limits.maxTexture2D;
  if (s.size > limit)
    throw Error("shadow.size " + std::to_string(s.size) + " is beyond the device's largest 2D texture (" +
                std::to_string(limit) + ")");
  return std::make_unique<Shadow>(ctx, s);
}

// The filter's taps, the cascades' size and their count, each against a far costlier
// configuration. The cost: the lighting pass, where the filter runs; for the cascades, also the
// shadow pass that renders them.
std::vector<Sweep> sweeps() {
  const std::vector<std::string> passes = {"shadow", "lighting"};
  auto values = [](const char* key, std::initializer_list<int> list) {
    std::vector<SweepPoint> points;
    for (int v : list) points.push_back({.label = std::to_string(v), .sets = {std::string(key) + "=" + std::to_string(v)}});
    return points;
  };
  return {
      {.name = "shadow.pcf_taps",
       .description = "percentage-closer filtering taps (a Vogel disc of bilinear compares, 1.5 texels)",
       .baseTier = "current-gen",
       .points = values("shadow.pcf_taps", {1, 4, 16, 64}),
       .truth = {.label = "256", .sets = {"shadow.pcf_taps=256"}},
       .truthNote = "256 taps over the same disc: 4x the largest point; its own error, the disc's "
                    "sampling, is below the 64-tap point's error against it",
       .passes = {"lighting"}},
      {.name = "shadow.size",
       .description = "texels along each side of a cascade (2 cascades)",
       .baseTier = "current-gen",
       .points = values("shadow.size", {512, 1024, 2048}),
       .truth = {.label = "4096", .sets = {"shadow.size=4096"}},
       .truthNote = "4096-texel cascades (next-gen's size, 4x the texels of current-gen's 2048); its "
                    "own error is below the 2048 point's against it (half the texel size halves it)",
       .passes = passes},
      {.name = "shadow.cascades",
       .description = "sun shadow cascades over the same 150 m, 2048-texel cascades",
       .baseTier = "current-gen",
       .points = values("shadow.cascades", {1, 2, 3, 4}),
       .truth = {.label = "4 x 4096", .sets = {"shadow.cascades=4", "shadow.size=4096"}},
       .truthNote = "4 cascades of 4096 texels: 8x the shadow texels of current-gen's 2 x 2048",
       .passes = passes},
  };
}

}  // namespace

TechniqueEntry entry() { return {.name = "shadow", .declareKeys = declareKeys, .create = create, .sweeps = sweeps}; }

}  // namespace squall::techniques::shadow
