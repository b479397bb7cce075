#version 450
// A point's sprite coordinate and its id: (gl_PointCoord, id, 1).
layout(location = 0) flat in float vId;
layout(location = 0) out vec4 outColor;

void main() { outColor = vec4(gl_PointCoord, vId, 1.0); }
