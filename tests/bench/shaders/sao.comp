#version 450
#extension GL_GOOGLE_include_directive : require
#include "sao_common.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 1, rgba8) uniform writeonly image2D outImage;
void main() {
  const ivec2 size = imageSize(outImage);
  const ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
  if (any(greaterThanEqual(pixel, size))) return;
  const float ao = obscurance(pixel, vec2(size));
  imageStore(outImage, pixel, vec4(ao, ao, ao, 1.0));
}
