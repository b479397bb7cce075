#version 450
#extension GL_GOOGLE_include_directive : require
// gi_denormalize.glsl for the ambient cube's six directions: R, G, B of the first four in three
// targets; of the last two, R and G in the fourth, B in the fifth's x and y, the presence in its z
// and w.
#define GI_DIRECTIONS 6
#include "gi_denormalize.glsl"

layout(location = 0) out vec4 outRed;
layout(location = 1) out vec4 outGreen;
layout(location = 2) out vec4 outBlue;
layout(location = 3) out vec4 outRedGreen45;
layout(location = 4) out vec4 outBlue45Presence;

void main() {
  ivec2 probe = ivec2(gl_FragCoord.xy);
  float height;
  float present = probePresence(probe, height);
  denormalizedTexel(probe, 0, present, outRed, outGreen, outBlue);
  vec4 r, g, b;
  denormalizedTexel(probe, 1, present, r, g, b);
  outRedGreen45 = vec4(r.xy, g.xy);
  outBlue45Presence = vec4(b.xy, present, present * height);
}
