#version 450
// Valid GLSL and SPIR-V, but outside squall's subset (separate texture and sampler objects).
layout(set = 0, binding = 0) uniform texture2D tex;
layout(set = 0, binding = 1) uniform sampler smp;
layout(location = 0) out vec4 color;
void main() { color = texture(sampler2D(tex, smp), vec2(0.5)); }
