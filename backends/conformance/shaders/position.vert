#version 450
// Depth-only passes: a position and no outputs.
layout(location = 0) in vec4 inPosition;

void main() { gl_Position = inPosition; }
