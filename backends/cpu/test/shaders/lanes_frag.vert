#version 450
// The fragment lane test's vertex shader (lanes_fragment_test.cpp): a clip position with its own
// w (perspective-correct varyings), a colour, coordinates and a flat id per triangle.
layout(location = 0) in vec4 position;
layout(location = 1) in vec4 color;
layout(location = 0) out vec4 vColor;
layout(location = 1) out vec2 vUv;
layout(location = 2) flat out int vId;
void main() {
  gl_Position = position;
  vColor = color;
  vUv = color.xy * 3.0 - 1.0;
  vId = gl_VertexIndex / 3;
}
