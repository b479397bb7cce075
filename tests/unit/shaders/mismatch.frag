#version 450
// Reads a location interface.vert does not write.
layout(location = 3) in vec4 missing;
layout(location = 0) out vec4 color;
void main() { color = missing; }
