#version 450
// Bad input: writes location 0 only; mismatch.frag reads location 1.
layout(location = 0) out vec4 vColor;

void main() {
  gl_Position = vec4(0.0, 0.0, 0.0, 1.0);
  vColor = vec4(1.0);
}
