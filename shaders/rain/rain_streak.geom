#version 450
#extension GL_GOOGLE_include_directive : require
// Current-gen rain: a point to a camera-facing streak (two triangles).
#include "rain_draw.glsl"

layout(points) in;
layout(triangle_strip, max_vertices = 4) out;
layout(location = 0) in vec4 inPositionSize[];
layout(location = 1) in vec4 inVelocityLife[];
layout(location = 0) out vec3 outUvAlpha;

void main() {
  if (inVelocityLife[0].w <= 0.0) return;
  for (int c = 0; c < 4; ++c) {
    float alpha;
    vec2 uv;
    gl_Position = streakCorner(inPositionSize[0], inVelocityLife[0], c, alpha, uv);
    outUvAlpha = vec3(uv, alpha);
    EmitVertex();
  }
  EndPrimitive();
}
