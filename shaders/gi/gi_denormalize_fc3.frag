#version 450
#extension GL_GOOGLE_include_directive : require
// gi_denormalize.glsl for Far Cry 3's four directions: R, G, B of the four in three targets, the
// presence in the fourth's z and w.
#define GI_DIRECTIONS 4
#include "gi_denormalize.glsl"

layout(location = 0) out vec4 outRed;
layout(location = 1) out vec4 outGreen;
layout(location = 2) out vec4 outBlue;
layout(location = 3) out vec4 outPresence;

void main() {
  ivec2 probe = ivec2(gl_FragCoord.xy);
  float height;
  float present = probePresence(probe, height);
  denormalizedTexel(probe, 0, present, outRed, outGreen, outBlue);
  outPresence = vec4(0.0, 0.0, present, present * height);
}
