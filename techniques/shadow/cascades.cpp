// Cascaded shadow maps: the view frustum up to shadow.distance split into cascades (the
// "practical" split, a blend of logarithmic and uniform), each covered by a light-space square
// fitted to its slice's bounding sphere. The square's size does not change as the camera turns
// and its origin is snapped to whole texels, so shadow edges do not shimmer as the camera moves.
#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/matrix.hpp>

#include "shadow/shadow.h"

namespace squall::techniques::shadow {

void fitCascades(const Settings& s, FrameUniforms& u, const glm::mat4& view, float fovY, float aspect, float nearPlane,
                 const glm::vec3& boundsMin, const glm::vec3& boundsMax) {
  const glm::mat4 invView = glm::inverse(view);
  const glm::vec3 sun = glm::vec3(u.sunDirection);
  const glm::vec3 up = std::abs(sun.y) > 0.99f ? glm::vec3(0, 0, 1) : glm::vec3(0, 1, 0);
  const float tanY = std::tan(fovY * 0.5f), tanX = tanY * aspect;
  const glm::vec3 sceneCentre = 0.5f * (boundsMin + boundsMax);
  const float sceneRadius = 0.5f * glm::length(boundsMax - boundsMin);

  float splitNear = nearPlane;
  u.cascadeFar = glm::vec4(0);
  u.cascadeTexel = glm::vec4(0);
  for (uint32_t c = 0; c < 4; ++c) u.cascadeViewProj[c] = glm::mat4(1);
  for (uint32_t c = 0; c < s.cascades; ++c) {
    const float t = float(c + 1) / float(s.cascades);
    const float logSplit = nearPlane * std::pow(s.distance / nearPlane, t);
    const float uniformSplit = nearPlane + (s.distance - nearPlane) * t;
    const float splitFar = c + 1 == s.cascades ? s.distance : 0.75f * logSplit + 0.25f * uniformSplit;

    // The slice's bounding sphere in view space: centred on the view axis where it is smallest.
    const float k2 = tanX * tanX + tanY * tanY;
    float zc = 0.5f * (splitNear + splitFar) * (1 + k2);
    zc = std::min(zc, splitFar);
    const float radius = std::sqrt(std::max((splitFar - zc) * (splitFar - zc) + splitFar * splitFar * k2,
                                            (zc - splitNear) * (zc - splitNear) + splitNear * splitNear * k2));
    const glm::vec3 centre = glm::vec3(invView * glm::vec4(0, 0, -zc, 1));

    // Light view looking along -sun, its depth range covering the whole scene so that casters
    // outside the slice still cast into it.
    glm::mat4 lightView = glm::lookAt(centre + sun * (sceneRadius + radius), centre, up);
    const float texel = 2 * radius / float(s.size);
    glm::vec4 origin = lightView * glm::vec4(centre, 1);
    const glm::vec2 snapped = glm::floor(glm::vec2(origin) / texel) * texel;
    lightView = glm::translate(glm::mat4(1), glm::vec3(snapped - glm::vec2(origin), 0)) * lightView;
    const float depthExtent = 2 * (sceneRadius + radius) + glm::length(centre - sceneCentre);
    const glm::mat4 proj = glm::orthoRH_ZO(-radius, radius, -radius, radius, 0.0f, depthExtent);
    u.cascadeViewProj[c] = proj * lightView;
    u.cascadeFar[c] = splitFar;
    u.cascadeTexel[c] = texel;
    splitNear = splitFar;
  }
}

}  // namespace squall::techniques::shadow
