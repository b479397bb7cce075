#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
// Each point becomes a quad of half-size pc.halfSize (NDC) around it.
layout(points) in;
layout(triangle_strip, max_vertices = 4) out;
layout(location = 0) in vec4 vColor[];
layout(location = 0) out vec4 gColor;
layout(push_constant) uniform Push {
  vec2 halfSize;
} pc;

void main() {
  for (uint c = 0u; c < 4u; ++c) {
    gl_Position = gl_in[0].gl_Position + vec4((quadCorner(c) * 2.0 - 1.0) * pc.halfSize, 0.0, 0.0);
    gColor = vColor[0];
    EmitVertex();
  }
  EndPrimitive();
}
