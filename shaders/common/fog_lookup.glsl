// The fog between the camera and a point, from the fog module's integrated volume (the product
// "fog.integral"): what the fog module applies to the radiance and what a transparent draw (the
// rain) applies to its own colour, c T + L_fog. The includer declares the volume first:
//   layout(set = S, binding = B) uniform sampler3D fogIntegral;  // linear filtering, clamped
// and reads it only when frame.fogParams.x > 0 (the frame has a volume).
//
// Texel s of the volume holds the fog to slice boundary s + 1, at view-axis depth
// range ((s + 1) / slices)^distribution; between two boundaries the values are interpolated,
// and boundary 0 (the camera) is no fog: (0, 0, 0, 1). Beyond the range: the fog to the range.
#ifndef SQUALL_FOG_LOOKUP_GLSL
#define SQUALL_FOG_LOOKUP_GLSL

vec4 fogBoundary(vec2 uv, int boundary) {
  if (boundary <= 0) return vec4(0.0, 0.0, 0.0, 1.0);
  return textureLod(fogIntegral, vec3(uv, (float(boundary) - 0.5) / frame.fogParams.x), 0.0);
}

// rgb the in-scattered light, a the transmittance, to view-axis depth `depth` at screen uv.
vec4 fogAt(vec2 uv, float depth) {
  float slices = frame.fogParams.x;
  float s = slices * pow(clamp(depth / frame.fogParams.y, 0.0, 1.0), frame.fogParams.z);
  int k = min(int(floor(s)), int(slices) - 1);
  return mix(fogBoundary(uv, k), fogBoundary(uv, k + 1), clamp(s - float(k), 0.0, 1.0));
}

#endif
