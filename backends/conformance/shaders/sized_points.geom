#version 450
// Each point becomes two points: of gl_PointSize 3 where it is, and of size 2 pc.offset (NDC)
// to its right. (Writing gl_PointSize here needs Vulkan's shaderTessellationAndGeometryPointSize:
// the CPU backend's own tests use it.)
layout(points) in;
layout(points, max_vertices = 2) out;
layout(location = 0) flat in float vId[];
layout(location = 0) flat out float gId;
layout(push_constant) uniform Push {
  vec2 offset;
} pc;

void main() {
  gl_Position = gl_in[0].gl_Position;
  gl_PointSize = 3.0;
  gId = vId[0];
  EmitVertex();
  gl_Position = gl_in[0].gl_Position + vec4(pc.offset, 0.0, 0.0);
  gl_PointSize = 2.0;
  gId = vId[0] + 1.0;
  EmitVertex();
}
