// Drawing a rain drop as a camera-facing streak: the same corners from the geometry shader
// (current-gen) and from the vertex shader of the manual-instancing path (next-gen), so both
// paths rasterize the same triangles.
#ifndef SQUALL_RAIN_DRAW_GLSL
#define SQUALL_RAIN_DRAW_GLSL

#include "frame_common.glsl"

layout(push_constant) uniform RainDrawConstants {
  vec4 streak;  // x exposure time (s): the streak is the path of the last x seconds;
                // y pixel angle (2 tan(fovY / 2) / height); z opacity; w 1 for bounce drops
} rainDraw;

// Corner c (0..3: head-left, head-right, tail-left, tail-right) of the drop's streak, in clip
// space; alpha is its opacity (0: the drop is dead, emit nothing). A drop thinner than a
// pixel is widened to 1.5 pixels with its opacity lowered in proportion, so thin streaks keep
// their brightness on average and do not alias.
vec4 streakCorner(vec4 positionSize, vec4 velocityLife, int c, out float alpha, out vec2 uv) {
  vec3 head = positionSize.xyz;
  vec3 tail = head - velocityLife.xyz * rainDraw.streak.x;
  vec3 toEye = frame.cameraPosition.xyz - head;
  float distance = max(length(toEye), 1e-3);
  vec3 axis = tail - head;
  vec3 side = cross(axis, toEye);
  float sideLength = length(side);
  side = sideLength > 1e-8 ? side / sideLength : normalize(cross(vec3(0.0, 1.0, 0.0), toEye) + vec3(1e-4, 0.0, 0.0));
  float diameter = positionSize.w;
  float width = max(diameter, 1.5 * rainDraw.streak.y * distance);
  alpha = velocityLife.w > 0.0 ? rainDraw.streak.z * diameter / width : 0.0;
  // A streak seen end-on (falling toward the camera) is at least as long as it is wide.
  if (length(axis) < width) axis = normalize(axis + vec3(0.0, -1e-4, 0.0)) * width;
  vec3 p = ((c & 2) != 0 ? head + axis : head) + side * (((c & 1) != 0 ? 0.5 : -0.5) * width);
  uv = vec2((c & 1) != 0 ? 1.0 : 0.0, (c & 2) != 0 ? 1.0 : 0.0);
  return frame.viewProj * vec4(p, 1.0);
}

#endif
