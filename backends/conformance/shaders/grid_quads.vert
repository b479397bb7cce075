#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
// Instance i: a quad at origin + i * step of size, corner gl_VertexIndex % 4 (a 4-vertex strip,
// or indices 0 1 2 2 1 3); coloured by gl_InstanceIndex.
layout(push_constant) uniform Push {
  vec2 origin;
  vec2 step;
  vec2 size;
} pc;
layout(location = 0) out vec4 vColor;

void main() {
  const vec2 p = pc.origin + pc.step * float(gl_InstanceIndex) + quadCorner(uint(gl_VertexIndex) % 4u) * pc.size;
  gl_Position = vec4(p, 0.0, 1.0);
  vColor = kPalette[gl_InstanceIndex % 8];
}
