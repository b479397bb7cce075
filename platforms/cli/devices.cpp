// `squall devices`: every backend built in, whether it can be created here, and what it can do.
#include "commands.h"

#include <squall/backends.h>

#include <cstdio>
#include <iterator>
#include <iostream>
#include <string>

namespace squall::cli {
namespace {

std::string formatCaps(uint32_t c) {
  std::string s;
  auto add = [&](uint32_t bit, const char* name) {
    if (c & bit) s += std::string(s.empty() ? "" : " ") + name;
  };
  add(rhi::kFormatSampled, "sampled");
  add(rhi::kFormatFilter, "filter");
  add(rhi::kFormatStorage, "storage");
  add(rhi::kFormatStorageAtomic, "atomic");
  add(rhi::kFormatRenderTarget, "render-target");
  add(rhi::kFormatBlend, "blend");
  add(rhi::kFormatDepthTarget, "depth-target");
  return s.empty() ? "-" : s;
}

void print(const rhi::Device& d) {
  const auto& i = d.info();
  const auto& c = d.caps();
  const auto& l = c.limits;
  std::printf("  device:      %s\n  driver:      %s\n  api:         %s\n", i.deviceName.c_str(), i.driver.c_str(),
              i.api.c_str());
  // Every capability of the rhi's list, wrapped under the label.
  std::string line = "  features:    ";
  for (size_t k = 0; k < std::size(rhi::kCapabilityFields); ++k) {
    const auto& f = rhi::kCapabilityFields[k];
    const std::string item = std::string(f.label) + (c.*f.field ? " yes" : " no") +
                             (k + 1 < std::size(rhi::kCapabilityFields) ? "," : "");
    if (line.size() + item.size() > 100) {
      std::printf("%s\n", line.c_str());
      line = "               ";
    } else if (line.back() != ' ') {
      line += ' ';
    }
    line += item;
  }
  std::printf("%s\n", line.c_str());
  std::printf("  limits:      texture 2D %u, 3D %u, cube %u, layers %u; colour targets %u; vertex attributes %u\n"
              "               buffer %llu B, uniform range %u B, storage range %llu B, push constants %u B\n"
              "               workgroup %ux%ux%u (%u invocations), shared memory %u B, GS output vertices %u\n"
              "               point sizes %g to %g\n",
              l.maxTexture2D, l.maxTexture3D, l.maxTextureCube, l.maxTextureLayers, l.maxColorTargets,
              l.maxVertexAttributes, (unsigned long long)l.maxBufferSize, l.maxUniformBufferRange,
              (unsigned long long)l.maxStorageBufferRange, l.maxPushConstantSize, l.maxWorkgroupSize[0],
              l.maxWorkgroupSize[1], l.maxWorkgroupSize[2], l.maxWorkgroupInvocations, l.maxSharedMemory,
              l.maxGeometryOutputVertices, double(l.pointSizeRange[0]), double(l.pointSizeRange[1]));
  std::printf("  formats:\n");
  for (size_t f = 1; f < rhi::kFormatCount; ++f)
    std::printf("    %-12s %s\n", rhi::formatInfo(rhi::Format(f)).name, formatCaps(c.formats[f]).c_str());
}

}  // namespace

int devices() {
  const auto names = builtinBackends();
  int available = 0;
  for (const auto& name : names) {
    // A backend with a choice of context platform is listed once per platform.
    auto platforms = backendPlatforms(name);
    if (platforms.empty()) platforms.push_back("");
    for (const auto& platform : platforms) {
      std::printf("%s%s:\n", name.c_str(), platform.empty() ? "" : (" (platform " + platform + ")").c_str());
      try {
        auto device = createDevice({.backend = name, .platform = platform});
        std::printf("  available:   yes\n");
        print(*device);
        ++available;
      } catch (const std::exception& e) {
        std::printf("  available:   no: %s\n", e.what());
      }
    }
  }
  if (names.empty()) std::printf("no backends built in\n");
  return available > 0 ? 0 : 1;
}

}  // namespace squall::cli
