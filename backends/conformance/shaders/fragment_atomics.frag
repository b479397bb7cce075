#version 450
// Counts the fragments that reach the end: a total and one counter per pixel with atomicAdd,
// and a plain store of the pixel's index + 1 per pixel. The increment is dFdx(gl_FragCoord.x),
// 1 in every lane: taking a derivative makes the quads run with helper lanes (pixels outside
// the triangle), whose stores and atomics must have no effect (Vulkan spec, "Helper
// Invocations"). Pixels with (x + 2y) % 5 == 0 are discarded first: they never write. The
// derivative is taken before the discard, in uniform control flow.
layout(std430, set = 0, binding = 0) buffer Counts {
  uint total;
  uint perPixel[];
};
layout(std430, set = 0, binding = 1) buffer Marks {
  uint marks[];
};
layout(push_constant) uniform Push {
  uint width;
} pc;
layout(location = 0) in vec4 vColor;  // pos_color.vert's (consumed: Vulkan's validation warns otherwise)
layout(location = 0) out vec4 outColor;

void main() {
  const uvec2 p = uvec2(gl_FragCoord.xy);
  const uint one = uint(dFdx(gl_FragCoord.x));
  if ((p.x + 2u * p.y) % 5u == 0u) discard;
  const uint i = p.y * pc.width + p.x;
  atomicAdd(total, one);
  atomicAdd(perPixel[i], one);
  marks[i] = i + 1u;
  outColor = vColor;
}
