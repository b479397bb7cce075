#version 450
// The branchy workload of the CPU-vs-lavapipe bench: a loop whose trip count differs from pixel
// to pixel (0-47, from a hash of the pixel), with a per-pixel early exit (break), a continue,
// and a discard of about a quarter of the pixels (scattered: most 2x2 quads keep some lanes).
layout(location = 0) out vec4 outColor;
void main() {
  const uvec2 p = uvec2(gl_FragCoord.xy);
  const uint h = (p.x * 73856093u) ^ (p.y * 19349663u);
  if ((h & 3u) == 0u) discard;
  const int trips = int((h >> 4) % 48u);
  float sum = 0.0;
  int i = 0;
  for (; i < trips; ++i) {
    if ((i & 3) == 3) continue;
    sum += abs(sin(float(i) * 0.37 + gl_FragCoord.x * 0.01 + gl_FragCoord.y * 0.013));
    if (sum > 12.0) break;
  }
  outColor = vec4(float(i) / 48.0, min(sum / 12.0, 1.0), 0.5, 1.0);
}
