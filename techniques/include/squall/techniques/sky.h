// Time of day: where the sun is, what colour it and the sky are, from the hour and a latitude.
//
// World axes: +x east, +y up, +z south (right-handed, so -z is north). Light is in relative
// units: 1 is the illuminance of a sun at the zenith above the atmosphere, so an exposure
// chosen once works from noon to dusk.
#pragma once

#include <glm/vec3.hpp>

namespace squall::techniques {

struct SunSky {
  glm::vec3 sunDirection{0, 1, 0};  // unit vector toward the sun (may point below the horizon)
  float sunElevationDegrees = 90;
  glm::vec3 sunIlluminance{0};      // colour and strength of direct sunlight on a surface facing it
  glm::vec3 skyAmbient{0};          // irradiance / pi from the sky dome on an upward surface
  glm::vec3 skyZenith{0};           // radiance of the sky straight up (background)
  glm::vec3 skyHorizon{0};          // radiance of the sky at the horizon (background)
  // What the GI issue multiplies its normalized (unit-sun, unit-sky) irradiance probes by to
  // get this hour's light: the luminance of the sun's and the sky's contributions.
  float sunLuminance = 0;
  float skyLuminance = 0;
};

// hour in [0, 24] local solar time, latitude in [-90, 90] degrees, dayOfYear in [1, 366].
// Throws squall::Error naming the argument when one is out of range.
SunSky sunSky(float hour, float latitudeDegrees, int dayOfYear);

}  // namespace squall::techniques
