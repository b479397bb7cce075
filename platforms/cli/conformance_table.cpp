// `squall conformance`: the suite outside CTest, one table per backend. When vulkan runs beside
// other backends it runs first, and each other backend's table has a column "vs vulkan": the
// largest difference of the case's outputs from vulkan's (conformance::compareBackends), "-" when
// not compared.
#include "commands.h"
#include "frame_io.h"

#include <squall/backends.h>
#include <squall/conformance.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <string>

namespace squall::cli {

namespace {

constexpr const char* kReference = "vulkan";

std::string firstLine(std::string s, size_t max) {
  if (const auto nl = s.find('\n'); nl != std::string::npos) s = s.substr(0, nl) + " ...";
  if (s.size() > max) s = s.substr(0, max - 3) + "...";
  return s;
}

}  // namespace

int conformance(const std::string& backend, const std::string& platform, const std::string& only, bool validation) {
  std::vector<std::string> backends = backend.empty() ? builtinBackends() : std::vector<std::string>{backend};
  // The reference first, so that its results are at hand for the other tables.
  const bool agreement = backends.size() > 1 && std::find(backends.begin(), backends.end(), kReference) != backends.end();
  if (agreement) std::stable_partition(backends.begin(), backends.end(), [](const std::string& b) { return b == kReference; });
  std::map<std::string, conformance::Result> referenceResults;  // by case; empty if vulkan could not run
  const auto outputDir = conformance::defaultOutputDir();
  int failedTotal = 0, disagreeTotal = 0;
  for (const auto& name : backends) {
    const std::unique_ptr<rhi::Device> device = openListedBackend(name, backend, platform, validation);
    if (!device) continue;
    const bool isReference = agreement && name == kReference;
    const bool compare = agreement && !isReference && !referenceResults.empty();
    if (compare)
      std::printf("  %-32s %-8s %-22s %-34s %s\n", "case", "result", "max error", "vs vulkan", "note");
    else
      std::printf("  %-32s %-8s %-22s %s\n", "case", "result", "max error", "note");
    int counts[3] = {0, 0, 0};
    int disagree = 0;
    for (const auto& c : conformance::cases()) {
      if (!only.empty() && c.name.find(only) == std::string::npos) continue;
      conformance::Result r = conformance::runCase(c, *device, outputDir);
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
      if (compare) {
        std::string vs = "-";
        if (const auto it = referenceResults.find(c.name); it != referenceResults.end()) {
          const conformance::AgreementResult a = conformance::compareBackends(
              it->second, r, {.referenceBackend = kReference, .otherBackend = name, .caseName = c.name, .outputDir = outputDir});
          if (a.status != conformance::Status::Skipped) vs = a.summary();
          if (a.status == conformance::Status::Failed) {
            ++disagree;
            vs += " DIFFERS";
            note = "vs vulkan: " + firstLine(a.message, 80) + (note.empty() ? "" : "; " + note);
          }
        }
        std::printf("  %-32s %-8s %-22s %-34s %s\n", c.name.c_str(), conformance::toString(r.status), err.c_str(),
                    vs.c_str(), note.c_str());
      } else {
        std::printf("  %-32s %-8s %-22s %s\n", c.name.c_str(), conformance::toString(r.status), err.c_str(), note.c_str());
      }
      if (isReference) referenceResults.emplace(c.name, std::move(r));
    }
    std::printf("  %s: %d passed, %d failed, %d skipped", name.c_str(), counts[0], counts[1], counts[2]);
    if (compare) std::printf("; %d disagree with vulkan", disagree);
    std::printf("\n\n");
    failedTotal += counts[1];
    disagreeTotal += disagree;
  }
  if (failedTotal || disagreeTotal) std::printf("failure images (if any) are in %s\n", outputDir.string().c_str());
  return failedTotal || disagreeTotal ? 1 : 0;
}

}  // namespace squall::cli
