#version 450
// Exercises reflection: every binding kind, access qualifiers, push constants, shared memory.
layout(local_size_x = 8, local_size_y = 4, local_size_z = 2) in;

layout(set = 0, binding = 0, std140) uniform Params {
  vec3 scale;
  float bias;
  mat4 transform;
} params;
layout(set = 0, binding = 1, std430) readonly buffer Input { vec4 values[]; } inputData;
layout(set = 1, binding = 3, std430) writeonly buffer Output { uint count; float results[]; } outputData;
layout(set = 2, binding = 0) uniform sampler2DArray layers;
layout(set = 2, binding = 1) uniform sampler2DShadow shadowMap;
layout(set = 2, binding = 2, rgba16f) uniform writeonly image3D volume;
layout(push_constant) uniform Push { uint frame; float time; } push;

shared float tile[64];

void main() {
  uint i = gl_LocalInvocationIndex;
  tile[i % 64] = inputData.values[i].x * params.scale.x + params.bias;
  barrier();
  vec4 l = texture(layers, vec3(0.5, 0.5, float(push.frame)));
  float s = texture(shadowMap, vec3(0.5, 0.5, push.time));
  outputData.results[i] = tile[(i + 1) % 64] + l.x + s + (params.transform * vec4(1.0)).x;
  imageStore(volume, ivec3(gl_GlobalInvocationID), vec4(1.0));
}
