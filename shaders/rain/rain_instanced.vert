#version 450
#extension GL_GOOGLE_include_directive : require
// Next-gen rain: manual instancing. One indexed draw of four vertices (six indices) per drop;
// the vertex fetches its drop from the simulation's storage buffer by gl_VertexIndex / 4.
#include "rain_draw.glsl"
#include "rain_drop.glsl"

layout(std430, set = 1, binding = 0) readonly buffer DropBuffer {
  Drop drops[];
};
layout(location = 0) out vec3 outUvAlpha;

void main() {
  Drop d = drops[gl_VertexIndex >> 2];
  float alpha;
  vec2 uv;
  gl_Position = streakCorner(d.positionSize, d.velocityLife, gl_VertexIndex & 3, alpha, uv);
  // A dead drop: all four corners on one point outside the view, a triangle of no area.
  if (alpha <= 0.0) gl_Position = vec4(2.0, 2.0, 2.0, 1.0);
  outUvAlpha = vec3(uv, alpha);
}
