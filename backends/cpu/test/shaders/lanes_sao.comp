#version 450
// The benchmark's SAO-like compute pass (tests/bench/shaders/sao_common.glsl), its result as
// floats (an RGBA32F image and a buffer), for lanes_test.cpp's lane-against-scalar comparison.
#extension GL_GOOGLE_include_directive : require
#include "sao_common.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 1, rgba32f) uniform writeonly image2D outImage;
layout(std430, set = 0, binding = 2) writeonly buffer Values { float values[]; };
void main() {
  const ivec2 size = imageSize(outImage);
  const ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
  if (any(greaterThanEqual(pixel, size))) return;
  const float ao = obscurance(pixel, vec2(size));
  imageStore(outImage, pixel, vec4(ao, float(pixel.x) / float(size.x), 0.25, 1.0));
  values[pixel.y * size.x + pixel.x] = ao;
}
