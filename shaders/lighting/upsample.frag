#version 450
#extension GL_GOOGLE_include_directive : require
// Depth-aware upsample of a half-resolution result: the four nearest half-resolution texels,
// bilinear weights times a weight that falls with the relative difference between their depth
// and this pixel's (joint bilateral), so an edge does not bleed across a depth discontinuity.
#include "frame_common.glsl"

layout(set = 1, binding = 0) uniform sampler2D halfColor;
layout(set = 1, binding = 1) uniform sampler2D halfDepth;
layout(set = 1, binding = 2) uniform sampler2D fullDepth;

layout(location = 0) out vec4 outColor;

void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  ivec2 halfSize = textureSize(halfColor, 0);
  float zFull = linearDepth(texelFetch(fullDepth, p, 0).r);
  // Half texel i holds full texel 2i: this pixel lies at half coordinate p / 2.
  vec2 q = vec2(p) * 0.5;
  ivec2 base = ivec2(floor(q));
  vec2 t = q - vec2(base);
  vec4 sum = vec4(0.0);
  float weights = 0.0;
  for (int j = 0; j < 2; ++j) {
    for (int i = 0; i < 2; ++i) {
      ivec2 s = clamp(base + ivec2(i, j), ivec2(0), halfSize - 1);
      float bilinear = (i == 0 ? 1.0 - t.x : t.x) * (j == 0 ? 1.0 - t.y : t.y);
      float zHalf = linearDepth(texelFetch(halfDepth, s, 0).r);
      float w = bilinear / (1e-3 + abs(zHalf - zFull) / zFull);
      sum += texelFetch(halfColor, s, 0) * w;
      weights += w;
    }
  }
  outColor = weights > 0.0 ? sum / weights : texelFetch(halfColor, clamp(base, ivec2(0), halfSize - 1), 0);
}
