#include "frame_maths.h"

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace squall::techniques::host {
namespace {

constexpr double kPi = std::numbers::pi;

double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

// The sky's two parts: the dome, a function of the elevation's sine h; the sun, of the cosine
// c of the angle to it.
glm::dvec3 dome(const SunSky& sky, double h) {
  const glm::dvec3 horizon(sky.skyHorizon), zenith(sky.skyZenith);
  return h < 0 ? horizon * 0.35 : glm::mix(horizon, zenith, std::sqrt(std::min(h, 1.0)));
}
glm::dvec3 sun(const SunSky& sky, double c) {
  return glm::dvec3(sky.sunIlluminance) *
         (smoothstep(0.99996, 0.99999, c) * 2000 + std::pow(std::max(c, 0.0), 400) * 2);
}

}  // namespace

glm::dvec3 viewRay(const Camera& camera, RenderSize size, uint32_t x, uint32_t y) {
  const glm::dvec3 forward = glm::normalize(glm::dvec3(camera.target) - glm::dvec3(camera.position));
  const glm::dvec3 up = std::abs(forward.y) > 0.999 ? glm::dvec3(0, 0, -1) : glm::dvec3(0, 1, 0);
  const glm::dvec3 right = glm::normalize(glm::cross(forward, up)), top = glm::cross(right, forward);
  const double t = std::tan(glm::radians(double(camera.fovYDegrees)) / 2), aspect = double(size.width) / size.height;
  const double u = (x + 0.5) / size.width * 2 - 1, v = 1 - (y + 0.5) / size.height * 2;
  return glm::normalize(forward + right * (u * t * aspect) + top * (v * t));
}

double rayEntersBox(glm::dvec3 origin, glm::dvec3 direction, glm::dvec3 lo, glm::dvec3 hi) {
  // Slab test: the ray is inside the box over the intersection of the intervals over which it
  // is inside each pair of planes; it enters the box where that intersection starts, if it is
  // not empty.
  double enter = 0, leave = INFINITY;
  for (int a = 0; a < 3; ++a) {
    if (direction[a] == 0) {
      if (origin[a] < lo[a] || origin[a] > hi[a]) return INFINITY;
      continue;
    }
    const double t0 = (lo[a] - origin[a]) / direction[a], t1 = (hi[a] - origin[a]) / direction[a];
    enter = std::max(enter, std::min(t0, t1));
    leave = std::min(leave, std::max(t0, t1));
  }
  return enter <= leave ? enter : INFINITY;
}

bool seesOnlySky(const Scene& scene, glm::dvec3 origin, glm::dvec3 direction) {
  const glm::dvec3 margin(1.0);
  return rayEntersBox(origin, direction, glm::dvec3(scene.boundsMin) - margin, glm::dvec3(scene.boundsMax) + margin) ==
         INFINITY;
}

std::vector<glm::uvec2> lightingSources(uint32_t x, uint32_t y, RenderSize size, bool halfResolution) {
  if (!halfResolution) return {{x, y}};
  // upsample.frag: pixel p lies at half-resolution coordinate p / 2, between texels floor(p / 2)
  // and the next (clamped to the image); an even coordinate weighs only the first.
  const glm::uvec2 half((size.width + 1) / 2, (size.height + 1) / 2);
  std::vector<glm::uvec2> out;
  for (uint32_t j = 0; j < (y % 2 ? 2u : 1u); ++j)
    for (uint32_t i = 0; i < (x % 2 ? 2u : 1u); ++i) {
      const glm::uvec2 s = glm::min(glm::uvec2(x / 2 + i, y / 2 + j), half - 1u);
      out.push_back(s * 2u);
    }
  return out;
}

glm::dvec3 skyRadiance(const SunSky& sky, glm::dvec3 direction) {
  return dome(sky, direction.y) + sun(sky, glm::dot(direction, glm::dvec3(sky.sunDirection)));
}

void Range::widen(const Range& other) {
  lo = glm::min(lo, other.lo);
  hi = glm::max(hi, other.hi);
}

Range skyRange(const SunSky& sky, glm::dvec3 direction) {
  const double d = kRayUncertainty;
  const double elevation = std::asin(std::clamp(direction.y, -1.0, 1.0));
  const double toSun = std::acos(std::clamp(glm::dot(direction, glm::dvec3(sky.sunDirection)), -1.0, 1.0));
  // The dome at both ends of the elevation interval, and at the horizon if it lies inside (the
  // step to the dim ground tone); the sun at the nearest and the farthest angle.
  Range r{dome(sky, std::sin(elevation - d)), dome(sky, std::sin(elevation - d))};
  r.widen({dome(sky, std::sin(elevation + d)), dome(sky, std::sin(elevation + d))});
  if (std::abs(elevation) <= d) r.widen({dome(sky, 0), dome(sky, 0)});
  if (elevation + d >= kPi / 2) r.widen({dome(sky, 1), dome(sky, 1)});
  r.lo += sun(sky, std::cos(std::min(toSun + d, kPi)));
  r.hi += sun(sky, std::cos(std::max(toSun - d, 0.0)));
  return r;
}

glm::dvec3 roughDielectricFacingUp(const SunSky& sky, glm::dvec3 albedo, glm::dvec3 v, double sunVisible) {
  const glm::dvec3 n(0, 1, 0), l(sky.sunDirection), h = glm::normalize(v + l);
  const glm::dvec3 e(sky.sunIlluminance), ambient(sky.skyAmbient);
  const double nl = std::max(glm::dot(n, l), 0.0), nv = std::max(glm::dot(n, v), 1e-4);
  const double vh = std::max(glm::dot(v, h), 0.0);
  const double f0 = 0.04, f = f0 + (1 - f0) * std::pow(1 - vh, 5);
  const glm::dvec3 sunLight = ((1 - f) * albedo / kPi + f / (2 * kPi * (nl + nv))) * e * nl * sunVisible;
  return sunLight + albedo * ambient + ambient * (f0 * 0.4524 - 0.0024);
}

ToneMap ToneMap::of(const SunSky& sky, const ResolvedTier& tier) {
  const double horizontal = sky.sunLuminance * std::max(double(sky.sunDirection.y), 0.0) + kPi * sky.skyLuminance;
  return {.exposure = std::exp2(tier.getFloat("output", "exposure")) * kPi / std::max(horizontal, 0.15),
          .reinhard = tier.getEnum("tonemap", "operator") == "reinhard"};
}

uint8_t ToneMap::code(double radiance) const {
  const double x = radiance * exposure;
  const double mapped =
      reinhard ? x / (1 + x) : std::clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
  const double encoded = mapped <= 0.0031308 ? 12.92 * mapped : 1.055 * std::pow(mapped, 1 / 2.4) - 0.055;
  return uint8_t(std::lround(std::clamp(encoded, 0.0, 1.0) * 255));
}

double srgbToLinear(double encoded) {
  return encoded <= 0.04045 ? encoded / 12.92 : std::pow((encoded + 0.055) / 1.055, 2.4);
}

}  // namespace squall::techniques::host
