#version 450
// interface.vert for point lists: Vulkan needs PointSize written when points are rasterized.
layout(location = 0) in vec3 position;
layout(location = 1) in uvec2 id;
layout(location = 0) out vec2 uv;
layout(location = 1) flat out uint material;
void main() {
  uv = position.xy;
  material = id.x;
  gl_Position = vec4(position, 1.0);
  gl_PointSize = 1.0;
}
