// `squall conformance`: the suite outside CTest, one table per backend.
#include "commands.h"

#include <squall/backends.h>
#include <squall/conformance.h>

#include <cstdio>
#include <string>

namespace squall::cli {

int conformance(const std::string& backend, const std::string& only, bool validation) {
  std::vector<std::string> backends = backend.empty() ? builtinBackends() : std::vector<std::string>{backend};
  const auto outputDir = conformance::defaultOutputDir();
  int failedTotal = 0;
  for (const auto& name : backends) {
    std::unique_ptr<rhi::Device> device;
    try {
      device = createDevice({.backend = name, .validation = validation});
    } catch (const std::exception& e) {
      if (!backend.empty()) throw;
      std::printf("%s: not available here: %s\n\n", name.c_str(), e.what());
      continue;
    }
    std::printf("%s (%s)%s\n", name.c_str(), device->info().deviceName.c_str(),
                device->info().validation ? ", validation on" : ", validation OFF");
    std::printf("  %-32s %-8s %-22s %s\n", "case", "result", "max error", "note");
    int counts[3] = {0, 0, 0};
    for (const auto& c : conformance::cases()) {
      if (!only.empty() && c.name.find(only) == std::string::npos) continue;
      const conformance::Result r = conformance::runCase(c, *device, outputDir);
      ++counts[int(r.status)];
      std::string err = r.errorUnit.empty() ? "-" : std::to_string(r.maxError);
      if (!r.errorUnit.empty()) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.3g %s", r.maxError, r.errorUnit.c_str());
        err = buf;
      }
      std::string note = r.message;
      if (const auto nl = note.find('\n'); nl != std::string::npos) note = note.substr(0, nl) + " ...";
      if (r.status == conformance::Status::Passed && note.size() > 90) note = note.substr(0, 87) + "...";
      std::printf("  %-32s %-8s %-22s %s\n", c.name.c_str(), conformance::toString(r.status), err.c_str(), note.c_str());
    }
    std::printf("  %s: %d passed, %d failed, %d skipped\n\n", name.c_str(), counts[0], counts[1], counts[2]);
    failedTotal += counts[1];
  }
  if (failedTotal) std::printf("failure images (if any) are in %s\n", outputDir.string().c_str());
  return failedTotal ? 1 : 0;
}

}  // namespace squall::cli
