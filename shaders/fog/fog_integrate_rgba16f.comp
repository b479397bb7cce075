#version 450
#extension GL_GOOGLE_include_directive : require
// fog_integrate.glsl with rgba16f volumes.
#define FOG_FORMAT rgba16f
#include "fog_integrate.glsl"
