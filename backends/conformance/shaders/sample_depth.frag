#version 450
// A depth texture sampled as a float texture, at texel centres.
layout(set = 0, binding = 0) uniform sampler2D depthTexture;
layout(location = 0) out float outDepth;

void main() {
  const vec2 uv = gl_FragCoord.xy / vec2(textureSize(depthTexture, 0));
  outDepth = texture(depthTexture, uv).r;
}
