#version 450
// Copies every member of two std140 uniform blocks to a std430 buffer of words, in declaration
// order (floats as their bits). The std140 offsets are in src/cases_layout.cpp.
layout(local_size_x = 1) in;

struct Pair {
  vec3 p;
  uint q;
};
layout(std140, set = 0, binding = 0) uniform Params {
  float a;
  vec3 b;
  float c;
  vec2 d;
  float arr[3];
  Pair s[2];
  mat3 m;
  vec4 e;
} params;
layout(std140, set = 0, binding = 1) uniform Persistent {
  uvec4 u;
  ivec2 iv;
  float f;
} persistent;
layout(std430, set = 0, binding = 2) writeonly buffer Output {
  uint words[];
};

uint n = 0u;
void putf(float v) { words[n++] = floatBitsToUint(v); }
void putu(uint v) { words[n++] = v; }

void main() {
  putf(params.a);
  for (int i = 0; i < 3; ++i) putf(params.b[i]);
  putf(params.c);
  for (int i = 0; i < 2; ++i) putf(params.d[i]);
  for (int i = 0; i < 3; ++i) putf(params.arr[i]);
  for (int k = 0; k < 2; ++k) {
    for (int i = 0; i < 3; ++i) putf(params.s[k].p[i]);
    putu(params.s[k].q);
  }
  for (int col = 0; col < 3; ++col)
    for (int i = 0; i < 3; ++i) putf(params.m[col][i]);
  for (int i = 0; i < 4; ++i) putf(params.e[i]);
  for (int i = 0; i < 4; ++i) putu(persistent.u[i]);
  for (int i = 0; i < 2; ++i) putu(uint(persistent.iv[i]));
  putf(persistent.f);
}
