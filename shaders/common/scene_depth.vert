#version 450
// Scene geometry into one shadow cascade: depth only.
layout(location = 0) in vec3 inPosition;

layout(push_constant) uniform ShadowConstants {
  mat4 modelLightViewProj;
} draw;

void main() { gl_Position = draw.modelLightViewProj * vec4(inPosition, 1.0); }
