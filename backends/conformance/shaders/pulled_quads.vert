#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
// Vertex pulling (manual instancing): no vertex buffer; index i is corner i % 4 of quad i / 4,
// whose rectangle and colour come from a storage buffer.
struct Quad {
  vec4 rect;  // x0, y0, x1, y1 in NDC
  vec4 color;
};
layout(std430, set = 0, binding = 0) readonly buffer Quads {
  Quad quads[];
};
layout(location = 0) out vec4 vColor;

void main() {
  const Quad q = quads[gl_VertexIndex / 4];
  const vec2 c = quadCorner(uint(gl_VertexIndex) % 4u);
  gl_Position = vec4(mix(q.rect.xy, q.rect.zw, c), 0.0, 1.0);
  vColor = q.color;
}
