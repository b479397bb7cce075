// `squall report`'s probe sweeps (report_gi.cpp).
#pragma once

#include <nlohmann/json.hpp>
#include <squall/rhi/device.h>
#include <squall/techniques/gi.h>
#include <squall/techniques/tiers.h>

#include <filesystem>
#include <vector>

namespace squall::cli {

// The Embree reference at every 4th probe of the camera's sector.
struct ProbeSweepTruth {
  techniques::gi::ProbeLayout layout;  // the camera's sector's probes
  std::vector<size_t> cells;           // the compared probes
  // The sun's bounce: [probe][hour][direction], the sum of the three channels. With `sky` (the
  // truth point's gi.sky = probes): the sky's light under noon's sky colours, [probe][axis
  // normal (+x, -x, +y, -y, +z, -z)], the sum of the three channels.
  std::vector<double> values;
  bool sky = false;
  double mean = 0;                     // the mean value: the unit of the error
  double noise = 0;                    // the reference's mean standard error, in that unit
  double msPerProbe = 0;
};
// bounces: of the sun's light in the reference (truth::sunBounce), the truth point's gi.bounces;
// sky: the sky's light instead (truth::skyLight), when the truth point has gi.sky = probes.
ProbeSweepTruth probeTruth(const techniques::Scene& scene, techniques::gi::Basis basis, uint32_t bounces, bool sky);
// A point: the bake at the tier, its time and its error against the reference.
nlohmann::json probePoint(rhi::Device& device, const techniques::Scene& scene, const techniques::ResolvedTier& tier,
                const ProbeSweepTruth& truth);

// The probes of the 5 x 5 sectors around the camera (the runtime's resident window) baked at the
// tier's basis, storage and face size, written to `file`; its bake time in milliseconds.
double bakeAroundCamera(rhi::Device& device, const techniques::Scene& scene, const techniques::ResolvedTier& tier,
                        const std::filesystem::path& file);

}  // namespace squall::cli
