#include <squall/techniques/sky.h>

#include <squall/rhi/types.h>

#include <glm/exponential.hpp>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace squall::techniques {
namespace {

float luminance(glm::vec3 c) { return 0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b; }

// Kasten & Young (1989): relative optical air mass, finite at the horizon.
float airMass(float elevationDegrees) {
  const float e = std::max(elevationDegrees, -0.5f);
  return 1.0f / (std::sin(glm::radians(e)) + 0.50572f * std::pow(e + 6.07995f, -1.6364f));
}

}  // namespace

float effectiveCloudCover(float cloudCover, float rain) {
  return rain > 0 ? std::max(cloudCover, std::min(1.0f, 0.6f + 0.4f * rain)) : cloudCover;
}

SunSky sunSky(float hour, float latitudeDegrees, int dayOfYear, float cloudCover) {
  if (!(cloudCover >= 0 && cloudCover <= 1))
    throw Error("cloud cover " + std::to_string(cloudCover) + " is outside [0, 1]");
  if (!(hour >= 0 && hour <= 24)) throw Error("time of day " + std::to_string(hour) + " is outside [0, 24] hours");
  if (!(latitudeDegrees >= -90 && latitudeDegrees <= 90))
    throw Error("latitude " + std::to_string(latitudeDegrees) + " is outside [-90, 90] degrees");
  if (dayOfYear < 1 || dayOfYear > 366) throw Error("day of year " + std::to_string(dayOfYear) + " is outside [1, 366]");

  // Solar declination (Cooper's approximation) and hour angle.
  const float decl = glm::radians(-23.44f) * std::cos(glm::radians(360.0f / 365.0f * float(dayOfYear + 10)));
  const float h = glm::radians(15.0f * (hour - 12.0f));
  const float lat = glm::radians(latitudeDegrees);
  const float up = std::sin(lat) * std::sin(decl) + std::cos(lat) * std::cos(decl) * std::cos(h);
  const float east = -std::cos(decl) * std::sin(h);
  const float north = std::sin(decl) * std::cos(lat) - std::cos(decl) * std::sin(lat) * std::cos(h);

  SunSky s;
  s.sunDirection = glm::normalize(glm::vec3(east, up, -north));
  s.sunElevationDegrees = glm::degrees(std::asin(std::clamp(up, -1.0f, 1.0f)));

  // Direct sun: extinction by Rayleigh (sea-level coefficients x 8 km scale height) and Mie
  // (aerosol, grey) along the air mass; faded out as the disc sets.
  const glm::vec3 rayleighDepth(0.0464f, 0.108f, 0.265f);
  const float mieDepth = 0.05f;
  const float m = airMass(s.sunElevationDegrees);
  const float disc = glm::smoothstep(-0.8f, 0.5f, s.sunElevationDegrees);
  s.sunIlluminance = glm::exp(-m * (rayleighDepth + mieDepth)) * disc;

  // Sky: blue by day (scattered light grows with the sun's height), orange-pink at the horizon
  // through twilight, a faint blue moonlit floor at night.
  const float day = std::clamp(up, 0.0f, 1.0f);
  const float twilight = glm::smoothstep(-12.0f, 2.0f, s.sunElevationDegrees) * (1.0f - glm::smoothstep(2.0f, 20.0f, s.sunElevationDegrees));
  const glm::vec3 blue(0.20f, 0.40f, 1.0f), dusk(0.95f, 0.45f, 0.25f), night(0.0015f, 0.0025f, 0.006f);
  // Scaled so that on a clear day the sky gives about a fifth of the light on the ground.
  const float dayStrength = 0.01f + 0.13f * std::pow(day, 0.6f);
  s.skyZenith = blue * dayStrength * glm::smoothstep(-6.0f, 4.0f, s.sunElevationDegrees) + night;
  s.skyHorizon = glm::mix(blue * 1.3f, dusk, twilight) * dayStrength * glm::smoothstep(-10.0f, 2.0f, s.sunElevationDegrees) + night;
  s.skyAmbient = 0.5f * (s.skyZenith + s.skyHorizon);

  // Clouds (sky.h: Kasten and Czeplak 1980 for the light, the CIE overcast sky for its gradation).
  if (cloudCover > 0) {
    const float c = cloudCover;
    const float global = 1.0f - 0.75f * std::pow(c, 3.4f);
    const float sunScale = global * (0.7f - 0.7f * c * c) / 0.7f;
    const float skyScale = global * (0.3f + 0.7f * c * c) / 0.3f;
    s.sunIlluminance *= sunScale;
    // The overcast dome of the same ambient luminance: zenith 1.5 Y, horizon 0.5 Y, so that
    // skyAmbient = (zenith + horizon) / 2 has luminance Y.
    const float y = skyScale * luminance(s.skyAmbient);
    s.skyZenith = glm::mix(s.skyZenith * skyScale, glm::vec3(1.5f * y), c);
    s.skyHorizon = glm::mix(s.skyHorizon * skyScale, glm::vec3(0.5f * y), c);
    s.skyAmbient = 0.5f * (s.skyZenith + s.skyHorizon);
  }
  s.cloudCover = cloudCover;
  s.sunLuminance = luminance(s.sunIlluminance);
  s.skyLuminance = luminance(s.skyAmbient);
  return s;
}

glm::vec2 skyGradient(float y) {
  if (y < 0) return {0.35f, 0.0f};
  const float s = std::sqrt(std::min(y, 1.0f));
  return {1 - s, s};
}

}  // namespace squall::techniques
