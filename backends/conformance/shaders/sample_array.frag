#version 450
// Blocks of 4x4 pixels, each sampling a 4x4 array texture at texel centres of the layer
// coordinate kLayer[block] (rounded to nearest and clamped by the sampler).
layout(set = 0, binding = 0) uniform sampler2DArray layers;
layout(location = 0) out vec4 outColor;

const float kLayer[7] = float[7](0.0, 1.0, 2.0, 0.9, 2.2, 5.0, -1.0);

void main() {
  const ivec2 p = ivec2(gl_FragCoord.xy);
  const vec2 uv = (vec2(float(p.x % 4), float(p.y)) + 0.5) / 4.0;
  outColor = texture(layers, vec3(uv, kLayer[p.x / 4]));
}
