// Ground truth independent of the rasterizer: the scene's triangles traced with Embree, and
// deterministic Monte-Carlo sampling (the same numbers for any thread count and any run).
//
//   truth::SceneTracer tracer(scene);                // every instance's world triangles
//   if (auto hit = tracer.intersect(o, d)) ...       // nearest hit: position, normals, albedo
//   tracer.occluded(o, d, 0, maxT);                  // any hit in [tMin, tMax]
//   truth::parallelFor(n, [&](size_t i) { ... });    // over the machine's cores
//
// The tracer is immutable after construction; intersect and occluded may be called from any
// number of threads at once.
#pragma once

#include <squall/techniques/scene.h>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <memory>
#include <optional>

namespace squall::truth {

struct Hit {
  float t = 0;                 // distance along the (unit) ray direction
  glm::vec3 position{0};       // world
  glm::vec3 geometricNormal{0};  // unit, the triangle's front side (counter-clockwise winding)
  glm::vec3 shadingNormal{0};  // unit, interpolated vertex normal, on the geometric normal's side
  bool frontFace = true;       // the ray arrived on the front side
  uint32_t instance = 0, triangle = 0;
  uint32_t material = 0;       // index into Scene::materials
  glm::vec2 uv{0};             // interpolated texture coordinates
};

class SceneTracer {
 public:
  // Builds the BVH over every instance's triangles in world space (high-quality, robust build).
  // Throws squall::Error when Embree fails (naming its error), or when a mesh has an index
  // out of range.
  explicit SceneTracer(const techniques::Scene& scene);
  ~SceneTracer();
  SceneTracer(const SceneTracer&) = delete;
  SceneTracer& operator=(const SceneTracer&) = delete;

  // The nearest hit on [tMin, tMax] along a unit direction; both faces hit.
  std::optional<Hit> intersect(glm::vec3 origin, glm::vec3 direction, float tMin = 0,
                               float tMax = 3.0e38f) const;
  // Whether anything lies on [tMin, tMax].
  bool occluded(glm::vec3 origin, glm::vec3 direction, float tMin = 0, float tMax = 3.0e38f) const;

  // The material's linear base colour at the hit: the factor times the base-colour texture
  // (sRGB decoded, bilinear, wrapped, at full resolution), as the G-buffer samples it at mip 0.
  glm::vec3 albedo(const Hit& hit) const;
  // The material's roughness and metalness at the hit (factor times texture G and B).
  glm::vec2 roughnessMetallic(const Hit& hit) const;

  size_t triangleCount() const;
  const techniques::Scene& scene() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The sun's single bounce at a point, the GI bake's model traced instead of rasterized: the
// irradiance E(b) = int L(w) max(w . b, 0) dw for each direction b, where L is the radiance of
// the first surface a ray meets, lit by a white sun of unit illuminance from sunDirection
// (Lambert: albedo / pi x max(n . l, 0) x the sun's visibility, traced to infinity), 0 for back
// faces and for nothing within the cube-map far plane (a hit counts when t max(|w.x|, |w.y|,
// |w.z|) <= farPlane, the bake's cube camera's clip). Estimated with `samples` cosine-weighted
// directions about each b: E = pi / N sum L, with its standard error (the estimator's own noise).
// The radiance toward `position` along -w of the first surface the ray from position along unit
// direction w meets, in the model above (0 for a back face, for nothing within the far plane, or
// with the sun down): what sunBounce integrates.
glm::vec3 sunBounceRadiance(const SceneTracer& tracer, glm::vec3 position, glm::vec3 w, glm::vec3 sunDirection,
                            float farPlane);
// The same with the sun's second bounce: the first surface's radiance is albedo / pi x (the sun on
// it, shadowed, plus the irradiance of the sun's single bounce on it, estimated by one cosine-
// weighted ray about its shading normal from (u1, u2) whose hit's sunBounceRadiance, unclipped,
// times pi is the estimate: unbiased). The bake's gi.bounces = 2 takes that irradiance from the
// probe's own first bounce instead.
glm::vec3 sunTwoBounceRadiance(const SceneTracer& tracer, glm::vec3 position, glm::vec3 w, glm::vec3 sunDirection,
                               float farPlane, float u1, float u2);
struct BounceEstimate {
  explicit BounceEstimate(size_t directions = 0) : irradiance(directions), standardError(directions) {}
  std::vector<glm::vec3> irradiance, standardError;  // per direction, rgb
};
BounceEstimate sunBounce(const SceneTracer& tracer, glm::vec3 position, const std::vector<glm::vec3>& directions,
                         glm::vec3 sunDirection, float farPlane, uint32_t samples, uint64_t seed, uint32_t bounces = 1);

// The sky's light at a point, the GI bake's sky slots (gi.sky = probes) traced: per unit radiance
// of the sky's horizon and zenith colours (sky.h skyGradient), the irradiance E(b) for each
// direction b of the radiance along each ray: the sky's gradient where nothing lies within the
// far plane (clipped as sunBounceRadiance clips), 0 for a back face, and for a front face its
// albedo / pi times the sky's irradiance on it, traced (a cosine-weighted ray about its shading
// normal that escapes to infinity sees the sky: one sample per ray, unbiased), which the bake
// takes unoccluded instead. Cosine-weighted about each b, with standard errors.
struct SkyLightEstimate {
  explicit SkyLightEstimate(size_t directions = 0)
      : horizon(directions), zenith(directions), horizonError(directions), zenithError(directions) {}
  std::vector<glm::vec3> horizon, zenith, horizonError, zenithError;  // per direction, rgb
};
SkyLightEstimate skyLight(const SceneTracer& tracer, glm::vec3 position, const std::vector<glm::vec3>& directions,
                          float farPlane, uint32_t samples, uint64_t seed);

// PCG32 (O'Neill 2014, pcg-random.org, "PCG XSH RR 64/32"): small, fast, statistically good,
// and seedable per sample index so that results do not depend on the order work is done in.
class Rng {
 public:
  explicit Rng(uint64_t seed, uint64_t stream = 0);
  uint32_t next();
  float uniform();  // [0, 1), 24 bits

 private:
  uint64_t state_ = 0, inc_ = 0;
};

// Directions about a unit normal n from two uniform numbers in [0, 1).
// Cosine-weighted: pdf cos(theta) / pi (Malley's method: a uniform disc point lifted, PBRT 3
// 13.6.3). Uniform: pdf 1 / (2 pi).
glm::vec3 cosineHemisphere(glm::vec3 n, float u1, float u2);
glm::vec3 uniformHemisphere(glm::vec3 n, float u1, float u2);
// An orthonormal basis (t, b) with t x b = n (Duff et al., "Building an Orthonormal Basis,
// Revisited", JCGT 2017).
void orthonormalBasis(glm::vec3 n, glm::vec3& t, glm::vec3& b);

// fn(i) for i in [0, count), spread over the machine's hardware threads (SQUALL_TRUTH_THREADS
// overrides the count); the first exception thrown is rethrown after all workers stop.
void parallelFor(size_t count, const std::function<void(size_t)>& fn);

}  // namespace squall::truth
