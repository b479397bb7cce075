#version 450
// The lane emitter's function variables, matrix products, shadow lookups and the GLSL functions
// that came with them (lanes_fragment_test.cpp, CpuFragmentLanes.Locals*): a local array written
// and read at per-pixel and uniform indices in a divergent loop, a constant array indexed per
// pixel, a vector component chosen per pixel, an array of structs, a function returning a value
// (what merge-return leaves as a variable), M * v and v * M of 2x2, 3x3 and 4x4 uniform
// matrices, an implicit-LOD texture() on a sampler2DArrayShadow, reflect, sign, abs of ints,
// isnan and isinf. marks[4 i ..] hold values the test recomputes from the pixel's hash alone;
// the colour outputs carry the rest for the lanes-against-scalar comparison.
layout(location = 0) in vec4 vColor;
layout(location = 1) in vec2 vUv;
layout(location = 2) flat in int vId;
layout(set = 0, binding = 1) buffer Marks { uint marks[]; };
layout(set = 0, binding = 2) uniform sampler2DArrayShadow shadowMap;
layout(set = 0, binding = 3) uniform Mats {
  mat4 m4;
  mat3 m3;
  mat2 m2;
} mats;
layout(push_constant) uniform Push { uint width; } pc;
layout(location = 0) out vec4 outColor;
layout(location = 1) out vec4 outDerivs;

const float kWeights[5] = float[](0.125, 0.25, 0.5, 0.25, 0.125);
struct Tap {
  vec2 o;
  int k;
};

vec3 octDecode(vec2 e) {
  vec3 n = vec3(e, 1.0 - abs(e.x) - abs(e.y));
  const float t = max(-n.z, 0.0);
  n.x += n.x >= 0.0 ? -t : t;
  n.y += n.y >= 0.0 ? -t : t;
  return normalize(n);
}

void main() {
  const ivec2 p = ivec2(gl_FragCoord.xy);
  const uint h = (uint(p.x) * 73856093u) ^ (uint(p.y) * 19349663u);
  const int j = int(h % 6u);
  float acc[6];
  for (int i = 0; i < 6; ++i) acc[i] = float(i) * 0.5;
  acc[j] += 10.0;                  // a store at a per-pixel index
  acc[int(pc.width % 6u)] -= 1.0;  // at a uniform one
  if ((h & 16u) != 0u) acc[2] = -3.0;  // at a uniform one in a divergent branch
  float s = 0.0;
  for (int i = 0; i < int(h % 5u) + 1; ++i) s += kWeights[(i + j) % 5] * acc[(i * 7 + j) % 6];
  vec3 v = vec3(0.25, 0.5, 0.75);
  v[j % 3] = s;  // a component at run time
  Tap taps[2] = Tap[](Tap(vec2(0.5, -0.25), 1), Tap(vec2(-0.125, 0.75), 2));
  taps[(h >> 3) & 1u].k += 5;
  const ivec2 a = abs(ivec2(h & 0xffu, (h >> 8) & 0xffu) - 128);
  const vec4 q = vec4(float(h & 255u), float((h >> 8) & 255u), 1.0, 2.0);
  const vec4 mq = mats.m4 * q;

  marks[4u * (uint(p.y) * pc.width + uint(p.x))] = h | 1u;
  marks[4u * (uint(p.y) * pc.width + uint(p.x)) + 1u] = floatBitsToUint(s);
  marks[4u * (uint(p.y) * pc.width + uint(p.x)) + 2u] =
      uint(taps[0].k) | (uint(taps[1].k) << 8) | (uint(a.x) << 16) | (uint(a.y) << 24);
  marks[4u * (uint(p.y) * pc.width + uint(p.x)) + 3u] = floatBitsToUint(mq.y + v.x + v.y + v.z);

  const vec3 m3v = mats.m3 * vColor.xyz;
  const vec2 m2v = mats.m2 * vUv;
  const vec4 vm = vColor * mats.m4;
  const vec3 r = reflect(normalize(vColor.xyz - 0.5), octDecode(vUv));
  const float sh = texture(shadowMap, vec4(vUv * 0.5 + 0.5, float(vId & 1), vColor.z));
  const vec4 sg = sign(vec4(vColor.xyz - 0.5, 0.0));
  const float z = vColor.x - vColor.x;
  const float bits = (isnan(z / z) ? 1.0 : 0.0) + (isinf(1.0 / z) ? 2.0 : 0.0) + (isnan(vColor.y) ? 4.0 : 0.0);
  outColor = mq * 0.001 + mats.m4 * vColor + vec4(m3v, m2v.x) + vm + vec4(r, sh) + vec4(taps[(h >> 4) & 1u].o, 0.0, 0.0);
  outDerivs = sg + vec4(m2v.y, bits, s, sh);
}
