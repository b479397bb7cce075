#version 450
// Half-resolution depth: texel 2p of the full-resolution depth (point sampled, the same texel a
// half-resolution pass reads), as a colour target so an upsample can texelFetch it.
layout(set = 1, binding = 0) uniform sampler2D fullDepth;
layout(location = 0) out float outDepth;

void main() { outDepth = texelFetch(fullDepth, ivec2(gl_FragCoord.xy) * 2, 0).r; }
