// What a frame must show, computed on the host from the scene alone (its camera, geometry and
// materials) and from the sky model's outputs (sunSky()), never from a backend's image.
//
// What is independent of the shaders, and what is not: the view ray of each pixel comes from
// the camera (a look-at basis and the field of view, in double precision), not from the
// frame's inverse view-projection; which pixels see only sky, and which points are lit or in
// shadow, come from the scene's geometry (a ray against boxes and planes), not from the depth
// or the shadow map. The sky's colours are sunSky()'s (the same function that fills the frame's
// uniforms: the issue asks for the sky from sunSky(), so what this checks is everything after
// it: the upload, the ray, the blend, the sun's disc and halo); the sky's blend between horizon
// and zenith, the sun's disc and halo, the rough dielectric's BRDF and the tone curve are the
// models the frame documents (frame_common.glsl, lighting.frag, tonemap.frag), written here
// again from their formulas.
#pragma once

#include <squall/techniques/frame.h>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <cstdint>
#include <vector>

namespace squall::techniques::host {

// The ray through the centre of pixel (x, y), row 0 at the top: the camera's look-at basis (+y
// up; north when it looks straight up or down, as Renderer::setCamera documents) and its
// vertical field of view over the image's aspect. Unit length.
glm::dvec3 viewRay(const Camera& camera, RenderSize size, uint32_t x, uint32_t y);

// Where a ray enters an axis-aligned box (0 if it starts inside), or infinity if it misses it.
double rayEntersBox(glm::dvec3 origin, glm::dvec3 direction, glm::dvec3 lo, glm::dvec3 hi);

// Whether a ray from `origin` provably reaches nothing of the scene: it misses the scene's
// bounding box, widened by a metre so that no triangle edge on the box can catch a pixel.
bool seesOnlySky(const Scene& scene, glm::dvec3 origin, glm::dvec3 direction);

// The full-resolution texels whose lighting makes pixel (x, y) of the frame's radiance: at full
// resolution the pixel itself; at half resolution, each half-resolution texel that the upsample
// weighs with a non-zero bilinear weight, which the lighting pass lit at full-resolution texel
// 2i (lighting.frag). The upsample's output is a convex combination of those (upsample.frag:
// positive weights, normalised), so it lies between their smallest and largest value.
std::vector<glm::uvec2> lightingSources(uint32_t x, uint32_t y, RenderSize size, bool halfResolution);

// The sky's radiance in a direction (frame_common.glsl's skyRadiance): sunSky()'s horizon and
// zenith blended by the square root of the elevation, a dim 0.35 of the horizon below it, the
// sun's disc (radiance 2000 x its illuminance, between 0.256 and 0.512 degrees from its centre)
// and its halo (2 x illuminance x cos^400 of the angle).
glm::dvec3 skyRadiance(const SunSky& sky, glm::dvec3 direction);

// How far the frame's view ray of a sky pixel may be from the exact one: the lighting pass
// reconstructs it through the inverse view-projection, which Renderer::setCamera computes in
// float and which is ill-conditioned (far / near = 10^4). Evaluating that reconstruction in
// float on the host gives rays up to 5.8e-4 rad off for the sun view and 1.1e-3 for the hard
// case far outside the town (against the exact ray in double); the devices' own evaluation
// differs again (the smallest allowance that passes every backend and tier here is 6e-4, of
// 4e-4, 6e-4, 8e-4, 1e-3). 2e-3 rad is allowed: one pixel of the sun view (20 degrees over 180
// rows), a tenth of one at 60 degrees over 54.
constexpr double kRayUncertainty = 2e-3;

// Per channel, the least and the most any value is allowed to be.
struct Range {
  glm::dvec3 lo{0}, hi{0};
  void widen(const Range& other);
};
// skyRadiance over every direction within kRayUncertainty of `direction`: its blend is monotonic
// in the elevation and its sun in the angle to the sun, so the bounds come from the ends of
// those two intervals.
Range skyRange(const SunSky& sky, glm::dvec3 direction);

// Radiance of an upward face (normal +y) of a rough dielectric (roughness 1, metallic 0, f0 =
// 0.04) of the given albedo, seen from direction v (unit, toward the eye), lit by the sun
// (sunVisible: 1 lit, 0 in shadow) and the sky: N.L E_sun albedo / pi plus the sky's ambient,
// with what the frame's BRDF adds at roughness 1: the diffuse is (1 - F) Lambert (Schlick's F),
// GGX's D is 1/pi and the height-correlated Smith visibility 1 / (2 (N.L + N.V)) (Heitz 2014,
// alpha = 1), so the sun's specular lobe is F / (2 pi (N.L + N.V)); the sky's diffuse on an
// upward face is albedo x skyAmbient (sky.h: skyAmbient is irradiance / pi), its specular
// skyAmbient x (f0 A + B) with Karis' fit at roughness 1 (A = 0.4524, B = -0.0024, independent
// of N.V).
glm::dvec3 roughDielectricFacingUp(const SunSky& sky, glm::dvec3 albedo, glm::dvec3 v, double sunVisible);

// The tone mapping of the output (tonemap.cpp, tonemap.frag): the exposure that maps a white
// Lambertian surface lying in this hour's light (horizontal illuminance, floored at 0.15 so
// that night stays dark) to 1, times 2^bias, then ACES (Narkowicz's fit) or Reinhard, then the
// sRGB encoding, rounded to the nearest 8-bit code.
struct ToneMap {
  double exposure = 1;
  bool reinhard = false;
  static ToneMap of(const SunSky& sky, const ResolvedTier& tier);
  uint8_t code(double radiance) const;
};

double srgbToLinear(double encoded);

}  // namespace squall::techniques::host
