#version 450
// The test module's pass (tests/frame/tint_test.cpp): the radiance times (1, 1 - s, 1 - s), a
// red tint of strength s.
layout(set = 1, binding = 0) uniform sampler2D radiance;
layout(push_constant) uniform TintConstants {
  vec4 strength;  // x: s
} pc;
layout(location = 0) out vec4 outRadiance;

void main() {
  vec4 c = texelFetch(radiance, ivec2(gl_FragCoord.xy), 0);
  outRadiance = vec4(c.r, c.gb * (1.0 - pc.strength.x), c.a);
}
