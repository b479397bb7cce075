#version 450
// Bad input: reads location 1, which mismatch.vert does not write.
layout(location = 1) in vec4 vMissing;
layout(location = 0) out vec4 outColor;

void main() { outColor = vMissing; }
