#version 450
layout(location = 0) in vec2 uv;
layout(location = 1) flat in uint material;
layout(location = 0) out vec4 color;
layout(location = 1) out uint id;
void main() {
  color = vec4(uv, 0.0, 1.0);
  id = material;
}
