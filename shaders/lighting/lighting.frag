#version 450
#extension GL_GOOGLE_include_directive : require
// Deferred lighting: the sun (GGX specular, Lambert diffuse) through the cascaded shadow map,
// the sky as ambient (or the indirect diffuse of another module, when the frame has one, times
// its ambient occlusion, when it has one), the sky itself where nothing was drawn. Runs at full or half resolution:
// at half, pixel p reads G-buffer texel 2p — the texel the half-resolution depth also holds, so
// the depth-aware upsample compares like with like.
#include "frame_common.glsl"
#include "wet.glsl"

layout(set = 1, binding = 0) uniform sampler2D gbufferAlbedo;
layout(set = 1, binding = 1) uniform sampler2D gbufferNormal;
layout(set = 1, binding = 2) uniform sampler2D gbufferDepth;
layout(set = 1, binding = 3) uniform sampler2DArrayShadow shadowMap;
// The products "ambient_occlusion" (r: the sky's visibility) and "indirect_diffuse" (rgb: the
// bounce irradiance / pi, added to the sky ambient; a: the share of the analytic sky ambient it
// replaces with its own sky light); read only when pc.inputs says the frame has them.
layout(set = 1, binding = 4) uniform sampler2D ambientOcclusion;
layout(set = 1, binding = 5) uniform sampler2D indirectDiffuse;
// The product "sky_visibility" (r: the sky's visibility at large scale, World AO), full
// resolution; read only when pc.inputs.w says the frame has it.
layout(set = 1, binding = 6) uniform sampler2D skyVisibility;
// The products "ripples.slopes" (rg: the rain ripples' slopes, wrapped over frame.wetParams.z
// metres) and "rain.map" (where the rain falls); read only when pc.more.x says the frame has ripples.
layout(set = 1, binding = 7) uniform sampler2D rippleSlopes;
layout(set = 1, binding = 8) uniform sampler2D rainMap;

layout(push_constant) uniform LightingConstants {
  vec4 inputs;  // x: full-resolution texels per output pixel (1 or 2); y: ambient occlusion (0/1); z: indirect diffuse (0/1); w: sky visibility (0/1)
  vec4 more;    // x: ripples (0/1)
} pc;

layout(location = 0) out vec4 outRadiance;

#include "shadow.glsl"


void main() {
  ivec2 texel = ivec2(gl_FragCoord.xy) * int(pc.inputs.x);
  vec2 uv = (vec2(texel) + 0.5) * frame.outputSize.zw;
  float z = texelFetch(gbufferDepth, texel, 0).r;
  if (z >= 1.0) {
    vec3 dir = normalize(worldPosition(uv, 1.0) - frame.cameraPosition.xyz);
    outRadiance = vec4(skyRadiance(dir), 1.0);
    return;
  }
  vec4 a = texelFetch(gbufferAlbedo, texel, 0);
  vec4 g = texelFetch(gbufferNormal, texel, 0);
  vec3 albedo = a.rgb;
  vec3 n = decodeNormal(g.xy);
  float roughness = g.z, metallic = g.w;

  vec3 world = worldPosition(uv, z);
  // Wet materials (wet.glsl): the G-buffer's wetness darkens, glosses and floods the material
  // before any light.
  vec3 f0;
  applyWetness(albedo, roughness, f0, n, metallic, a.a, puddleCover(world, n, a.a, frame.wetParams.x));
  if (pc.more.x > 0.5)
    n = rippleNormal(n, textureLod(rippleSlopes, world.xz / frame.wetParams.z, 0.0).rg, a.a, rainExposure(rainMap, world));
  vec3 toEye = frame.cameraPosition.xyz - world;
  float viewDistance = dot(-toEye, frame.cameraForward.xyz);
  vec3 v = normalize(toEye);
  vec3 l = frame.sunDirection.xyz;
  vec3 h = normalize(v + l);
  float nl = max(dot(n, l), 0.0), nv = max(dot(n, v), 1e-4), nh = max(dot(n, h), 0.0), vh = max(dot(v, h), 0.0);

  float alpha = roughness * roughness, a2 = alpha * alpha;
  float d = a2 / (kPi * pow(nh * nh * (a2 - 1.0) + 1.0, 2.0));
  // Height-correlated Smith visibility (Heitz 2014).
  float vis = 0.5 / (nl * sqrt(nv * nv * (1.0 - a2) + a2) + nv * sqrt(nl * nl * (1.0 - a2) + a2) + 1e-7);
  vec3 f = f0 + (1.0 - f0) * pow(1.0 - vh, 5.0);
  vec3 diffuse = (1.0 - f) * (1.0 - metallic) * albedo / kPi;
  vec3 radiance = (diffuse + d * vis * f) * frame.sunIlluminance.rgb * nl * sunVisibility(world, n, viewDistance, int(frame.shadowParams.y));

  // Sky: diffuse from the dome (less on faces turned down, a little bounce from the ground),
  // specular from the sky in the mirror direction, weighted by Karis' analytic environment BRDF.
  float skyView = 0.5 + 0.5 * n.y;
  vec3 ambient = frame.skyAmbient.rgb * kPi * (skyView + 0.2 * (1.0 - skyView) * albedo);
  // World AO darkens the sky's light only (the talk, slide 43: the GI's baked bounce already
  // holds that frequency); the GI's sun bounce (irradiance / pi) adds to it (as shipped, it holds
  // no sky light itself); SAO multiplies the sum of the ambient terms.
  if (pc.inputs.w > 0.5) ambient *= textureLod(skyVisibility, uv, 0.0).r;
  // The indirect diffuse's alpha is the share of this analytic sky ambient it replaces (its own
  // sky light, gi.sky = probes; 0 for the sun's bounce alone).
  if (pc.inputs.z > 0.5) {
    vec4 indirect = textureLod(indirectDiffuse, uv, 0.0);
    ambient = ambient * (1.0 - indirect.a) + indirect.rgb * kPi;
  }
  if (pc.inputs.y > 0.5) ambient *= textureLod(ambientOcclusion, uv, 0.0).r;
  radiance += (1.0 - metallic) * albedo / kPi * ambient;
  vec4 c0 = vec4(-1.0, -0.0275, -0.572, 0.022), c1 = vec4(1.0, 0.0425, 1.04, -0.04);
  vec4 r = roughness * c0 + c1;
  float a004 = min(r.x * r.x, exp2(-9.28 * nv)) * r.x + r.y;
  vec2 ab = vec2(-1.04, 1.04) * a004 + r.zw;
  vec3 refl = reflect(-v, n);
  vec3 skyRefl = mix(frame.skyHorizon.rgb, frame.skyZenith.rgb, pow(clamp(refl.y, 0.0, 1.0), 0.5));
  skyRefl = mix(skyRefl, frame.skyAmbient.rgb, roughness);
  radiance += skyRefl * (f0 * ab.x + ab.y);
  outRadiance = vec4(radiance, 1.0);
}
