#version 450
#extension GL_GOOGLE_include_directive : require
// gi_apply.glsl with layers in height (gi.layers > 1) for SH L2: 27 coefficients and the presence in eight textures.
#define GI_LAYERED
#define GI_DIRECTIONS 9
#include "gi_apply.glsl"
