// What the lane-path tests (lanes_test.cpp, lanes_fragment_test.cpp) share: a scope that sets
// the lane width, and the test shaders of squall_cpu_lane_shaders.
#pragma once

#include <squall/cpu/shader.h>
#include <squall/shaders.h>

#include <cstdint>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

SQUALL_DECLARE_SHADER_LIBRARY(squall_cpu_lane_shaders)

namespace squall::rhi::lanes_test {

// SQUALL_CPU_LANES for the scope (read by every dispatch and draw; set between submissions only).
struct Lanes {
  explicit Lanes(uint32_t n) { setenv("SQUALL_CPU_LANES", std::to_string(n).c_str(), 1); }
  ~Lanes() { unsetenv("SQUALL_CPU_LANES"); }
};

inline const shaders::Embedded& laneShader(const char* name) {
  return shaders::find(shaders::squall_cpu_lane_shaders(), name);
}

// The CPU backend's module for an embedded shader (null: none).
inline const cpu::ShaderModule* moduleOf(const shaders::Embedded& e) { return cpu::findModule(e.words, e.wordCount); }

// A clip-space position with its own w and a colour (the fragment lane tests' lanes_frag.vert).
struct ClipVertex {
  float p[4], c[4];
};

// `count` random triangles, each vertex with w in [1, 2.5] (perspective-correct varyings),
// overlapping, the first four large and the rest small, so that many quads are partly covered;
// colours in [0, 1] but alpha in [alphaBase, alphaBase + 1].
inline std::vector<ClipVertex> randomTriangles(std::mt19937& rng, int count, float alphaBase) {
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<ClipVertex> verts;
  for (int t = 0; t < count; ++t) {
    const float cx = u(rng) * 2.0f - 1.0f, cy = u(rng) * 2.0f - 1.0f, r = 0.3f + u(rng) * (t < 4 ? 1.6f : 0.6f);
    for (int k = 0; k < 3; ++k) {
      const float w = 1.0f + 1.5f * u(rng);
      const float x = cx + r * (u(rng) * 2 - 1), y = cy + r * (u(rng) * 2 - 1), z = 0.1f + 0.8f * u(rng);
      verts.push_back({{x * w, y * w, z * w, w}, {u(rng), u(rng), u(rng), alphaBase + u(rng)}});
    }
  }
  return verts;
}

}  // namespace squall::rhi::lanes_test
