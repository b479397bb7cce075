#version 450
// Copies every member of a std430 storage block to a std430 buffer of words, in declaration
// order (floats as their bits). The std430 offsets are in src/cases_layout.cpp.
layout(local_size_x = 1) in;

struct Pair {
  vec3 p;
  uint q;
};
layout(std430, set = 0, binding = 0) readonly buffer Input {
  float a;
  vec3 b;
  float c;
  vec2 d;
  float arr[3];
  Pair s[2];
  vec4 e;
  vec3 v3[2];
  uint tail[];
} inp;
layout(std430, set = 0, binding = 1) writeonly buffer Output {
  uint words[];
};

uint n = 0u;
void putf(float v) { words[n++] = floatBitsToUint(v); }
void putu(uint v) { words[n++] = v; }

void main() {
  putf(inp.a);
  for (int i = 0; i < 3; ++i) putf(inp.b[i]);
  putf(inp.c);
  for (int i = 0; i < 2; ++i) putf(inp.d[i]);
  for (int i = 0; i < 3; ++i) putf(inp.arr[i]);
  for (int k = 0; k < 2; ++k) {
    for (int i = 0; i < 3; ++i) putf(inp.s[k].p[i]);
    putu(inp.s[k].q);
  }
  for (int i = 0; i < 4; ++i) putf(inp.e[i]);
  for (int k = 0; k < 2; ++k)
    for (int i = 0; i < 3; ++i) putf(inp.v3[k][i]);
  for (int i = 0; i < inp.tail.length(); ++i) putu(inp.tail[i]);
}
