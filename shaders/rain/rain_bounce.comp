#version 450
#extension GL_GOOGLE_include_directive : require
// rain_bounce: the splashes that rain_collide spawned fall back under gravity with the same
// drag and wind as the rain (dragStep) for their short life; at life <= 0 a slot is free.
#include "rain_common.glsl"

layout(local_size_x = 64) in;
layout(set = 0, binding = 2, std430) buffer BounceBuffer { Drop bounces[]; };

void main() {
  const uint i = gl_GlobalInvocationID.x;
  const float dt = rain.wind.w;
  if (i >= uint(rain.volume.w) || dt <= 0.0) return;
  Drop b = bounces[i];
  if (b.velocityLife.w <= 0.0) return;
  const vec3 v = dragStep(b.velocityLife.xyz, b.positionSize.w, dt);
  const float life = b.velocityLife.w - dt;
  bounces[i].positionSize.xyz = b.positionSize.xyz + v * dt;
  bounces[i].velocityLife = vec4(v, life > 0.0 ? life : 0.0);
}
