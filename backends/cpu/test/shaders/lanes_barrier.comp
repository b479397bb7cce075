#version 450
// barrier() and shared memory: outside the lane path (lanes_test.cpp checks the reason).
layout(local_size_x = 16) in;
layout(std430, set = 0, binding = 0) buffer Data { uint data[]; };
shared uint tile[16];
void main() {
  tile[gl_LocalInvocationIndex] = data[gl_GlobalInvocationID.x];
  barrier();
  data[gl_GlobalInvocationID.x] = tile[15u - gl_LocalInvocationIndex];
}
