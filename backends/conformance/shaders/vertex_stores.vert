#version 450
// Each vertex records itself: values[v] = 7v + 3 (a plain store) and bit v of seen (atomicOr),
// v = gl_VertexIndex. Both are the same however often an implementation shades a vertex. The
// position is outside the clip volume: nothing is rasterized.
layout(std430, set = 0, binding = 0) buffer VertexRecord {
  uint seen[4];
  uint values[];
};

void main() {
  const uint v = uint(gl_VertexIndex);
  values[v] = 7u * v + 3u;
  atomicOr(seen[v / 32u], 1u << (v % 32u));
  gl_Position = vec4(4.0, 4.0, 0.5, 1.0);
}
