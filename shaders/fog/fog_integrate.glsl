// fog_integrate: the medium integrated along each cell's centre ray, front to back, energy-
// conserving (Hillaire, "Physically Based and Unified Volumetric Rendering in Frostbite",
// SIGGRAPH 2015): over a slice of length l along the ray with extinction sigma_t and source S,
//   S_int = (S - S e^(-sigma_t l)) / sigma_t = S l (1 - e^-x) / x,  x = sigma_t l,
//   L += T S_int,  T *= e^-x,
// exact for a medium that is homogeneous within each slice, whatever the slice count, and
// written through escapeFraction so that sigma_t -> 0 gives S l exactly (no division by zero).
#include "fog_common.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 1, binding = 0) uniform sampler3D medium;  // fog_froxel's (texelFetch)
layout(set = 1, binding = 1, FOG_FORMAT) uniform writeonly image3D integral;

void main() {
  ivec2 id = ivec2(gl_GlobalInvocationID.xy);
  if (id.x >= int(fog.grid.x) || id.y >= int(fog.grid.y)) return;
  // Ray length per unit of view-axis depth through this cell's centre.
  float stretch = 1.0 / dot(cellRay(vec2(id)), frame.cameraForward.xyz);
  vec3 light = vec3(0.0);
  float transmittance = 1.0, near = 0.0;
  int slices = int(fog.grid.z);
  for (int s = 0; s < slices; ++s) {
    float far = sliceDepth(float(s + 1));
    float len = (far - near) * stretch;
    near = far;
    vec4 m = texelFetch(medium, ivec3(id, s), 0);
    float x = m.a * len;
    light += transmittance * m.rgb * (len * escapeFraction(x));
    transmittance *= exp(-x);
    imageStore(integral, ivec3(id, s), vec4(light, transmittance));
  }
}
