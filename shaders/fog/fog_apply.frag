#version 450
#extension GL_GOOGLE_include_directive : require
// fog_apply: every pixel of the radiance, opaque or sky, seen through the fog to its depth:
// L = L_surface T + L_fog, one lookup in the integrated volume (Wronski 2014). The sky is
// fogged to the volume's range.
layout(set = 1, binding = 0) uniform sampler2D radiance;
layout(set = 1, binding = 1) uniform sampler2D sceneDepth;
layout(set = 1, binding = 2) uniform sampler3D fogIntegral;

#include "frame_common.glsl"
#include "fog_lookup.glsl"

layout(location = 0) out vec4 outRadiance;

void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  vec2 uv = (vec2(p) + 0.5) * frame.outputSize.zw;
  vec4 c = texelFetch(radiance, p, 0);
  float z = texelFetch(sceneDepth, p, 0).r;
  vec4 f = fogAt(uv, z >= 1.0 ? frame.fogParams.y : linearDepth(z));
  outRadiance = vec4(c.rgb * f.a + f.rgb, c.a);
}
