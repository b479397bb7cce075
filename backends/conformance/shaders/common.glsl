// Shared by the conformance shaders (#include "common.glsl").
#ifndef SQUALL_CONFORMANCE_COMMON_GLSL
#define SQUALL_CONFORMANCE_COMMON_GLSL

// Eight colours made of exact 8-bit codes (0, 51, 102, 153, 204, 255), indexed by instance or
// point; the host's copy is kPalette in src/cases_draw.cpp.
const vec4 kPalette[8] = vec4[8](vec4(1.0, 0.0, 0.0, 1.0), vec4(0.0, 1.0, 0.0, 1.0), vec4(0.0, 0.0, 1.0, 1.0),
                                 vec4(1.0, 1.0, 0.0, 1.0), vec4(0.0, 1.0, 1.0, 1.0), vec4(1.0, 0.0, 1.0, 1.0),
                                 vec4(0.2, 0.4, 0.6, 1.0), vec4(0.8, 0.6, 0.4, 1.0));

// Corner c (0..3) of a unit quad: 0 top-left, 1 top-right, 2 bottom-left, 3 bottom-right (y down).
vec2 quadCorner(uint c) { return vec2(float(c & 1u), float((c >> 1u) & 1u)); }

#endif
