#version 450
// One triangle covering the viewport: (-1,-1), (3,-1), (-1,3). Fragment shaders work from
// gl_FragCoord.

void main() {
  const vec2 p = vec2(float((gl_VertexIndex & 1) * 4 - 1), float((gl_VertexIndex & 2) * 2 - 1));
  gl_Position = vec4(p, 0.0, 1.0);
}
