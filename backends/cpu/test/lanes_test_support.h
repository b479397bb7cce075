// What the lane-path tests (lanes_test.cpp, lanes_fragment_test.cpp) share: a scope that sets
// the lane width, and the test shaders of squall_cpu_lane_shaders.
#pragma once

#include <squall/shaders.h>

#include <cstdint>
#include <cstdlib>
#include <string>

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

}  // namespace squall::rhi::lanes_test
