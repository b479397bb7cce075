#version 450
// imageStore at the fragment's own pixel: x * 1000 + y + dFdx(gl_FragCoord.x) (= + 1), the
// derivative making the quads run with helper lanes, whose stores must have no effect (Vulkan
// spec, "Helper Invocations").
layout(set = 0, binding = 0, r32ui) uniform writeonly uimage2D image;
layout(location = 0) in vec4 vColor;  // pos_color.vert's (consumed: Vulkan's validation warns otherwise)
layout(location = 0) out vec4 outColor;

void main() {
  const uvec2 p = uvec2(gl_FragCoord.xy);
  imageStore(image, ivec2(p), uvec4(p.x * 1000u + p.y + uint(dFdx(gl_FragCoord.x))));
  outColor = vColor;
}
