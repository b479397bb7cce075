#version 450
// Four targets (RGBA8Unorm, RGBA16F, R32F, R32Uint), each a function of the pixel that the
// target's format represents exactly.
layout(location = 0) out vec4 out0;
layout(location = 1) out vec4 out1;
layout(location = 2) out float out2;
layout(location = 3) out uint out3;

void main() {
  const vec2 p = floor(gl_FragCoord.xy);
  out0 = vec4(17.0 * p.x, 17.0 * p.y, 255.0 - 17.0 * p.x, 51.0) / 255.0;
  out1 = vec4(p.x, p.y, p.x * 0.25, -1.0);
  out2 = p.x * 16.0 + p.y + 0.5;
  out3 = uint(p.y) * 16u + uint(p.x) + 0xABC00000u;
}
