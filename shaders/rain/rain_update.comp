#version 450
#extension GL_GOOGLE_include_directive : require
// rain_update: every live rain drop falls one step (gravity, drag, wind: dragStep), is wrapped
// into the cell its cluster simulates this frame (so a camera that moves or teleports hands
// clusters over without drops popping: each keeps its place in its cell), and dies below the
// rain map's surface (under a roof) or below the kill depth; rain_spawn, which runs after it,
// restarts it at the top. It is the frame's first rain pass: the pass clears the frame's
// counters before it dispatches.
//
// A drop far outside the column (the camera teleported or moved vertically faster than the
// drops fall) is restarted at a uniformly random height of the column, not at its top, so that
// the sky is full at once after a teleport. With dt = 0 nothing moves and nothing dies; only
// the wrap and that restart, which depend on the camera alone, apply.
#include "rain_common.glsl"

layout(local_size_x = 64) in;
layout(set = 0, binding = 1, std430) buffer DropBuffer { Drop drops[]; };
layout(set = 0, binding = 3, std430) buffer RainCounters {
  uint bounceHead;
  uint hits;
  uint rainMapKills;
  uint respawned;
} counters;
layout(set = 1, binding = 0) uniform sampler2D rainMap;  // D32F, depth 0 at the top

// Beyond this distance outside the column a drop did not get there by falling (a live drop
// is always inside the column after a frame): the camera moved more than this in a frame.
const float kColumnMargin = 2.0;

// Below the surface of the rain map (which covers the 3x3 clusters from above)? Outside the
// map, or above its near plane, the sky is open.
bool underRainMap(vec3 p) {
  vec4 clip = rain.rainMapViewProj * vec4(p, 1.0);
  vec3 ndc = clip.xyz / clip.w;
  vec2 uv = ndc.xy * 0.5 + 0.5;
  if (!(uv.x >= 0.0 && uv.x < 1.0 && uv.y >= 0.0 && uv.y < 1.0)) return false;
  ivec2 size = textureSize(rainMap, 0);
  ivec2 texel = min(ivec2(uv * vec2(size)), size - 1);
  float surface = texelFetch(rainMap, texel, 0).r;
  return surface < 1.0 && ndc.z > surface;
}

void main() {
  const uint i = gl_GlobalInvocationID.x;
  const uint perCluster = rainDropsPerCluster();
  if (i >= 9u * perCluster) return;
  Drop drop = drops[i];
  if (drop.velocityLife.w <= 0.0) return;
  const float size = rain.cameraPosition.w, dt = rain.wind.w;
  const float top = rain.cameraPosition.y + rain.volume.x, bottom = rain.cameraPosition.y - rain.volume.y;
  vec3 p = drop.positionSize.xyz, v = drop.velocityLife.xyz;
  float d = drop.positionSize.w;

  if (p.y > top + kColumnMargin || p.y < bottom - kColumnMargin) {
    d = sampleMarshallPalmer(random01(i, rainSeed(32u)));
    p.y = bottom + (top - bottom) * random01(i, rainSeed(33u));
    v = vec3(rain.wind.x, -terminalVelocity(d), rain.wind.z);
    atomicAdd(counters.respawned, 1u);
  } else if (dt > 0.0) {
    v = dragStep(v, d, dt);
    p += v * dt;
  }
  const vec2 origin = clusterCellOrigin(i / perCluster, rain.cameraPosition.xz, size);
  p.x = wrapInto(p.x, origin.x, size);
  p.z = wrapInto(p.z, origin.y, size);

  float alive = 1.0;
  if (dt > 0.0) {
    if (p.y < bottom) {
      alive = 0.0;
    } else if (underRainMap(p)) {
      alive = 0.0;
      atomicAdd(counters.rainMapKills, 1u);
    }
  }
  drops[i].positionSize = vec4(p, d);
  drops[i].velocityLife = vec4(v, alive);
}
