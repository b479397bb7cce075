#include "scene_internal.h"

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace squall::techniques::detail {

void computeBounds(Scene& scene) {
  constexpr float inf = std::numeric_limits<float>::infinity();
  for (Mesh& m : scene.meshes) {
    glm::vec3 lo(inf), hi(-inf);
    for (const Vertex& v : m.vertices) {
      lo = glm::min(lo, v.position);
      hi = glm::max(hi, v.position);
    }
    if (m.vertices.empty()) lo = hi = glm::vec3(0);
    m.boundsMin = lo;
    m.boundsMax = hi;
  }
  glm::vec3 lo(inf), hi(-inf);
  for (const Instance& inst : scene.instances) {
    const Mesh& m = scene.meshes[inst.mesh];
    if (m.vertices.empty()) continue;
    for (int c = 0; c < 8; ++c) {
      const glm::vec3 corner((c & 1) ? m.boundsMax.x : m.boundsMin.x, (c & 2) ? m.boundsMax.y : m.boundsMin.y,
                             (c & 4) ? m.boundsMax.z : m.boundsMin.z);
      const glm::vec3 w = glm::vec3(inst.transform * glm::vec4(corner, 1));
      lo = glm::min(lo, w);
      hi = glm::max(hi, w);
    }
  }
  if (lo.x > hi.x) lo = hi = glm::vec3(0);
  scene.boundsMin = lo;
  scene.boundsMax = hi;
}

Camera cameraForBounds(glm::vec3 lo, glm::vec3 hi) {
  Camera c;
  const glm::vec3 centre = 0.5f * (lo + hi);
  const float radius = std::max(0.5f * glm::length(hi - lo), 1e-3f);
  c.fovYDegrees = 60;
  const float distance = radius / std::sin(glm::radians(0.5f * c.fovYDegrees)) * 1.05f;
  c.target = centre;
  c.position = centre + distance * glm::normalize(glm::vec3(0, 0.5f, 1));
  c.nearPlane = std::max(distance - radius, distance * 1e-3f) * 0.5f;
  c.farPlane = distance + 2 * radius;
  return c;
}

}  // namespace squall::techniques::detail
