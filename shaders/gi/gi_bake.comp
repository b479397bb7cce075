#version 450
// The GI bake's lighting and convolution (techniques/gi/gi_bake.cpp): one workgroup per probe
// slot of a sector, for one slot (an hour, or the sky's). Each texel of the probe's six cube faces is lit by the sun
// normalized to white unit illuminance (Lambert: albedo / pi x max(n . l, 0) x the sector's
// shadow map), and its radiance added to the irradiance of each stored direction b:
//   E(b) = sum over texels of L x max(w . b, 0) x dOmega,
// dOmega the texel's exact solid angle on the unit cube (gi_bake.cpp's texel table: the
// integral of 1 / (1 + u^2 + v^2)^1.5 over the texel). Texels that saw nothing within the far
// plane add nothing (the probes hold the sun's bounce only); back faces add their solid angle
// to the probe's back-face fraction (counted in the sector's first dispatch).
// The sky's slots (next-gen, gi.sky = probes; slot 8 the horizon colour's, 9 the zenith's, per
// unit radiance of each): texels that saw nothing within the far plane see the sky, radiance
// skyGradient(w.y) (sky.h, the frame's sky model); then, in a second dispatch per slot, front
// faces add the sky's first bounce, albedo / pi x the sky's irradiance on their normal, taken
// as what the probe itself receives from the sky on that normal (its first dispatch's values,
// through the basis): in a street the walls and the ground see about the sky the probe sees
// between them, where the unoccluded sky would light them two to three times too much (tests/gi,
// the Embree reference).
// gi.bounces = 2 (next-gen, the talk's slide 32 "Multiple bounces"): after each hour's dispatch a
// second one adds the sun's second bounce the same way: front faces lit by the probe's own first
// bounce on their normal (its values through the basis, per colour).
layout(local_size_x = 64) in;

layout(set = 0, binding = 0, std140) uniform BakeUniforms {
  mat4 sunViewProj;   // the sector's shadow map
  vec4 sunDirection;  // xyz toward the sun; w: 1 when the sun is up
  vec4 params;        // x face size R, y values per colour (4, 6 or 9), z normal offset (m), w the basis
  vec4 depth;         // x near, y far (the cube faces' perspective)
  vec4 basis[6];      // the stored directions (fc3, ambient cube); params.w: 0 fc3, 1 cube, 2 SH L2 (gi.h Basis)
} bake;
layout(set = 0, binding = 1) uniform sampler2D probeAlbedo;  // rgb linear albedo, a front face
layout(set = 0, binding = 2) uniform sampler2D probeNormal;  // xyz unit normal toward the probe
layout(set = 0, binding = 3) uniform sampler2D probeDepth;
layout(set = 0, binding = 4) uniform sampler2DShadow sunShadow;
layout(set = 0, binding = 5, std430) readonly buffer Probes { vec4 probes[]; };  // xyz, w: 1 valid
layout(set = 0, binding = 6, std430) buffer Results { float results[]; };
// Per texel of the six faces (the same for every probe, made once on the host): the direction
// w and its solid angle, the weight of each stored value times dOmega (max(w . b_k, 0) for a
// direction b_k; Y_k(w) for SH L2's coefficient k: the projection), and the ray length per unit
// of view depth (1 / (w . face axis)).
struct Texel {
  vec4 direction;  // xyz w, w: dOmega
  vec4 weights0;   // values 0-3
  vec4 weights1;   // values 4-7
  vec4 weights2;   // x: value 8, w: 1 / (w . axis)
};
layout(set = 0, binding = 7, std430) readonly buffer Texels { Texel texels[]; };

layout(push_constant) uniform BakeConstants {
  uvec4 slot;  // x slot (0-7 the hours, 8 and 9 the sky's), y first float of this sector's
               // results, z: 1 to count back faces, 2 the bounce of the slot's own values
               // (added to them), w: slots per probe
} pc;

const float kPi = 3.14159265358979;
const int kValues = 28;  // 9 values x rgb, and the back-face solid angle
const int kBack = kValues - 1;

shared float partial[64 * kValues];
shared float direct[27];  // a bounce dispatch: the probe's values of the slot so far (value k, colour c at 3 k + c)

// The weight of stored value k for a unit normal n (gi.h basisWeights; gi_apply.glsl's): FC3's
// clamped cosines, the cube's n^2 on the faces n points to, SH L2's A_l Y_lm(n).
float basisWeight(int k, vec3 n) {
  int kind = int(bake.params.w);
  if (kind == 2) {
    const float a1 = 2.0 * kPi / 3.0 * 0.488603, a2 = kPi / 4.0 * 1.092548;
    float w[9] = float[9](kPi * 0.282095, a1 * n.y, a1 * n.z, a1 * n.x, a2 * n.x * n.y, a2 * n.y * n.z,
                          kPi / 4.0 * 0.315392 * (3.0 * n.z * n.z - 1.0), a2 * n.x * n.z,
                          kPi / 4.0 * 0.546274 * (n.x * n.x - n.y * n.y));
    return w[k];
  }
  float c = max(dot(n, bake.basis[k].xyz), 0.0);
  return kind == 1 ? c * c : c;
}

// A texel's radiance L into each stored value: its weight (times dOmega) times L.
void accumulate(inout float acc[kValues], Texel t, vec3 L, int dirs) {
  for (int k = 0; k < dirs; ++k) {
    float c = k < 4 ? t.weights0[k] : k < 8 ? t.weights1[k - 4] : t.weights2.x;
    acc[3 * k] += L.r * c;
    acc[3 * k + 1] += L.g * c;
    acc[3 * k + 2] += L.b * c;
  }
}

void main() {
  uint probe = gl_WorkGroupID.x, lane = gl_LocalInvocationID.x;
  vec4 p = probes[probe];
  int R = int(bake.params.x), dirs = int(bake.params.y);
  float acc[kValues];
  for (int k = 0; k < kValues; ++k) acc[k] = 0.0;
  bool sunUp = bake.sunDirection.w > 0.5, countBack = pc.slot.z == 1u, bounce = pc.slot.z == 2u;
  int sky = int(pc.slot.x) - 7;  // 1 the horizon's slot, 2 the zenith's; <= 0 an hour
  uint slotAt = pc.slot.y + (probe * pc.slot.w + pc.slot.x) * uint(kValues);
  if (bounce && lane < uint(3 * dirs)) direct[lane] = results[slotAt + lane];
  barrier();
  if (p.w > 0.5) {
    ivec2 base = ivec2(int(probe % 16u) * 6 * R, int(probe / 16u) * R);
    float n = bake.depth.x, f = bake.depth.y;
    for (int i = int(lane); i < 6 * R * R; i += 64) {
      int face = i / (R * R), rem = i - face * R * R;
      int ty = rem / R, tx = rem - ty * R;
      ivec2 texel = base + ivec2(face * R + tx, ty);
      float z = texelFetch(probeDepth, texel, 0).r;
      Texel t = texels[i];
      if (z >= 1.0) {
        if (sky <= 0 || bounce) continue;
        // The sky's gradient (sky.h skyGradient): (1 - sqrt(y), sqrt(y)) above the horizon, (0.35, 0) below.
        float y = t.direction.y, s = sqrt(clamp(y, 0.0, 1.0));
        accumulate(acc, t, vec3(y < 0.0 ? (sky == 1 ? 0.35 : 0.0) : (sky == 1 ? 1.0 - s : s)), dirs);
        continue;
      }
      vec4 a = texelFetch(probeAlbedo, texel, 0);
      if (a.a < 0.5) {
        acc[kBack] += t.direction.w;
        continue;
      }
      vec3 nrm = texelFetch(probeNormal, texel, 0).xyz;
      if (bounce) {
        vec3 e = vec3(0.0);
        for (int k = 0; k < dirs; ++k) e += basisWeight(k, nrm) * vec3(direct[3 * k], direct[3 * k + 1], direct[3 * k + 2]);
        accumulate(acc, t, a.rgb / kPi * max(e, vec3(0.0)), dirs);
        continue;
      }
      if (sky > 0 || !sunUp) continue;
      float nl = max(dot(nrm, bake.sunDirection.xyz), 0.0);
      if (nl <= 0.0) continue;
      // Depth to distance: view depth n f / (f - z (f - n)) (perspectiveRH_ZO), along the ray.
      float viewDepth = n * f / (f - z * (f - n));
      vec3 world = p.xyz + t.direction.xyz * (viewDepth * t.weights2.w);
      vec4 s = bake.sunViewProj * vec4(world + nrm * bake.params.z, 1.0);
      float visibility = texture(sunShadow, vec3(s.xy * 0.5 + 0.5, s.z));
      accumulate(acc, t, a.rgb / kPi * nl * visibility, dirs);
    }
  }
  if (!countBack) acc[kBack] = 0.0;
  for (int k = 0; k < kValues; ++k) partial[lane * uint(kValues) + uint(k)] = acc[k];
  barrier();
  if (lane < uint(kValues)) {
    float sum = 0.0;
    for (uint j = 0u; j < 64u; ++j) sum += partial[j * uint(kValues) + lane];
    uint at = slotAt + lane;
    // The back-face solid angle is counted once per probe (in its first dispatch), at hour 0's slot.
    if (lane == uint(kBack)) at = pc.slot.y + probe * pc.slot.w * uint(kValues) + uint(kBack);
    if (lane < uint(kBack) || countBack) results[at] = bounce ? results[at] + sum : sum;
  }
}
