// An SAO-like obscurance estimate: kTaps depth taps on a spiral around the pixel (sin/cos per
// tap), the same code for the fragment and the compute workload of the CPU-vs-lavapipe bench.
layout(set = 0, binding = 0) uniform sampler2D depthTexture;

const int kTaps = 8;

float obscurance(ivec2 pixel, vec2 size) {
  const vec2 uv = (vec2(pixel) + 0.5) / size;
  const float z = texelFetch(depthTexture, pixel, 0).r;
  const float spin = float((3 * pixel.x ^ pixel.y + pixel.x * pixel.y) * 10);
  float sum = 0.0;
  for (int i = 0; i < kTaps; ++i) {
    const float alpha = (float(i) + 0.5) / float(kTaps);
    const float angle = alpha * 7.0 * 6.2831853 + spin;
    const vec2 offset = vec2(cos(angle), sin(angle)) * alpha * (24.0 / size);
    const float tap = textureLod(depthTexture, uv + offset, 0.0).r;
    const float dz = z - tap;
    sum += max(0.0, dz) / (dz * dz + 0.01);
  }
  return max(0.0, 1.0 - 2.0 * sum / float(kTaps));
}
