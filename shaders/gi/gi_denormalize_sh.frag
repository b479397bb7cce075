#version 450
#extension GL_GOOGLE_include_directive : require
// gi_denormalize.glsl for SH L2's nine coefficients: R, G, B of coefficients 0-3 in targets 0-2,
// of 4-7 in targets 3-5; coefficient 8's R, G, B and the presence in target 6's x, y, z and w,
// the presence x height in target 7's x.
#define GI_DIRECTIONS 9
#include "gi_denormalize.glsl"

layout(location = 0) out vec4 outRed;
layout(location = 1) out vec4 outGreen;
layout(location = 2) out vec4 outBlue;
layout(location = 3) out vec4 outRed47;
layout(location = 4) out vec4 outGreen47;
layout(location = 5) out vec4 outBlue47;
layout(location = 6) out vec4 outRgb8Presence;
layout(location = 7) out vec4 outHeight;

void main() {
  ivec2 probe = ivec2(gl_FragCoord.xy);
  float height;
  float present = probePresence(probe, height);
  denormalizedTexel(probe, 0, present, outRed, outGreen, outBlue);
  denormalizedTexel(probe, 1, present, outRed47, outGreen47, outBlue47);
  vec4 r, g, b;
  denormalizedTexel(probe, 2, present, r, g, b);
  outRgb8Presence = vec4(r.x, g.x, b.x, present);
  outHeight = vec4(present * height, 0.0, 0.0, 0.0);
}
