// The GI runtime's full-screen pass (techniques/gi/gi.cpp), after gi_denormalize: for each pixel,
// the resident window's de-normalized probes around it, bilinear (hardware filtering of the
// premultiplied values, divided by the filtered presence: the probes present, weights
// renormalized, missing ones skipped), the basis evaluated for the pixel's normal, faded out
// with height above the probe layer. Output ("indirect_diffuse"): rgb the irradiance / pi, which
// the lighting adds to the sky ambient; a the share of the lighting's analytic sky ambient it
// replaces: 0 for probes of the sun's bounce alone, the fade for probes that hold the sky's light
// too (gi.sky = probes), so that above the probe layer the analytic sky takes over again. At half resolution pixel p reads G-buffer texel 2p,
// as the lighting does. With layers in height (gi.layers > 1; their rows stacked in the textures,
// gi.cpp) the pixel's height picks the two layers around it and blends them linearly, the
// premultiplied values and the presence alike: the trilinear blend of the probes present, the
// missing ones skipped, the fade measured from the blend's mean probe height. The includer defines GI_DIRECTIONS (4 or 6); the textures are
// gi_denormalize's targets, colour-major (gi_denormalize.glsl).
#include "frame_common.glsl"

layout(set = 1, binding = 0) uniform sampler2D gbufferNormal;
layout(set = 1, binding = 1) uniform sampler2D gbufferDepth;
#define GI_UNIFORMS_BINDING 2
#include "gi_uniforms.glsl"
layout(set = 1, binding = 3) uniform sampler2D giValues0;  // R of directions 0-3
layout(set = 1, binding = 4) uniform sampler2D giValues1;  // G
layout(set = 1, binding = 5) uniform sampler2D giValues2;  // B
layout(set = 1, binding = 6) uniform sampler2D giValues3;  // fc3: presence in z, w; cube: R, G of 4-5; sh: R of 4-7
#if GI_DIRECTIONS >= 6
layout(set = 1, binding = 7) uniform sampler2D giValues4;  // cube: B of 4-5, presence in z, w; sh: G of 4-7
#endif
#if GI_DIRECTIONS == 9
layout(set = 1, binding = 8) uniform sampler2D giValues5;  // sh: B of 4-7
layout(set = 1, binding = 9) uniform sampler2D giValues6;  // sh: R, G, B of 8, presence
layout(set = 1, binding = 10) uniform sampler2D giValues7;  // sh: presence x height
#endif

layout(location = 0) out vec4 outIndirect;

#if GI_DIRECTIONS == 9
#define GI_TARGETS 8
#elif GI_DIRECTIONS == 6
#define GI_TARGETS 5
#else
#define GI_TARGETS 4
#endif

// The de-normalized window filtered at (p.x, row) of layer `layer`, premultiplied by presence.
// `row` is clamped to the layer's first and last texel centres, so filtering never reaches into
// the layer stacked beside it (each layer clamped to its edge, as the sampler does at the window's).
struct Window {
  vec4 v[GI_TARGETS];
};
Window windowAt(float x, float row, float layer) {
  vec2 uv = vec2(x, (row + layer * gi.layers.z) / (gi.layers.z * gi.layers.x));
  Window w;
  w.v[0] = textureLod(giValues0, uv, 0.0);
  w.v[1] = textureLod(giValues1, uv, 0.0);
  w.v[2] = textureLod(giValues2, uv, 0.0);
  w.v[3] = textureLod(giValues3, uv, 0.0);
#if GI_DIRECTIONS >= 6
  w.v[4] = textureLod(giValues4, uv, 0.0);
#endif
#if GI_DIRECTIONS == 9
  w.v[5] = textureLod(giValues5, uv, 0.0);
  w.v[6] = textureLod(giValues6, uv, 0.0);
  w.v[7] = textureLod(giValues7, uv, 0.0);
#endif
  return w;
}

// Filtered presence and presence x height (gi_denormalize's last targets).
vec2 presenceOf(Window w) {
#if GI_DIRECTIONS == 9
  return vec2(w.v[6].w, w.v[7].x);
#elif GI_DIRECTIONS == 6
  return w.v[4].zw;
#else
  return w.v[3].zw;
#endif
}

void main() {
  ivec2 texel = ivec2(gl_FragCoord.xy) * int(gi.params.x);
  vec2 uv = (vec2(texel) + 0.5) * frame.outputSize.zw;
  float z = texelFetch(gbufferDepth, texel, 0).r;
  outIndirect = vec4(0.0);
  if (z >= 1.0) return;
  vec3 world = worldPosition(uv, z);
  // Probe (i, j) stands at the centre of cell (i, j): the texel centre (i + 0.5) / side.
  vec2 p = (world.xz - gi.window.xz) * gi.window.y / gi.window.w;
  if (p.x < 0.0 || p.y < 0.0 || p.x > 1.0 || p.y > 1.0) return;  // outside the resident window
  float row = clamp(p.y * gi.layers.z, 0.5, gi.layers.z - 0.5);
  Window w = windowAt(p.x, row, 0.0);
  vec2 presence = presenceOf(w);
  if (presence.x < 1e-4) return;  // far from every probe: the sky ambient alone
  if (gi.layers.x > 1.5) {
    // Layer coordinate t from the height above layer 0's (filtered mean) probe height; the two
    // layers around it blended by its fraction (above the top layer: the top layer, faded).
    float t = clamp((world.y - presence.y / presence.x) / gi.layers.y, 0.0, gi.layers.x - 1.0);
    float l0 = min(floor(t), gi.layers.x - 2.0), f = t - l0;
    Window a = l0 < 0.5 ? w : windowAt(p.x, row, l0);
    Window b = windowAt(p.x, row, l0 + 1.0);
    for (int k = 0; k < GI_TARGETS; ++k) w.v[k] = mix(a.v[k], b.v[k], f);
    presence = presenceOf(w);
    if (presence.x < 1e-4) return;
  }
  vec3 n = decodeNormal(texelFetch(gbufferNormal, texel, 0).xy);
  // The weight of stored value k for normal n (gi.h basisWeights): the clamped cosine for
  // Far Cry 3's vectors, n^2 on the faces n points to for the ambient cube (max(c, 0)^2), and
  // A_l Y_lm(n) for SH L2 (gi.h shL2Basis: Sloan 2008's real SH; A = pi, 2 pi / 3, pi / 4).
#if GI_DIRECTIONS == 9
  const float a1 = 2.0 * kPi / 3.0 * 0.488603, a2 = kPi / 4.0 * 1.092548;
  vec4 wt = vec4(kPi * 0.282095, a1 * n.y, a1 * n.z, a1 * n.x);
  vec4 w47 = vec4(a2 * n.x * n.y, a2 * n.y * n.z, kPi / 4.0 * 0.315392 * (3.0 * n.z * n.z - 1.0), a2 * n.x * n.z);
  float w8 = kPi / 4.0 * 0.546274 * (n.x * n.x - n.y * n.y);
  vec3 e45 = vec3(dot(w47, w.v[3]), dot(w47, w.v[4]), dot(w47, w.v[5])) + w8 * w.v[6].rgb;
#elif GI_DIRECTIONS == 6
  vec4 c = max(vec4(dot(n, gi.basis[0].xyz), dot(n, gi.basis[1].xyz), dot(n, gi.basis[2].xyz), dot(n, gi.basis[3].xyz)), 0.0);
  vec4 wt = c * c;
  vec2 c45 = max(vec2(dot(n, gi.basis[4].xyz), dot(n, gi.basis[5].xyz)), 0.0);
  vec2 w45 = c45 * c45;
  vec3 e45 = vec3(dot(w45, w.v[3].xy), dot(w45, w.v[3].zw), dot(w45, w.v[4].xy));
#else
  vec4 wt = max(vec4(dot(n, gi.basis[0].xyz), dot(n, gi.basis[1].xyz), dot(n, gi.basis[2].xyz), dot(n, gi.basis[3].xyz)), 0.0);
  vec3 e45 = vec3(0.0);
#endif
  vec3 e = vec3(dot(wt, w.v[0]), dot(wt, w.v[1]), dot(wt, w.v[2])) + e45;
  float fade = 1.0 - clamp((world.y - presence.y / presence.x) / gi.hours.w, 0.0, 1.0);
  // SH L2's rebuilt irradiance can ring below 0 where the light is one-sided; none is negative.
  outIndirect = vec4(max(e, vec3(0.0)) / presence.x * (fade / kPi), gi.params.y > 0.5 ? fade : 0.0);
}
