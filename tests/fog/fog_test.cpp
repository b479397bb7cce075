// The fog module on every backend built in, against the maths of each case (never against
// another backend's output, except in the agreement test):
//   - the integration (FogIntegrator, on a medium the test writes) is exact for a homogeneous
//     medium at 64 and 128 slices, for extinctions from 0 (L = S l, T = 1) through 1e-6 to 10
//     per metre and a thick 100 per metre (optical depth 1e4: T = 0, L = S / sigma_t, finite);
//   - the medium of every froxel is the lighting model's: albedo sigma_t (E_sun p_HG + L_sky), with
//     the Henyey-Greenstein phase normalized (its integral over the sphere, numerically, is 1);
//   - energy: deep in a medium of albedo rho the in-scattered light tends to rho L_in whatever the
//     extinction;
//   - applied to the frame, the sky seen through the fog is L T + L_fog of the closed form of
//     exponential height fog (the analytic fallback to float rounding, the volume within its
//     slices' discretization);
//   - the temporal history, with a still camera, converges to the mean of each cell (the
//     integral over its length, in closed form) and does not drift; NaN and Inf in the history do
//     not propagate; a camera cut gives exactly the frame a fresh renderer makes there;
//   - shadowed, inhomogeneous fog against a reference ray-marched on the host with a 2 cm step
//     through the same density, phase and an exact sun visibility (the occluder is a box);
//   - no fog in the weather: no fog pass declared, nothing allocated;
//   - the fogged town agrees with vulkan's on the other backends.
// Tests with the volume skip on devices without compute (opengl33 gets the analytic fog).
#include <gtest/gtest.h>
#include <squall/backends.h>
#include <squall/conformance.h>
#include <squall/techniques/fog.h>
#include <squall/techniques/frame.h>
#include <squall/test/device.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/matrix.hpp>
#include <limits>

#include "frame_maths.h"

namespace squall::techniques::fog {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Henyey-Greenstein, normalized over the sphere (Henyey and Greenstein 1941).
double henyeyGreenstein(double cosTheta, double g) {
  const double d = 1 + g * g - 2 * g * cosTheta;
  return (1 - g * g) / (4 * kPi * d * std::sqrt(d));
}

// A volume read back: texel (i, j, s) as RGBA doubles.
struct Volume {
  uint32_t width = 0, height = 0, slices = 0;
  std::vector<glm::dvec4> texels;
  const glm::dvec4& at(uint32_t i, uint32_t j, uint32_t s) const {
    return texels[(size_t(s) * height + j) * width + i];
  }
};
Volume readVolume(rhi::Device& device, rhi::Texture texture) {
  const rhi::TextureDesc& d = device.desc(texture);
  Volume v{d.width, d.height, d.depth, {}};
  for (uint32_t s = 0; s < d.depth; ++s) {
    const conformance::Image image = conformance::decodeImage(device.readTexture(texture, 0, s));
    for (uint32_t j = 0; j < d.height; ++j)
      for (uint32_t i = 0; i < d.width; ++i)
        v.texels.emplace_back(image.at(i, j, 0), image.at(i, j, 1), image.at(i, j, 2), image.at(i, j, 3));
  }
  return v;
}
bool finite(const glm::dvec4& v) { return std::isfinite(v.x + v.y + v.z + v.w); }

// An empty world (every ray sees only sky), the camera 2 m up looking south and a little down.
Scene emptyWorld(float hour, const FogWeather& fog) {
  Scene s;
  s.name = "empty";
  s.timeOfDay = hour;
  s.camera = {.position = {0, 2, 0}, .target = {0, 1, 20}, .fovYDegrees = 60, .nearPlane = 0.5f, .farPlane = 500};
  s.weather.fog = fog;
  return s;
}

// The froxel centre ray of cell (i, j), from the camera alone (double precision).
glm::dvec3 cellRay(const Camera& camera, const FogGrid& g, uint32_t i, uint32_t j) {
  return host::viewRay(camera, {g.width, g.height}, i, j);
}
double stretchOf(const Camera& camera, glm::dvec3 ray) {
  return 1 / glm::dot(ray, glm::normalize(glm::dvec3(camera.target) - glm::dvec3(camera.position)));
}

class FogTest : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override { device_ = test::validatedDevice(GetParam()); }
  bool hasVolume() const {
    const rhi::Capabilities& c = device_->caps();
    return c.compute && (c.format(rhi::Format::RGBA32F) & rhi::kFormatStorage);
  }
  // current-gen with small shadow maps and a small volume, plus the test's sets.
  ResolvedTier tier(std::vector<std::string> sets, const char* base = "current-gen") const {
    sets.insert(sets.begin(), {"shadow.size=512", "fog.width=32", "fog.height=18", "fog.format=rgba32f"});
    return resolveTier(frameSchema(), base, sets, device_->caps());
  }
  static const Fog* fogOf(const Renderer& r) { return r.technique<Fog>("fog"); }
  test::TestDevice device_;
};

// ---------------------------------------------------------------------------------------------
// The integration alone, on a homogeneous medium written by the test: for a source S and
// extinction sigma constant along a ray, L(l) = (S / sigma)(1 - e^(-sigma l)) and T = e^(-sigma l)
// at every slice boundary l (Hillaire's per-slice step telescopes to it exactly); at sigma = 0,
// L = S l. Float rounding: the boundary's ray length sums 128 float terms (relative 1e-5 at
// most), then exp and the running products (a few ulps per slice): 2e-5 relative plus 1e-7 of S l
// absolute; T within 2e-5 (1 + x) relative, x the optical depth.
TEST_P(FogTest, IntegrationIsExactForAHomogeneousMedium) {
  if (!hasVolume()) GTEST_SKIP() << GetParam() << " has no compute with rgba32f storage";
  rhi::Device& dev = *device_;
  const Camera camera{
      .position = {1, 3, -2}, .target = {4, 1, 30}, .fovYDegrees = 60, .nearPlane = 0.5f, .farPlane = 500};
  const FogGrid base{.width = 16, .height = 9, .range = 100, .distribution = 2};
  FrameUniforms frame{};
  {
    const glm::mat4 view = glm::lookAt(camera.position, camera.target, glm::vec3(0, 1, 0));
    glm::mat4 proj =
        glm::perspectiveRH_ZO(glm::radians(camera.fovYDegrees), 16.0f / 9, camera.nearPlane, camera.farPlane);
    proj[1][1] = -proj[1][1];
    frame.invViewProj = glm::inverse(proj * view);
    frame.cameraPosition = glm::vec4(camera.position, 1);
    frame.cameraForward = glm::vec4(glm::normalize(camera.target - camera.position), 0);
  }
  const glm::dvec3 source(0.3, 0.5, 0.7);
  FogIntegrator integrator(dev, rhi::Format::RGBA32F);
  for (const uint32_t slices : {64u, 128u}) {
    FogGrid g = base;
    g.slices = slices;
    FogUniforms u;
    u.grid = glm::vec4(g.width, g.height, g.slices, g.range);
    u.slicing = glm::vec4(g.distribution, 1 / g.distribution, 0.5f, 0);
    const rhi::TextureDesc desc{.type = rhi::TextureType::Tex3D,
                                .format = rhi::Format::RGBA32F,
                                .width = g.width,
                                .height = g.height,
                                .depth = g.slices,
                                .usage = rhi::kTextureSampled | rhi::kTextureStorage,
                                .name = "test medium"};
    rhi::Owned<rhi::Texture> medium(dev, dev.createTexture(desc)), integral(dev, dev.createTexture(desc));
    for (const double sigma : {0.0, 1e-6, 1e-3, 0.1, 10.0, 100.0}) {
      std::vector<glm::vec4> texels(g.texels(), glm::vec4(glm::vec3(source), float(sigma)));
      dev.writeTexture(medium, rhi::bytesOf(std::span<const glm::vec4>(texels)), {.layerCount = g.slices});
      rhi::CommandList cmd = dev.commands("fog integrate test");
      integrator.record(cmd, frame, u, medium, integral);
      dev.wait(dev.submit(std::move(cmd)));
      const Volume v = readVolume(dev, integral);
      double worstL = 0, worstT = 0;
      for (uint32_t j = 0; j < g.height; ++j)
        for (uint32_t i = 0; i < g.width; ++i) {
          const double stretch = stretchOf(camera, cellRay(camera, g, i, j));
          for (uint32_t s = 0; s < g.slices; ++s) {
            const double l = g.range * std::pow(double(s + 1) / g.slices, double(g.distribution)) * stretch;
            const double x = sigma * l;
            const double t = std::exp(-x);
            const glm::dvec3 light = sigma == 0 ? source * l : source / sigma * -std::expm1(-x);
            const glm::dvec4& got = v.at(i, j, s);
            ASSERT_TRUE(finite(got)) << GetParam() << " sigma " << sigma << " texel " << i << "," << j << "," << s;
            for (int c = 0; c < 3; ++c) {
              const double err = std::abs(got[c] - light[c]);
              worstL = std::max(worstL, err / (light[c] + 1e-30));
              ASSERT_LE(err, 2e-5 * light[c] + 1e-7 * source[c] * l)
                  << GetParam() << " " << slices << " slices, sigma " << sigma << ", texel " << i << "," << j << ","
                  << s << " channel " << c << ": " << got[c] << " against " << light[c];
            }
            const double errT = std::abs(got.w - t);
            worstT = std::max(worstT, errT / (t + 1e-30));
            ASSERT_LE(errT, 2e-5 * (1 + x) * t + 1e-30)
                << GetParam() << " " << slices << " slices, sigma " << sigma << ", texel " << i << "," << j << "," << s
                << ": T " << got.w << " against " << t;
          }
        }
      std::printf("%s %u slices, sigma %g/m: worst relative error L %.2e, T %.2e\n", GetParam().c_str(), slices, sigma,
                  worstL, worstT);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// The phase function the tests expect is normalized: its integral over the sphere, by the
// midpoint rule in cos theta (2,000,000 intervals: at g = 0.95 the peak is narrow, and 20,000
// leave 1.8e-4; the error falls as 1 / n^2, below 2e-8 here), is 1. (A public sample of this technique
// writes 1.0/4.0*PI, pi/4 where 1/(4 pi) is meant: 9.87 times too much.)
TEST(FogPhase, HenyeyGreensteinIntegratesToOne) {
  for (const double g : {-0.9, -0.3, 0.0, 0.5, 0.8, 0.95}) {
    const int n = 2000000;
    double sum = 0;
    for (int k = 0; k < n; ++k) sum += henyeyGreenstein(-1 + (k + 0.5) * 2.0 / n, g) * 2 * kPi * (2.0 / n);
    EXPECT_NEAR(sum, 1.0, 1e-6) << "g " << g;
  }
}

// The medium of every froxel, without temporal history (the sample at the cell's middle), in a
// homogeneous medium with nothing to cast shadows: S = albedo sigma (E_sun p_HG(sun . ray) + L_sky)
// and sigma itself. The ray of each cell is the host's (the device reconstructs it through the
// float inverse view-projection, up to 1e-3 rad off: host::kRayUncertainty), so S is held to 1%,
// sigma to float rounding. In the morning (sun low, forward scattering strong toward it) and at
// midnight (no sun: the sky alone).
TEST_P(FogTest, MediumIsTheLightingModelOfEachFroxel) {
  if (!hasVolume()) GTEST_SKIP() << GetParam() << " has no compute with rgba32f storage";
  for (const float hour : {7.5f, 0.0f}) {
    const FogWeather fw{.density = 0.05f, .albedo = 0.8f, .anisotropy = 0.6f};
    const Scene scene = emptyWorld(hour, fw);
    Renderer r(*device_, scene, tier({"fog.history_frames=1"}), {64, 36});
    r.render();
    const Fog* fog = fogOf(r);
    ASSERT_NE(fog, nullptr);
    ASSERT_TRUE(fog->froxels());
    const Volume v = readVolume(*device_, fog->medium());
    const SunSky& sky = r.sky();
    const glm::dvec3 sunDir(sky.sunDirection),
        sun = sky.sunLuminance > 0 ? glm::dvec3(sky.sunIlluminance) : glm::dvec3(0);
    double worst = 0;
    for (uint32_t j = 0; j < v.height; ++j)
      for (uint32_t i = 0; i < v.width; ++i) {
        const glm::dvec3 ray = cellRay(scene.camera, fog->grid(), i, j);
        const glm::dvec3 lin =
            sun * henyeyGreenstein(glm::dot(sunDir, ray), fw.anisotropy) + glm::dvec3(sky.skyAmbient);
        const glm::dvec3 expected = double(fw.albedo) * fw.density * lin;
        for (uint32_t s = 0; s < v.slices; s += 7) {
          const glm::dvec4& m = v.at(i, j, s);
          ASSERT_NEAR(m.w, fw.density, 1e-7)
              << GetParam() << " hour " << hour << " texel " << i << "," << j << "," << s;
          for (int c = 0; c < 3; ++c) {
            worst = std::max(worst, std::abs(m[c] / expected[c] - 1));
            ASSERT_NEAR(m[c], expected[c], 0.01 * expected[c])
                << GetParam() << " hour " << hour << " texel " << i << "," << j << "," << s << " channel " << c;
          }
        }
      }
    std::printf("%s hour %.1f: worst relative error of S %.2e\n", GetParam().c_str(), hour, worst);
  }
}

// Energy: deep in a homogeneous medium of albedo rho the light scattered toward the camera tends
// to rho L_in (S / sigma_t = rho L_in) whatever the extinction; at the volume's end (80 m, x =
// sigma l >= 40) the remainder e^-x is below 1e-17.
TEST_P(FogTest, DeepFogTendsToAlbedoTimesTheInScatteredLight) {
  if (!hasVolume()) GTEST_SKIP() << GetParam() << " has no compute with rgba32f storage";
  for (const float density : {0.5f, 2.0f, 10.0f}) {
    const FogWeather fw{.density = density, .albedo = 0.7f, .anisotropy = 0.3f};
    const Scene scene = emptyWorld(10, fw);
    Renderer r(*device_, scene, tier({"fog.history_frames=1"}), {64, 36}, {.keepRadiance = true});
    r.render();
    const Fog* fog = fogOf(r);
    ASSERT_NE(fog, nullptr);
    // The camera inside dense fog: the frame is finite.
    for (const double value : conformance::decodeImage(r.readRadiance()).values) ASSERT_TRUE(std::isfinite(value));
    const Volume v = readVolume(*device_, fog->integral());
    const SunSky& sky = r.sky();
    for (uint32_t j = 0; j < v.height; j += 3)
      for (uint32_t i = 0; i < v.width; i += 3) {
        const glm::dvec3 ray = cellRay(scene.camera, fog->grid(), i, j);
        const glm::dvec3 lin =
            glm::dvec3(sky.sunIlluminance) * henyeyGreenstein(glm::dot(glm::dvec3(sky.sunDirection), ray), 0.3) +
            glm::dvec3(sky.skyAmbient);
        const glm::dvec4& end = v.at(i, j, v.slices - 1);
        EXPECT_LT(end.w, 1e-15) << GetParam() << " density " << density;
        for (int c = 0; c < 3; ++c)
          ASSERT_NEAR(end[c], 0.7 * lin[c], 0.01 * 0.7 * lin[c])
              << GetParam() << " density " << density << " cell " << i << "," << j;
      }
  }
}

// ---------------------------------------------------------------------------------------------
// The fog applied to the frame: every pixel of the empty world is sky, fogged to the volume's
// range (80 m along the view axis). Exponential height fog has a closed form along a ray from c in
// direction u to length l: tau = sigma_0 e^(-k (c_y - h)) l (1 - e^(-k u_y l)) / (k u_y l), and with
// no shadow the in-scattered light is albedo L_in (1 - e^-tau). The fogged radiance must be
// R T + L_fog, R the same frame's radiance without fog. The analytic path is that formula (held
// to 0.3%: the ray's reconstruction and half floats); the volume approximates the density as
// constant over each slice (at its middle), within 2%.
TEST_P(FogTest, FoggedSkyIsTheClosedFormOfHeightFog) {
  const FogWeather fw{.density = 0.03f, .height = 0, .falloff = 0.15f, .albedo = 0.9f, .anisotropy = 0.5f};
  const RenderSize size{64, 36};
  Scene clear = emptyWorld(9, {});
  Renderer plain(*device_, clear, tier({}), size, {.keepRadiance = true});
  plain.render();
  const conformance::Image base = conformance::decodeImage(plain.readRadiance());
  for (const char* method : {"froxels", "analytic"}) {
    if (std::string(method) == "froxels" && !hasVolume()) continue;
    const Scene scene = emptyWorld(9, fw);
    Renderer r(*device_, scene, tier({std::string("fog.method=") + method, "fog.history_frames=1", "fog.slices=128"}),
               size, {.keepRadiance = true});
    r.render();
    const conformance::Image fogged = conformance::decodeImage(r.readRadiance());
    const SunSky& sky = r.sky();
    const double range = 80, tolerance = std::string(method) == "analytic" ? 0.003 : 0.02;
    double worst = 0;
    for (uint32_t y = 0; y < size.height; ++y)
      for (uint32_t x = 0; x < size.width; ++x) {
        const glm::dvec3 u = host::viewRay(scene.camera, size, x, y);
        const double l = range * stretchOf(scene.camera, u), k = fw.falloff, c = scene.camera.position.y;
        const double a = k * u.y * l;
        const double tau = fw.density * std::exp(-k * (c - fw.height)) * l * (a == 0 ? 1 : -std::expm1(-a) / a);
        const double t = std::exp(-tau);
        const glm::dvec3 lin =
            glm::dvec3(sky.sunIlluminance) * henyeyGreenstein(glm::dot(glm::dvec3(sky.sunDirection), u), 0.5) +
            glm::dvec3(sky.skyAmbient);
        for (int ch = 0; ch < 3; ++ch) {
          const double expected = base.at(x, y, ch) * t + fw.albedo * lin[ch] * (1 - t);
          const double got = fogged.at(x, y, ch);
          worst = std::max(worst, std::abs(got / expected - 1));
          ASSERT_NEAR(got, expected, tolerance * expected)
              << GetParam() << " " << method << " pixel " << x << "," << y << " channel " << ch;
        }
      }
    std::printf("%s %s: worst relative error of the fogged sky %.2e\n", GetParam().c_str(), method, worst);
  }
}

// ---------------------------------------------------------------------------------------------
// The temporal history with a still camera: each frame samples the cell at the next point of a
// 16-point stratified sequence, and the history is the running mean of every frame since the
// camera last moved. So after 16 frames each froxel's extinction is the 16-point midpoint rule of
// the cell's mean over its length, which for exponential height fog is, in closed form,
//   sigma_0 e^(-k (p0_y - h)) (1 - e^(-k u_y L)) / (k u_y L), p0 the cell's near end, L its length
// along the ray. The error of one sample at the cell's middle (no history) is the midpoint rule's;
// 16 stratified samples must do 100 times better (in theory 256; measured 255), and after 64
// frames still as well: no drift. Negative controls, seen failing: an exponential average of 16
// frames instead of the running mean leaves 2.6e-2 after 64 frames, near the midpoint rule's
// 2.9e-2; the history read through the reprojection (the inverse view-projection's 1e-3 rad)
// instead of in place with a still camera smears it to 1.3e-2.
// While the medium moves (noise carried by the wind), the history is held to 16 frames.
TEST_P(FogTest, TemporalHistoryConvergesToTheCellMean) {
  if (!hasVolume()) GTEST_SKIP() << GetParam() << " has no compute with rgba32f storage";
  const FogWeather fw{.density = 0.2f, .height = 0, .falloff = 0.8f, .albedo = 0.9f, .anisotropy = 0.0f};
  Scene scene = emptyWorld(10, fw);
  scene.camera.position = {0, 6, 0};
  scene.camera.target = {0, 0, 12};  // 27 degrees down: the far cells span metres of height
  auto worstError = [&](const Renderer& r) {
    const Fog* fog = fogOf(r);
    const FogGrid& g = fog->grid();
    const Volume v = readVolume(*device_, fog->medium());
    double worst = 0;
    for (uint32_t j = 0; j < v.height; j += 2)
      for (uint32_t i = 0; i < v.width; i += 2) {
        const glm::dvec3 u = cellRay(scene.camera, g, i, j);
        const double stretch = stretchOf(scene.camera, u);
        for (uint32_t s = 0; s < v.slices; ++s) {
          const double t0 = g.sliceDepth(float(s)) * stretch, t1 = g.sliceDepth(float(s + 1)) * stretch;
          const double y0 = scene.camera.position.y + u.y * t0, a = fw.falloff * u.y * (t1 - t0);
          const double mean =
              fw.density * std::exp(-fw.falloff * (y0 - fw.height)) * (a == 0 ? 1 : -std::expm1(-a) / a);
          if (mean > 1000) continue;  // beyond the volume's cap
          worst = std::max(worst, std::abs(v.at(i, j, s).w / mean - 1));
        }
      }
    return worst;
  };
  Renderer single(*device_, scene, tier({"fog.history_frames=1"}), {64, 36});
  single.render();
  const double midpoint = worstError(single);
  Renderer temporal(*device_, scene, tier({"fog.history_frames=16"}), {64, 36});
  for (int f = 0; f < 16; ++f) temporal.render();
  EXPECT_EQ(fogOf(temporal)->historyFrames(), 15u);
  const double after16 = worstError(temporal);
  for (int f = 16; f < 64; ++f) temporal.render();
  const double after64 = worstError(temporal);
  std::printf(
      "%s: worst relative error of a cell's extinction: one middle sample %.3e, 16 frames %.3e, 64 frames %.3e\n",
      GetParam().c_str(), midpoint, after16, after64);
  EXPECT_GT(midpoint, 1e-3) << "the case must be hard enough for the midpoint rule to show";
  EXPECT_LT(after16, midpoint / 100);
  EXPECT_LT(after64, midpoint / 100);
  EXPECT_EQ(fogOf(temporal)->historyFrames(), 63u);

  scene.weather.fog.noise = 0.5f;
  scene.weather.wind = {4, 0};
  Renderer windy(*device_, scene, tier({"fog.history_frames=16"}), {64, 36});
  for (int f = 0; f < 40; ++f) windy.render();
  EXPECT_EQ(fogOf(windy)->historyFrames(), 15u);
}

// NaN and Inf written into the history (the medium the next frame reprojects) are rejected there:
// the next frame's volumes and radiance are finite, and the poisoned froxels hold this frame's
// sample alone (the value of a renderer without history, up to the other froxels' blending).
TEST_P(FogTest, NaNAndInfInTheHistoryDoNotPropagate) {
  if (!hasVolume()) GTEST_SKIP() << GetParam() << " has no compute with rgba32f storage";
  const FogWeather fw{.density = 0.05f, .albedo = 0.9f, .anisotropy = 0.5f};
  const Scene scene = emptyWorld(10, fw);
  Renderer r(*device_, scene, tier({"fog.history_frames=16"}), {64, 36}, {.keepRadiance = true});
  for (int f = 0; f < 3; ++f) r.render();
  const Fog* fog = fogOf(r);
  const FogGrid& g = fog->grid();
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  std::vector<glm::vec4> poison(g.texels(), glm::vec4(nan));
  for (size_t k = 0; k < poison.size(); k += 2) poison[k] = glm::vec4(inf, -inf, inf, inf);
  device_->writeTexture(fog->medium(), rhi::bytesOf(std::span<const glm::vec4>(poison)), {.layerCount = g.slices});
  r.render();
  for (const rhi::Texture t : {fog->medium(), fog->integral()}) {
    const Volume v = readVolume(*device_, t);
    for (const glm::dvec4& texel : v.texels) ASSERT_TRUE(finite(texel)) << GetParam();
  }
  const conformance::Image radiance = conformance::decodeImage(r.readRadiance());
  for (const double value : radiance.values) ASSERT_TRUE(std::isfinite(value)) << GetParam();
  // Homogeneous medium: every sample is the same, so the rejected history changes nothing.
  const Volume v = readVolume(*device_, fog->medium());
  for (const glm::dvec4& texel : v.texels) ASSERT_NEAR(texel.w, 0.05, 1e-7) << GetParam();
}

// A camera cut (here a 1 km teleport) rejects the history and restarts the sample sequence: the
// frame after it is bit for bit the first frame of a fresh renderer at the new place. A small
// step is no cut: the history is kept (the negative control of the comparison).
TEST_P(FogTest, ACameraCutGivesTheFrameOfAFreshRenderer) {
  if (!hasVolume()) GTEST_SKIP() << GetParam() << " has no compute with rgba32f storage";
  const FogWeather fw{.density = 0.05f, .height = 0, .falloff = 0.2f, .albedo = 0.9f, .anisotropy = 0.5f};
  const Scene scene = emptyWorld(10, fw);
  Camera moved = scene.camera;
  moved.position += glm::vec3(1000, 0, 0);
  moved.target += glm::vec3(1000, 0, 0);
  Scene there = scene;
  there.camera = moved;
  Renderer fresh(*device_, there, tier({}), {64, 36});
  fresh.render();
  const Volume expected = readVolume(*device_, fogOf(fresh)->medium());

  Renderer r(*device_, scene, tier({}), {64, 36});
  for (int f = 0; f < 5; ++f) r.render();
  r.setCamera(moved);
  r.render();
  EXPECT_EQ(fogOf(r)->historyFrames(), 0u);
  const Volume got = readVolume(*device_, fogOf(r)->medium());
  ASSERT_EQ(got.texels.size(), expected.texels.size());
  size_t differ = 0;
  for (size_t k = 0; k < got.texels.size(); ++k) differ += got.texels[k] != expected.texels[k];
  EXPECT_EQ(differ, 0u) << GetParam() << ": the frame after the cut is not a fresh frame";

  // A 10 cm step: the history is kept, and the volume is not a fresh frame's.
  Camera step = moved;
  step.position.z += 0.1f;
  step.target.z += 0.1f;
  r.setCamera(step);
  r.render();
  EXPECT_EQ(fogOf(r)->historyFrames(), 1u);
}

// ---------------------------------------------------------------------------------------------
// Shadowed, inhomogeneous fog against a host reference: a 40 x 40 m slab 12 m up (0.5 m thick)
// over an empty world at 10:00, the camera under its edge looking out; height fog. The
// reference marches each cell's centre ray with a 2 cm step (midpoint rule for the transmittance
// and the in-scattering; halving the step must change it by less than 1e-3: its own error) through the
// same density, the same phase, and the sun's exact visibility (the ray toward the sun against
// the slab's box), to each slice boundary, the last step of each slice ending on its boundary.
// Reported per slice count; measured 0.30% (64 slices) and 0.11% (128) mean relative error of the
// in-scattered light, 2e-5 and 1e-5 of the transmittance; held to 1% and 1e-3 at 128 slices (the
// shadow map's texels and the piecewise-constant slices are the error). The control, seen
// failing: the reference without the slab's shadow is 20% off.
TEST_P(FogTest, ShadowedFogAgainstAHostRayMarch) {
  if (!hasVolume()) GTEST_SKIP() << GetParam() << " has no compute with rgba32f storage";
  const FogWeather fw{.density = 0.04f, .height = 0, .falloff = 0.05f, .albedo = 0.9f, .anisotropy = 0.6f};
  Scene scene = emptyWorld(10, fw);
  const glm::vec3 lo(-20, 12, -20), hi(20, 12.5f, 20);
  {
    Mesh box;
    box.name = "slab";
    const glm::vec3 c[8] = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z}, {lo.x, hi.y, lo.z},
                            {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z}, {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}};
    for (const glm::vec3& p : c) box.vertices.push_back({.position = p, .normal = {0, 1, 0}});
    box.indices = {0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4,
                   3, 7, 6, 3, 6, 2, 0, 4, 7, 0, 7, 3, 1, 2, 6, 1, 6, 5};
    box.boundsMin = lo;
    box.boundsMax = hi;
    scene.meshes.push_back(box);
    scene.materials.push_back({});
    scene.instances.push_back({.mesh = 0, .transform = glm::mat4(1)});
    scene.boundsMin = lo;
    scene.boundsMax = hi;
  }
  scene.camera.position = {0, 2, 10};
  scene.camera.target = {0, 6, 40};
  const double step = 0.02;
  for (const uint32_t slices : {64u, 128u}) {
    Renderer r(*device_, scene,
               tier({"fog.history_frames=1", "fog.slices=" + std::to_string(slices), "shadow.size=2048"}), {64, 36});
    r.render();
    const Fog* fog = fogOf(r);
    const FogGrid& g = fog->grid();
    const Volume v = readVolume(*device_, fog->integral());
    const SunSky& sky = r.sky();
    const glm::dvec3 sunDir(sky.sunDirection), cam(scene.camera.position);
    // The reference along cell (i, j)'s ray to every 8th slice boundary: light (rgb) and tau.
    auto march = [&](uint32_t i, uint32_t j, double h) {
      const glm::dvec3 u = cellRay(scene.camera, g, i, j);
      const double stretch = stretchOf(scene.camera, u);
      const glm::dvec3 sunLight = glm::dvec3(sky.sunIlluminance) * henyeyGreenstein(glm::dot(sunDir, u), fw.anisotropy);
      std::vector<glm::dvec4> out;
      glm::dvec3 light(0);
      double tau = 0, t = 0;
      for (uint32_t s = 0; s < g.slices; ++s) {
        const double end = g.sliceDepth(float(s + 1)) * stretch;
        while (t < end) {  // steps of h, the last one ending on the boundary
          const double dt = std::min(h, end - t);
          const glm::dvec3 p = cam + u * (t + dt / 2);
          const double sigma = fw.density * std::exp(-fw.falloff * (p.y - fw.height));
          const bool lit = std::isinf(host::rayEntersBox(p, sunDir, lo, hi));
          const glm::dvec3 lin = (lit ? sunLight : glm::dvec3(0)) + glm::dvec3(sky.skyAmbient);
          light += std::exp(-(tau + sigma * dt / 2)) * fw.albedo * sigma * lin * dt;
          tau += sigma * dt;
          t += dt;
        }
        if (s % 8 == 7) out.emplace_back(light, tau);
      }
      return out;
    };
    double sumL = 0, sumT = 0, stepError = 0;
    size_t n = 0;
    for (uint32_t j = 0; j < g.height; j += 3)
      for (uint32_t i = 0; i < g.width; i += 3) {
        const std::vector<glm::dvec4> ref = march(i, j, step);
        if (slices == 128 && i % 9 == 0 && j % 9 == 0) {  // the reference's own error: half the step
          const std::vector<glm::dvec4> fine = march(i, j, step / 2);
          for (size_t k = 0; k < ref.size(); ++k)
            stepError = std::max(stepError,
                                 std::abs((ref[k].x + ref[k].y + ref[k].z) / (fine[k].x + fine[k].y + fine[k].z) - 1));
        }
        for (size_t k = 0; k < ref.size(); ++k) {
          const glm::dvec4& got = v.at(i, j, uint32_t(8 * k + 7));
          const double lum = ref[k].x + ref[k].y + ref[k].z, t = std::exp(-ref[k].w);
          sumL += std::abs((got.x + got.y + got.z) - lum) / lum;
          sumT += std::abs(got.w - t) / t;
          ++n;
        }
      }
    if (slices == 128) {
      std::printf("%s: the reference's own error (2 cm against 1 cm steps): %.2e\n", GetParam().c_str(), stepError);
      EXPECT_LT(stepError, 1e-3);
    }
    const double meanL = sumL / double(n), meanT = sumT / double(n);
    std::printf(
        "%s %u slices: against the host ray-march, mean relative error of the in-scattered light %.4f, "
        "of the transmittance %.5f (%zu samples)\n",
        GetParam().c_str(), slices, meanL, meanT, n);
    if (slices == 128) {
      EXPECT_LT(meanL, 0.01) << GetParam();
      EXPECT_LT(meanT, 1e-3) << GetParam();
    }
  }
}

// Rain seen through the fog: each drop's colour is fogged to its own depth (fog_lookup.glsl in
// rain.frag). In fog of 20 per metre (10, doubled by the rain) a drop 0.5 m away keeps e^-5 = 0.7% of its colour, and
// the fogged light in front of it is what the background shows too: the frame with rain must match the frame without,
// but for the few drops nearer than that (under 0.2% of the pixels beyond 1%). The control: in fog of 0.002 per metre
// the same rain changes more than 1% of the pixels. (The negative control, seen failing: rain.frag without the fog
// lookup changes 4.8% of the pixels in the thick fog.)
TEST_P(FogTest, RainIsSeenThroughTheFog) {
  if (!hasVolume()) GTEST_SKIP() << GetParam() << " has no compute with rgba32f storage";
  auto changed = [&](float density) {
    // The same weather (rain thickens the fog: weather.rain 1 doubles it), with and without drops.
    auto render = [&](int drops) {
      Scene scene = defaultScene();
      scene.weather.rain = 1;
      scene.weather.fog = {.density = density, .albedo = 0.9f, .anisotropy = 0.5f};
      Renderer r(*device_, scene, tier({"rain.max_drops=" + std::to_string(drops)}), {160, 90}, {.keepRadiance = true});
      for (int f = 0; f < 3; ++f) r.render();
      EXPECT_EQ(drops > 0, r.technique<Technique>("rain") != nullptr);
      return conformance::decodeImage(r.readRadiance());
    };
    const conformance::Image dry = render(0), wet = render(50000);
    size_t beyond = 0;
    for (uint32_t y = 0; y < 90; ++y)
      for (uint32_t x = 0; x < 160; ++x) {
        bool differs = false;
        for (int c = 0; c < 3; ++c)
          differs |= std::abs(wet.at(x, y, c) - dry.at(x, y, c)) > 0.01 * std::abs(dry.at(x, y, c)) + 1e-4;
        beyond += differs;
      }
    return double(beyond) / (160 * 90);
  };
  const double thick = changed(10), thin = changed(0.001f);
  std::printf("%s: rain changes %.3f%% of the pixels in fog of 20/m, %.3f%% in fog of 0.002/m\n", GetParam().c_str(),
              100 * thick, 100 * thin);
  EXPECT_LT(thick, 0.002);
  EXPECT_GT(thin, 0.01);
}

// ---------------------------------------------------------------------------------------------
// No fog in the weather: no fog module, no fog pass even declared, no volume.
TEST_P(FogTest, NoFogDeclaresAndAllocatesNothing) {
  Scene scene = defaultScene();
  ASSERT_EQ(scene.weather.fog.density, 0.0f);
  Renderer r(*device_, scene, tier({}), {64, 36});
  r.render();
  EXPECT_EQ(fogOf(r), nullptr);
  for (const auto& p : r.graph().report()) EXPECT_NE(p.name.rfind("fog", 0), 0u) << p.name << " was declared";
  for (const std::string& name : r.plannedPasses()) EXPECT_NE(name.rfind("fog", 0), 0u) << name;
}

// Fog in the weather: the module's passes are scheduled in its phases (the volume after the
// G-buffer, applied after the lighting and before the tone mapping), or the analytic pass where
// the device has no compute (and the tier says so: a fallback).
TEST_P(FogTest, FoggyWeatherSchedulesTheFogPasses) {
  Scene scene = defaultScene();
  scene.weather.fog.density = 0.02f;
  Renderer r(*device_, scene, tier({}), {64, 36});
  r.render();
  const Fog* fog = fogOf(r);
  ASSERT_NE(fog, nullptr);
  std::vector<std::string> scheduled;
  for (const auto& p : r.graph().report())
    if (p.scheduled) scheduled.push_back(p.name);
  EXPECT_EQ(scheduled, r.plannedPasses());
  auto at = [&](const char* name) { return std::find(scheduled.begin(), scheduled.end(), name) - scheduled.begin(); };
  EXPECT_LT(at("tonemap"), std::ptrdiff_t(scheduled.size()));
  if (device_->caps().compute) {
    EXPECT_TRUE(fog->froxels());
    EXPECT_LT(at("gbuffer"), at("fog_froxel"));
    EXPECT_LT(at("fog_froxel"), at("fog_integrate"));
    EXPECT_LT(at("lighting"), at("fog_apply"));
    EXPECT_LT(at("fog_apply"), at("tonemap"));
    EXPECT_EQ(fog->bytes(), 3ull * 32 * 18 * 64 * 16);
  } else {
    EXPECT_FALSE(fog->froxels());
    EXPECT_LT(at("lighting"), at("fog_analytic"));
    EXPECT_LT(at("fog_analytic"), at("tonemap"));
    EXPECT_EQ(fog->bytes(), 0u);
    EXPECT_EQ(r.tier().setting("fog", "method").source, TierSource::Fallback);
  }
}

// ---------------------------------------------------------------------------------------------
// The README's humid morning (docs/scenes/humid-morning.toml) at current-gen, 160x90, after 4
// frames: the radiance agrees with vulkan's per channel within 3% (relative) plus 0.002 on all
// but 0.5% of the pixels (the shadow map's edges and the depth test land on other texels per
// rasterizer; the noise and phase are evaluated in each backend's float). opengl33 draws the
// analytic fog, another model: it is compared with nothing.
TEST_P(FogTest, HumidMorningAgreesWithVulkan) {
  if (GetParam() == "vulkan" || !hasVolume()) GTEST_SKIP() << "compared with vulkan where both draw the volume";
  const Scene scene = loadScene(SQUALL_SCENES_DIR "/humid-morning.toml");
  auto render = [&](rhi::Device& dev) {
    Renderer r(dev, scene, resolveTier(frameSchema(), "current-gen", {"shadow.size=1024"}, dev.caps()), {160, 90},
               {.keepRadiance = true});
    for (int f = 0; f < 4; ++f) r.render();
    return conformance::decodeImage(r.readRadiance());
  };
  test::TestDevice vulkan = test::validatedDevice("vulkan");
  const conformance::Image reference = render(*vulkan), got = render(*device_);
  size_t beyond = 0;
  for (size_t k = 0; k < got.values.size(); ++k) {
    if (k % 4 == 3) continue;
    beyond += std::abs(got.values[k] - reference.values[k]) > 0.03 * std::abs(reference.values[k]) + 0.002;
  }
  const double fraction = double(beyond) / (got.values.size() / 4 * 3);
  std::printf("%s: %.3f%% of the channels beyond 3%% + 0.002 of vulkan's\n", GetParam().c_str(), 100 * fraction);
  EXPECT_LT(fraction, 0.005);
}

INSTANTIATE_TEST_SUITE_P(Backends, FogTest, ::testing::ValuesIn(builtinBackends()),
                         [](const auto& info) { return info.param + "_"; });

}  // namespace
}  // namespace squall::techniques::fog
