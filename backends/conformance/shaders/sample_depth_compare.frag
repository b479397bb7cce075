#version 450
// A depth texture holding the plane z = 0.5 x / w + 0.5 y / h, compared (LessEqual) against
// the plane +1/256 on even pixels (x + y) and -1/256 on odd ones: 0 on even, 1 on odd.
layout(set = 0, binding = 0) uniform sampler2DShadow shadowMap;
layout(location = 0) out float outResult;

void main() {
  const vec2 size = vec2(textureSize(shadowMap, 0));
  const vec2 uv = gl_FragCoord.xy / size;
  const ivec2 p = ivec2(gl_FragCoord.xy);
  const float plane = 0.5 * uv.x + 0.5 * uv.y;
  const float ref = plane + (((p.x + p.y) & 1) == 0 ? 1.0 / 256.0 : -1.0 / 256.0);
  outResult = texture(shadowMap, vec3(uv, ref));
}
