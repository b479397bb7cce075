#version 450
// A point to a quad (two triangles), like rain streaks drawn from a geometry shader.
layout(points) in;
layout(triangle_strip, max_vertices = 4) out;
layout(location = 0) in vec4 inPointSize[];
layout(location = 0) out vec4 outColor;
void main() {
  const vec4 p = inPointSize[0];
  for (int c = 0; c < 4; ++c) {
    const vec2 corner = vec2(c & 1, c >> 1);
    gl_Position = vec4(p.xy + (corner - 0.5) * vec2(p.w * 0.3, p.w), p.z, 1.0);
    outColor = vec4(corner, 0.5, 0.25);
    EmitVertex();
  }
  EndPrimitive();
}
