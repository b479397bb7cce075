// Ray-traced references per pixel of a view (squall/truth_ao.h): ambient obscurance, sky
// visibility and the sun's bounce.
#include <squall/truth_ao.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

namespace squall::truth {

double obscuranceAt(const SceneTracer& tracer, glm::vec3 p, glm::vec3 n, float radius, uint32_t rays, uint64_t seed) {
  Rng rng(seed, 0x5a0);
  double sum = 0;
  for (uint32_t k = 0; k < rays; ++k) {
    const float u1 = rng.uniform(), u2 = rng.uniform();
    const auto h = tracer.intersect(p, cosineHemisphere(n, u1, u2), 0, radius);
    if (!h) continue;
    const double q = 1 - double(h->t) * h->t / (double(radius) * radius);
    sum += q > 0 ? q * q * q : 0.0;
  }
  return 1 - sum / rays;
}

double skyVisibilityAt(const SceneTracer& tracer, glm::vec3 p, glm::vec3 n, uint32_t rays, uint64_t seed) {
  Rng rng(seed, 0x5a0);
  double sum = 0;
  for (uint32_t k = 0; k < rays; ++k) {
    const float u1 = rng.uniform(), u2 = rng.uniform();
    sum += tracer.occluded(p, cosineHemisphere(n, u1, u2)) ? 0.0 : 1.0;
  }
  return sum / rays;
}

std::optional<SurfacePoint> pixelSurface(const SceneTracer& tracer, const techniques::Camera& camera,
                                         techniques::RenderSize size, size_t pixel) {
  // The pixel's ray from the camera's look-at basis in double (as Renderer::setCamera frames it:
  // +y up, vertical field of view over the image's aspect), through the pixel's centre.
  const glm::dvec3 eye(camera.position), forward = glm::normalize(glm::dvec3(camera.target) - eye);
  glm::dvec3 up(0, 1, 0);
  if (std::abs(glm::dot(forward, up)) > 0.999) up = glm::dvec3(0, 0, -1);
  const glm::dvec3 right = glm::normalize(glm::cross(forward, up)), trueUp = glm::cross(right, forward);
  const double tanY = std::tan(glm::radians(double(camera.fovYDegrees)) / 2);
  const double tanX = tanY * double(size.width) / double(size.height);
  const uint32_t x = uint32_t(pixel % size.width), y = uint32_t(pixel / size.width);
  const double sx = (2 * (x + 0.5) / size.width - 1) * tanX, sy = (1 - 2 * (y + 0.5) / size.height) * tanY;
  const glm::vec3 dir(glm::normalize(forward + sx * right + sy * trueUp));
  const auto hit = tracer.intersect(glm::vec3(eye), dir, camera.nearPlane);
  if (!hit) return std::nullopt;
  glm::vec3 n = hit->shadingNormal;
  if (glm::dot(n, dir) > 0) n = -n;  // the side the camera sees
  // Rays leave 1 mm above the surface along the geometric normal (on the seen side).
  glm::vec3 g = hit->geometricNormal;
  if (glm::dot(g, dir) > 0) g = -g;
  return SurfacePoint{hit->position + g * 1e-3f, n};
}

std::vector<double> ambientReference(const SceneTracer& tracer, const techniques::Camera& camera,
                                     techniques::RenderSize size, AoReference what, float radius, uint32_t rays) {
  std::vector<double> out(size_t(size.width) * size.height, 1.0);
  parallelFor(out.size(), [&](size_t i) {
    const auto s = pixelSurface(tracer, camera, size, i);
    if (!s) return;
    out[i] = what == AoReference::SkyVisibility ? skyVisibilityAt(tracer, s->origin, s->normal, rays, i)
                                                : obscuranceAt(tracer, s->origin, s->normal, radius, rays, i);
  });
  return out;
}

std::vector<glm::vec3> bounceReference(const SceneTracer& tracer, const techniques::Camera& camera,
                                       techniques::RenderSize size, glm::vec3 sunDirection, uint32_t rays,
                                       double* meanStandardError) {
  std::vector<glm::vec3> out(size_t(size.width) * size.height, glm::vec3(0)), error(out.size(), glm::vec3(0));
  parallelFor(out.size(), [&](size_t i) {
    const auto s = pixelSurface(tracer, camera, size, i);
    if (!s) return;
    const BounceEstimate e = sunBounce(tracer, s->origin, {s->normal}, sunDirection, 3.0e38f, rays, i);
    out[i] = e.irradiance[0];
    error[i] = e.standardError[0];
  });
  if (meanStandardError) {
    double sum = 0;
    for (const glm::vec3& e : error) sum += double(e.r + e.g + e.b) / 3;
    *meanStandardError = sum / double(std::max<size_t>(error.size(), 1));
  }
  return out;
}

}  // namespace squall::truth
