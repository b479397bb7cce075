// fog_froxel: the medium of every froxel at this frame's sample in its cell, blended with the
// previous frame's volume reprojected (Wronski 2014's temporal reprojection).
//
// The sample is at depth d(s) + u (d(s + 1) - d(s)) along the cell's centre ray, u the frame's
// sample (fog.slicing.z, a stratified sequence in the tiers that accumulate; 0.5 without): so a
// still camera's history converges to the cell's mean over its length, the integral the
// integration step needs. The light in-scattered toward the camera there:
//   L_in = E_sun V_sun p_HG(cos theta) + L_sky,
// the sun through the shadow map (one bilinear compare of its cascade) with the normalized
// Henyey-Greenstein phase, and the sky ambient as a uniform radiance field of skyAmbient (the
// phase integrates to 1 over it); S = albedo sigma_t L_in.
#include "fog_common.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 1, binding = 0) uniform sampler2DArrayShadow shadowMap;
layout(set = 1, binding = 1) uniform sampler3D history;  // the previous frame's medium (linear, clamped)
layout(set = 1, binding = 2, FOG_FORMAT) uniform writeonly image3D medium;

#include "shadow.glsl"

bool finite4(vec4 v) { return !(any(isnan(v)) || any(isinf(v))); }

void main() {
  ivec3 id = ivec3(gl_GlobalInvocationID);
  if (id.x >= int(fog.grid.x) || id.y >= int(fog.grid.y) || id.z >= int(fog.grid.z)) return;
  vec3 ray = cellRay(vec2(id.xy));
  float cosAxis = dot(ray, frame.cameraForward.xyz);
  float d0 = sliceDepth(float(id.z)), d1 = sliceDepth(float(id.z + 1));
  float depth = mix(d0, d1, fog.slicing.z);
  vec3 p = frame.cameraPosition.xyz + ray * (depth / cosAxis);

  float sigmaT = fogExtinction(p);
  vec3 sun = frame.sunIlluminance.rgb * henyeyGreenstein(dot(frame.sunDirection.xyz, ray), fog.phase.x);
  if (dot(sun, sun) > 0.0) sun *= sunVisibility(p, vec3(0.0), depth, 1);
  vec4 current = vec4(fog.medium.w * sigmaT * (sun + frame.skyAmbient.rgb), sigmaT);

  if (fog.slicing.w > 0.0 && fog.wind.z > 0.5) {
    // A still camera: the history's own texel (a reprojection through the float inverse view-
    // projection lands up to 1e-3 rad off, 2% of a cell, and blending that in every frame would
    // smear the history toward its neighbours).
    vec4 h = texelFetch(history, id, 0);
    if (finite4(h)) current = mix(current, h, fog.slicing.w);
  } else if (fog.slicing.w > 0.0) {
    // Where this texel's centre (slice coordinate s + 0.5) was in the previous frame's volume.
    vec3 centre = frame.cameraPosition.xyz + ray * (sliceDepth(float(id.z) + 0.5) / cosAxis);
    vec4 clip = fog.prevViewProj * vec4(centre, 1.0);
    float prevDepth = dot(centre - fog.prevCamera.xyz, fog.prevForward.xyz);
    if (clip.w > 0.0 && prevDepth > 0.0) {
      vec3 t = vec3(clip.xy / clip.w * 0.5 + 0.5, pow(prevDepth / fog.grid.w, fog.slicing.y));
      if (all(greaterThanEqual(t, vec3(0.0))) && all(lessThanEqual(t, vec3(1.0)))) {
        vec4 h = textureLod(history, t, 0.0);
        // NaN or Inf in the history (a driver fault, an injected test value) is rejected.
        if (finite4(h)) current = mix(current, h, fog.slicing.w);
      }
    }
  }
  imageStore(medium, id, current);
}
