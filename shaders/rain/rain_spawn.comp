#version 450
#extension GL_GOOGLE_include_directive : require
// rain_spawn: every dead rain drop starts again at the top of the cell its cluster simulates
// this frame, at a new random place and size (sampled by flux, see sampleFluxSize), falling at
// its terminal velocity with the wind. It runs after rain_update, which killed the drops that
// fell out of the column during this step, so it places each at top - u vt dt: the drops
// enter the volume spread over the step's fall, as if they had fallen in during it, not in a
// sheet at the top (after a long step too).
#include "rain_common.glsl"

layout(local_size_x = 64) in;
layout(set = 0, binding = 1, std430) buffer DropBuffer { Drop drops[]; };
layout(set = 0, binding = 3, std430) buffer RainCounters {
  uint bounceHead;
  uint hits;
  uint rainMapKills;
  uint respawned;
} counters;

void main() {
  const uint i = gl_GlobalInvocationID.x;
  const uint perCluster = rainDropsPerCluster();
  if (i >= 9u * perCluster || drops[i].velocityLife.w > 0.0) return;
  const float size = rain.cameraPosition.w;
  const vec2 origin = clusterCellOrigin(i / perCluster, rain.cameraPosition.xz, size);
  const float d = sampleFluxSize(i, 16u);
  const float vt = terminalVelocity(d);
  const float top = rain.cameraPosition.y + rain.volume.x;
  const vec3 p = vec3(origin.x + size * random01(i, rainSeed(0u)), top - random01(i, rainSeed(2u)) * vt * rain.wind.w,
                      origin.y + size * random01(i, rainSeed(1u)));
  drops[i].positionSize = vec4(p, d);
  drops[i].velocityLife = vec4(rain.wind.x, -vt, rain.wind.z, 1.0);
  atomicAdd(counters.respawned, 1u);
}
