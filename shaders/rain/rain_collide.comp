#version 450
#extension GL_GOOGLE_include_directive : require
// rain_collide: screen-space collision of the live rain drops against the camera's depth
// buffer. A drop that is behind the visible surface by less than the collision thickness (or
// than its own step |v| dt, so that a fast drop cannot pass through a surface between two
// frames) has hit it: it dies and spawns bounce drops at the surface point. A drop far behind
// the surface is hidden by it, not on it, and goes on falling.
#include "rain_common.glsl"

layout(local_size_x = 64) in;
layout(set = 0, binding = 1, std430) buffer DropBuffer { Drop drops[]; };
layout(set = 0, binding = 2, std430) buffer BounceBuffer { Drop bounces[]; };
layout(set = 0, binding = 3, std430) buffer RainCounters {
  uint bounceHead;
  uint hits;
  uint rainMapKills;
  uint respawned;
} counters;
layout(set = 1, binding = 0) uniform sampler2D depthBuffer;  // D32F of viewProj

// View-space distance along the view axis of a [0, 1] depth (a perspective projection).
float linearDepth(float z) {
  float n = rain.depthParams.x, f = rain.depthParams.y;
  return n * f / (f - z * (f - n));
}

void main() {
  const uint i = gl_GlobalInvocationID.x;
  const float dt = rain.wind.w;
  if (i >= 9u * rainDropsPerCluster() || dt <= 0.0) return;
  const Drop drop = drops[i];
  if (drop.velocityLife.w <= 0.0) return;
  const vec3 p = drop.positionSize.xyz;
  const vec4 clip = rain.viewProj * vec4(p, 1.0);
  if (clip.w <= 0.0) return;
  const vec3 ndc = clip.xyz / clip.w;
  if (!(abs(ndc.x) < 1.0 && abs(ndc.y) < 1.0 && ndc.z > 0.0 && ndc.z < 1.0)) return;
  const ivec2 size = textureSize(depthBuffer, 0);
  const ivec2 texel = min(ivec2((ndc.xy * 0.5 + 0.5) * vec2(size)), size - 1);
  const float surfaceZ = texelFetch(depthBuffer, texel, 0).r;
  if (surfaceZ >= 1.0) return;  // sky
  const float dropDepth = linearDepth(ndc.z), surfaceDepth = linearDepth(surfaceZ);
  const float behind = dropDepth - surfaceDepth;
  const float thickness = max(rain.bounceParams.w, length(drop.velocityLife.xyz) * dt);
  if (!(behind >= 0.0 && behind <= thickness)) return;

  drops[i].velocityLife.w = 0.0;
  atomicAdd(counters.hits, 1u);
  const uint perHit = uint(rain.bounceParams.x), capacity = uint(rain.volume.w);
  if (perHit == 0u || capacity == 0u) return;
  // The surface point of the texel the drop is in (its centre, at the texel's depth): on the
  // surface, at most half a texel beside the drop. (Its depth along the drop's own ray would
  // be beside the surface, by up to half a texel's depth slope: metres at grazing angles.)
  const vec4 h = rain.invViewProj * vec4((vec2(texel) + 0.5) / vec2(size) * 2.0 - 1.0, surfaceZ, 1.0);
  const vec3 surface = h.xyz / h.w;
  const uint first = atomicAdd(counters.bounceHead, perHit);
  for (uint j = 0u; j < perHit; ++j) {
    const uint slot = (first + j) % capacity;
    const uint r = i * 8u + j;  // a random stream per (drop, bounce)
    const float angle = 6.2831853 * random01(r, rainSeed(64u));
    const float spread = 0.6 * random01(r, rainSeed(65u));
    const vec3 dir = normalize(vec3(cos(angle) * spread, 1.0, sin(angle) * spread));
    const float speed = rain.bounceParams.z * (0.75 + 0.5 * random01(r, rainSeed(66u)));
    const float d = max(drop.positionSize.w * (0.2 + 0.2 * random01(r, rainSeed(67u))), 1e-4);
    const float life = rain.bounceParams.y * (0.75 + 0.5 * random01(r, rainSeed(68u)));
    bounces[slot].positionSize = vec4(surface, d);
    bounces[slot].velocityLife = vec4(dir * speed, life);
  }
}
