#version 450
// Discards from main (pixels with x + y even) and from a function main calls (x a multiple of
// 3, found in a loop over k = 0, 3, 6, ... up to x), and writes the pixel's codes otherwise.
layout(location = 0) out vec4 outColor;

void discardMultiplesOfThree(int x) {
  for (int k = 0; k <= x; k += 3) {
    if (k == x) discard;
  }
}

void main() {
  const ivec2 p = ivec2(gl_FragCoord.xy);
  if (((p.x + p.y) & 1) == 0) discard;
  discardMultiplesOfThree(p.x);
  outColor = vec4(float(p.x * 17) / 255.0, float(p.y * 17) / 255.0, 1.0, 1.0);
}
