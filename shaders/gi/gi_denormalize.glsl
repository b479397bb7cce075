// The GI runtime's first pass (the talk's slide 22: "generate on GPU denormalized data in 3
// textures ... select slice / apply sun color"), once per frame over the resident window of
// probes, one fragment per probe: the two stored hours around the time blended, de-normalized
// by this hour's sun (the probes hold the bounce of a white sun of unit illuminance), with
// next-gen's sky slots (gi.sky = probes) times the frame's sky colours added, and
// premultiplied by the probe's presence, so that the full-screen pass's hardware bilinear
// filtering, divided by the filtered presence, is the bilinear blend of the probes present
// (missing ones skipped, the weights renormalized). The outputs are colour-major, the talk's
// three textures (R, G and B of the first four directions), so that gi_apply.glsl evaluates a
// colour with one dot product; the includer (gi_denormalize_fc3.frag, _cube.frag) writes them
// and the presence (1, probe height) or (0, 0) in the last target's z and w.
#include "frame_common.glsl"

layout(set = 1, binding = 0) uniform sampler2DArray probeData;  // gi.cpp's layout, one layer per slot
layout(set = 1, binding = 1) uniform sampler2D probeHeight;     // world y; below -1e29: no probe
#define GI_UNIFORMS_BINDING 2
#include "gi_uniforms.glsl"

const int kTexels = (GI_DIRECTIONS + 3) / 4;  // T: texels per colour (B x T, G x T, R x T per probe)

// presence: 1 for a probe, 0 where there is none; its height.
float probePresence(ivec2 probe, out float height) {
  height = texelFetch(probeHeight, probe, 0).r;
  return height < -1e29 ? 0.0 : 1.0;
}

// Texel t of each colour (directions 4t .. 4t + 3) of probe `probe`: the hours blended, times the
// sun's illuminance, plus the sky's slots (8: per unit horizon radiance, 9: zenith) times the
// frame's sky colours (sky.h skyGradient: the frame's sky is skyHorizon g.x + skyZenith g.y),
// times presence.
void denormalizedTexel(ivec2 probe, int t, float presence, out vec4 r, out vec4 g, out vec4 b) {
  int x = probe.x * 3 * kTexels + t;
  ivec3 h0 = ivec3(x, probe.y, int(gi.hours.x)), h1 = ivec3(x, probe.y, int(gi.hours.y));
  ivec3 green = ivec3(kTexels, 0, 0), red = ivec3(2 * kTexels, 0, 0);
  vec3 sun = frame.sunIlluminance.rgb * presence;
  b = mix(texelFetch(probeData, h0, 0), texelFetch(probeData, h1, 0), gi.hours.z) * sun.b;
  g = mix(texelFetch(probeData, h0 + green, 0), texelFetch(probeData, h1 + green, 0), gi.hours.z) * sun.g;
  r = mix(texelFetch(probeData, h0 + red, 0), texelFetch(probeData, h1 + red, 0), gi.hours.z) * sun.r;
  if (gi.params.y > 0.5) {
    ivec3 hz = ivec3(x, probe.y, 8), zz = ivec3(x, probe.y, 9);
    vec3 H = frame.skyHorizon.rgb * presence, Z = frame.skyZenith.rgb * presence;
    b += texelFetch(probeData, hz, 0) * H.b + texelFetch(probeData, zz, 0) * Z.b;
    g += texelFetch(probeData, hz + green, 0) * H.g + texelFetch(probeData, zz + green, 0) * Z.g;
    r += texelFetch(probeData, hz + red, 0) * H.r + texelFetch(probeData, zz + red, 0) * Z.r;
  }
}
