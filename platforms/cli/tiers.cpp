// `squall tiers` and `squall tiers show NAME --backend B`.
#include "commands.h"
#include "frame_io.h"

#include <squall/techniques/tiers.h>

#include <cstdio>

namespace squall::cli {

int tiers() {
  std::fputs(techniques::formatTierList().c_str(), stdout);
  return 0;
}

int tiersShow(const std::string& name, const std::string& backend, const std::string& platform,
              const std::vector<std::string>& sets) {
  auto device = makeDevice(backend, platform, false);
  const auto tier = techniques::resolveTier(techniques::frameSchema(), name, sets, device->caps());
  std::printf("device: %s (%s)\n", device->info().backend.c_str(), device->info().deviceName.c_str());
  std::fputs(techniques::formatResolvedTier(tier).c_str(), stdout);
  return 0;
}

}  // namespace squall::cli
