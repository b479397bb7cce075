#version 450
// Samples tex at uv = gl_FragCoord.xy * scale + bias.
layout(set = 0, binding = 0) uniform sampler2D tex;
layout(push_constant) uniform Push {
  vec2 scale;
  vec2 bias;
} pc;
layout(location = 0) out vec4 outColor;

void main() { outColor = texture(tex, gl_FragCoord.xy * pc.scale + pc.bias); }
