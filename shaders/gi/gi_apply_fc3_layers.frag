#version 450
#extension GL_GOOGLE_include_directive : require
// gi_apply.glsl with layers in height (gi.layers > 1) for Far Cry 3's four directions: R, G, B in three textures, the presence in a fourth.
#define GI_LAYERED
#define GI_DIRECTIONS 4
#include "gi_apply.glsl"
