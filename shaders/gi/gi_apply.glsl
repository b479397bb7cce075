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

// Where the window is read: layer A's filtered texel at uvA, and with layers (the includer defines
// GI_LAYERED: gi_apply_*_layers.frag) blended with layer B's at uvB by blendB. Rows are clamped to
// a layer's first and last texel centres, so filtering never reaches into the layer stacked beside
// it (each layer clamped to its edge, as the sampler does at the window's). One layer has its own
// shaders: llvmpipe samples both sides of a branch, so a layered lookup behind a condition would
// still cost the one-layer pass its lookups twice (measured: gi 2x).
vec2 uvA, uvB;
float blendB = 0.0;
vec2 layerUv(vec2 p, float layer) {
  float row = clamp(p.y * gi.layers.z, 0.5, gi.layers.z - 0.5);
  return vec2(p.x, (row + layer * gi.layers.z) / (gi.layers.z * gi.layers.x));
}
vec4 atA(sampler2D t) { return textureLod(t, uvA, 0.0); }
vec4 at(sampler2D t) {
#ifdef GI_LAYERED
  return mix(atA(t), textureLod(t, uvB, 0.0), blendB);
#else
  return atA(t);
#endif
}
// Filtered presence and presence x height (gi_denormalize's last targets); `last` is the target
// that holds the presence (its other channels are values the basis needs: the cube's B of
// directions 4-5, SH L2's coefficient 8); of layer A alone (`blended` false: before the layers
// around the pixel are known, one lookup instead of a blend of a texel with itself) or blended.
vec2 presenceAt(out vec4 last, bool blended) {
#ifdef GI_LAYERED
#define GI_PRESENCE_AT(t) (blended ? at(t) : atA(t))  // a constant after inlining: one side compiled
#else
#define GI_PRESENCE_AT(t) atA(t)
#endif
#if GI_DIRECTIONS == 9
  last = GI_PRESENCE_AT(giValues6);
  return vec2(last.w, GI_PRESENCE_AT(giValues7).x);
#elif GI_DIRECTIONS == 6
  last = GI_PRESENCE_AT(giValues4);
  return last.zw;
#else
  last = GI_PRESENCE_AT(giValues3);
  return last.zw;
#endif
#undef GI_PRESENCE_AT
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
  uvA = layerUv(p, 0.0);
  vec4 last;
  vec2 presence = presenceAt(last, false);
  if (presence.x < 1e-4) return;  // far from every probe: the sky ambient alone
#ifdef GI_LAYERED
  {
    // Layer coordinate t from the height above layer 0's (filtered mean) probe height; the two
    // layers around it blended by its fraction (above the top layer: the top layer, faded).
    float t = clamp((world.y - presence.y / presence.x) / gi.layers.y, 0.0, gi.layers.x - 1.0);
    float l0 = min(floor(t), gi.layers.x - 2.0);
    uvA = layerUv(p, l0);
    uvB = layerUv(p, l0 + 1.0);
    blendB = t - l0;
    presence = presenceAt(last, true);
    if (presence.x < 1e-4) return;
  }
#endif
  vec3 n = decodeNormal(texelFetch(gbufferNormal, texel, 0).xy);
  // The weight of stored value k for normal n (gi.h basisWeights): the clamped cosine for
  // Far Cry 3's vectors, n^2 on the faces n points to for the ambient cube (max(c, 0)^2), and
  // A_l Y_lm(n) for SH L2 (gi.h shL2Basis: Sloan 2008's real SH; A = pi, 2 pi / 3, pi / 4).
#if GI_DIRECTIONS == 9
  const float a1 = 2.0 * kPi / 3.0 * 0.488603, a2 = kPi / 4.0 * 1.092548;
  vec4 wt = vec4(kPi * 0.282095, a1 * n.y, a1 * n.z, a1 * n.x);
  vec4 w47 = vec4(a2 * n.x * n.y, a2 * n.y * n.z, kPi / 4.0 * 0.315392 * (3.0 * n.z * n.z - 1.0), a2 * n.x * n.z);
  float w8 = kPi / 4.0 * 0.546274 * (n.x * n.x - n.y * n.y);
  vec3 e45 = vec3(dot(w47, at(giValues3)), dot(w47, at(giValues4)), dot(w47, at(giValues5))) + w8 * last.rgb;
#elif GI_DIRECTIONS == 6
  vec4 c = max(vec4(dot(n, gi.basis[0].xyz), dot(n, gi.basis[1].xyz), dot(n, gi.basis[2].xyz), dot(n, gi.basis[3].xyz)), 0.0);
  vec4 wt = c * c;
  vec2 c45 = max(vec2(dot(n, gi.basis[4].xyz), dot(n, gi.basis[5].xyz)), 0.0);
  vec2 w45 = c45 * c45;
  vec4 rg45 = at(giValues3);
  vec3 e45 = vec3(dot(w45, rg45.xy), dot(w45, rg45.zw), dot(w45, last.xy));
#else
  vec4 wt = max(vec4(dot(n, gi.basis[0].xyz), dot(n, gi.basis[1].xyz), dot(n, gi.basis[2].xyz), dot(n, gi.basis[3].xyz)), 0.0);
  vec3 e45 = vec3(0.0);
#endif
  vec3 e = vec3(dot(wt, at(giValues0)), dot(wt, at(giValues1)), dot(wt, at(giValues2))) + e45;
  float fade = 1.0 - clamp((world.y - presence.y / presence.x) / gi.hours.w, 0.0, 1.0);
  // SH L2's rebuilt irradiance can ring below 0 where the light is one-sided; none is negative.
  outIndirect = vec4(max(e, vec3(0.0)) / presence.x * (fade / kPi), gi.params.y > 0.5 ? fade : 0.0);
}
