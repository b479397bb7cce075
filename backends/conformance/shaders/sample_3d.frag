#version 450
// Block k (4x4 pixels) samples slice k of a 4x4x4 texture at texel centres.
layout(set = 0, binding = 0) uniform sampler3D volume;
layout(location = 0) out vec4 outColor;

void main() {
  const ivec2 p = ivec2(gl_FragCoord.xy);
  const vec3 uvw = (vec3(float(p.x % 4), float(p.y), float(p.x / 4)) + 0.5) / 4.0;
  outColor = texture(volume, uvw);
}
