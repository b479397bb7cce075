#version 450
// The lane path's per-batch sample writes and lane-wide textureLod (lanes_gather_test.cpp): a
// colour across and outside [0, 1] (the UNORM target clamps it), values near the 8-bit rounding
// ties, NaN in some pixels (sqrt of a negative), plus a lookup at a uniform level (a push
// constant: one level for the batch) at coordinates outside [0, 1] (the sampler's wrap).
layout(set = 0, binding = 0) uniform sampler2D tex;
layout(push_constant) uniform P {
  float lod;
} pc;
layout(location = 0) in vec4 vColor;
layout(location = 1) in vec2 vUv;
layout(location = 0) out vec4 outColor;
void main() {
  const ivec2 p = ivec2(gl_FragCoord.xy);
  vec4 c = vColor * 3.0 - 1.0;
  c += textureLod(tex, vUv * 2.5, pc.lod) * 0.5;
  if ((p.x + p.y) % 5 == 0) c.y = (float((p.x * 7 + p.y * 13) % 256) + 0.5) / 255.0;
  if ((p.x * p.y) % 11 == 3) c.z = sqrt(vColor.x - 2.0);
  outColor = c;
}
