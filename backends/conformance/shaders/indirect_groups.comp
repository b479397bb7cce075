#version 450
// Dispatched indirectly: each invocation records its workgroup, local id and the group count.
layout(local_size_x = 4) in;
layout(std430, set = 0, binding = 0) writeonly buffer Output {
  uint values[];
};

void main() {
  const uvec3 g = gl_WorkGroupID;
  const uint l = gl_LocalInvocationID.x;
  const uint index = ((g.z * gl_NumWorkGroups.y + g.y) * gl_NumWorkGroups.x + g.x) * 4u + l;
  values[index] = g.x | (g.y << 8u) | (l << 16u) | (gl_NumWorkGroups.x << 24u);
}
