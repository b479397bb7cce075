// The GI runtime's uniform block (techniques/gi/gi.cpp's GiUniforms), shared by its two passes;
// the includer defines GI_UNIFORMS_BINDING.
#ifndef SQUALL_GI_UNIFORMS_GLSL
#define SQUALL_GI_UNIFORMS_GLSL
layout(set = 1, binding = GI_UNIFORMS_BINDING, std140) uniform GiUniforms {
  vec4 window;  // x, z: world corner of the resident window; y: 1 / cell size; w: probes per side
  vec4 hours;   // x: layer of the hour before, y: of the hour after, z: blend, w: fade height (m)
  vec4 params;  // x: G-buffer texels per pixel (1 or 2), y: 1 when the probes hold the sky's light, z: T, w: directions
  vec4 basis[6];
  vec4 layers;  // x: layers in height, y: metres between them, z: rows per layer (probes per side)
} gi;
#endif
