#version 450
#extension GL_GOOGLE_include_directive : require
// fog_analytic: the fog without a volume, for devices without compute (GL 3.3): per pixel, the
// closed form of exponential height fog along the view ray, unshadowed and without the noise.
// For sigma(y) = sigma_0 e^(-k (y - h)) along c + u t, the optical depth to distance l is
//   tau = sigma_0 e^(-k (c_y - h)) l (1 - e^(-k u_y l)) / (k u_y l)
// (the integral of an exponential; Quilez, "Better fog", 2010), and with a source proportional to
// the extinction, S = albedo sigma_t L_in, L_in constant along the ray (no shadow), the
// in-scattered light is exactly albedo L_in (1 - e^-tau). The froxel volume tends to it as its
// slices shrink (tests/fog).
#include "fog_common.glsl"

layout(set = 1, binding = 0) uniform sampler2D radiance;
layout(set = 1, binding = 1) uniform sampler2D sceneDepth;

layout(location = 0) out vec4 outRadiance;

void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  vec2 uv = (vec2(p) + 0.5) * frame.outputSize.zw;
  vec4 c = texelFetch(radiance, p, 0);
  float z = texelFetch(sceneDepth, p, 0).r;
  vec3 cam = frame.cameraPosition.xyz;
  vec3 u = normalize(worldPosition(uv, 1.0) - cam);
  float depth = z >= 1.0 ? fog.grid.w : linearDepth(z);
  float l = depth / dot(u, frame.cameraForward.xyz);
  float k = fog.medium.z;
  float tau = fog.medium.x * exp(min(-k * (cam.y - fog.medium.y), 30.0)) * l * escapeFraction(max(k * u.y * l, -80.0));
  float t = exp(-min(tau, 1e4));
  vec3 lin = frame.sunIlluminance.rgb * henyeyGreenstein(dot(frame.sunDirection.xyz, u), fog.phase.x) + frame.skyAmbient.rgb;
  outRadiance = vec4(c.rgb * t + fog.medium.w * lin * (1.0 - t), c.a);
}
