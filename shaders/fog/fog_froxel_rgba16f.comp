#version 450
#extension GL_GOOGLE_include_directive : require
// fog_froxel.glsl with rgba16f volumes.
#define FOG_FORMAT rgba16f
#include "fog_froxel.glsl"
