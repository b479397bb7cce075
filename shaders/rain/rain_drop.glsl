// One rain drop as the simulation stores it (std430, 32 bytes; also read as a vertex buffer of
// stride 32 by the geometry-shader draw path).
#ifndef SQUALL_RAIN_DROP_GLSL
#define SQUALL_RAIN_DROP_GLSL

struct Drop {
  vec4 positionSize;  // xyz world position (m), w diameter (m)
  vec4 velocityLife;  // xyz velocity (m/s); w: rain drops: 1 alive, 0 dead (respawned by
                      // rain_spawn); bounce drops: seconds of life left (<= 0 free)
};

#endif
