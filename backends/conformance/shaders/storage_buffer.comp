#version 450
// values[i] = (i * i * 3 + 7, the global id of the mirror invocation in the workgroup), the
// second through shared memory and a barrier; i < pc.count only.
layout(local_size_x = 64) in;
layout(std430, set = 0, binding = 0) writeonly buffer Output {
  uvec2 values[];
};
layout(push_constant) uniform Push {
  uint count;
} pc;
shared uint ids[64];

void main() {
  const uint i = gl_GlobalInvocationID.x;
  const uint l = gl_LocalInvocationID.x;
  ids[l] = i;
  barrier();
  if (i < pc.count) values[i] = uvec2(i * i * 3u + 7u, ids[63u - l]);
}
