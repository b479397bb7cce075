#version 450
// The texture-heavy workload of the CPU-vs-lavapipe bench: 16 bilinear lookups per pixel, on a
// 4x4 grid of offsets that fall between texels (so every lookup blends four texels).
layout(set = 0, binding = 0) uniform sampler2D colorTexture;
layout(location = 0) out vec4 outColor;
void main() {
  const vec2 size = vec2(textureSize(colorTexture, 0));
  const vec2 uv = gl_FragCoord.xy / size;
  vec4 sum = vec4(0.0);
  for (int i = 0; i < 16; ++i) {
    const vec2 offset = vec2(float(i % 4) - 1.37, float(i / 4) - 1.61) * 1.7 / size;
    sum += textureLod(colorTexture, uv + offset, 0.0);
  }
  outColor = sum / 16.0;
}
