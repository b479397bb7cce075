// The GPU rain simulation on every backend built in, against what the physics and the
// statistics of the case say (never against another backend):
//   - drops started at rest follow dragStep's integration scheme (rain_common.glsl, computed
//     here in double) to within float rounding: to Atlas et al.'s terminal velocity per drop
//     size, and to the wind; drops that start at their terminal velocity stay on it;
//   - live drops uniform over a 4x4 grid of each cluster's cell and over the column's height
//     (Pearson's chi-square, both tails), each case in several independent draws (seeds), and
//     the distribution of each test's p-values uniform (Kolmogorov-Smirnov), with the camera
//     still, moving, faster than a cluster per frame, and teleported by 1 km; drops killed by
//     collisions with a depth buffer respawned uniformly over their cell, wherever they died;
//   - the statistics' own controls: clumped, too regular and weakly biased drops (drawn on the
//     host, or placed by the collisions) are rejected by the same checks, uniform ones accepted;
//   - no live drop under a roof of the rain map, drops under open sky at the same height;
//   - no live drop within the collision band behind a depth-buffer surface, hits, and bounce
//     drops spawned on the surface;
//   - hard cases: dt = 0, a 1 s hitch, 40 m/s wind, no drops, too many drops, bad sizes and
//     intensity; and in every test no NaN and no drop lost from the pool.
// The Vulkan validation layer and GL debug output are on; any message fails the test.
#include <squall/techniques/rain.h>
#include <squall/test/device.h>

#include <gtest/gtest-spi.h>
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
#include <random>

namespace squall::techniques::rain {
namespace {

constexpr float kDt = 1.0f / 60;
constexpr double kGravity = 9.81;  // m/s^2, rain_common.glsl's kGravity

// Terminal velocity of a raindrop of D mm, in m/s: Atlas, Srivastava & Sekhon (1973) from 0.6 mm,
// linear below it down to 0.27 m/s at 0.1 mm (Gunn & Kinzer 1949): the physics that
// rain_common.glsl's terminalVelocity implements.
double atlas(double mm) { return 9.65 - 10.3 * std::exp(-0.6 * mm); }
double terminalVelocity(double mm) {
  return mm >= 0.6 ? atlas(mm) : 0.27 + (atlas(0.6) - 0.27) * std::clamp((mm - 0.1) / 0.5, 0.0, 1.0);
}

// One step of dragStep's scheme (rain_common.glsl), in double: gravity, and quadratic drag toward
// vt implicit in the drag, v_rel' = (v_rel + g dt) / (1 + k |v_rel| dt), k = g / vt^2 (times
// kScale, for the control that a wrong drag constant would be seen).
glm::dvec3 dragStep(glm::dvec3 v, glm::dvec3 wind, double vt, double dt, double kScale = 1) {
  const double k = kScale * kGravity / (vt * vt);
  const glm::dvec3 rel = v - wind;
  return (rel + glm::dvec3(0, -kGravity * dt, 0)) / (1 + k * glm::length(rel) * dt) + wind;
}

// How far float rounding can take a drop's velocity from the scheme's exact one, for a drop of
// terminal velocity vt and speed about `speed`, in steps of at least dt. Each float step is the
// exact step plus its rounding errors: about 12 operations in dragStep (the subtraction, length,
// products, sums and the division), each within 2.5 ulps on a Vulkan device (the precision the
// specification allows division and sqrt; Mesa and the cpu backend round correctly), so at most
// kRoundings = 32 ulps (u = 2^-24) of the speed. A step carries an earlier error e on as at most
// e: along the fall its derivative is (1 - a^2) / (1 + k w dt)^2 with a = g dt / vt, within
// [0, 1] for a <= 1 (every step here that starts off the terminal velocity), and near the
// terminal velocity it shrinks e to e (1 - a) / (1 + a) along the fall and to e / (1 + a) across
// it. So the errors of all steps sum to at most kRoundings u speed (1 + a) / a (a geometric
// series of ratio 1 / (1 + a)), plus kRoundings u speed once more for vt itself (its float exp
// and the diameter's rounding) and the last step.
constexpr double kRoundings = 32, kUlp = 1.0 / (1 << 24);
double roundingBound(double speed, double vt, double dt) {
  const double a = kGravity * dt / vt;
  return kRoundings * kUlp * speed * (1 + (1 + a) / a);
}

test::TestDevice device(const std::string& backend) { return test::validatedDevice(backend); }

bool hasCompute(const rhi::Device& d) { return d.caps().compute && d.caps().storageBuffers; }

// The cell of cluster k for a camera (the same rule as clusterCellOrigin in rain_common.glsl).
glm::vec2 cellOrigin(uint32_t k, glm::vec3 camera, float size) {
  const glm::ivec2 camCell(int(std::floor(camera.x / size)), int(std::floor(camera.z / size)));
  const glm::ivec2 slot(int(k % 3), int(k / 3)), first = camCell - 1;
  const glm::ivec2 cell = first + ((slot - first) % 3 + 3) % 3;
  return glm::vec2(cell) * size;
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

// ---- Statistics --------------------------------------------------------------------------------
// Uniformity is tested by Pearson's chi-square in both tails: above the upper critical value
// the drops are clumped (their density is not flat), below the lower one they are too regular
// to be independent draws (a stratified or lattice spawn, draws reused). Each snapshot of the
// simulation is one draw with its own seed (RainSettings::seed), so that no draw is tested
// twice and the p-values of a test are independent; their distribution is then tested too
// (Kolmogorov-Smirnov against uniform), which sees a bias too weak for any one draw, such as
// statistics that all sit above the null mean.
//
// Levels: each chi-square test at kAlphaDraw = 1e-6 (5e-7 a tail), each KS test at kAlphaKs =
// 1e-6. A run makes kSeeds (3) x 11 snapshots x 2 statistics = 66 chi-square tests of the
// simulation (LiveDrops... 3 snapshots, Teleports... 4, Hitches... 4), 12 of respawns, 2 of the
// host's uniform control, and 3 + 1 + 1 KS tests: 85 tests that a correct simulation passes, so
// it fails the suite by chance with probability at most 8.5e-5 (Bonferroni's inequality, which
// needs no independence). The controls that must be rejected are rejected by margins that make
// a miss far less likely (each says by how much). The backends count once: they run the same
// seeds and make the same drops (to rounding), so a chance failure is the same on all of them.
//
// The seeds are fixed so that a run is reproducible and a failure can be rerun and debugged.
// The outcome of a run is then deterministic, and 8.5e-5 is the probability that a correct
// change that redraws the random streams (another hash, drop count or order of draws) fails.
constexpr double kAlphaDraw = 1e-6, kAlphaKs = 1e-6;
constexpr uint32_t kSeeds = 3;
// The seed of draw s of a test's snapshot j: first + j kSeeds + s, each test its own range.
uint32_t seedOf(uint32_t first, uint32_t snapshot, uint32_t s) { return first + snapshot * kSeeds + s; }

// The tails of the chi-square distribution with `dof` degrees of freedom at x2, P(X <= x2) and
// P(X >= x2): the regularized incomplete gamma functions P(dof / 2, x2 / 2) and Q = 1 - P, each
// computed directly where it is the smaller, so that tails down to 1e-300 keep their digits.
// Numerical Recipes, 3rd ed. (Press et al. 2007), section 6.2: the series (6.2.5) for
// x < a + 1, the continued fraction (6.2.7) by Lentz's method otherwise. Checked against
// published critical values by RainStatistics.ChiSquareTailsMatchPublishedValues.
struct Tails {
  double lower, upper;
};
Tails chiSquareTails(double x2, double dof) {
  const double a = dof / 2, x = x2 / 2;
  if (x <= 0) return {0, 1};
  const double front = std::exp(a * std::log(x) - x - std::lgamma(a));
  if (x < a + 1) {
    double term = 1 / a, sum = term;
    for (int n = 1; n < 10000 && term > 1e-16 * sum; ++n) sum += term *= x / (a + n);
    return {front * sum, 1 - front * sum};
  }
  constexpr double kTiny = 1e-300;
  double b = x + 1 - a, c = 1 / kTiny, d = 1 / b, h = d;
  for (int i = 1; i < 10000; ++i) {
    const double an = -i * (i - a);
    b += 2;
    d = an * d + b;
    if (std::abs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1 / d;
    h *= d * c;
    if (std::abs(d * c - 1) < 1e-15) break;
  }
  return {1 - front * h, front * h};
}

// Pearson's chi-square of counts against their mean (0 for no counts).
double chiSquare(const std::vector<double>& observed) {
  const double total = std::accumulate(observed.begin(), observed.end(), 0.0);
  const double expected = total / double(observed.size());
  double x2 = 0;
  for (double o : observed) x2 += (o - expected) * (o - expected) / expected;
  return total > 0 ? x2 : 0.0;
}

// Live drops per 4x4 grid cell of each cluster's cell and per tenth of the column's height.
// Each cluster's grid is tested against that cluster's own count of live drops: given the
// counts the grid's numbers are multinomial, and the sum over the clusters with drops is
// chi-square with 15 degrees of freedom each (135 for nine). The clusters' counts themselves
// test nothing: drops belong to clusters by index and rain_spawn restarts every dead drop in
// the frame it died, so each cluster always holds exactly its share.
struct Uniformity {
  double grid = 0, gridDof = 0, height = 0;
  uint32_t outside = 0, outOfColumn = 0;  // live drops outside their cluster's cell, the column
};
Uniformity measureUniformity(const RainSettings& s, const std::vector<Drop>& drops, glm::vec3 camera) {
  const uint32_t K = s.drops / 9;
  std::vector<double> height(10, 0);
  std::vector<std::vector<double>> grid(9, std::vector<double>(16, 0));
  const float bottom = camera.y - s.killDepth, top = camera.y + s.spawnHeight;
  Uniformity u;
  for (uint32_t i = 0; i < drops.size(); ++i) {
    const Drop& d = drops[i];
    if (d.velocityLife.w != 1.0f) continue;
    const uint32_t k = i / K;
    const glm::vec2 local =
        (glm::vec2(d.positionSize.x, d.positionSize.z) - cellOrigin(k, camera, s.clusterSize)) / s.clusterSize;
    if (!(local.x >= -1e-4f && local.x <= 1 + 1e-4f && local.y >= -1e-4f && local.y <= 1 + 1e-4f)) {
      ++u.outside;
      continue;
    }
    // Spawned drops may be up to one step above the top; only drops in the column are counted.
    const float h = (d.positionSize.y - bottom) / (top - bottom);
    if (!(h >= -1e-4f && h <= 1.05f)) ++u.outOfColumn;
    grid[k][std::min(3, int(local.y * 4)) * 4 + std::min(3, int(local.x * 4))] += 1;
    if (h >= 0 && h < 1) height[std::min(9, int(h * 10))] += 1;
  }
  for (const auto& cell : grid)
    if (std::accumulate(cell.begin(), cell.end(), 0.0) > 0) {
      u.grid += chiSquare(cell);
      u.gridDof += 15;
    }
  u.height = chiSquare(height);
  return u;
}

// Both tails of a statistic at kAlphaDraw. Appends its upper-tail p-value to `pValues` (uniform
// on [0, 1] for a correct simulation: the KS test's input).
void expectBothTails(const std::string& when, const char* what, double x2, double dof, std::vector<double>& pValues) {
  const Tails t = chiSquareTails(x2, dof);
  EXPECT_GE(t.lower, kAlphaDraw / 2) << when << ": " << what
                                     << " too regular for independent uniform drops: chi-square " << x2 << " with "
                                     << dof << " degrees of freedom, P(X <= x) = " << t.lower;
  EXPECT_GE(t.upper, kAlphaDraw / 2) << when << ": " << what << " clumped, not uniform: chi-square " << x2 << " with "
                                     << dof << " degrees of freedom, P(X >= x) = " << t.upper;
  pValues.push_back(t.upper);
}

// Every live drop inside its cluster's cell (so inside the 3x3 area) and in the column, and
// uniform over the cells' 4x4 grids and (for Over::CellsAndHeight) over the column's height.
enum class Over { CellsAndHeight, Cells };
void expectUniform(const RainSettings& s, const std::vector<Drop>& drops, glm::vec3 camera, const std::string& when,
                   std::vector<double>& pValues, Over over = Over::CellsAndHeight) {
  const Uniformity u = measureUniformity(s, drops, camera);
  EXPECT_EQ(u.outside, 0u) << when << ": live drops outside their cluster's cell";
  EXPECT_EQ(u.outOfColumn, 0u) << when << ": live drops outside the column";
  expectBothTails(when, "the 4x4 grids of the cells", u.grid, u.gridDof, pValues);
  const Tails g = chiSquareTails(u.grid, u.gridDof), h = chiSquareTails(u.height, 9);
  if (over == Over::Cells) {
    std::printf("[ rain     ] %s: 4x4 grids %.1f (%.0f dof; P(X <= x) %.3f, P(X >= x) %.3f)\n", when.c_str(), u.grid,
                u.gridDof, g.lower, g.upper);
    return;
  }
  expectBothTails(when, "the 10 height bins", u.height, 9, pValues);
  std::printf(
      "[ rain     ] %s: 4x4 grids %.1f (%.0f dof; P(X <= x) %.3f, P(X >= x) %.3f), height %.2f (9 dof; %.3f, "
      "%.3f)\n",
      when.c_str(), u.grid, u.gridDof, g.lower, g.upper, u.height, h.lower, h.upper);
}

// The p-values of a test's draws against the uniform distribution: the Kolmogorov-Smirnov
// statistic D = sup |F_n(p) - p|, whose tail is bounded for every n by the Dvoretzky-Kiefer-
// Wolfowitz inequality with Massart's constant, P(D > d) <= 2 exp(-2 n d^2) (P. Massart, Ann.
// Probab. 18 (1990) 1269-1283). Rejecting where that bound is below kAlphaKs fails a correct
// simulation with probability at most kAlphaKs (the exact distribution would reject a little
// more: the bound is the conservative side).
void expectUniformPValues(std::vector<double> p, const std::string& when) {
  std::sort(p.begin(), p.end());
  const double n = double(p.size());
  double d = 0;
  for (size_t i = 0; i < p.size(); ++i) d = std::max({d, double(i + 1) / n - p[i], p[i] - double(i) / n});
  const double bound = std::min(1.0, 2 * std::exp(-2 * n * d * d));
  const double critical = std::sqrt(std::log(2 / kAlphaKs) / (2 * n));
  EXPECT_GE(bound, kAlphaKs) << when << ": the " << p.size()
                             << " p-values are not uniform: Kolmogorov-Smirnov D = " << d << ", P(D >= d) <= " << bound
                             << " (critical D " << critical << " at " << kAlphaKs << ")";
  std::printf("[ rain     ] %s: %zu p-values, Kolmogorov-Smirnov D = %.3f (critical %.3f at %g; P(D >= d) <= %.2g)\n",
              when.c_str(), p.size(), d, critical, kAlphaKs, bound);
}

// A control runs the very check that a test makes on a sample the check must reject, with the
// check's failures intercepted, and expects them: each of `failures` in one of their messages
// (which are printed: the log shows how the check fails).
void expectRejected(const std::function<void()>& check, const std::vector<std::string>& failures, const char* control) {
  ::testing::TestPartResultArray results;
  {
    ::testing::ScopedFakeTestPartResultReporter intercept(
        ::testing::ScopedFakeTestPartResultReporter::INTERCEPT_ONLY_CURRENT_THREAD, &results);
    check();
  }
  std::vector<std::string> messages;
  for (int i = 0; i < results.size(); ++i) {
    std::string m = results.GetTestPartResult(i).message();
    std::replace(m.begin(), m.end(), '\n', ' ');
    std::printf("[ control  ] %s: rejected, as it must be: %s\n", control, m.c_str());
    messages.push_back(m);
  }
  EXPECT_FALSE(messages.empty()) << control << ": accepted; the check cannot fail";
  for (const std::string& f : failures)
    EXPECT_TRUE(std::any_of(messages.begin(), messages.end(),
                            [&](const std::string& m) { return m.find(f) != std::string::npos; }))
        << control << ": no failure says \"" << f << "\"";
}

// Uniform doubles in [0, 1) from std::mt19937_64, whose output the C++ standard specifies: the
// host's draws are the same on every platform.
struct Uniform01 {
  std::mt19937_64 bits;
  double operator()() { return double(bits() >> 11) * 0x1p-53; }
};

// Drops made on the host for the statistics' controls: s.drops / 9 in each cluster's cell,
// drop j of cluster k at place(k, j) in [0, 1)^3 (x and z across the cell, y up the column).
std::vector<Drop> hostDrops(const RainSettings& s, glm::vec3 camera,
                            const std::function<glm::dvec3(uint32_t, uint32_t)>& place) {
  const uint32_t K = s.drops / 9;
  std::vector<Drop> drops(9 * K);
  const float bottom = camera.y - s.killDepth, height = s.spawnHeight + s.killDepth;
  for (uint32_t k = 0; k < 9; ++k) {
    const glm::vec2 origin = cellOrigin(k, camera, s.clusterSize);
    for (uint32_t j = 0; j < K; ++j) {
      const glm::dvec3 q = place(k, j);
      drops[k * K + j] = {glm::vec4(origin.x + s.clusterSize * float(q.x), bottom + height * float(q.y),
                                    origin.y + s.clusterSize * float(q.z), 1e-3f),
                          glm::vec4(0, -4, 0, 1)};
    }
  }
  return drops;
}

// "<backend> <what> (seed s)": the name of one draw in the log and in failures.
std::string draw(const std::string& backend, const std::string& what, uint32_t seed) {
  return backend + " " + what + " (seed " + std::to_string(seed) + ")";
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
// Drops of one size started at rest follow dragStep's scheme, computed here in double, to within
// float rounding (roundingBound: from 5e-5 of the speed at 1 mm to 1.1e-4 at 5 mm), and
// so reach Atlas' terminal velocity as the scheme does: near vt each step shrinks the relative
// error by (1 - a) / (1 + a), a = g dt / vt, as the continuous fall's exp(-2 g dt / vt) does,
// which leaves 4.4e-5 of vt after 5 s at 5 mm. With wind, the horizontal velocity approaches the
// wind's by 1 / (1 + k |v_rel| dt) a step. A drag constant 1% off moves the terminal velocity by
// 0.5%: 40 times the tolerance or more (checked below, on the scheme). The column is 400 m high
// so that no drop leaves it in 5 s.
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
    const int frames = 300;  // 5 s
    rig.run(sim, frames, kDt, camera, 60);
    drops = sim.readDrops();
    ASSERT_EQ(checkPool(sim, drops, "after 5 s"), sim.dropCount()) << "a drop died in the column";

    const double vt = terminalVelocity(mm);
    const glm::dvec3 w(wind.x, 0, wind.y);
    glm::dvec3 expected(0), offByOnePercent(0);
    for (int f = 0; f < frames; ++f) {
      expected = dragStep(expected, w, vt, kDt);
      offByOnePercent = dragStep(offByOnePercent, w, vt, kDt, 1.01);
    }
    const double tolerance = roundingBound(glm::length(expected), vt, kDt);
    // The control: the bound sees a drag constant 1% off.
    EXPECT_GT(glm::length(offByOnePercent - expected), 10 * tolerance) << mm << " mm: a 1% drag error would pass";
    double worst = 0;
    for (const Drop& d : drops) worst = std::max(worst, glm::length(glm::dvec3(glm::vec3(d.velocityLife)) - expected));
    EXPECT_LE(worst, tolerance) << mm << " mm, wind (" << wind.x << ", " << wind.y << "): the scheme gives ("
                                << expected.x << ", " << expected.y << ", " << expected.z << ") m/s after 5 s";
    // The scheme itself converges: 5 s from rest leave it within 1e-4 of Atlas' velocity.
    const double residual = std::abs(-expected.y - vt) / vt;
    EXPECT_LT(residual, 1e-4) << mm << " mm";
    std::printf(
        "[ rain     ] %s: %.0f mm from rest, 5 s at 60 Hz: fall speed %.6f m/s (the scheme %.6f, %.2e from Atlas' "
        "%.6f); wind (%.0f, %.0f): horizontal error %.2e m/s (the scheme %.2e); worst distance from the scheme "
        "%.2e m/s (rounding bound %.2e; a 1%% drag error: %.2e)\n",
        GetParam().c_str(), mm, -drops[0].velocityLife.y, -expected.y, residual, vt, wind.x, wind.y,
        glm::length(glm::vec2(drops[0].velocityLife.x, drops[0].velocityLife.z) - wind),
        glm::length(glm::dvec2(expected.x, expected.z) - glm::dvec2(w.x, w.z)), worst, tolerance,
        glm::length(offByOnePercent - expected));
  }
}

// ---------------------------------------------------------------------------------------------
// Uniformity, camera still and moving: kSeeds draws of each snapshot (the initial drops; after
// 2 s at 60 Hz with the camera still; after 2 s moving), each its own simulation and seed.
// 36k drops: 250 per grid cell expected.
TEST_P(RainSimulationTest, LiveDropsStayUniformOverTheirCellsAndHeight) {
  std::vector<double> pValues;
  for (uint32_t s = 0; s < kSeeds; ++s) {
    const glm::vec3 camera(5, 2, -3);
    {
      const RainSettings st{.drops = 36000, .wind = {3, 1}, .seed = seedOf(1, 0, s)};
      RainSimulation sim(*device_, st, camera);
      expectUniform(st, sim.readDrops(), camera, draw(GetParam(), "initial", st.seed), pValues);
    }
    {
      const RainSettings st{.drops = 36000, .wind = {3, 1}, .seed = seedOf(1, 1, s)};
      RainSimulation sim(*device_, st, camera);
      Rig rig(*device_);
      rig.run(sim, 120, kDt, camera);
      const auto drops = sim.readDrops();
      checkPool(sim, drops, "camera still");
      expectUniform(st, drops, camera, draw(GetParam(), "camera still, 2 s", st.seed), pValues);
    }
    {
      // 40 m/s along a diagonal: five cells in 2 s, clusters handed over at every border.
      const RainSettings st{.drops = 36000, .wind = {3, 1}, .seed = seedOf(1, 2, s)};
      const glm::vec3 start(5, 2, -3), velocity(40, 0, -25);
      RainSimulation sim(*device_, st, start);
      Rig rig(*device_);
      rig.run(sim, 120, kDt, [&](int f) { return start + velocity * (kDt * float(f)); });
      const glm::vec3 end = start + velocity * (kDt * 119);
      const auto drops = sim.readDrops();
      checkPool(sim, drops, "camera moving");
      expectUniform(st, drops, end, draw(GetParam(), "camera moving 40 m/s, 2 s", st.seed), pValues);
    }
  }
  expectUniformPValues(pValues, GetParam() + " live drops");
}

// Faster than a cluster per frame (20 m per frame, cells of 16 m), and teleports by 1 km
// horizontally and vertically: the next frame is uniform, inside the 3x3 area and the column.
// kSeeds draws of each, each its own simulation and seed.
TEST_P(RainSimulationTest, TeleportsAndFastCamerasKeepTheDistribution) {
  const glm::vec3 start(5, 2, -3);
  std::vector<double> pValues;
  for (uint32_t s = 0; s < kSeeds; ++s) {
    {
      const RainSettings st{.drops = 36000, .seed = seedOf(10, 0, s)};
      RainSimulation sim(*device_, st, start);
      Rig rig(*device_);
      const glm::vec3 step(20, 0, 7);
      rig.run(sim, 30, kDt, [&](int f) { return start + step * float(f); });
      const auto drops = sim.readDrops();
      checkPool(sim, drops, "fast camera");
      expectUniform(st, drops, start + step * 29.0f, draw(GetParam(), "camera 20 m per frame", st.seed), pValues);
    }
    const glm::vec3 jumps[] = {glm::vec3(1000, 0, -1000), glm::vec3(0, 1000, 0), glm::vec3(0, -1000, 0)};
    for (uint32_t j = 0; j < 3; ++j) {
      const RainSettings st{.drops = 36000, .seed = seedOf(10, 1 + j, s)};
      RainSimulation sim(*device_, st, start);
      Rig rig(*device_);
      rig.run(sim, 30, kDt, start);
      rig.run(sim, 1, kDt, start + jumps[j]);
      const auto drops = sim.readDrops();
      EXPECT_EQ(checkPool(sim, drops, "teleport"), sim.dropCount())
          << "after a teleport every drop is in the new column";
      char what[64];
      std::snprintf(what, sizeof what, "teleport by (%.0f, %.0f, %.0f)", jumps[j].x, jumps[j].y, jumps[j].z);
      expectUniform(st, drops, start + jumps[j], draw(GetParam(), what, st.seed), pValues);
    }
  }
  expectUniformPValues(pValues, GetParam() + " fast cameras and teleports");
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

// Collisions kill drops where the depth buffer has a surface, not uniformly; rain_spawn must
// still restart each over its cluster's whole cell, uniformly. The view is from 1 km above the
// 3x3 area (rays within 1.5 degrees of the vertical), the surface a plane 0.5 m below the top of
// the column over three quarters of every cell (all but where x and z are both in the upper
// half of the cell), sky elsewhere, and the collision band the whole column: one frame kills every
// drop under the surface, and a frame of dt = 0 respawns exactly those (nothing else moves or
// dies). Their new places must pass the 4x4 grids' test, in each of 12 draws (seeds 34-45), and
// the 12 p-values the KS test: a spawn whose density across the cell is 10% off would have the
// grids' chi-square of noncentrality 26550 x 0.3125 x 0.1^2 = 83: p-values of about 1e-5. The
// control: the places of death, what a spawn that kept a drop's place would give, must fail.
TEST_P(RainSimulationTest, DropsKilledByCollisionsRespawnUniformlyOverTheirCell) {
  const glm::vec3 camera(5, 2, -3);
  const float size = RainSettings{}.clusterSize, surfaceY = camera.y + RainSettings{}.spawnHeight - 0.5f;
  const glm::vec2 centre = (glm::floor(glm::vec2(camera.x, camera.z) / size) + 0.5f) * size;
  constexpr float kAbove = 1000;       // the eye above the surface
  const float half = 1.5f * size + 2;  // the 3x3 area and a margin, at the surface
  constexpr float kNear = 900, kFar = 1100;
  const glm::vec3 eye(centre.x, surfaceY + kAbove, centre.y);
  const glm::mat4 viewProj = glm::perspectiveRH_ZO(2 * std::atan(half / kAbove), 1.0f, kNear, kFar) *
                             glm::lookAt(eye, eye - glm::vec3(0, 1, 0), glm::vec3(0, 0, -1));
  const glm::mat4 inverse = glm::inverse(viewProj);
  constexpr uint32_t kW = 256;
  std::vector<float> texels(kW * kW, 1.0f);
  for (uint32_t y = 0; y < kW; ++y)
    for (uint32_t x = 0; x < kW; ++x) {
      const glm::vec2 ndc((x + 0.5f) / kW * 2 - 1, (y + 0.5f) / kW * 2 - 1);
      const glm::vec4 a = inverse * glm::vec4(ndc, 0, 1), b = inverse * glm::vec4(ndc, 1, 1);
      const glm::vec3 p0 = glm::vec3(a) / a.w, p1 = glm::vec3(b) / b.w;
      const glm::vec3 p = p0 + (p1 - p0) * ((surfaceY - p0.y) / (p1.y - p0.y));
      const glm::vec2 local = glm::fract(glm::vec2(p.x, p.z) / size);
      if (local.x >= 0.5f && local.y >= 0.5f) continue;
      const glm::vec4 c = viewProj * glm::vec4(p, 1);
      texels[y * kW + x] = c.z / c.w;
    }

  std::vector<double> pValues, scratch;
  constexpr uint32_t kDraws = 12, kFirstSeed = 34;
  for (uint32_t s = 0; s < kDraws; ++s) {
    RainSettings st{.drops = 36000, .collisionThickness = 40, .seed = kFirstSeed + s};
    RainSimulation sim(*device_, st, camera);
    Rig rig(*device_);
    rig.viewProj = viewProj;
    rig.nearPlane = kNear;
    rig.farPlane = kFar;
    rig.depthSize = {kW, kW};
    rig.depth = rig.depthTexture(kW, kW, texels, "three quarters of every cell");
    rig.run(sim, 1, kDt, camera);
    std::vector<Drop> died = sim.readDrops();
    const uint32_t dead = sim.dropCount() - checkPool(sim, died, "collisions");
    rig.run(sim, 1, 0.0f, camera);
    std::vector<Drop> respawned = sim.readDrops();
    EXPECT_EQ(checkPool(sim, respawned, "respawned"), sim.dropCount());
    EXPECT_EQ(sim.readCounters().respawned, dead);
    // Three quarters of the area, 29.5 of the column's 30 m: 26550 (the parallax of 1 km moves the
    // quarters by < 1 m, not their area); the binomial's sd is 83, so 10% is 32 of them.
    EXPECT_NEAR(double(dead), 36000 * 0.75 * 29.5 / 30, 2655);
    // Only the drops that died count: the rest, alive, are set dead for the statistics.
    for (uint32_t i = 0; i < sim.dropCount(); ++i) {
      const bool hit = died[i].velocityLife.w == 0.0f;
      died[i].velocityLife.w = hit ? 1.0f : 0.0f;
      respawned[i].velocityLife.w = hit ? 1.0f : 0.0f;
    }
    expectUniform(st, respawned, camera, draw(GetParam(), std::to_string(dead) + " respawned", st.seed), pValues,
                  Over::Cells);
    // Died in 12 of each cell's 16 grid cells: their grids' chi-square is about 26550 / 3 = 8850,
    // against the upper critical value 231.
    expectRejected([&] { expectUniform(st, died, camera, "places of death", scratch, Over::Cells); },
                   {"grids of the cells clumped"}, (GetParam() + ": spawn at the place of death").c_str());
  }
  expectUniformPValues(pValues, GetParam() + " respawns");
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
// stable. Every drop starts at its terminal velocity with the wind (the initial drops, the
// respawned ones), and that is the scheme's fixed point for any dt: v_rel = -vt y gives
// (-vt - g dt) / (1 + (g / vt^2) vt dt) = -vt. So every drop keeps the speed hypot(vt, |wind|)
// to within rounding (roundingBound), neither faster nor slower: a drag constant 1% off would
// move it by up to 0.5%. No NaN, and the drops stay uniform (kSeeds draws of each case).
TEST_P(RainSimulationTest, HitchesAndExtremeWindStayBounded) {
  const glm::vec3 camera(8, 0, 8);
  const std::vector<std::pair<float, glm::vec2>> cases{
      {1.0f / 15, {4, 0}}, {1.0f, {4, 0}}, {1.0f / 15, {40, 0}}, {1.0f, {0, -40}}};
  std::vector<double> pValues;
  for (uint32_t c = 0; c < cases.size(); ++c)
    for (uint32_t s = 0; s < kSeeds; ++s) {
      const auto [maxDt, wind] = cases[c];
      RainSettings st{.drops = 36000, .bounceCapacity = 0, .dropMinMm = 0.1f, .dropMaxMm = 6.0f, .wind = wind};
      st.maxDt = maxDt;
      st.seed = seedOf(22, c, s);
      RainSimulation sim(*device_, st, camera);
      Rig rig(*device_);
      rig.run(sim, 30, kDt, camera);
      rig.run(sim, 1, 1.0f, camera);  // the hitch
      EXPECT_FLOAT_EQ(sim.uniforms().wind.w, std::min(1.0f, maxDt));
      rig.run(sim, 30, kDt, camera);
      const auto drops = sim.readDrops();
      checkPool(sim, drops, "hitch");
      uint32_t off = 0;
      double worst = 0;  // the largest |speed - hypot(vt, |wind|)| / its rounding bound
      for (const Drop& d : drops) {
        if (d.velocityLife.w != 1.0f) continue;
        const double vt = terminalVelocity(d.positionSize.w * 1e3);
        const double expected = std::hypot(vt, double(glm::length(wind)));
        const double deviation = std::abs(glm::length(glm::dvec3(glm::vec3(d.velocityLife))) - expected);
        const double bound = roundingBound(expected, vt, kDt);  // kDt is the shortest step
        worst = std::max(worst, deviation / bound);
        if (deviation > bound) ++off;
      }
      EXPECT_EQ(off, 0u) << "maxDt " << maxDt << ", wind " << glm::length(wind)
                         << " m/s: drops off their terminal velocity with the wind";
      char what[64];
      std::snprintf(what, sizeof what, "hitch (max dt %.3f s), wind %.0f m/s", maxDt, glm::length(wind));
      expectUniform(st, drops, camera, draw(GetParam(), what, st.seed), pValues);
      std::printf("[ rain     ] %s: the speed farthest from hypot(vt, wind) is %.3f of its rounding bound\n",
                  draw(GetParam(), what, st.seed).c_str(), worst);
    }
  expectUniformPValues(pValues, GetParam() + " hitches");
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
  expectError([&] { RainSimulation(*device_, {.drops = 900, .seed = 256}, glm::vec3(0)); }, {"rain.seed", "255"});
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

// ---------------------------------------------------------------------------------------------
// The statistics' own tests, on the host (no device; CTest names rain.RainStatistics.*).

// The tails against published critical values: NIST/SEMATECH e-Handbook of Statistical
// Methods, section 1.3.6.7.4 (upper and lower critical values of the chi-square distribution at
// 0.001), whose x are rounded to 3 decimals, which moves P by up to 1.8e-4 of itself (1.152 at
// 9 dof): hence 3e-7 on 1e-3. And the deep tails that the tests use, P(X <= x) = 5e-7 and
// P(X >= x) = 5e-7 at 135 dof, x computed with mpmath 1.3 (gammainc, 40 digits) to 11 digits.
TEST(RainStatistics, ChiSquareTailsMatchPublishedValues) {
  EXPECT_NEAR(chiSquareTails(27.877, 9).upper, 1e-3, 3e-7);
  EXPECT_NEAR(chiSquareTails(1.152, 9).lower, 1e-3, 3e-7);
  EXPECT_NEAR(chiSquareTails(149.449, 100).upper, 1e-3, 3e-7);
  EXPECT_NEAR(chiSquareTails(61.918, 100).lower, 1e-3, 3e-7);
  EXPECT_NEAR(chiSquareTails(231.15966624, 135).upper, 5e-7, 1e-16);
  EXPECT_NEAR(chiSquareTails(69.274476627, 135).lower, 5e-7, 1e-16);
  EXPECT_EQ(chiSquareTails(0, 135).lower, 0.0);
  EXPECT_EQ(chiSquareTails(1e6, 135).upper, 0.0);
}

// Both tails reject: drops clumped toward a corner of every cell and the top of the column
// (each coordinate the larger of two uniform draws: density 2q), and drops too regular to be
// independent (stratified: each cell's drops one per square of an 80 x 50 lattice, jittered
// within it; the heights one per 1/36000 of the column), through the checks of the simulation's
// tests. Independent uniform drops pass. Margins: the clumped grids' chi-square is about 26000
// (noncentrality 36000 (16 (84/256)^2 - 1)) against the upper critical value 231, the height's
// about 12000 (36000 x 0.33) against 46; the stratified statistics are about 3 and 0 against the
// lower critical values 69 (135 dof) and 0.195 (9 dof).
TEST(RainStatistics, BothTailsRejectClumpedAndTooRegularDrops) {
  const RainSettings s{.drops = 36000};
  const glm::vec3 camera(5, 2, -3);
  Uniform01 u{std::mt19937_64(21)};
  std::vector<double> pValues, scratch;
  expectUniform(s, hostDrops(s, camera, [&](uint32_t, uint32_t) { return glm::dvec3(u(), u(), u()); }), camera,
                "host: independent uniform drops", pValues);
  const auto clumped = hostDrops(s, camera, [&](uint32_t, uint32_t) {
    return glm::dvec3(std::max(u(), u()), std::max(u(), u()), std::max(u(), u()));
  });
  expectRejected([&] { expectUniform(s, clumped, camera, "host: clumped drops", scratch); },
                 {"grids of the cells clumped", "height bins clumped"}, "clumped drops");
  const uint32_t K = s.drops / 9;
  const auto stratified = hostDrops(s, camera, [&](uint32_t k, uint32_t j) {
    return glm::dvec3((j % 80 + u()) / 80, (k * K + j + u()) / s.drops, (j / 80 + u()) / 50);
  });
  expectRejected([&] { expectUniform(s, stratified, camera, "host: stratified drops", scratch); },
                 {"grids of the cells too regular", "height bins too regular"}, "stratified drops");
}

// The distribution of the p-values over draws sees a bias too weak for one draw: 48 draws whose
// density across the cell is 1 + 0.06 (2x - 1) have grids' chi-square of noncentrality 11250 x
// 0.06^2 = 40.5, a mean of 175.5 against the upper critical value 231 (one draw rejected with
// probability about 4e-3), but about 92% of their p-values fall below 0.2, so that D is about
// 0.7 (0.66 for these draws) against the critical 0.39; missing it would take that share below
// 59%, 8 sd of its binomial. 48 independent uniform draws pass.
TEST(RainStatistics, TheDistributionOverDrawsSeesABiasTooWeakForOneDraw) {
  const RainSettings s{.drops = 36000};
  const glm::vec3 camera(5, 2, -3);
  Uniform01 u{std::mt19937_64(4)};
  constexpr double kBias = 0.06;
  // The inverse of the distribution function x + kBias (x^2 - x) of density 1 + kBias (2x - 1).
  auto biased = [&] { return (kBias - 1 + std::sqrt((1 - kBias) * (1 - kBias) + 4 * kBias * u())) / (2 * kBias); };
  std::vector<double> uniform, weak;
  uint32_t rejectedAlone = 0;
  for (int i = 0; i < 48; ++i) {
    const Uniformity a = measureUniformity(
        s, hostDrops(s, camera, [&](uint32_t, uint32_t) { return glm::dvec3(u(), u(), u()); }), camera);
    uniform.push_back(chiSquareTails(a.grid, a.gridDof).upper);
    const Uniformity b = measureUniformity(
        s, hostDrops(s, camera, [&](uint32_t, uint32_t) { return glm::dvec3(biased(), u(), u()); }), camera);
    weak.push_back(chiSquareTails(b.grid, b.gridDof).upper);
    rejectedAlone += weak.back() < kAlphaDraw / 2;
  }
  std::printf("[ control  ] %u of the 48 weakly biased draws are rejected alone\n", rejectedAlone);
  expectUniformPValues(uniform, "host: 48 independent uniform draws");
  expectRejected([&] { expectUniformPValues(weak, "host: 48 weakly biased draws"); }, {"p-values are not uniform"},
                 "weakly biased draws");
}

std::string paramName(const ::testing::TestParamInfo<std::string>& info) { return info.param + "_"; }
INSTANTIATE_TEST_SUITE_P(Backends, RainSimulationTest, ::testing::ValuesIn(builtinBackends()), paramName);
INSTANTIATE_TEST_SUITE_P(Backends, RainCapabilityTest, ::testing::ValuesIn(builtinBackends()), paramName);

}  // namespace
}  // namespace squall::techniques::rain
