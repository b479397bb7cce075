// The default scene through the whole frame, per backend and tier.
//
// Each frame is checked against what the maths of the scene says it must contain (sky above,
// lit ground below, finite radiance, the passes the tier asks for), and each backend's image
// against Vulkan's. The agreement tolerance is per pixel with a budget, not a perceptual metric
// (FLIP is not packaged for Debian and a perceptual threshold would hide exactly the kind of
// one-pass mistake this test is for): a pixel fails if any channel differs by more than
// kLevels 8-bit levels; at most kBudget of the pixels may fail. Both figures are generous on
// purpose for GPUs (edge coverage and transcendental precision differ between drivers) and the
// measured figures on llvmpipe/lavapipe are printed by each test for the README.
#include <squall/backends.h>
#include <squall/conformance.h>
#include <squall/techniques/frame.h>

#include <squall/test/device.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace squall::techniques {
namespace {

constexpr RenderSize kSize{320, 180};
constexpr int kLevels = 16;
constexpr double kBudget = 0.01;

struct Param {
  std::string backend, tier;
};

std::vector<Param> params() {
  std::vector<Param> out;
  for (const auto& b : builtinBackends())
    for (const auto& t : builtinTiers()) out.push_back({b, t});
  return out;
}

std::string paramName(const ::testing::TestParamInfo<Param>& info) {
  std::string t = info.param.tier;
  for (char& c : t)
    if (c == '-') c = '_';
  return info.param.backend + "_" + t;
}

const Scene& town() {
  static const Scene scene = defaultScene();
  return scene;
}

test::TestDevice device(const std::string& backend) { return test::validatedDevice(backend); }

struct Frame {
  rhi::ImageData ldr, hdr;
  std::vector<std::string> scheduled, planned;  // by the graph; by the modules
};

Frame renderTown(rhi::Device& d, const std::string& tier, const Scene& scene = town(), RenderSize size = kSize) {
  Renderer r(d, scene, resolveTier(frameSchema(), tier, {}, d.caps()), size, {.keepRadiance = true});
  r.render();
  Frame f{r.readOutput(), r.readRadiance(), {}, r.plannedPasses()};
  for (const auto& p : r.graph().report())
    if (p.scheduled) f.scheduled.push_back(p.name);
  return f;
}

std::filesystem::path outputDir() {
  const auto dir = conformance::defaultOutputDir() / "frame";
  std::filesystem::create_directories(dir);
  return dir;
}

void writePng(const std::filesystem::path& path, const rhi::ImageData& img) {
  std::vector<float> px(img.bytes.size());
  for (size_t i = 0; i < px.size(); ++i) px[i] = float(img.bytes[i]) / 255.0f;
  const std::string err = conformance::writeImageFile(path, img.width, img.height, 4, px.data());
  ASSERT_TRUE(err.empty()) << err;
}

class FrameTest : public ::testing::TestWithParam<Param> {};

// What the scene's maths says: the camera looks along a street at 10:00 under a clear sky, so
// the top rows are sky (blue over red, brighter than the street), the bottom rows are lit street,
// every radiance is finite and non-negative, and the tier's passes are the ones scheduled.
size_t nonFinite(const rhi::ImageData& hdr) {
  const conformance::Image v = conformance::decodeImage(hdr);
  return size_t(std::count_if(v.values.begin(), v.values.end(), [](double x) { return !std::isfinite(x) || x < 0; }));
}

TEST_P(FrameTest, DefaultSceneRenders) {
  auto d = device(GetParam().backend);
  const Frame f = renderTown(*d, GetParam().tier);
  writePng(outputDir() / (GetParam().backend + "-" + GetParam().tier + ".png"), f.ldr);

  ASSERT_EQ(f.hdr.format, rhi::Format::RGBA16F);
  EXPECT_EQ(nonFinite(f.hdr), 0u) << "radiance values that are NaN, infinite or negative";

  auto rowMean = [&](uint32_t y0, uint32_t y1, int c) {
    double s = 0;
    for (uint32_t y = y0; y < y1; ++y)
      for (uint32_t x = 0; x < f.ldr.width; ++x) s += double(uint8_t(f.ldr.texel(x, y)[c]));
    return s / double((y1 - y0) * f.ldr.width);
  };
  const uint32_t h = f.ldr.height;
  const double skyR = rowMean(0, h / 10, 0), skyB = rowMean(0, h / 10, 2), groundG = rowMean(h * 9 / 10, h, 1);
  EXPECT_GT(skyB, skyR) << "the top tenth should be blue sky";
  EXPECT_GT(groundG, 20.0) << "the street should be lit";
  EXPECT_LT(groundG, 250.0) << "the street should not be burnt out";
  // Not a flat image: the standard deviation of luminance says there is structure.
  double sum = 0, sum2 = 0;
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < f.ldr.width; ++x) {
      const double l = uint8_t(f.ldr.texel(x, y)[1]);
      sum += l;
      sum2 += l * l;
    }
  const double n = double(h) * f.ldr.width, sd = std::sqrt(sum2 / n - (sum / n) * (sum / n));
  EXPECT_GT(sd, 20.0);

  // The passes the modules plan at this tier are the ones the graph scheduled; and the lighting
  // module's own: a half-resolution tier adds the half depth and the upsample around it.
  EXPECT_EQ(f.scheduled, f.planned);
  const auto tier = resolveTier(frameSchema(), GetParam().tier, {}, d->caps());
  const bool half = tier.getEnum("lighting", "resolution") == "half";
  const std::vector<std::string> lighting = {"depth_downsample", "lighting", "lighting_upsample"};
  EXPECT_EQ(std::search(f.scheduled.begin(), f.scheduled.end(), lighting.begin(), lighting.end()) != f.scheduled.end(),
            half);
}

// Every backend against Vulkan, at the same tier: per-pixel threshold plus a budget.
TEST_P(FrameTest, AgreesWithVulkan) {
  if (GetParam().backend == "vulkan") GTEST_SKIP() << "the reference itself";
  const std::vector<std::string> built = builtinBackends();
  if (std::find(built.begin(), built.end(), "vulkan") == built.end())
    GTEST_SKIP() << "the reference, vulkan, is not built in (SQUALL_VULKAN=OFF)";
  auto ref = device("vulkan");
  auto other = device(GetParam().backend);
  const Frame a = renderTown(*ref, GetParam().tier), b = renderTown(*other, GetParam().tier);
  // The conformance library's agreement: the output image of each (RGB, 8-bit levels of the
  // sRGB code), kLevels per channel, a budget of kBudget of the pixels; on failure it writes
  // both images and their difference.
  const size_t pixels = size_t(a.ldr.width) * a.ldr.height;
  auto result = [&](const rhi::ImageData& image) {
    conformance::Result r;
    r.outputs.push_back({.what = "output",
                         .image = image,
                         .exact = false,
                         .tolerance = {.threshold = kLevels, .budget = size_t(kBudget * double(pixels))},
                         .channels = 3});
    return r;
  };
  const std::string stem = GetParam().backend + "-vs-vulkan-" + GetParam().tier;
  const conformance::AgreementResult agreement = conformance::compareBackends(
      result(a.ldr), result(b.ldr),
      {.referenceBackend = "vulkan", .otherBackend = GetParam().backend, .caseName = stem, .outputDir = outputDir()});
  ASSERT_EQ(agreement.outputs.size(), 1u) << agreement.message;
  const conformance::OutputAgreement& o = agreement.outputs[0];
  std::printf("[ frame    ] %s vs vulkan, %s: largest difference %g levels, %.4f%% of pixels beyond %d\n",
              GetParam().backend.c_str(), GetParam().tier.c_str(), o.maxDifference,
              100.0 * double(o.differing) / double(pixels), kLevels);
  EXPECT_EQ(agreement.status, conformance::Status::Passed) << o.message;
}

// Hard cases of the view and the sun: looking straight down and straight up (the up vector of
// a look-at is degenerate there), the sun on the horizon (grazing shadow projection, the
// longest air mass), midnight (no shadow pass), a camera far outside the town looking back at
// it (cascades far from the geometry). Every radiance must stay finite and non-negative.
TEST_P(FrameTest, HardCasesStayFinite) {
  auto d = device(GetParam().backend);
  struct Case {
    const char* what;
    glm::vec3 position, target;
    float hour;
  };
  const Camera c = town().camera;
  const Case cases[] = {
      {"straight down", c.position + glm::vec3(0, 30, 0), c.position, 10.0f},
      {"straight up", c.position, c.position + glm::vec3(0, 50, 0), 12.0f},
      {"sun on the horizon", c.position, c.target, 5.25f},
      {"midnight", c.position, c.target, 0.0f},
      {"far outside", glm::vec3(0, 300, 900), glm::vec3(0, 0, -100), 15.0f},
  };
  for (const Case& k : cases) {
    Scene scene = town();
    scene.camera.position = k.position;
    scene.camera.target = k.target;
    scene.timeOfDay = k.hour;
    const Frame f = renderTown(*d, GetParam().tier, scene, {96, 54});
    EXPECT_EQ(nonFinite(f.hdr), 0u) << k.what;
  }
}

// A user scene: a glTF (node hierarchy, a base-colour texture with mips) through a scene file.
TEST_P(FrameTest, GltfSceneRenders) {
  auto d = device(GetParam().backend);
  const Scene scene = loadScene(std::filesystem::path(SQUALL_TEST_DATA_DIR) / "scenes" / "hierarchy.toml");
  ASSERT_FALSE(scene.textures.empty());
  const Frame f = renderTown(*d, GetParam().tier, scene, {96, 54});
  EXPECT_EQ(nonFinite(f.hdr), 0u);
}

// Speed against error: half-resolution lighting with the depth-aware upsample against the same
// frame lit at full resolution (the ground truth for this pass). Measured at 320x180 on
// lavapipe and llvmpipe: mean relative error 0.053, 2.4% of pixels off by more than 50%. Most of
// it is at albedo and shadow edges inside one surface, which depth cannot see (lighting at half
// resolution also halves the albedo it multiplies: see the notes); the bounds below leave room
// for drivers, and catch an upsample that bleeds across depth edges or misplaces texels.
TEST_P(FrameTest, HalfResolutionLightingErrorAgainstFull) {
  if (GetParam().tier != "next-gen") GTEST_SKIP() << "measured once per backend";
  auto d = device(GetParam().backend);
  auto radiance = [&](const char* resolution) {
    Renderer r(*d, town(), resolveTier(frameSchema(), "next-gen", {std::string("lighting.resolution=") + resolution}, d->caps()),
               kSize, {.keepRadiance = true});
    r.render();
    return r.readRadiance();
  };
  const rhi::ImageData full = radiance("full"), half = radiance("half");
  const conformance::Image f = conformance::decodeImage(full), h = conformance::decodeImage(half);
  double sum = 0;
  size_t big = 0, n = 0;
  for (uint32_t y = 0; y < f.height; ++y)
    for (uint32_t x = 0; x < f.width; ++x) {
      double lf = 0, lh = 0;
      for (uint32_t c = 0; c < 3; ++c) {
        lf += f.at(x, y, c);
        lh += h.at(x, y, c);
      }
      const double e = std::abs(lh - lf) / std::max(lf, 1e-3);
      sum += e;
      big += e > 0.5;
      ++n;
    }
  const double mean = sum / double(n), bigFraction = double(big) / double(n);
  std::printf("[ frame    ] %s: half-resolution lighting vs full: mean relative error %.4f, %.3f%% of pixels beyond 50%%\n",
              GetParam().backend.c_str(), mean, 100 * bigFraction);
  EXPECT_LT(mean, 0.08);
  EXPECT_LT(bigFraction, 0.04);
}

INSTANTIATE_TEST_SUITE_P(Frames, FrameTest, ::testing::ValuesIn(params()), paramName);

}  // namespace
}  // namespace squall::techniques
