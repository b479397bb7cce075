#version 450
// Row 0: textureLod at lod = x through a nearest-mip sampler; row 1: lod = x + 0.25 through a
// linear-mip sampler.
layout(set = 0, binding = 0) uniform sampler2D nearestMips;
layout(set = 0, binding = 1) uniform sampler2D linearMips;
layout(location = 0) out vec4 outColor;

void main() {
  const ivec2 p = ivec2(gl_FragCoord.xy);
  const float lod = float(p.x);
  outColor = p.y == 0 ? textureLod(nearestMips, vec2(0.5), lod) : textureLod(linearMips, vec2(0.5), lod + 0.25);
}
