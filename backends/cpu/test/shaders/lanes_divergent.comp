#version 450
// Divergent control flow for the lane path (lanes_test.cpp): an if/else chain on a per-
// invocation hash, a uniform loop inside a divergent branch, a loop whose trip count differs
// per invocation with per-lane break and continue, values carried out of that loop, and an
// early return (the workgroup size, 61, is no multiple of 8 or 16: the last batch is masked).
layout(local_size_x = 61) in;
layout(push_constant) uniform Push {
  uint count;
  float scale;
} pc;
layout(std140, set = 0, binding = 0) uniform Params {
  vec4 bias;
  ivec4 steps;
} params;
layout(std430, set = 0, binding = 1) readonly buffer In { float xs[]; };
layout(std430, set = 0, binding = 2) writeonly buffer OutInts { uint ints[]; };
layout(std430, set = 0, binding = 3) writeonly buffer OutFloats { float floats[]; };

uint hash(uint x) {
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}

void main() {
  // (From the local index: a lane past the last batch's mask would be an invocation past the
  // dispatch, writing past what the test reads as written.)
  const uint i = gl_WorkGroupID.x * gl_WorkGroupSize.x + gl_LocalInvocationIndex;
  const uint h = hash(i);
  uint acc = 0u;
  float f = xs[i];
  if ((h & 3u) == 0u) {
    acc = h % 1000u;
    f = sin(f * pc.scale) + params.bias.x;
  } else if ((h & 3u) == 1u) {
    for (int k = 0; k < params.steps.y; ++k) acc += uint(k) * 3u;
    f = exp2(f) * params.bias.y;
  } else {
    f = sqrt(abs(f)) + float(h & 255u);
  }
  const uint trips = h >> 27;
  uint k = 0u;
  for (; k < 40u; ++k) {
    if (k >= trips) break;
    if ((k & 1u) == 1u && ((h >> k) & 1u) == 0u) continue;
    acc = acc * 31u + k;
    f = f * 0.5 + float(k);
    if (acc % 97u == 13u) break;
  }
  ints[2u * i] = acc;
  ints[2u * i + 1u] = k;
  floats[i] = f;
  if (h % 7u == 0u) return;
  floats[pc.count + i] = f * 2.0;
}
