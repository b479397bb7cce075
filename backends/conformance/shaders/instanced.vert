#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
// A unit quad per vertex (corner), placed per instance (origin, NDC); coloured by
// gl_InstanceIndex, which counts from firstInstance.
layout(location = 0) in vec2 corner;
layout(location = 1) in vec2 origin;
layout(push_constant) uniform Push {
  vec2 size;  // NDC
} pc;
layout(location = 0) out vec4 vColor;

void main() {
  gl_Position = vec4(origin + corner * pc.size, 0.0, 1.0);
  vColor = kPalette[gl_InstanceIndex % 8];
}
