#version 450
// One invocation that adds 1 to one element of a storage buffer: each dispatch reads and
// writes the same buffer, so consecutive dispatches depend on each other.
layout(local_size_x = 1) in;
layout(set = 0, binding = 0) buffer Counters { uint values[]; } counters;
layout(push_constant) uniform Push { uint index; } pc;
void main() { counters.values[pc.index] += 1u; }
