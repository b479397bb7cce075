#version 450
#extension GL_GOOGLE_include_directive : require
// fog_froxel.glsl with rgba32f volumes.
#define FOG_FORMAT rgba32f
#include "fog_froxel.glsl"
