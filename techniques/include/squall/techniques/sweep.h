// A sweep: what a tier key buys and costs, measured by `squall report` (platforms/cli/report.cpp).
// Declared by the module that owns the key (TechniqueEntry::sweeps): the points (tier values set
// over a base tier), the ground truth they are compared against, what is compared and the
// passes whose time is the cost.
#pragma once

#include <squall/techniques/scene.h>

#include <optional>
#include <string>
#include <vector>

namespace squall::techniques {

struct SweepPoint {
  std::string label;               // e.g. "16" or "half": what the plot writes beside the point
  std::vector<std::string> sets;   // `pass.key=value`s over the sweep's base tier
  unsigned cpuThreads = 0;         // the cpu backend's worker threads (SQUALL_CPU_THREADS); 0: default
};

// What a point's frame is compared with the ground truth's on.
enum class SweepCompare {
  Radiance,  // linear radiance before exposure: per-pixel relative luminance error
  Exact,     // the same radiance, bit for bit (any difference fails the point)
  None,      // time only (no error: e.g. two draw paths of the same drops)
  // The product named Sweep::product (its R channel, as the module that made it keeps it:
  // Technique::keptProduct) against per-pixel values computed by the report's reference of the
  // name Sweep::reference, from the scene, the camera, the size and the point's tier (e.g. the
  // ray-traced obscurance at the tier's ao.radius): mean and 99th percentile of |value - reference|.
  // A product at half the size is compared at the pixels it reads (2p, as half-resolution passes).
  Reference,
  // Not a frame: the GI probes of the camera's sector baked at each point's tier, their stored
  // irradiance against the Embree reference of the sun's bounce at the same probes (the report's
  // probe sweeps, platforms/cli/report_gi.cpp); the truth point is that reference.
  ProbeIrradiance,
};

struct Sweep {
  std::string name;         // unique: "<module>.<what>", e.g. "shadow.pcf_taps"
  std::string description;  // one line for the report
  std::string baseTier;     // the tier the points' sets apply over
  std::vector<SweepPoint> points;
  SweepPoint truth;         // the ground truth's configuration (measured too)
  std::string truthNote;    // what the ground truth is, and its own error
  SweepCompare compare = SweepCompare::Radiance;
  std::vector<std::string> passes;  // graph passes whose device time is the point's cost
  std::vector<std::string> backends;  // empty: every backend asked for; else only these
  float rain = -1;          // the scene's rain intensity for this sweep; -1: the scene's own
  std::optional<FogWeather> fog;  // the scene's fog for this sweep; empty: the scene's own
  std::string product;      // SweepCompare::Reference: the product compared
  std::string reference;    // SweepCompare::Reference: the name of the report's reference function
  std::optional<float> wetness;   // the scene's surface wetness for this sweep; empty: the scene's own
  // SweepCompare::Reference: errors in units of the reference's mean over the pixels (beyond the
  // threshold: 5% of it) rather than absolute (beyond: 0.05).
  bool relativeError = false;
  // Each point's frame gets the GI probes of the 5 x 5 sectors around the camera, baked by the
  // report at the point's tier (gi.basis, gi.storage, gi.face_size) beside report.json.
  bool bakeProbes = false;
};

}  // namespace squall::techniques
