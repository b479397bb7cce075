#version 450
#extension GL_GOOGLE_include_directive : require
// gi_apply.glsl with layers in height (gi.layers > 1) for the ambient cube's six directions: 18 values and the presence in five textures.
#define GI_LAYERED
#define GI_DIRECTIONS 6
#include "gi_apply.glsl"
