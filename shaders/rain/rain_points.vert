#version 450
// Current-gen rain: one point per drop, read from the simulation's buffer as a vertex buffer;
// the geometry shader expands it.
layout(location = 0) in vec4 inPositionSize;
layout(location = 1) in vec4 inVelocityLife;
layout(location = 0) out vec4 outPositionSize;
layout(location = 1) out vec4 outVelocityLife;

void main() {
  outPositionSize = inPositionSize;
  outVelocityLife = inVelocityLife;
  gl_Position = vec4(inPositionSize.xyz, 1.0);
}
