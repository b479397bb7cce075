// The sun's visibility through the cascaded shadow map of the shadow module (FrameUniforms'
// cascades and shadowParams). The including shader declares the map first:
//   layout(set = S, binding = B) uniform sampler2DArrayShadow shadowMap;
// (lighting.frag samples it per pixel, the fog module per froxel).
#ifndef SQUALL_SHADOW_GLSL
#define SQUALL_SHADOW_GLSL

float cascadeComponent(vec4 v, int i) { return i == 0 ? v.x : i == 1 ? v.y : i == 2 ? v.z : v.w; }
mat4 cascadeMatrix(int i) {
  return i == 0 ? frame.cascadeViewProj[0] : i == 1 ? frame.cascadeViewProj[1]
       : i == 2 ? frame.cascadeViewProj[2] : frame.cascadeViewProj[3];
}

float sunVisibility(vec3 world, vec3 n, float viewDistance, int taps) {
  if (frame.shadowParams.w < 0.5) return 1.0;
  int count = int(frame.shadowParams.x);
  int c = -1;
  for (int i = count - 1; i >= 0; --i)
    if (viewDistance <= cascadeComponent(frame.cascadeFar, i)) c = i;
  if (c < 0) return 1.0;  // beyond the last cascade: unshadowed
  float texel = cascadeComponent(frame.cascadeTexel, c);
  // Normal offset against acne on surfaces at grazing sun angles.
  float ndotl = clamp(dot(n, frame.sunDirection.xyz), 0.0, 1.0);
  vec3 p = world + n * texel * (1.0 + 1.5 * (1.0 - ndotl));
  vec4 s = cascadeMatrix(c) * vec4(p, 1.0);
  vec3 uvz = vec3(s.xy * 0.5 + 0.5, s.z);
  if (any(lessThan(uvz.xy, vec2(0.0))) || any(greaterThan(uvz.xy, vec2(1.0)))) return 1.0;
  float layer = float(c);
  if (frame.shadowParams.z < 0.5 || taps <= 1) return texture(shadowMap, vec4(uvz.xy, layer, uvz.z));
  // PCF: a Vogel disc of `taps` bilinear compares, radius 1.5 texels; the same pattern for every
  // pixel (no per-pixel rotation), so every backend gives the same result.
  vec2 size = vec2(textureSize(shadowMap, 0).xy);
  float sum = 0.0;
  for (int i = 0; i < taps; ++i) {
    float r = sqrt((float(i) + 0.5) / float(taps)) * 1.5;
    float a = float(i) * 2.39996323;
    vec2 o = vec2(cos(a), sin(a)) * r / size;
    sum += texture(shadowMap, vec4(uvz.xy + o, layer, uvz.z));
  }
  return sum / float(taps);
}

#endif
