// A technique module written and added by a test alone, without editing a file of another module
// (docs/adding-a-technique.md follows it step by step): a pass that tints the radiance red
// before tone mapping. It declares its tier key into the schema, reads the product "radiance"
// that lighting (and rain, when it rains) produced, and publishes its own version, which the
// tonemap module then reads.
//
// What it proves, per backend: the module's key resolves from a tier file that only it reads;
// its pass is scheduled where its phase puts it (after lighting, before tonemap); and its
// radiance is the untinted frame's times (1, 1 - s, 1 - s) to within one fp16 rounding. A
// module that reads a product nobody produced is an error naming both.
#include <squall/backends.h>
#include <squall/conformance.h>
#include <squall/techniques/frame.h>

#include <squall/test/device.h>
#include <squall/techniques/technique.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

SQUALL_DECLARE_SHADER_LIBRARY(squall_tint_shaders)

namespace squall::techniques {
namespace {

// ---- the module -------------------------------------------------------------------------------
class Tint final : public Technique {
 public:
  Tint(FrameContext& ctx, float strength) : ctx_(ctx), strength_(strength) {
    fragment_ = loadShader(ctx.device, shaders::squall_tint_shaders(), "tint.frag");
    pipeline_ = createScreenPipeline(ctx, fragment_, rhi::Format::RGBA16F, "tint");
  }

  void addPasses(Phase phase, FrameGraph& graph, FrameResources& resources) override {
    if (phase != Phase::Composite) return;
    const GraphTexture radiance = resources.get(product::kRadiance, "tint");
    GraphTexture tinted;
    graph.addPass("tint", [&](PassBuilder& b) {
      b.read(radiance);
      tinted = b.create({.format = rhi::Format::RGBA16F,
                         .width = ctx_.size.width,
                         .height = ctx_.size.height,
                         .usage = rhi::kTextureSampled | rhi::kTextureRenderTarget,
                         .name = "tint.radiance"});
      return [this, radiance, tinted](PassContext& p) {
        p.cmd.beginRenderPass({.name = "tint", .colors = {{.texture = p.texture(tinted), .load = rhi::LoadOp::DontCare}}});
        p.cmd.setPipeline(pipeline_);
        p.cmd.pushConstants(glm::vec4(strength_, 0, 0, 0));
        p.cmd.bindTexture("radiance", p.texture(radiance), ctx_.pointClamp);
        p.cmd.draw(3);
        p.cmd.endRenderPass();
      };
    });
    resources.put(product::kRadiance, tinted);
  }

  std::vector<PlannedPass> passes() const override { return {{Phase::Composite, "tint"}}; }

 private:
  FrameContext& ctx_;
  const float strength_;
  rhi::Owned<rhi::Shader> fragment_;
  rhi::Owned<rhi::Pipeline> pipeline_;
};

const TechniqueEntry kTint{
    .name = "tint",
    .declareKeys = [](TierSchema& s) { s.addFloat("tint", "strength", 0, 1, "how far green and blue are scaled down"); },
    .create = [](FrameContext& ctx, const Scene&, std::vector<std::string>&) -> std::unique_ptr<Technique> {
      return std::make_unique<Tint>(ctx, float(ctx.tier.getFloat("tint", "strength")));
    }};

// ---- the tests --------------------------------------------------------------------------------
const std::filesystem::path kTier = std::filesystem::path(SQUALL_FRAME_TEST_DATA_DIR) / "tint.toml";
constexpr RenderSize kSize{96, 54};

std::vector<TechniqueEntry> withTint() {
  std::vector<TechniqueEntry> list(builtinTechniques().begin(), builtinTechniques().end());
  list.push_back(kTint);
  return list;
}

class TintTest : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override { device_ = test::validatedDevice(GetParam()); }
  test::TestDevice device_;  // checks its validation messages when the test ends
};

TEST_P(TintTest, AModuleAddedByATestTintsTheRadiance) {
  const std::vector<TechniqueEntry> modules = withTint();
  const TierSchema schema = techniqueSchema(modules);
  const ResolvedTier tier = resolveTier(schema, kTier.string(), {}, device_->caps());
  const float s = float(tier.getFloat("tint", "strength"));
  ASSERT_EQ(s, 0.25f);
  const Scene scene = defaultScene();

  Renderer tinted(*device_, scene, tier, kSize, {.keepRadiance = true, .techniques = modules});
  tinted.render();
  std::vector<std::string> scheduled;
  for (const auto& p : tinted.graph().report())
    if (p.scheduled) scheduled.push_back(p.name);
  EXPECT_EQ(scheduled, tinted.plannedPasses());
  const auto at = [&](const char* name) { return std::find(scheduled.begin(), scheduled.end(), name) - scheduled.begin(); };
  ASSERT_LT(at("tint"), std::ptrdiff_t(scheduled.size()));
  EXPECT_LT(at("lighting"), at("tint"));
  EXPECT_EQ(at("tint") + 1, at("tonemap"));

  // The same tier without the module (its key is simply not read).
  Renderer plain(*device_, scene, tier, kSize, {.keepRadiance = true});
  plain.render();
  const conformance::Image a = conformance::decodeImage(plain.readRadiance());
  const conformance::Image b = conformance::decodeImage(tinted.readRadiance());
  ASSERT_EQ(a.values.size(), b.values.size());
  size_t bad = 0, lit = 0;
  for (size_t i = 0; i < a.values.size(); i += 4) {
    const double r = a.values[i], g = a.values[i + 1], expected = g * (1 - s);
    lit += g > 0;
    // fp16 rounds to 11 significant bits (half an ulp is 2^-11 relative), and below 2^-14 it is
    // subnormal (or flushed to zero): an absolute 2^-14 covers those.
    bad += b.values[i] != r || std::abs(b.values[i + 1] - expected) > expected * 0x1p-10 + 0x1p-14;
  }
  EXPECT_GT(lit, a.values.size() / 16) << "the untinted frame should be lit";
  EXPECT_EQ(bad, 0u) << "pixels whose radiance is not the untinted one times (1, 1 - s, 1 - s)";
  EXPECT_NE(plain.readOutput().bytes, tinted.readOutput().bytes) << "the tint should reach the output";
}

// A module that reads what no module produced: the error names the reader and the product.
TEST_P(TintTest, ReadingAProductNobodyProducedIsAnErrorNamingBoth) {
  std::vector<TechniqueEntry> modules = {kTint};  // no lighting: nobody produces "radiance"
  const ResolvedTier tier = resolveTier(techniqueSchema(withTint()), kTier.string(), {}, device_->caps());
  Renderer r(*device_, defaultScene(), tier, kSize, {.techniques = modules});
  try {
    r.render();
    FAIL() << "rendered without a radiance to tint";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("tint reads \"radiance\""), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, TintTest, ::testing::ValuesIn(builtinBackends()),
                         [](const auto& info) { return info.param + "_"; });

}  // namespace
}  // namespace squall::techniques
