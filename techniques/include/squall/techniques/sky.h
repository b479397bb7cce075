// Time of day: where the sun is, what colour it and the sky are, from the hour and a latitude.
//
// World axes: +x east, +y up, +z south (right-handed, so -z is north). Light is in relative
// units: 1 is the illuminance of a sun at the zenith above the atmosphere, so an exposure
// chosen once works from noon to dusk.
#pragma once

#include <glm/vec2.hpp>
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
  float cloudCover = 0;  // the cover this sky was made with (sunSky's cloudCover)
};

// hour in [0, 24] local solar time, latitude in [-90, 90] degrees, dayOfYear in [1, 366],
// cloudCover in [0, 1] (0: the clear sky). Throws squall::Error naming the argument when one is
// out of range.
//
// Cloud cover (the wet-weather issue, #17) acts on the clear sky's light after Kasten and
// Czeplak ("Solar and terrestrial radiation dependent on the amount and type of cloud", Solar
// Energy 24, 1980), with the cover c = N/8 in oktas: the global irradiance on the ground is
// G(c) = G(0) (1 - 0.75 c^3.4) and its diffuse fraction D/G = 0.3 + 0.7 c^2. The sun's
// illuminance is scaled by the direct part relative to the clear sky's, (1 - 0.75 c^3.4)
// (0.7 - 0.7 c^2) / 0.7, and the sky's light by the diffuse part's, (1 - 0.75 c^3.4) (0.3 + 0.7
// c^2) / 0.3: at c = 1 there is no direct sun and the sky gives 0.83 of the clear sky's light.
// The sky's colour goes from the clear sky's to a grey of the same luminance with the CIE
// overcast sky's gradation (Moon and Spencer 1942: L(theta) = L_z (1 + 2 cos theta) / 3, so the
// horizon is a third of the zenith), blended by c. sunLuminance and skyLuminance are those of the
// clouded light: what the GI de-normalizes with is what the lighting shades with.
SunSky sunSky(float hour, float latitudeDegrees, int dayOfYear, float cloudCover = 0);

// The cloud cover a weather gives the sky: its own, or, in rain, at least 0.6 + 0.4 rain
// (squall's choice: a shower falls from a mostly covered sky, a downpour from an overcast one).
float effectiveCloudCover(float cloudCover, float rain);

// The frame's sky background without the sun (shaders/common/frame_common.glsl, skyRadiance):
// the radiance toward unit direction w is skyHorizon g.x + skyZenith g.y with g = skyGradient(w.y):
// (1 - sqrt(y), sqrt(y)) above the horizon, (0.35, 0) below (the dim ground/sea tone). The sun's
// disc and halo are not in it (the sun's light is the direct term and what bounces of it).
glm::vec2 skyGradient(float y);

}  // namespace squall::techniques
