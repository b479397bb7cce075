#version 450
#extension GL_GOOGLE_include_directive : require
// Scene geometry into the G-buffer: world position, normal and texture coordinates.
#include "frame_common.glsl"

layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec2 inUv;

layout(push_constant) uniform DrawConstants {
  mat4 model;
  vec4 baseColor;
  vec4 material;  // x roughness, y metallic, z water (0/1), w unused
} draw;

layout(location = 0) out vec3 outWorld;
layout(location = 1) out vec3 outNormal;
layout(location = 2) out vec2 outUv;

void main() {
  vec4 world = draw.model * vec4(inPosition, 1.0);
  outWorld = world.xyz;
  outNormal = transpose(inverse(mat3(draw.model))) * inNormal;
  outUv = inUv;
  gl_Position = frame.viewProj * world;
}
