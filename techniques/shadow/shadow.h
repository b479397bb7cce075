// The shadow module's own parts (private to techniques/shadow/).
#pragma once

#include <squall/techniques/technique.h>

namespace squall::techniques::shadow {

struct Settings {
  uint32_t size = 0, cascades = 0, pcfTaps = 0;
  float distance = 0;
  bool pcf = false;
};

// Fills the cascades of u (cascadeViewProj, cascadeFar, cascadeTexel) for this view and sun.
void fitCascades(const Settings& s, FrameUniforms& u, const glm::mat4& view, float fovY, float aspect, float nearPlane,
                 const glm::vec3& boundsMin, const glm::vec3& boundsMax);

}  // namespace squall::techniques::shadow
