#version 450
// Exact 8-bit codes (17x, 17y, 255 - 17x, 17 floor((x + y) / 2)) / 255 for pixels 0..15.
layout(location = 0) out vec4 outColor;

void main() {
  const vec2 p = floor(gl_FragCoord.xy);
  outColor = vec4(17.0 * p.x, 17.0 * p.y, 255.0 - 17.0 * p.x, 17.0 * floor((p.x + p.y) * 0.5)) / 255.0;
}
