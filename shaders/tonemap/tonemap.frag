#version 450
#extension GL_GOOGLE_include_directive : require
// Exposure and tone mapping of linear radiance to the display; the sRGB target encodes.
#include "frame_common.glsl"

layout(set = 1, binding = 0) uniform sampler2D radiance;
layout(location = 0) out vec4 outColor;

// Narkowicz's fit of the ACES reference rendering transform.
vec3 aces(vec3 x) { return clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0); }

void main() {
  vec3 c = texelFetch(radiance, ivec2(gl_FragCoord.xy), 0).rgb * frame.toneParams.x;
  c = frame.toneParams.y < 0.5 ? aces(c) : c / (1.0 + c);
  outColor = vec4(c, 1.0);
}
