#version 450
// image(x, y) = x * 1000 + y + 1 inside pc.size.
layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0, r32ui) uniform writeonly uimage2D image;
layout(push_constant) uniform Push {
  uvec2 size;
} pc;

void main() {
  const uvec2 p = gl_GlobalInvocationID.xy;
  if (any(greaterThanEqual(p, pc.size))) return;
  imageStore(image, ivec2(p), uvec4(p.x * 1000u + p.y + 1u));
}
