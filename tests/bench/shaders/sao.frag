#version 450
#extension GL_GOOGLE_include_directive : require
#include "sao_common.glsl"
layout(location = 0) out vec4 outColor;
void main() {
  const float ao = obscurance(ivec2(gl_FragCoord.xy), vec2(textureSize(depthTexture, 0)));
  outColor = vec4(ao, ao, ao, 1.0);
}
