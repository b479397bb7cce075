// The rhi side of the RHI-overhead benchmarks: the same objects and workloads on any backend,
// measured against each backend's raw API (rhi_overhead_vulkan.cpp, rhi_overhead_opengl.cpp).
#pragma once

#include <squall/backends.h>
#include <squall/rhi/device.h>
#include <squall/shaders.h>

#include <cstdint>
#include <cstring>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

SQUALL_DECLARE_SHADER_LIBRARY(squall_bench_shaders)

namespace squall::bench {

constexpr uint32_t kSize = 64;      // the render target is kSize x kSize RGBA8
constexpr uint32_t kCounters = 64;  // touch.comp's storage buffer, in uint32 counters

inline std::span<const uint32_t> spirv(const char* name) {
  return shaders::find(shaders::squall_bench_shaders(), name).spirv();
}

struct RhiSide {
  std::unique_ptr<rhi::Device> device;
  rhi::Texture target;
  rhi::Pipeline triangle;
  rhi::Buffer counters;
  rhi::Pipeline touch;

  explicit RhiSide(const char* backend) {
    device = createDevice({.backend = backend, .validation = false});
    target = device->createTexture({.format = rhi::Format::RGBA8Unorm, .width = kSize, .height = kSize,
                                    .usage = rhi::kTextureRenderTarget, .name = "bench.target"});
    rhi::Shader vs = device->createShader(spirv("tri.vert"), "tri.vert");
    rhi::Shader fs = device->createShader(spirv("tri.frag"), "tri.frag");
    triangle = device->createPipeline(rhi::GraphicsPipelineDesc{
        .vertex = vs, .fragment = fs, .colorTargets = {{.format = rhi::Format::RGBA8Unorm}}, .name = "bench.tri"});
    counters = device->createBuffer({.size = kCounters * 4, .usage = rhi::kBufferStorage, .name = "bench.counters"});
    rhi::Shader cs = device->createShader(spirv("touch.comp"), "touch.comp");
    touch = device->createPipeline(rhi::ComputePipelineDesc{.compute = cs, .name = "bench.touch"});
  }

  rhi::CommandList recordDraws(int64_t n, bool timestamps = false) {
    rhi::CommandList cmd = device->commands("draws", {.timestamps = timestamps});
    cmd.beginRenderPass({.name = "draws", .colors = {{.texture = target}}});
    cmd.setPipeline(triangle);
    for (int64_t i = 0; i < n; ++i) cmd.draw(3);
    cmd.endRenderPass();
    return cmd;
  }

  // The counters after one dispatch per counter, each adding 1 (what the raw side must match
  // before either is timed: checkSameCounters below).
  std::vector<uint32_t> countersAfterOneRound() {
    const std::vector<std::byte> before = device->readBuffer(counters);
    device->wait(device->submit(recordDispatches(kCounters)));
    const std::vector<std::byte> after = device->readBuffer(counters);
    std::vector<uint32_t> a(kCounters), b(kCounters);
    std::memcpy(a.data(), before.data(), kCounters * 4);
    std::memcpy(b.data(), after.data(), kCounters * 4);
    for (uint32_t i = 0; i < kCounters; ++i) b[i] -= a[i];
    return b;
  }

  rhi::CommandList recordDispatches(int64_t n) {
    rhi::CommandList cmd = device->commands("dispatches");
    cmd.setPipeline(touch);
    cmd.bindBuffer(0, 0, counters);
    for (int64_t i = 0; i < n; ++i) {
      const uint32_t index = uint32_t(i) % kCounters;
      cmd.pushConstants(index);
      cmd.dispatch(1);  // the rhi places a barrier before each dependent dispatch
    }
    return cmd;
  }
};

// Both sides did the same work before anything is timed: one round of dispatches added 1 to
// every counter on each (a side that skipped its dispatches, or ran them on the wrong buffer,
// would be timed doing nothing). Throws naming the side and the counter.
inline void checkSameCounters(const std::vector<uint32_t>& rhiDelta, const std::vector<uint32_t>& rawDelta) {
  for (uint32_t i = 0; i < kCounters; ++i)
    if (rhiDelta.at(i) != 1 || rawDelta.at(i) != 1)
      throw std::runtime_error("the sides disagree before timing: counter " + std::to_string(i) + " grew by " +
                               std::to_string(rhiDelta[i]) + " through the rhi and " + std::to_string(rawDelta[i]) +
                               " through the raw API, not 1");
}

}  // namespace squall::bench
