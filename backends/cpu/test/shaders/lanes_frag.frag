#version 450
// The fragment lane test (lanes_fragment_test.cpp): derivatives (dFdx, dFdy, fwidth) and
// implicit-LOD lookups (texture, with and without a bias) in quad-uniform control flow, then a
// discard of some pixels, a divergent if/else, a loop whose trip count differs per pixel (with
// continue and break), a storage-buffer store (helper lanes must not store), two colour outputs
// and gl_FragDepth. Lane-wide and scalar runs must give the same bits.
layout(location = 0) in vec4 vColor;
layout(location = 1) in vec2 vUv;
layout(location = 2) flat in int vId;
layout(set = 0, binding = 0) uniform sampler2D tex;
layout(set = 0, binding = 1) buffer Marks { uint marks[]; };
layout(push_constant) uniform Push { uint width; } pc;
layout(location = 0) out vec4 outColor;
layout(location = 1) out vec4 outDerivs;
void main() {
  const ivec2 p = ivec2(gl_FragCoord.xy);
  const vec2 dx = dFdx(vUv), dy = dFdy(vUv);
  const float fw = fwidth(vColor.z * vColor.w);
  const vec4 t = texture(tex, vUv);
  const vec4 tb = texture(tex, vUv * 0.37, 0.75);
  const float ft = fwidth(t.x + tb.y);  // of lookups' results: helper lanes must have looked up too
  const vec4 derivs = vec4(dFdx(gl_FragCoord.x), dFdy(gl_FragCoord.y), fwidth(gl_FragCoord.x + 2.0 * gl_FragCoord.y),
                           gl_HelperInvocation ? 1.0 : 0.0);
  const uint h = (uint(p.x) * 73856093u) ^ (uint(p.y) * 19349663u);
  if ((h & 7u) == 0u) discard;
  vec4 c;
  if ((h & 8u) != 0u)
    c = t * vColor;
  else
    c = tb + vec4(dx, dy);
  const int trips = int((h >> 5) % 23u);
  float s = 0.0;
  for (int i = 0; i < trips; ++i) {
    if ((i & 3) == 1) continue;
    s += sin(float(i) * 0.7 + vColor.x);
    if (s > 3.0) break;
  }
  outColor = c + vec4(s, fw, float(vId), ft);
  outDerivs = derivs;
  marks[uint(p.y) * pc.width + uint(p.x)] = h | 1u;
  gl_FragDepth = vColor.w * 0.5 + float(h & 15u) / 64.0;
}
