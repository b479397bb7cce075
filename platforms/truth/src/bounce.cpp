#include <squall/truth.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>

namespace squall::truth {

glm::vec3 sunBounceRadiance(const SceneTracer& tracer, glm::vec3 position, glm::vec3 w, glm::vec3 sunDirection,
                            float farPlane) {
  constexpr float kPi = 3.14159265358979f;
  if (sunDirection.y <= 0) return glm::vec3(0);
  const float axis = std::max({std::abs(w.x), std::abs(w.y), std::abs(w.z)});
  if (const auto hit = tracer.intersect(position, w, 0, farPlane / axis); hit && hit->frontFace) {
    const float nl = glm::dot(hit->shadingNormal, sunDirection);
    if (nl > 0 && !tracer.occluded(hit->position + hit->geometricNormal * 1e-3f, sunDirection, 0))
      return tracer.albedo(*hit) / kPi * nl;
  }
  return glm::vec3(0);
}

BounceEstimate sunBounce(const SceneTracer& tracer, glm::vec3 position, const std::vector<glm::vec3>& directions,
                         glm::vec3 sunDirection, float farPlane, uint32_t samples, uint64_t seed) {
  constexpr float kPi = 3.14159265358979f;
  BounceEstimate out;
  const bool sunUp = sunDirection.y > 0;
  for (size_t d = 0; d < directions.size(); ++d) {
    Rng rng(seed, d);
    glm::dvec3 sum(0), sumSq(0);
    for (uint32_t i = 0; i < samples && sunUp; ++i) {
      const glm::vec3 w = cosineHemisphere(directions[d], rng.uniform(), rng.uniform());
      const glm::vec3 L = sunBounceRadiance(tracer, position, w, sunDirection, farPlane);
      sum += glm::dvec3(L);
      sumSq += glm::dvec3(L) * glm::dvec3(L);
    }
    const double n = std::max<double>(samples, 1);
    const glm::dvec3 mean = sum / n, var = glm::max(sumSq / n - mean * mean, glm::dvec3(0));
    out.irradiance.push_back(glm::vec3(double(kPi) * mean));
    out.standardError.push_back(glm::vec3(double(kPi) * glm::sqrt(var / n)));
  }
  return out;
}

}  // namespace squall::truth
