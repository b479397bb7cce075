#version 450
// Invocations i < pc.n with i % 3 == 0 or i % 7 == 0 append 2i + 1 through an atomic counter.
layout(local_size_x = 64) in;
layout(std430, set = 0, binding = 0) buffer Append {
  uint count;
  uint values[];
};
layout(push_constant) uniform Push {
  uint n;
} pc;

void main() {
  const uint i = gl_GlobalInvocationID.x;
  if (i >= pc.n || (i % 3u != 0u && i % 7u != 0u)) return;
  const uint slot = atomicAdd(count, 1u);
  values[slot] = 2u * i + 1u;
}
