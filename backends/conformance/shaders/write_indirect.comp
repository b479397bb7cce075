#version 450
// Writes indirect arguments: words 0..3 DrawIndirectArgs, 4..8 DrawIndexedIndirectArgs,
// 9..11 DispatchIndirectArgs.
layout(local_size_x = 1) in;
layout(std430, set = 0, binding = 0) writeonly buffer Args {
  uint words[];
};
layout(push_constant) uniform Push {
  uint instances;         // of the non-indexed draw (4 vertices each)
  uint indexedInstances;  // of the indexed draw (6 indices each)
  uvec2 groups;           // of the dispatch (z = 1)
} pc;

void main() {
  words[0] = 4u;
  words[1] = pc.instances;
  words[2] = 0u;
  words[3] = 0u;
  words[4] = 6u;
  words[5] = pc.indexedInstances;
  words[6] = 0u;
  words[7] = 0u;  // vertexOffset
  words[8] = 0u;
  words[9] = pc.groups.x;
  words[10] = pc.groups.y;
  words[11] = 1u;
}
