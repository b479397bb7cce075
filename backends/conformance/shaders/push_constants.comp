#version 450
// Copies every member of the push constant block to a buffer of words (floats as bits).
layout(local_size_x = 1) in;
layout(push_constant, std430) uniform Push {
  vec4 color;  // 0
  uint a;      // 16
  float b;     // 20
  uvec2 c;     // 24
  vec3 d;      // 32
  float e;     // 44
} pc;          // 48 bytes
layout(std430, set = 0, binding = 0) writeonly buffer Output {
  uint words[];
};

void main() {
  for (int i = 0; i < 4; ++i) words[i] = floatBitsToUint(pc.color[i]);
  words[4] = pc.a;
  words[5] = floatBitsToUint(pc.b);
  words[6] = pc.c.x;
  words[7] = pc.c.y;
  for (int i = 0; i < 3; ++i) words[8 + i] = floatBitsToUint(pc.d[i]);
  words[11] = floatBitsToUint(pc.e);
}
