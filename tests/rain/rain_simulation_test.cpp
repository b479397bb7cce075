// The GPU rain simulation on every backend built in, against what the physics and the
// statistics of the case say (never against another backend):
//   - terminal velocity per drop size (Atlas et al. 1973, computed here), and the wind;
//   - live drops uniform over the 3x3 clusters, over a 4x4 grid in each cluster's cell and over
//     the column's height (Pearson's chi-square against uniform, significance 0.001), with the
//     camera still, moving, faster than a cluster per frame, and teleported by 1 km;
//   - no live drop under a roof of the rain map, drops under open sky at the same height;
//   - no live drop within the collision band behind a depth-buffer surface, hits, and bounce
//     drops spawned on the surface;
//   - hard cases: dt = 0, a 1 s hitch, 40 m/s wind, no drops, too many drops, bad sizes and
//     intensity; and in every test no NaN and no drop lost from the pool.
// The Vulkan validation layer and GL debug output are on; any message fails the test.
#include <squall/techniques/rain.h>
#include <squall/test/device.h>

#include <gtest/gtest.h>
#include <squall/backends.h>
#include <squall/conformance.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/matrix.hpp>
#include <numeric>

namespace squall::techniques::rain {
namespace {

constexpr float kDt = 1.0f / 60;

// Pearson's chi-square critical values at significance 0.001 (upper tail), by degrees of freedom.
// (Computed from the regularized upper incomplete gamma function, Q(k/2, x/2) = 0.001.)
constexpr double kChi2Crit8 = 26.124;    // 9 clusters
constexpr double kChi2Crit9 = 27.877;    // 10 height bins
constexpr double kChi2Crit135 = 191.52;  // a 4x4 grid in each of the 9 cells: 9 x 15
constexpr double kChi2Crit15 = 37.697;   // one cell's grid: printed, not tested (nine tests at 0.001
                                         // each would be a test at about 0.009)

// Atlas, Srivastava & Sekhon (1973): terminal velocity of a raindrop of D mm, in m/s.
double atlas(double mm) { return 9.65 - 10.3 * std::exp(-0.6 * mm); }

test::TestDevice device(const std::string& backend) { return test::validatedDevice(backend); }

bool hasCompute(const rhi::Device& d) { return d.caps().compute && d.caps().storageBuffers; }

// The cell of cluster k for a camera (the same rule as clusterCellOrigin in rain_common.glsl).
glm::vec2 cellOrigin(uint32_t k, glm::vec3 camera, float size) {
  const glm::ivec2 camCell(int(std::floor(camera.x / size)), int(std::floor(camera.z / size)));
  const glm::ivec2 slot(int(k % 3), int(k / 3)), first = camCell - 1;
  const glm::ivec2 cell = first + ((slot - first) % 3 + 3) % 3;
  return glm::vec2(cell) * size;
}

double chiSquare(const std::vector<double>& observed) {
  const double total = std::accumulate(observed.begin(), observed.end(), 0.0);
  const double expected = total / double(observed.size());
  double x2 = 0;
  for (double o : observed) x2 += (o - expected) * (o - expected) / expected;
  return x2;
}

// The pool: every drop finite, exactly alive (1) or dead (0), and all of them there. Returns
// the number alive.
uint32_t checkPool(const RainSimulation& sim, const std::vector<Drop>& drops, const char* when) {
  EXPECT_EQ(drops.size(), sim.dropCount()) << when;
  uint32_t alive = 0, dead = 0, bad = 0;
  for (const Drop& d : drops) {
    const float sum = d.positionSize.x + d.positionSize.y + d.positionSize.z + d.positionSize.w + d.velocityLife.x +
                      d.velocityLife.y + d.velocityLife.z;
    if (!std::isfinite(sum)) ++bad;
    if (d.velocityLife.w == 1.0f)
      ++alive;
    else if (d.velocityLife.w == 0.0f)
      ++dead;
  }
  EXPECT_EQ(bad, 0u) << when << ": drops with NaN or Inf";
  EXPECT_EQ(alive + dead, sim.dropCount()) << when << ": drops neither alive nor dead";
  return alive;
}

// Drives the simulation frame by frame through the pass graph, as the Renderer does, with an
// optional rain map and depth buffer, several frames to a command list.
class Rig {
 public:
  explicit Rig(rhi::Device& d) : device(d), pool(d) {}
  rhi::Device& device;
  ResourcePool pool;
  rhi::Texture rainMap, depth;
  glm::mat4 rainMapViewProj{1}, viewProj{1};
  float nearPlane = 0.1f, farPlane = 200.0f;
  glm::uvec2 depthSize{1, 1};
  std::vector<std::string> scheduled;  // the rain passes of the last frame

  void run(RainSimulation& sim, int frames, float dt, const std::function<glm::vec3(int)>& camera, int batch = 30) {
    for (int f = 0; f < frames;) {
      rhi::CommandList cmd = device.commands("rain");
      for (int b = 0; b < batch && f < frames; ++b, ++f) {
        sim.beginFrame(viewProj, camera(f), nearPlane, farPlane, depthSize, rainMapViewProj, dt);
        FrameGraph g;
        const RainGraph rg = sim.import(g);
        const GraphTexture map = rainMap ? g.importTexture("rain.map", rainMap, device.desc(rainMap)) : GraphTexture{};
        const GraphTexture dep = depth ? g.importTexture("depth", depth, device.desc(depth)) : GraphTexture{};
        sim.addSimulation(g, rg, map);
        sim.addCollision(g, rg, dep);
        g.compile(pool);
        g.execute(cmd);
        scheduled.clear();
        for (const auto& p : g.report())
          if (p.scheduled) scheduled.push_back(p.name);
      }
      device.wait(device.submit(std::move(cmd)));
    }
  }
  void run(RainSimulation& sim, int frames, float dt, glm::vec3 camera, int batch = 30) {
    run(
        sim, frames, dt, [camera](int) { return camera; }, batch);
  }

  rhi::Texture depthTexture(uint32_t w, uint32_t h, const std::vector<float>& texels, const char* name) {
    const rhi::Texture t = device.createTexture({.format = rhi::Format::D32F,
                                                 .width = w,
                                                 .height = h,
                                                 .usage = rhi::kTextureSampled | rhi::kTextureRenderTarget,
                                                 .name = name});
    device.writeTexture(t, rhi::bytesOf(texels));
    owned.push_back(t);
    return t;
  }
  ~Rig() {
    for (rhi::Texture t : owned) device.destroy(t);
  }

 private:
  std::vector<rhi::Texture> owned;
};

// Live drops per cluster, per 4x4 grid cell of each cluster's cell, per tenth of the column's
// height; every live drop must be inside its cluster's cell (so inside the 3x3 area) and in
// the column. Fails with the statistic, degrees of freedom and critical value.
struct Uniformity {
  double clusters = 0, grid = 0, worstGrid = 0, height = 0;
};
Uniformity expectUniform(const RainSimulation& sim, const std::vector<Drop>& drops, glm::vec3 camera,
                         const char* when) {
  const RainSettings& s = sim.settings();
  const uint32_t K = sim.dropsPerCluster();
  std::vector<double> perCluster(9, 0), height(10, 0);
  std::vector<std::vector<double>> grid(9, std::vector<double>(16, 0));
  const float bottom = camera.y - s.killDepth, top = camera.y + s.spawnHeight;
  uint32_t outside = 0, outOfColumn = 0;
  for (uint32_t i = 0; i < drops.size(); ++i) {
    const Drop& d = drops[i];
    if (d.velocityLife.w != 1.0f) continue;
    const uint32_t k = i / K;
    const glm::vec2 local =
        (glm::vec2(d.positionSize.x, d.positionSize.z) - cellOrigin(k, camera, s.clusterSize)) / s.clusterSize;
    if (!(local.x >= -1e-4f && local.x <= 1 + 1e-4f && local.y >= -1e-4f && local.y <= 1 + 1e-4f)) {
      ++outside;
      continue;
    }
    // Spawned drops may be up to one step above the top; only drops in the column are counted.
    const float h = (d.positionSize.y - bottom) / (top - bottom);
    if (!(h >= -1e-4f && h <= 1.05f)) ++outOfColumn;
    perCluster[k] += 1;
    grid[k][std::min(3, int(local.y * 4)) * 4 + std::min(3, int(local.x * 4))] += 1;
    if (h >= 0 && h < 1) height[std::min(9, int(h * 10))] += 1;
  }
  EXPECT_EQ(outside, 0u) << when << ": live drops outside their cluster's cell";
  EXPECT_EQ(outOfColumn, 0u) << when << ": live drops outside the column";
  Uniformity u;
  u.clusters = chiSquare(perCluster);
  EXPECT_LT(u.clusters, kChi2Crit8) << when << ": live drops per cluster, chi-square with 8 degrees of freedom";
  // Each cluster's grid against that cluster's own count: the sum is chi-square with 9 x 15
  // degrees of freedom.
  for (uint32_t k = 0; k < 9; ++k) {
    const double x2 = chiSquare(grid[k]);
    u.grid += x2;
    u.worstGrid = std::max(u.worstGrid, x2);
  }
  EXPECT_LT(u.grid, kChi2Crit135) << when << ": 4x4 grids of the 9 cells, chi-square with 135 degrees of freedom";
  u.height = chiSquare(height);
  EXPECT_LT(u.height, kChi2Crit9) << when << ": live drops over 10 height bins, chi-square with 9 degrees of freedom";
  std::printf(
      "[ rain     ] %s: chi-square clusters %.2f (8 dof, critical %.2f), 4x4 grids %.1f (135 dof, %.1f; "
      "worst cell %.1f, 15 dof, %.1f), height %.2f (9 dof, %.2f)\n",
      when, u.clusters, kChi2Crit8, u.grid, kChi2Crit135, u.worstGrid, kChi2Crit15, u.height, kChi2Crit9);
  return u;
}

class RainSimulationTest : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    device_ = device(GetParam());
    if (!hasCompute(*device_)) GTEST_SKIP() << GetParam() << " has no compute with storage buffers";
  }
  test::TestDevice device_;  // checks its validation messages when the test ends
};

// ---------------------------------------------------------------------------------------------
// Drops of one size started at rest reach Atlas' terminal velocity; with wind, their horizontal
// velocity becomes the wind's. The column is 400 m high so that no drop leaves it in 5 s.
TEST_P(RainSimulationTest, DropsReachTheirTerminalVelocity) {
  EXPECT_NEAR(atlas(2), 6.5, 0.06);  // the figures: about 6.5 m/s at 2 mm, 9.1 m/s at 5 mm
  EXPECT_NEAR(atlas(5), 9.1, 0.06);
  const glm::vec3 camera(8, 0, 8);
  for (const auto& [mm, wind] :
       std::vector<std::pair<float, glm::vec2>>{{1.0f, {0, 0}}, {2.0f, {0, 0}}, {5.0f, {0, 0}}, {2.0f, {6, -3}}}) {
    RainSettings s{.drops = 9 * 64, .spawnHeight = 400, .dropMinMm = mm, .dropMaxMm = mm, .wind = wind};
    RainSimulation sim(*device_, s, camera);
    std::vector<Drop> drops = sim.readDrops();
    for (Drop& d : drops) {
      ASSERT_FLOAT_EQ(d.positionSize.w, mm * 1e-3f);  // min == max: every drop has this size
      d.positionSize.y = camera.y + 390;
      d.velocityLife = glm::vec4(0, 0, 0, 1);  // at rest
    }
    device_->writeBuffer(sim.dropBuffer(), 0, rhi::bytesOf(drops));
    Rig rig(*device_);
    const int frames = 300;  // 5 s: vt tanh(g t / vt) is within 1e-4 of vt at 5 mm
    rig.run(sim, frames, kDt, camera, 60);
    drops = sim.readDrops();
    ASSERT_EQ(checkPool(sim, drops, "after 5 s"), sim.dropCount()) << "a drop died in the column";
    const double expected = atlas(mm);
    double worst = 0, worstWind = 0;
    for (const Drop& d : drops) {
      worst = std::max(worst, std::abs(-d.velocityLife.y - expected) / expected);
      worstWind = std::max(worstWind, double(glm::length(glm::vec2(d.velocityLife.x, d.velocityLife.z) - wind)));
    }
    EXPECT_LT(worst, 0.01) << mm << " mm: terminal velocity " << expected << " m/s";
    EXPECT_LT(worstWind, 0.01 * std::max(1.0f, glm::length(wind)))
        << mm << " mm, wind (" << wind.x << ", " << wind.y << ")";
    std::printf(
        "[ rain     ] %s: %.0f mm from rest, 5 s at 60 Hz: fall speed %.4f m/s (Atlas %.4f), worst relative "
        "error %.2e; wind (%.0f, %.0f): worst horizontal error %.2e m/s\n",
        GetParam().c_str(), mm, -drops[0].velocityLife.y, expected, worst, wind.x, wind.y, worstWind);
  }
}

// ---------------------------------------------------------------------------------------------
// Uniformity, camera still and moving: 2 s at 60 Hz, 36k drops (250 per grid cell expected).
TEST_P(RainSimulationTest, LiveDropsStayUniformOverClustersCellsAndHeight) {
  const RainSettings s{.drops = 36000, .wind = {3, 1}};
  {
    const glm::vec3 camera(5, 2, -3);
    RainSimulation sim(*device_, s, camera);
    expectUniform(sim, sim.readDrops(), camera, (GetParam() + " initial").c_str());
    Rig rig(*device_);
    rig.run(sim, 120, kDt, camera);
    const auto drops = sim.readDrops();
    checkPool(sim, drops, "camera still");
    expectUniform(sim, drops, camera, (GetParam() + " camera still, 2 s").c_str());
  }
  {
    // 40 m/s along a diagonal: five cells in 2 s, clusters handed over at every border.
    const glm::vec3 start(5, 2, -3), velocity(40, 0, -25);
    RainSimulation sim(*device_, s, start);
    Rig rig(*device_);
    rig.run(sim, 120, kDt, [&](int f) { return start + velocity * (kDt * float(f)); });
    const glm::vec3 camera = start + velocity * (kDt * 119);
    const auto drops = sim.readDrops();
    checkPool(sim, drops, "camera moving");
    expectUniform(sim, drops, camera, (GetParam() + " camera moving 40 m/s, 2 s").c_str());
  }
}

// Faster than a cluster per frame (20 m per frame, cells of 16 m), and teleports by 1 km
// horizontally and vertically: the next frame is uniform, inside the 3x3 area and the column.
TEST_P(RainSimulationTest, TeleportsAndFastCamerasKeepTheDistribution) {
  const RainSettings s{.drops = 36000};
  const glm::vec3 start(5, 2, -3);
  {
    RainSimulation sim(*device_, s, start);
    Rig rig(*device_);
    const glm::vec3 step(20, 0, 7);
    rig.run(sim, 30, kDt, [&](int f) { return start + step * float(f); });
    const auto drops = sim.readDrops();
    checkPool(sim, drops, "fast camera");
    expectUniform(sim, drops, start + step * 29.0f, (GetParam() + " camera 20 m per frame").c_str());
  }
  for (const glm::vec3 jump : {glm::vec3(1000, 0, -1000), glm::vec3(0, 1000, 0), glm::vec3(0, -1000, 0)}) {
    RainSimulation sim(*device_, s, start);
    Rig rig(*device_);
    rig.run(sim, 30, kDt, start);
    rig.run(sim, 1, kDt, start + jump);
    const auto drops = sim.readDrops();
    EXPECT_EQ(checkPool(sim, drops, "teleport"), sim.dropCount()) << "after a teleport every drop is in the new column";
    char when[128];
    std::snprintf(when, sizeof when, "%s teleport by (%.0f, %.0f, %.0f)", GetParam().c_str(), jump.x, jump.y, jump.z);
    expectUniform(sim, drops, start + jump, when);
  }
}

// ---------------------------------------------------------------------------------------------
// The rain map: the 3x3 area from above (as the Renderer builds it), a roof 3 m above the
// camera over the western half. No live drop is below it; under open sky there are drops at the
// same heights, as many as the density says.
TEST_P(RainSimulationTest, NoRainFallsUnderTheRainMapsRoof) {
  const RainSettings s{.drops = 36000};
  const glm::vec3 camera(8, 0, 8);
  const float roofY = camera.y + 3;
  const glm::vec2 centre = (glm::floor(glm::vec2(camera.x, camera.z) / s.clusterSize) + 0.5f) * s.clusterSize;
  const float top = camera.y + s.spawnHeight + 1, bottom = camera.y - s.killDepth - 1, half = 1.5f * s.clusterSize;
  const glm::mat4 view =
      glm::lookAt(glm::vec3(centre.x, top, centre.y), glm::vec3(centre.x, top - 1, centre.y), glm::vec3(0, 0, -1));
  const glm::mat4 mapViewProj = glm::orthoRH_ZO(-half, half, -half, half, 0.0f, top - bottom) * view;
  const glm::mat4 inverse = glm::inverse(mapViewProj);
  constexpr uint32_t kMap = 128;
  std::vector<float> texels(kMap * kMap, 1.0f);
  std::vector<bool> roof(kMap * kMap, false);
  for (uint32_t y = 0; y < kMap; ++y)
    for (uint32_t x = 0; x < kMap; ++x) {
      const glm::vec4 w = inverse * glm::vec4((x + 0.5f) / kMap * 2 - 1, (y + 0.5f) / kMap * 2 - 1, 0.5f, 1);
      if (w.x / w.w < centre.x) {
        const glm::vec4 c = mapViewProj * glm::vec4(w.x / w.w, roofY, w.z / w.w, 1);
        texels[y * kMap + x] = c.z / c.w;
        roof[y * kMap + x] = true;
      }
    }
  Rig rig(*device_);
  rig.rainMap = rig.depthTexture(kMap, kMap, texels, "rain map with a roof");
  rig.rainMapViewProj = mapViewProj;
  RainSimulation sim(*device_, s, camera);
  rig.run(sim, 60, kDt, camera);
  const uint32_t kills = sim.readCounters().rainMapKills;
  rig.run(sim, 60, kDt, camera);
  const auto drops = sim.readDrops();
  checkPool(sim, drops, "rain map");
  uint32_t underRoof = 0, openBelow = 0, roofAbove = 0;
  for (const Drop& d : drops) {
    if (d.velocityLife.w != 1.0f) continue;
    const glm::vec4 c = mapViewProj * glm::vec4(glm::vec3(d.positionSize), 1);
    const glm::vec2 t = (glm::vec2(c) / c.w * 0.5f + 0.5f) * float(kMap);
    const glm::vec2 f = t - glm::floor(t);
    if (t.x < 0 || t.y < 0 || t.x >= kMap || t.y >= kMap) continue;
    if (std::min({f.x, f.y, 1 - f.x, 1 - f.y}) < 0.01f) continue;  // on a texel border: either texel is right
    const uint32_t texel = uint32_t(t.y) * kMap + uint32_t(t.x);
    if (roof[texel] && c.z / c.w > texels[texel]) ++underRoof;
    if (roof[texel] && d.positionSize.y >= roofY) ++roofAbove;
    if (!roof[texel] && d.positionSize.y < roofY && d.positionSize.y >= camera.y - s.killDepth) ++openBelow;
  }
  // Open sky below the roof's height: half the 3x3 area, 8 of the column's 30 m.
  const double expected =
      double(sim.dropCount()) / 2 * (roofY - (camera.y - s.killDepth)) / (s.spawnHeight + s.killDepth);
  std::printf(
      "[ rain     ] %s: rain map: %u live drops under the roof, %u under open sky below its height (%.0f "
      "expected), %u above the roof, %u rain-map kills in frame 60\n",
      GetParam().c_str(), underRoof, openBelow, expected, roofAbove, kills);
  EXPECT_EQ(underRoof, 0u);
  EXPECT_NEAR(double(openBelow), expected, 0.1 * expected);
  EXPECT_GT(roofAbove, 0u);
  EXPECT_GT(kills, 0u);
}

// ---------------------------------------------------------------------------------------------
// The depth buffer: a camera 2 m above the ground plane y = -1, looking down the street; the
// ground's depth per texel is the ray's intersection with the plane (sky above the horizon).
TEST_P(RainSimulationTest, DropsCollideWithTheDepthBufferAndBounceOffIt) {
  // At thickness 0 the band is only each drop's own step |v| dt: a drop that crossed the
  // ground during the step must still be caught (no tunnelling through a thin surface).
  for (const float thickness : {0.2f, 0.0f}) {
    SCOPED_TRACE("collision thickness " + std::to_string(thickness));
    RainSettings s{.drops = 36000, .bounceCapacity = 16384};
    s.collisionThickness = thickness;
    const glm::vec3 eye(8, 1, 8);
    const float ground = -1;
    constexpr uint32_t kW = 128, kH = 64;
    Rig rig(*device_);
    glm::mat4 proj = glm::perspectiveRH_ZO(glm::radians(60.0f), float(kW) / kH, rig.nearPlane, rig.farPlane);
    proj[1][1] = -proj[1][1];  // NDC y = -1 is the top row
    rig.viewProj = proj * glm::lookAt(eye, eye + glm::vec3(0, -0.5f, -1), glm::vec3(0, 1, 0));
    rig.depthSize = {kW, kH};
    const glm::mat4 inverse = glm::inverse(rig.viewProj);
    std::vector<float> texels(kW * kH, 1.0f);
    for (uint32_t y = 0; y < kH; ++y)
      for (uint32_t x = 0; x < kW; ++x) {
        const glm::vec2 ndc((x + 0.5f) / kW * 2 - 1, (y + 0.5f) / kH * 2 - 1);
        const glm::vec4 a = inverse * glm::vec4(ndc, 0, 1), b = inverse * glm::vec4(ndc, 1, 1);
        const glm::vec3 p0 = glm::vec3(a) / a.w, p1 = glm::vec3(b) / b.w;
        const float t = (ground - p0.y) / (p1.y - p0.y);
        if (!(t > 0 && t < 1)) continue;
        const glm::vec4 c = rig.viewProj * glm::vec4(p0 + (p1 - p0) * t, 1);
        texels[y * kW + x] = c.z / c.w;
      }
    rig.depth = rig.depthTexture(kW, kH, texels, "ground depth");
    RainSimulation sim(*device_, s, eye);
    auto linear = [&](float z) {
      return rig.nearPlane * rig.farPlane / (rig.farPlane - z * (rig.farPlane - rig.nearPlane));
    };

    // Each frame's new bounces are slots [before.bounceHead, after.bounceHead) of the ring; the
    // bounce pass has moved them one step since rain_collide placed them, so where they were
    // spawned is p - v dt (the step is explicit in position).
    uint64_t hits = 0;
    RainCounters before{}, after{};
    uint32_t fresh = 0, offGround = 0, freshBad = 0;
    float worst = 0;
    for (int f = 0; f < 20; ++f) {
      before = sim.readCounters();
      rig.run(sim, 1, kDt, eye);
      after = sim.readCounters();
      hits += after.hits;
      EXPECT_EQ(after.bounceHead - before.bounceHead, after.hits * s.bouncesPerHit) << "frame " << f;
      const auto bounces = sim.readBounces();
      for (uint32_t h = before.bounceHead; h != after.bounceHead; ++h) {
        const Drop& b = bounces[h % s.bounceCapacity];
        const float spawnedY = b.positionSize.y - b.velocityLife.y * kDt;
        ++fresh;
        worst = std::max(worst, std::abs(spawnedY - ground));
        if (std::abs(spawnedY - ground) > 1e-3f) ++offGround;
        if (!(b.velocityLife.w > 0 && b.velocityLife.w <= s.bounceLife * 1.25f && b.positionSize.w > 0 &&
              b.velocityLife.y > 0))
          ++freshBad;
      }
    }
    const auto drops = sim.readDrops();
    const uint32_t alive = checkPool(sim, drops, "collision");
    uint32_t inBand = 0, hidden = 0, onScreen = 0;
    for (const Drop& d : drops) {
      if (d.velocityLife.w != 1.0f) continue;
      const glm::vec4 c = rig.viewProj * glm::vec4(glm::vec3(d.positionSize), 1);
      if (c.w <= 0) continue;
      const glm::vec3 ndc = glm::vec3(c) / c.w;
      if (!(std::abs(ndc.x) < 1 && std::abs(ndc.y) < 1 && ndc.z > 0 && ndc.z < 1)) continue;
      const glm::vec2 t = (glm::vec2(ndc) * 0.5f + 0.5f) * glm::vec2(kW, kH);
      const glm::vec2 fr = t - glm::floor(t);
      if (std::min({fr.x, fr.y, 1 - fr.x, 1 - fr.y}) < 0.01f) continue;  // on a texel border
      ++onScreen;
      const float surface = texels[uint32_t(t.y) * kW + uint32_t(t.x)];
      if (surface >= 1) continue;
      const float behind = linear(ndc.z) - linear(surface);
      const float thickness = std::max(s.collisionThickness, glm::length(glm::vec3(d.velocityLife)) * kDt);
      if (behind > 1e-3f && behind < thickness - 1e-3f) ++inBand;
      if (behind > thickness + 1e-3f) ++hidden;
    }
    const auto bounces = sim.readBounces();
    uint32_t bouncesAlive = 0;
    for (const Drop& b : bounces) bouncesAlive += b.velocityLife.w > 0;
    std::printf(
        "[ rain     ] %s: collision (thickness %.1f m): %llu hits in 20 frames (%u in the last), %u live drops on "
        "screen, %u in the "
        "band behind the ground, %u hidden farther behind; %u bounces alive, %u spawned in 20 frames, "
        "the farthest spawned %.5f m from the ground\n",
        GetParam().c_str(), thickness, (unsigned long long)hits, after.hits, onScreen, inBand, hidden, bouncesAlive,
        fresh, worst);
    EXPECT_GT(alive, 0u);
    EXPECT_GT(onScreen, 1000u);
    EXPECT_EQ(inBand, 0u) << "live drops within the collision band behind the surface";
    EXPECT_GT(hidden, 0u) << "drops far behind the ground are hidden by it, not hits";
    EXPECT_GT(hits, 0u);
    EXPECT_GT(fresh, 0u);
    EXPECT_EQ(offGround, 0u) << "bounces spawned off the surface";
    EXPECT_EQ(freshBad, 0u);
    EXPECT_GT(bouncesAlive, 0u);

    // After rain_spawn every drop is alive again: the dead ones (hit last frame) are respawned,
    // none lost and none twice (a frame of dt = 0 moves and kills nothing).
    const uint32_t dead = sim.dropCount() - alive;
    EXPECT_GT(dead, 0u);
    rig.run(sim, 1, 0.0f, eye);
    EXPECT_EQ(checkPool(sim, sim.readDrops(), "after spawn"), sim.dropCount());
    const RainCounters c = sim.readCounters();
    EXPECT_EQ(c.respawned, dead);
    EXPECT_EQ(c.hits, 0u);
  }
}

// ---------------------------------------------------------------------------------------------
// dt = 0: nothing moves, bit for bit, and nothing is counted, with a rain map and a depth buffer.
TEST_P(RainSimulationTest, ZeroTimeStepChangesNothing) {
  const glm::vec3 camera(8, 0, 8);
  RainSimulation sim(*device_, {.drops = 9000, .bounceCapacity = 1024, .wind = {5, 0}}, camera);
  Rig rig(*device_);
  const std::vector<float> mid(128 * 128, 0.5f), near(64 * 64, 0.2f);
  rig.rainMap = rig.depthTexture(128, 128, mid, "rain map");
  rig.rainMapViewProj = glm::orthoRH_ZO(-24.0f, 24.0f, -24.0f, 24.0f, 0.0f, 40.0f) *
                        glm::lookAt(glm::vec3(8, 26, 8), glm::vec3(8, 25, 8), glm::vec3(0, 0, -1));
  rig.depth = rig.depthTexture(64, 64, near, "depth");
  rig.viewProj = glm::perspectiveRH_ZO(1.0f, 1.0f, rig.nearPlane, rig.farPlane) *
                 glm::lookAt(camera, camera + glm::vec3(0, 0, -1), glm::vec3(0, 1, 0));
  rig.depthSize = {64, 64};
  const auto initial = sim.readDrops();
  rig.run(sim, 5, 0.0f, camera);
  const auto drops = sim.readDrops();
  EXPECT_EQ(checkPool(sim, drops, "dt = 0"), sim.dropCount());
  ASSERT_EQ(drops.size(), initial.size());
  EXPECT_EQ(std::memcmp(drops.data(), initial.data(), drops.size() * sizeof(Drop)), 0) << "a drop changed at dt = 0";
  const RainCounters c = sim.readCounters();
  EXPECT_EQ(c.hits + c.rainMapKills + c.respawned + c.bounceHead, 0u);
  EXPECT_EQ(sim.uniforms().wind.w, 0.0f);
}

// A 1 s hitch is simulated as maxDt; and with maxDt = 1 s, one implicit step of 1 s is still
// stable. No NaN, and no drop faster than its terminal velocity with the wind (plus 1%).
TEST_P(RainSimulationTest, HitchesAndExtremeWindStayBounded) {
  const glm::vec3 camera(8, 0, 8);
  for (const auto& [maxDt, wind] : std::vector<std::pair<float, glm::vec2>>{
           {1.0f / 15, {4, 0}}, {1.0f, {4, 0}}, {1.0f / 15, {40, 0}}, {1.0f, {0, -40}}}) {
    RainSettings s{.drops = 36000, .bounceCapacity = 0, .dropMinMm = 0.1f, .dropMaxMm = 6.0f, .wind = wind};
    s.maxDt = maxDt;
    RainSimulation sim(*device_, s, camera);
    Rig rig(*device_);
    rig.run(sim, 30, kDt, camera);
    rig.run(sim, 1, 1.0f, camera);  // the hitch
    EXPECT_FLOAT_EQ(sim.uniforms().wind.w, std::min(1.0f, maxDt));
    rig.run(sim, 30, kDt, camera);
    const auto drops = sim.readDrops();
    checkPool(sim, drops, "hitch");
    uint32_t fast = 0;
    double worst = 0;
    for (const Drop& d : drops) {
      if (d.velocityLife.w != 1.0f) continue;
      const double mm = d.positionSize.w * 1e3;
      const double vt = mm >= 0.6 ? atlas(mm) : 0.27 + (atlas(0.6) - 0.27) * std::clamp((mm - 0.1) / 0.5, 0.0, 1.0);
      const double bound = std::hypot(vt, double(glm::length(wind)));
      const double speed = glm::length(glm::vec3(d.velocityLife));
      worst = std::max(worst, speed / bound);
      if (speed > 1.01 * bound + 0.01) ++fast;
    }
    EXPECT_EQ(fast, 0u) << "maxDt " << maxDt << ", wind " << glm::length(wind) << " m/s: drops beyond terminal + wind";
    char when[128];
    std::snprintf(when, sizeof when, "%s hitch (max dt %.3f s), wind %.0f m/s", GetParam().c_str(), maxDt,
                  glm::length(wind));
    expectUniform(sim, drops, camera, when);
    std::printf("[ rain     ] %s: fastest drop / (terminal + wind) = %.4f\n", when, worst);
  }
}

// No drops: nothing is scheduled, nothing is read, nothing fails.
TEST_P(RainSimulationTest, NoDropsRecordsNoWork) {
  RainSimulation sim(*device_, {.drops = 8, .bounceCapacity = 64}, glm::vec3(0));  // 8 < 9: no drop per cluster
  EXPECT_EQ(sim.dropCount(), 0u);
  Rig rig(*device_);
  rig.run(sim, 3, kDt, glm::vec3(0));
  EXPECT_TRUE(rig.scheduled.empty());
  EXPECT_TRUE(sim.readDrops().empty());
  const RainCounters c = sim.readCounters();
  EXPECT_EQ(c.hits + c.rainMapKills + c.respawned + c.bounceHead, 0u);
  for (const Drop& b : sim.readBounces()) EXPECT_EQ(b.velocityLife.w, 0.0f);
}

void expectError(const std::function<void()>& f, const std::vector<std::string>& words) {
  try {
    f();
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    for (const auto& w : words) EXPECT_NE(std::string(e.what()).find(w), std::string::npos) << e.what();
  }
}

TEST_P(RainSimulationTest, BadSettingsAreErrorsNamingTheKey) {
  const rhi::Limits& l = device_->caps().limits;
  const uint64_t limit = l.maxBufferSize ? std::min(l.maxStorageBufferRange, l.maxBufferSize) : l.maxStorageBufferRange;
  const uint64_t tooMany = std::min<uint64_t>(limit / sizeof(Drop) + 9, UINT32_MAX);
  expectError([&] { RainSimulation(*device_, {.drops = uint32_t(tooMany)}, glm::vec3(0)); },
              {"rain.max_drops", std::to_string(limit)});
  expectError([&] { RainSimulation(*device_, {.drops = 900, .dropMinMm = 0.05f}, glm::vec3(0)); },
              {"rain.drop_min_mm"});
  expectError([&] { RainSimulation(*device_, {.drops = 900, .dropMaxMm = 7.0f}, glm::vec3(0)); }, {"rain.drop_max_mm"});
  expectError([&] { RainSimulation(*device_, {.drops = 900, .dropMinMm = 3, .dropMaxMm = 2}, glm::vec3(0)); },
              {"rain.drop_min_mm", "rain.drop_max_mm"});
  expectError([&] { RainSimulation(*device_, {.drops = 900, .intensity = -0.5f}, glm::vec3(0)); }, {"rain.intensity"});
  expectError([&] { RainSimulation(*device_, {.drops = 900, .intensity = NAN}, glm::vec3(0)); }, {"rain.intensity"});
  RainSimulation sim(*device_, {.drops = 900}, glm::vec3(0));
  expectError([&] { sim.beginFrame(glm::mat4(1), glm::vec3(0), 0.1f, 100, {1, 1}, glm::mat4(1), -1); }, {"time step"});
  expectError([&] { sim.beginFrame(glm::mat4(1), glm::vec3(0), 0.1f, 100, {1, 1}, glm::mat4(1), NAN); }, {"time step"});
}

// Devices without compute or storage buffers (opengl33): the simulation names what is missing.
class RainCapabilityTest : public ::testing::TestWithParam<std::string> {};
TEST_P(RainCapabilityTest, ADeviceWithoutComputeIsAnErrorNamingTheCapability) {
  auto d = device(GetParam());
  if (hasCompute(*d)) GTEST_SKIP() << GetParam() << " has compute and storage buffers";
  expectError([&] { RainSimulation(*d, {.drops = 900}, glm::vec3(0)); },
              {d->caps().compute ? "storage buffers" : "compute"});
}

std::string paramName(const ::testing::TestParamInfo<std::string>& info) { return info.param + "_"; }
INSTANTIATE_TEST_SUITE_P(Backends, RainSimulationTest, ::testing::ValuesIn(builtinBackends()), paramName);
INSTANTIATE_TEST_SUITE_P(Backends, RainCapabilityTest, ::testing::ValuesIn(builtinBackends()), paramName);

}  // namespace
}  // namespace squall::techniques::rain
