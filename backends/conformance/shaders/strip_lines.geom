#version 450
// Each point becomes a two-segment line strip: 10 pixels to the right, then 9 pixels right and
// 3 down (slope 1/3); pc.pixel is a pixel's size in NDC.
layout(points) in;
layout(line_strip, max_vertices = 3) out;
layout(location = 0) in vec4 vColor[];
layout(location = 0) out vec4 gColor;
layout(push_constant) uniform Push {
  vec2 pixel;
} pc;

void main() {
  const vec2 steps[3] = vec2[3](vec2(0.0, 0.0), vec2(10.0, 0.0), vec2(19.0, 3.0));
  for (int i = 0; i < 3; ++i) {
    gl_Position = gl_in[0].gl_Position + vec4(steps[i] * pc.pixel, 0.0, 0.0);
    gColor = vColor[0];
    EmitVertex();
  }
  EndPrimitive();
}
