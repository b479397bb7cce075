// The fog module's volume (after Wronski, "Volumetric Fog: Unified compute shader based solution
// to atmospheric scattering", SIGGRAPH 2014): a camera-frustum-aligned grid of froxels, W x H
// cells on screen and S depth slices out to `range` metres, the slices denser near the camera.
//
// Slice boundaries are at view-axis depths d(s) = range * (s / S)^k, s = 0..S (k = 1: uniform;
// the tiers use k = 2); a froxel's texel (i, j, s) covers [d(s), d(s + 1)] along the ray
// through the centre of screen cell (i, j). The volumes hold, per texel:
//   the medium  (fog_froxel.comp): rgb the in-scattered radiance per metre S = sigma_s * L_in,
//                                  a the extinction sigma_t (per metre), at one sample of the cell;
//   the integral (fog_integrate.comp): rgb the light scattered toward the camera between it and
//                                  the cell's far boundary d(s + 1), a the transmittance to there.
#ifndef SQUALL_FOG_COMMON_GLSL
#define SQUALL_FOG_COMMON_GLSL

#include "frame_common.glsl"

layout(set = 0, binding = 1, std140) uniform FogUniforms {
  mat4 prevViewProj;  // the previous frame's camera (reprojection of the history)
  vec4 grid;          // x cells across, y cells down, z slices S, w range (m)
  vec4 slicing;       // x distribution exponent k, y 1 / k, z this frame's sample in the cell [0, 1), w history weight (0: none)
  vec4 medium;        // x extinction at the base height (1/m, rain included), y base height (m), z falloff (1/m), w albedo
  vec4 phase;         // x Henyey-Greenstein g, y noise amplitude, z time (s), w noise frequency (1/m)
  vec4 wind;          // xy wind (m/s) along x and z, z 1 when the camera has not moved (the history is read in place)
  vec4 prevCamera;    // xyz the previous frame's camera position
  vec4 prevForward;   // xyz the previous frame's view axis
} fog;

// View-axis depth of slice boundary s (continuous; the inverse is fog_lookup.glsl's, from fogParams).
float sliceDepth(float s) { return fog.grid.w * pow(s / fog.grid.z, fog.slicing.x); }

// The unit ray through the centre of screen cell `cell` (row 0 at the top), from the camera.
vec3 cellRay(vec2 cell) {
  vec2 uv = (cell + 0.5) / fog.grid.xy;
  return normalize(worldPosition(uv, 1.0) - frame.cameraPosition.xyz);
}

// Henyey and Greenstein (1941), normalized over the sphere: p(theta) = (1 - g^2) /
// (4 pi (1 + g^2 - 2 g cos theta)^(3/2)), its integral over all directions is 1. cos theta is
// between the light's direction of travel and the scattered direction.
float henyeyGreenstein(float cosTheta, float g) {
  float d = 1.0 + g * g - 2.0 * g * cosTheta;
  return (1.0 - g * g) / (4.0 * kPi * d * sqrt(d));
}

// (1 - e^-x) / x, with its limit 1 at x = 0: the fraction of a segment's source that
// leaves it (Hillaire 2015's S_int = (S - S e^(-sigma_t d)) / sigma_t = S d (1 - e^-x) / x,
// x = sigma_t d). Below x = 0.1 the Taylor series (terms to x^6, truncation < x^7 / 8! = 2.5e-12)
// instead of the difference, whose rounding would be 6e-8 / x relative.
float escapeFraction(float x) {
  if (abs(x) < 0.1) return 1.0 - x * (1.0 / 2.0 - x * (1.0 / 6.0 - x * (1.0 / 24.0 - x * (1.0 / 120.0 - x * (1.0 / 720.0 - x * (1.0 / 5040.0))))));
  return (1.0 - exp(-x)) / x;
}

// Value noise in [0, 1] (trilinear between hashed lattice values; the hash after Hugo Elias'
// integer noise): the density's wind-driven variation.
float latticeValue(ivec3 c) {
  uint n = uint(c.x) * 73856093u ^ uint(c.y) * 19349663u ^ uint(c.z) * 83492791u;
  n = (n << 13u) ^ n;
  n = n * (n * n * 15731u + 789221u) + 1376312589u;
  return float(n & 0x00ffffffu) / 16777215.0;
}
float valueNoise(vec3 p) {
  vec3 f = floor(p);
  ivec3 c = ivec3(f);
  vec3 t = p - f;
  t = t * t * (3.0 - 2.0 * t);
  float v00 = mix(latticeValue(c), latticeValue(c + ivec3(1, 0, 0)), t.x);
  float v10 = mix(latticeValue(c + ivec3(0, 1, 0)), latticeValue(c + ivec3(1, 1, 0)), t.x);
  float v01 = mix(latticeValue(c + ivec3(0, 0, 1)), latticeValue(c + ivec3(1, 0, 1)), t.x);
  float v11 = mix(latticeValue(c + ivec3(0, 1, 1)), latticeValue(c + ivec3(1, 1, 1)), t.x);
  return mix(mix(v00, v10, t.y), mix(v01, v11, t.y), t.z);
}

// The densest medium the volume holds: 1000 per metre (a mean free path of 1 mm). With
// g <= 0.95 the phase peaks at 62 per steradian, so S = sigma_s L_in stays within a half
// float's range (65504) in the rgba16f volumes; below the base height the exponential would
// otherwise grow without bound.
const float kMaxExtinction = 1000.0;

// Extinction at world position p: exponential height fog, times the noise carried by the wind.
float fogExtinction(vec3 p) {
  float sigma = fog.medium.x * exp(min(-fog.medium.z * (p.y - fog.medium.y), 30.0));
  if (fog.phase.y > 0.0) {
    vec3 q = (p - vec3(fog.wind.x, 0.0, fog.wind.y) * fog.phase.z) * fog.phase.w;
    sigma *= max(1.0 + fog.phase.y * (2.0 * valueNoise(q) - 1.0), 0.0);
  }
  return min(sigma, kMaxExtinction);
}

#endif
