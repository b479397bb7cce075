#version 450
// out[i] = in[i] * 2 + push.add: small enough to check exactly, dependent enough for hazards.
layout(local_size_x = 64) in;
layout(set = 0, binding = 0, std430) readonly buffer Src { uint src[]; };
layout(set = 0, binding = 1, std430) buffer Dst { uint dst[]; };
layout(push_constant) uniform Push { uint add; uint count; } push;
void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i < push.count) dst[i] = src[i] * 2u + push.add;
}
