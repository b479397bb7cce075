// The GI runtime's full-screen pass (techniques/gi/gi.cpp), after gi_denormalize: for each pixel,
// the resident window's de-normalized probes around it, bilinear (hardware filtering of the
// premultiplied values, divided by the filtered presence: the probes present, weights
// renormalized, missing ones skipped), the basis evaluated for the pixel's normal, faded out
// with height above the probe layer. Output ("indirect_diffuse"): rgb the irradiance / pi, which
// the lighting adds to the sky ambient; a the share of the lighting's analytic sky ambient it
// replaces: 0 for probes of the sun's bounce alone, the fade for probes that hold the sky's light
// too (gi.sky = probes), so that above the probe layer the analytic sky takes over again. At half resolution pixel p reads G-buffer texel 2p,
// as the lighting does. The includer defines GI_DIRECTIONS (4 or 6); the textures are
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
#if GI_DIRECTIONS == 9
  vec4 last = textureLod(giValues6, p, 0.0);
  vec2 presence = vec2(last.w, textureLod(giValues7, p, 0.0).x);
#elif GI_DIRECTIONS == 6
  vec4 last = textureLod(giValues4, p, 0.0);
  vec2 presence = last.zw;  // filtered presence, presence x height
#else
  vec4 last = textureLod(giValues3, p, 0.0);
  vec2 presence = last.zw;
#endif
  if (presence.x < 1e-4) return;  // far from every probe: the sky ambient alone
  vec3 n = decodeNormal(texelFetch(gbufferNormal, texel, 0).xy);
  // The weight of stored value k for normal n (gi.h basisWeights): the clamped cosine for
  // Far Cry 3's vectors, n^2 on the faces n points to for the ambient cube (max(c, 0)^2), and
  // A_l Y_lm(n) for SH L2 (gi.h shL2Basis: Sloan 2008's real SH; A = pi, 2 pi / 3, pi / 4).
#if GI_DIRECTIONS == 9
  const float a1 = 2.0 * kPi / 3.0 * 0.488603, a2 = kPi / 4.0 * 1.092548;
  vec4 w = vec4(kPi * 0.282095, a1 * n.y, a1 * n.z, a1 * n.x);
  vec4 w47 = vec4(a2 * n.x * n.y, a2 * n.y * n.z, kPi / 4.0 * 0.315392 * (3.0 * n.z * n.z - 1.0), a2 * n.x * n.z);
  float w8 = kPi / 4.0 * 0.546274 * (n.x * n.x - n.y * n.y);
  vec3 e45 = vec3(dot(w47, textureLod(giValues3, p, 0.0)), dot(w47, textureLod(giValues4, p, 0.0)),
                  dot(w47, textureLod(giValues5, p, 0.0))) + w8 * last.rgb;
#elif GI_DIRECTIONS == 6
  vec4 c = max(vec4(dot(n, gi.basis[0].xyz), dot(n, gi.basis[1].xyz), dot(n, gi.basis[2].xyz), dot(n, gi.basis[3].xyz)), 0.0);
  vec4 w = c * c;
  vec2 c45 = max(vec2(dot(n, gi.basis[4].xyz), dot(n, gi.basis[5].xyz)), 0.0);
  vec2 w45 = c45 * c45;
  vec4 rg45 = textureLod(giValues3, p, 0.0);
  vec3 e45 = vec3(dot(w45, rg45.xy), dot(w45, rg45.zw), dot(w45, last.xy));
#else
  vec4 w = max(vec4(dot(n, gi.basis[0].xyz), dot(n, gi.basis[1].xyz), dot(n, gi.basis[2].xyz), dot(n, gi.basis[3].xyz)), 0.0);
  vec3 e45 = vec3(0.0);
#endif
  vec3 e = vec3(dot(w, textureLod(giValues0, p, 0.0)), dot(w, textureLod(giValues1, p, 0.0)),
                dot(w, textureLod(giValues2, p, 0.0))) + e45;
  float fade = 1.0 - clamp((world.y - presence.y / presence.x) / gi.hours.w, 0.0, 1.0);
  // SH L2's rebuilt irradiance can ring below 0 where the light is one-sided; none is negative.
  outIndirect = vec4(max(e, vec3(0.0)) / presence.x * (fade / kPi), gi.params.y > 0.5 ? fade : 0.0);
}
