#version 450
// A small triangle (a few pixels of a 64x64 target), positions from the vertex index.
void main() {
  const vec2 p[3] = vec2[3](vec2(-0.1, -0.1), vec2(0.1, -0.1), vec2(0.0, 0.1));
  gl_Position = vec4(p[gl_VertexIndex], 0.5, 1.0);
}
