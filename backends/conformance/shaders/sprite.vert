#version 450
// A point of size inSize (gl_PointSize) carrying its id (flat) to sprite.frag.
layout(location = 0) in vec4 inPosition;
layout(location = 1) in float inSize;
layout(location = 2) in float inId;
layout(location = 0) flat out float vId;

void main() {
  gl_Position = inPosition;
  gl_PointSize = inSize;
  vId = inId;
}
