#include <squall/techniques/sky.h>
#include <squall/truth.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>

namespace squall::truth {
namespace {

// A Monte-Carlo irradiance estimate of cosine-weighted samples of radiance L: E = pi / N sum L,
// its standard error pi sqrt(var(L) / N).
struct CosineEstimate {
  glm::dvec3 sum{0}, sumSq{0};
  void add(glm::dvec3 L) { sum += L, sumSq += L * L; }
  void result(uint32_t samples, glm::vec3& irradiance, glm::vec3& standardError) const {
    constexpr double kPi = 3.14159265358979;
    const double n = std::max<double>(samples, 1);
    const glm::dvec3 mean = sum / n, var = glm::max(sumSq / n - mean * mean, glm::dvec3(0));
    irradiance = glm::vec3(kPi * mean), standardError = glm::vec3(kPi * glm::sqrt(var / n));
  }
};

}  // namespace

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

glm::vec3 sunTwoBounceRadiance(const SceneTracer& tracer, glm::vec3 position, glm::vec3 w, glm::vec3 sunDirection,
                               float farPlane, float u1, float u2) {
  constexpr float kPi = 3.14159265358979f;
  if (sunDirection.y <= 0) return glm::vec3(0);
  const float axis = std::max({std::abs(w.x), std::abs(w.y), std::abs(w.z)});
  const auto hit = tracer.intersect(position, w, 0, farPlane / axis);
  if (!hit || !hit->frontFace) return glm::vec3(0);
  const glm::vec3 origin = hit->position + hit->geometricNormal * 1e-3f;
  const float nl = glm::dot(hit->shadingNormal, sunDirection);
  glm::vec3 e(0);
  if (nl > 0 && !tracer.occluded(origin, sunDirection, 0)) e += nl;
  if (const glm::vec3 w2 = cosineHemisphere(hit->shadingNormal, u1, u2); glm::dot(w2, hit->geometricNormal) > 0)
    e += kPi * sunBounceRadiance(tracer, origin, w2, sunDirection, 3.0e38f);
  return tracer.albedo(*hit) / kPi * e;
}

BounceEstimate sunBounce(const SceneTracer& tracer, glm::vec3 position, const std::vector<glm::vec3>& directions,
                         glm::vec3 sunDirection, float farPlane, uint32_t samples, uint64_t seed, uint32_t bounces) {
  BounceEstimate out(directions.size());
  const bool sunUp = sunDirection.y > 0;
  for (size_t d = 0; d < directions.size(); ++d) {
    Rng rng(seed, d);
    CosineEstimate e;
    for (uint32_t i = 0; i < samples && sunUp; ++i) {
      const glm::vec3 w = cosineHemisphere(directions[d], rng.uniform(), rng.uniform());
      const glm::vec3 L = bounces == 2 ? sunTwoBounceRadiance(tracer, position, w, sunDirection, farPlane, rng.uniform(), rng.uniform())
                                       : sunBounceRadiance(tracer, position, w, sunDirection, farPlane);
      e.add(glm::dvec3(L));
    }
    e.result(samples, out.irradiance[d], out.standardError[d]);
  }
  return out;
}

SkyLightEstimate skyLight(const SceneTracer& tracer, glm::vec3 position, const std::vector<glm::vec3>& directions,
                          float farPlane, uint32_t samples, uint64_t seed) {
  SkyLightEstimate out(directions.size());
  for (size_t d = 0; d < directions.size(); ++d) {
    Rng rng(seed, 0x5c1 + d);
    CosineEstimate horizon, zenith;
    for (uint32_t i = 0; i < samples; ++i) {
      const glm::vec3 w = cosineHemisphere(directions[d], rng.uniform(), rng.uniform());
      const float u1 = rng.uniform(), u2 = rng.uniform();  // drawn for every ray: the streams stay aligned
      const float axis = std::max({std::abs(w.x), std::abs(w.y), std::abs(w.z)});
      glm::dvec3 L[2] = {glm::dvec3(0), glm::dvec3(0)};
      if (const auto hit = tracer.intersect(position, w, 0, farPlane / axis)) {
        if (hit->frontFace) {
          // albedo / pi x E, E estimated by one cosine-weighted ray: pi x its sky radiance.
          const glm::vec3 w2 = cosineHemisphere(hit->shadingNormal, u1, u2);
          if (glm::dot(w2, hit->geometricNormal) > 0 && !tracer.occluded(hit->position + hit->geometricNormal * 1e-3f, w2)) {
            const glm::vec2 g = techniques::skyGradient(w2.y);
            const glm::dvec3 a(tracer.albedo(*hit));
            L[0] = a * double(g.x), L[1] = a * double(g.y);
          }
        }
      } else {
        const glm::vec2 g = techniques::skyGradient(w.y);
        L[0] = glm::dvec3(g.x), L[1] = glm::dvec3(g.y);
      }
      horizon.add(L[0]), zenith.add(L[1]);
    }
    horizon.result(samples, out.horizon[d], out.horizonError[d]);
    zenith.result(samples, out.zenith[d], out.zenithError[d]);
  }
  return out;
}

}  // namespace squall::truth
