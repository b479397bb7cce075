// Ray-traced references per pixel of a view, over the scene's triangles (SceneTracer),
// independent of the screen: for the ambient occlusion modules (techniques/ao,
// techniques/world_ao) and for the GI's indirect diffuse (techniques/gi).
//
// Ambient obscurance with SAO's falloff: at the point p seen through the pixel, with normal n,
//   A = 1 - (1 / pi) integral over the hemisphere of rho(t(w)) cos(theta) dw,
//   rho(t) = max(1 - t^2 / r^2, 0)^3 (the (r^2 - v.v)^3 / r^6 of SAO's estimator, HPG 2012,
// equation 10), t(w) the distance to the first surface along w (rho = 0 when none within r),
// estimated with `rays` cosine-weighted directions (Malley): the estimate's standard deviation
// is at most 1 / (2 sqrt(rays)) per pixel (rho in [0, 1]).
// Sky visibility (what World AO approximates): V = (1 / pi) integral of [no surface along w]
// cos(theta) dw, unbounded; the same noise bound.
// Pixels that see only sky get 1 (both); each pixel's rays are seeded by its index alone, so the
// result is the same for any thread count.
#pragma once

#include <squall/techniques/frame.h>
#include <squall/truth.h>

#include <vector>

namespace squall::truth {

enum class AoReference { Obscurance, SkyVisibility };

// At one point p with unit normal n (rays leave from p, which the caller lifts off its surface):
// `rays` cosine-weighted directions from the stream seeded by `seed`.
double obscuranceAt(const SceneTracer& tracer, glm::vec3 p, glm::vec3 n, float radius, uint32_t rays, uint64_t seed);
double skyVisibilityAt(const SceneTracer& tracer, glm::vec3 p, glm::vec3 n, uint32_t rays, uint64_t seed);

// What pixel `pixel` (row-major, row 0 at the top) of `size` through `camera` sees: the point 1 mm
// off its surface on the side the camera sees, and the shading normal on that side; empty when
// the ray meets nothing.
struct SurfacePoint {
  glm::vec3 origin, normal;
};
std::optional<SurfacePoint> pixelSurface(const SceneTracer& tracer, const techniques::Camera& camera,
                                         techniques::RenderSize size, size_t pixel);

// Row-major, row 0 at the top, one value per pixel of `size` through `camera`.
std::vector<double> ambientReference(const SceneTracer& tracer, const techniques::Camera& camera,
                                     techniques::RenderSize size, AoReference what, float radius, uint32_t rays);

// The sun's single bounce at each pixel's surface (sunBounce about the pixel's normal, nothing
// clipped: the whole scene's one bounce of a white sun of unit illuminance), irradiance rgb; 0
// where the pixel sees only sky. `rays` cosine-weighted rays per pixel, seeded by its index;
// meanStandardError (when given): the estimates' mean standard error over pixels and channels.
std::vector<glm::vec3> bounceReference(const SceneTracer& tracer, const techniques::Camera& camera,
                                       techniques::RenderSize size, glm::vec3 sunDirection, uint32_t rays,
                                       double* meanStandardError = nullptr);

}  // namespace squall::truth
