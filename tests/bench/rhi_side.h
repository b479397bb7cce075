// The rhi side of the RHI-overhead benchmarks: the same objects and workloads on any backend,
// measured against each backend's raw API (rhi_overhead_vulkan.cpp, rhi_overhead_opengl.cpp).
#pragma once

#include <squall/backends.h>
#include <squall/rhi/device.h>
#include <squall/shaders.h>

#include <cstdint>
#include <memory>
#include <span>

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

}  // namespace squall::bench
