#version 450
// A point (centre in clip space, size in NDC in w of the attribute) passed to sprite.geom.
layout(location = 0) in vec4 inPointSize;
layout(location = 0) out vec4 outPointSize;
void main() {
  outPointSize = inPointSize;
  gl_Position = vec4(inPointSize.xyz, 1.0);
}
