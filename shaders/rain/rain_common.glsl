// GPU rain (the talk's slides 62-70): drops live in a 3x3 grid of clusters around the camera.
// Shared by the simulation (rain_*.comp) and the two draw paths (rain_*.vert/geom).
//
// Cluster k (0..8) owns drops [k * dropsPerCluster, (k + 1) * dropsPerCluster). World cell
// (cx, cz) (cells of clusterSize metres) is simulated by cluster (cx mod 3) + 3 (cz mod 3), so
// when the camera crosses a cell border the three clusters that fall behind are reused ahead,
// their drops keeping their place inside the cell (and their height): the distribution stays
// uniform and nothing pops in at the top.
#ifndef SQUALL_RAIN_COMMON_GLSL
#define SQUALL_RAIN_COMMON_GLSL

#include "rain_drop.glsl"

layout(set = 0, binding = 0, std140) uniform RainUniforms {
  mat4 viewProj;         // the camera this frame (collision against its depth buffer)
  mat4 rainMapViewProj;  // top-down orthographic view of the rain map (depth 0 = highest)
  vec4 cameraPosition;   // xyz; w: clusterSize (m)
  vec4 wind;             // xyz wind velocity (m/s, y = 0); w: dt (s, already clamped)
  vec4 dropSize;         // x min diameter (m), y max diameter (m), z Marshall-Palmer slope (1/m), w frame index
  vec4 volume;           // x spawn height above the camera, y kill depth below it (m), z dropsPerCluster, w bounceCapacity
  vec4 depthParams;      // x near, y far of viewProj (depth in [0, 1], not reversed); zw depth buffer size
  vec4 bounceParams;     // x bounce drops per hit, y bounce life (s), z bounce speed (m/s), w collision thickness (m)
  mat4 invViewProj;      // inverse of viewProj (surface points from the depth buffer)
} rain;

const float kGravity = 9.81;

// Terminal velocity of a raindrop of diameter d metres: Atlas, Srivastava & Sekhon (1973)
// 9.65 - 10.3 exp(-0.6 D[mm]) m/s, valid from about 0.6 mm (6.5 m/s at 2 mm, 9.1 m/s at 5 mm);
// below that, linear down to 0.27 m/s at 0.1 mm (measured, Gunn & Kinzer 1949).
float terminalVelocity(float d) {
  float mm = d * 1000.0;
  float atlas = 9.65 - 10.3 * exp(-0.6 * max(mm, 0.6));
  return mm >= 0.6 ? atlas : mix(0.27, atlas, clamp((mm - 0.1) / 0.5, 0.0, 1.0));
}

// Deterministic hash random in [0, 1) (PCG), from a drop index and a frame/purpose seed.
uint pcgHash(uint v) {
  uint state = v * 747796405u + 2891336453u;
  uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
  return (word >> 22u) ^ word;
}
float random01(uint index, uint seed) { return float(pcgHash(index ^ pcgHash(seed)) >> 8) * (1.0 / 16777216.0); }

// World xz origin of the cell that cluster k simulates for a camera at camera.xz.
vec2 clusterCellOrigin(uint k, vec2 cameraXZ, float size) {
  ivec2 camCell = ivec2(floor(cameraXZ / size));
  ivec2 slot = ivec2(int(k % 3u), int(k / 3u));
  ivec2 first = camCell - 1;
  // (slot - first) mod 3. GLSL leaves % of a negative operand undefined (llvmpipe's GL and
  // lavapipe disagree), so it is taken of a non-negative int: offset by a multiple of 3
  // (3 * 2^29), enough for any cell within 5e8 cells of the origin.
  uvec2 m = uvec2(slot - first + 1610612736) % 3u;
  ivec2 cell = first + ivec2(m);
  return vec2(cell) * size;
}

// ---- Simulation helpers (rain_*.comp) ----------------------------------------------------------
// Seeds: one stream per frame and purpose (purposes < 256).
uint rainSeed(uint purpose) { return uint(rain.dropSize.w) * 256u + purpose; }

// Marshall-Palmer N(D) ~ exp(-lambda D), truncated to [min, max], by its inverse CDF. This is
// the number of drops per volume of air: the distribution of the drops alive in the volume.
float sampleMarshallPalmer(float u) {
  float dmin = rain.dropSize.x, span = rain.dropSize.y - rain.dropSize.x, lambda = rain.dropSize.z;
  if (lambda * span < 1e-4) return dmin + u * span;  // (nearly) flat over the range, or min == max
  float c = 1.0 - exp(-lambda * span);
  return clamp(dmin - log(1.0 - u * c) / lambda, dmin, rain.dropSize.y);
}

// The sizes of drops entering the volume at the top: the flux N(D) vt(D), by rejection from
// N(D) (accepted with vt(D) / vt(max)). Spawning by flux keeps the drops alive distributed as
// N(D) and uniform in height; spawning by N(D) would fill the top with slow small drops.
float sampleFluxSize(uint index, uint purpose) {
  float vmax = terminalVelocity(rain.dropSize.y);
  float d = rain.dropSize.x;
  for (uint t = 0u; t < 24u; ++t) {  // acceptance is about <vt> / vt(max) > 1/3: 24 tries fail < 1e-4
    d = sampleMarshallPalmer(random01(index, rainSeed(purpose + 2u * t)));
    if (random01(index, rainSeed(purpose + 2u * t + 1u)) * vmax <= terminalVelocity(d)) break;
  }
  return d;
}

// One step of gravity, quadratic drag toward the terminal velocity and wind, implicit in the
// drag: v_rel' = (v_rel + g dt) / (1 + k |v_rel| dt), k = g / vt^2. Its fixed point is the
// terminal velocity for any dt, and the error contracts by (1 - a) / (1 + a), a = g dt / vt,
// so no time step can make it diverge.
vec3 dragStep(vec3 v, float diameter, float dt) {
  vec3 wind = vec3(rain.wind.x, 0.0, rain.wind.z);
  float vt = terminalVelocity(diameter);
  float k = kGravity / (vt * vt);
  vec3 rel = v - wind;
  rel = (rel + vec3(0.0, -kGravity * dt, 0.0)) / (1.0 + k * length(rel) * dt);
  return rel + wind;
}

// x into [origin, origin + size), unchanged (bit for bit) when it is inside already.
float wrapInto(float x, float origin, float size) {
  if (x >= origin && x < origin + size) return x;
  float r = x - origin;
  r -= size * floor(r / size);
  return origin + clamp(r, 0.0, size * 0.99999);
}

uint rainDropsPerCluster() { return uint(rain.volume.z); }

#endif
