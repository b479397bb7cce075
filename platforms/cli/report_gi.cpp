// `squall report`'s probe sweeps (SweepCompare::ProbeIrradiance, declared by the gi module): each
// point bakes the GI probes of the camera's sector at its tier, and every 4th probe's stored
// irradiance at 9:00, 12:00 and 15:00 is compared, direction by direction, with the Embree
// reference of the sun's bounce at the same probe (truth::sunBounce, with the truth point's
// gi.bounces: 1 or 2). The truth point is that
// reference: its cost is Embree's time per probe, its error 0, its own noise reported. A sweep
// whose truth point has gi.sky = probes compares the sky's light instead: at the same probes,
// under noon's sky colours, the irradiance on the six axis normals rebuilt from the sky's slots
// (or, for a point with gi.sky = analytic, the lighting's analytic dome) against truth::skyLight.
#include <squall/techniques/gi.h>
#include <squall/techniques/sky.h>
#include <squall/truth.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "report_gi.h"

namespace squall::cli {
namespace gi = techniques::gi;
using nlohmann::json;

namespace {

constexpr uint32_t kSamples = 4096;
constexpr uint32_t kHoursCompared[] = {3, 4, 5};  // 9:00, 12:00, 15:00
const std::vector<glm::vec3> kAxes = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
constexpr float kDomeAlbedo = 0.4f;  // the analytic dome's ground term, at the receiver's albedo (lighting.frag)

// The camera's sector's probes alone (the others NaN).
gi::ProbeLayout cameraSector(const techniques::Scene& scene) {
  gi::ProbeLayout l = gi::placeProbes(scene, {});
  if (l.placed == 0) return l;
  const glm::vec3 c = scene.camera.position;
  const int sx = std::clamp(int((c.x - l.origin.x) / gi::kSectorSize), 0, int(l.sectorsX) - 1);
  const int sz = std::clamp(int((c.z - l.origin.z) / gi::kSectorSize), 0, int(l.sectorsZ) - 1);
  for (size_t k = 0; k < l.probeY.size(); ++k)
    if (l.sectorOf(k) != uint32_t(sz) * l.sectorsX + uint32_t(sx)) l.probeY[k] = std::numeric_limits<float>::quiet_NaN();
  return l;
}

}  // namespace

ProbeSweepTruth probeTruth(const techniques::Scene& scene, gi::Basis basis, uint32_t bounces, bool sky) {
  ProbeSweepTruth t;
  t.layout = cameraSector(scene);
  t.sky = sky;
  const truth::SceneTracer tracer(scene);
  const auto dirs = gi::basisDirections(basis);
  const std::vector<glm::vec3> directions(dirs.begin(), dirs.end());
  std::vector<size_t> cells;
  for (size_t k = 0, n = 0; k < t.layout.probeY.size(); ++k)
    if (!std::isnan(t.layout.probeY[k]) && n++ % 4 == 0) cells.push_back(k);
  t.cells = cells;
  t.values.assign(cells.size() * (sky ? kAxes.size() : std::size(kHoursCompared) * directions.size()), 0.0);
  std::vector<double> noise(t.values.size(), 0.0);
  const auto t0 = std::chrono::steady_clock::now();
  const techniques::SunSky noon = techniques::sunSky(12, scene.latitudeDegrees, scene.dayOfYear);
  truth::parallelFor(cells.size(), [&](size_t i) {
    if (sky) {
      const truth::SkyLightEstimate e = truth::skyLight(tracer, t.layout.position(cells[i]), kAxes, 30, kSamples, cells[i]);
      for (size_t n = 0; n < kAxes.size(); ++n)
        for (uint32_t c = 0; c < 3; ++c) {
          t.values[i * kAxes.size() + n] += noon.skyHorizon[c] * e.horizon[n][c] + noon.skyZenith[c] * e.zenith[n][c];
          noise[i * kAxes.size() + n] += noon.skyHorizon[c] * e.horizonError[n][c] + noon.skyZenith[c] * e.zenithError[n][c];
        }
      return;
    }
    for (size_t h = 0; h < std::size(kHoursCompared); ++h) {
      const techniques::SunSky sun = techniques::sunSky(kHoursCompared[h] * gi::kHourStep, scene.latitudeDegrees, scene.dayOfYear);
      const truth::BounceEstimate e = truth::sunBounce(tracer, t.layout.position(cells[i]), directions,
                                                       sun.sunDirection, 30, kSamples, cells[i] * 8 + h, bounces);
      for (size_t d = 0; d < directions.size(); ++d) {
        const size_t k = (i * std::size(kHoursCompared) + h) * directions.size() + d;
        t.values[k] = e.irradiance[d].x + e.irradiance[d].y + e.irradiance[d].z;
        noise[k] = e.standardError[d].x + e.standardError[d].y + e.standardError[d].z;
      }
    }
  });
  t.msPerProbe = cells.empty() ? 0
                               : std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() /
                                     double(cells.size());
  for (double v : t.values) t.mean += v / double(t.values.size());
  for (size_t k = 0; k < noise.size(); ++k) t.noise += noise[k] / t.mean / double(noise.size());
  return t;
}

double bakeAroundCamera(rhi::Device& device, const techniques::Scene& scene, const techniques::ResolvedTier& tier,
                        const std::filesystem::path& file) {
  gi::ProbeLayout l = gi::placeProbes(scene, gi::placementSettings(tier));
  const glm::vec3 c = scene.camera.position;
  const int sx = int(std::floor((c.x - l.origin.x) / gi::kSectorSize)), sz = int(std::floor((c.z - l.origin.z) / gi::kSectorSize));
  for (size_t k = 0; k < l.probeY.size(); ++k) {
    const int i = int(l.sectorOf(k) % l.sectorsX), j = int(l.sectorOf(k) / l.sectorsX);
    if (std::abs(i - sx) > 2 || std::abs(j - sz) > 2) l.probeY[k] = std::numeric_limits<float>::quiet_NaN();
  }
  const auto t0 = std::chrono::steady_clock::now();
  gi::writeProbeFile(file, gi::bakeProbes(device, scene, l, gi::bakeSettings(tier)));
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

json probePoint(rhi::Device& device, const techniques::Scene& scene, const techniques::ResolvedTier& tier,
                const ProbeSweepTruth& t) {
  const gi::BakeSettings settings = gi::bakeSettings(tier);
  // A sky point with gi.sky = analytic: the lighting's dome, compared at the probes its tier's bake
  // keeps (the bake leaves out those inside geometry).
  const bool dome = t.sky && !settings.sky;
  const auto t0 = std::chrono::steady_clock::now();
  const gi::ProbeFile f = gi::bakeProbes(device, scene, t.layout, settings);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  uint64_t probes = 0;
  for (float y : t.layout.probeY) probes += !std::isnan(y);
  const uint32_t dirs = f.directions();
  const techniques::SunSky noon = techniques::sunSky(12, scene.latitudeDegrees, scene.dayOfYear);
  std::vector<double> e;
  size_t beyond = 0;
  std::vector<std::vector<float>> axisWeights;  // the basis's weights for each axis normal (sky points)
  for (const glm::vec3& n : kAxes) axisWeights.push_back(gi::basisWeights(f.basis, n));
  const auto compare = [&](double got, double want) {
    e.push_back(std::abs(got - want) / t.mean);
    beyond += e.back() > 0.05;
  };
  for (size_t i = 0; i < t.cells.size(); ++i) {
    if (std::isnan(f.layout.probeY[t.cells[i]])) continue;  // left out: inside geometry
    if (t.sky) {
      for (size_t n = 0; n < kAxes.size(); ++n) {
        const std::vector<float>& w = axisWeights[n];
        double got = 0;
        for (uint32_t c = 0; c < 3; ++c) {
          if (dome) {  // lighting.frag: pi skyAmbient (v + 0.2 (1 - v) albedo), v = (1 + n.y) / 2
            const double v = 0.5 * (1 + kAxes[n].y);
            got += 3.14159265358979 * noon.skyAmbient[c] * (v + 0.2 * (1 - v) * kDomeAlbedo);
            continue;
          }
          double eh = 0, ez = 0;
          for (uint32_t d = 0; d < dirs; ++d) {
            eh += w[d] * f.irradiance[f.index(t.cells[i], gi::kSkyHorizonSlot, d) + c];
            ez += w[d] * f.irradiance[f.index(t.cells[i], gi::kSkyZenithSlot, d) + c];
          }
          got += noon.skyHorizon[c] * std::max(eh, 0.0) + noon.skyZenith[c] * std::max(ez, 0.0);
        }
        compare(got, t.values[i * kAxes.size() + n]);
      }
      continue;
    }
    for (size_t h = 0; h < std::size(kHoursCompared); ++h)
      for (uint32_t d = 0; d < dirs; ++d) {
        double got = 0;
        for (uint32_t c = 0; c < 3; ++c) got += f.irradiance[f.index(t.cells[i], kHoursCompared[h], d) + c];
        compare(got, t.values[(i * std::size(kHoursCompared) + h) * dirs + d]);
      }
  }
  json err = json::object();
  if (!e.empty()) {
    double mean = 0;
    for (double x : e) mean += x / double(e.size());
    std::vector<double> sorted = e;
    const size_t k = std::min(e.size() - 1, size_t(std::ceil(0.99 * double(e.size()))) - 1);
    std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(k), sorted.end());
    err = {{"mean", mean}, {"p99", sorted[k]}, {"beyond_threshold", double(beyond) / double(e.size())}};
  }
  const uint64_t texelBytes = settings.storage == gi::Storage::Rgba8 ? 4 : 8;
  return {{"cost_ms", probes ? ms / double(probes) : 0},
          {"cost_is", "bake wall time per probe (8 hours)"},
          {"frame_ms", ms},
          {"bytes", uint64_t(f.slots()) * 3 * ((dirs + 3) / 4) * texelBytes + 4},
          {"bytes_are", "per probe in the file and on the device"},
          {"probes", probes},
          {"compared", e.size()},
          {"error", err},
          {"error_unit", t.sky ? "|E - E_embree| / mean E_embree of the sky's light under noon's sky, per probe and axis "
                                 "normal (beyond: 5% of the mean)"
                               : "|E - E_embree| / mean E_embree, per probe, direction and hour (beyond: 5% of the mean)"},
          {"status", "measured"}};
}

}  // namespace squall::cli
