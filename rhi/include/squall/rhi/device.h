// squall rhi — the device and its command lists.
//
// Usage, top to bottom:
//
//   auto device = squall::createDevice({.backend = "vulkan", .validation = true});  // backends.h
//   rhi::Buffer vb = device->createBuffer({.size = sizeof(verts), .usage = rhi::kBufferVertex,
//                                          .name = "triangle"}, bytesOf(verts));
//   rhi::Shader vs = device->createShader(spirvOf("triangle.vert"));
//   rhi::Pipeline p = device->createPipeline(rhi::GraphicsPipelineDesc{.vertex = vs, ...});
//
//   rhi::CommandList cmd = device->commands("frame");
//   cmd.beginRenderPass({.name = "gbuffer", .colors = {{.texture = albedo}}});
//   cmd.setPipeline(p);
//   cmd.bindTexture("shadowMap", shadow, compareSampler);    // names come from reflection
//   cmd.setUniforms("Camera", camera);                       // transient uniform data
//   cmd.draw(3);
//   cmd.endRenderPass();
//   rhi::SubmitId id = device->submit(std::move(cmd));
//   device->wait(id);
//
// Rules:
//   * Every call is validated before a backend sees it; a wrong call throws squall::Error naming
//     the resource, pass or shader and the reason. Nothing is half-done when it throws.
//   * Hazards are tracked by the rhi: reads after writes, writes after reads, attachments and
//     copies get the barriers they need, across command lists too. Inside a render pass no
//     barrier can be placed: a resource written by a shader in a render pass is visible only
//     after the pass ends.
//   * destroy() is safe at any time: the handle dies at once, the object when the GPU is done.
//   * Bindings persist across setPipeline; a draw or dispatch checks that everything its
//     pipeline declares is bound, with the right kind of resource.
#pragma once

#include <squall/rhi/reflection.h>
#include <squall/rhi/types.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace squall::rhi {

namespace backend {
class Driver;
}

class Device;
struct CommandStream;

constexpr uint64_t kWholeSize = ~0ull;

template <class T>
std::span<const std::byte> bytesOf(const T& value) {
  if constexpr (requires { std::span(value); }) {
    return std::as_bytes(std::span(value));
  } else {
    static_assert(std::is_trivially_copyable_v<T>);
    return {reinterpret_cast<const std::byte*>(&value), sizeof(T)};
  }
}

class CommandList {
 public:
  CommandList(CommandList&&) noexcept;
  CommandList& operator=(CommandList&&) noexcept;
  ~CommandList();

  // Render passes. Attachments must share one size (of their mip level).
  void beginRenderPass(const RenderPassDesc& desc);
  void endRenderPass();
  // A named, timed section outside render passes (compute or copy work).
  void beginPass(std::string_view name);
  void endPass();

  void setPipeline(Pipeline pipeline);
  void setViewport(const Viewport& viewport);  // default: the whole render pass
  void setScissor(const Rect& scissor);        // default: the whole render pass
  void setVertexBuffer(uint32_t slot, Buffer buffer, uint64_t offset = 0);
  void setIndexBuffer(Buffer buffer, IndexType type, uint64_t offset = 0);

  // Bindings by (set, binding) or by the name the shader gives (looked up in the current
  // pipeline's reflection).
  void bindBuffer(uint32_t set, uint32_t binding, Buffer buffer, uint64_t offset = 0,
                  uint64_t size = kWholeSize);
  void bindBuffer(std::string_view name, Buffer buffer, uint64_t offset = 0, uint64_t size = kWholeSize);
  void bindTexture(uint32_t set, uint32_t binding, Texture texture, Sampler sampler,
                   const TextureRange& range = {});
  void bindTexture(std::string_view name, Texture texture, Sampler sampler, const TextureRange& range = {});
  void bindStorageTexture(uint32_t set, uint32_t binding, Texture texture, uint32_t mip = 0);
  void bindStorageTexture(std::string_view name, Texture texture, uint32_t mip = 0);
  // Transient uniform data for a uniform block: copied now, uploaded at submit.
  void setUniforms(uint32_t set, uint32_t binding, std::span<const std::byte> data);
  void setUniforms(std::string_view name, std::span<const std::byte> data);
  template <class T>
  void setUniforms(std::string_view name, const T& value) {
    setUniforms(name, bytesOf(value));
  }
  void pushConstants(std::span<const std::byte> data, uint32_t offset = 0);
  template <class T>
  void pushConstants(const T& value) {
    pushConstants(bytesOf(value));
  }

  void draw(uint32_t vertexCount, uint32_t instanceCount = 1, uint32_t firstVertex = 0,
            uint32_t firstInstance = 0);
  void drawIndexed(uint32_t indexCount, uint32_t instanceCount = 1, uint32_t firstIndex = 0,
                   int32_t vertexOffset = 0, uint32_t firstInstance = 0);
  void drawIndirect(Buffer args, uint64_t offset = 0, uint32_t drawCount = 1,
                    uint32_t stride = sizeof(DrawIndirectArgs));
  void drawIndexedIndirect(Buffer args, uint64_t offset = 0, uint32_t drawCount = 1,
                           uint32_t stride = sizeof(DrawIndexedIndirectArgs));
  void dispatch(uint32_t x, uint32_t y = 1, uint32_t z = 1);
  void dispatchIndirect(Buffer args, uint64_t offset = 0);

  void copyBuffer(Buffer src, uint64_t srcOffset, Buffer dst, uint64_t dstOffset, uint64_t size);
  void copyBufferToTexture(Buffer src, Texture dst, const BufferTextureCopy& region = {});
  void copyTextureToBuffer(Texture src, Buffer dst, const BufferTextureCopy& region = {});
  void copyTexture(Texture src, Texture dst, const TextureCopy& region = {});
  // Writes small data into a buffer in command order (copied now, uploaded at submit).
  void updateBuffer(Buffer dst, uint64_t offset, std::span<const std::byte> data);
  // Fills size bytes (a multiple of 4) with a 32-bit value.
  void fillBuffer(Buffer dst, uint64_t offset, uint64_t size, uint32_t value);

  std::string_view name() const;
  size_t commandCount() const;

 private:
  friend class Device;
  CommandList(Device* device, std::unique_ptr<CommandStream> stream, std::string name);
  Device* device_;
  std::unique_ptr<CommandStream> stream_;
};

// Options of one command list.
struct CommandOptions {
  // Write a timestamp at the begin and end of every pass (render pass or beginPass/endPass),
  // read with Device::timings. Off by default: on some drivers (lavapipe) a timestamp costs a
  // pipeline drain, tens of microseconds per pass.
  bool timestamps = false;
};

class Device {
 public:
  explicit Device(std::unique_ptr<backend::Driver> driver);
  ~Device();  // waits for all submitted work
  Device(const Device&) = delete;
  Device& operator=(const Device&) = delete;

  const DeviceInfo& info() const;
  const Capabilities& caps() const;

  Buffer createBuffer(const BufferDesc& desc, std::span<const std::byte> initialData = {});
  Texture createTexture(const TextureDesc& desc);
  Sampler createSampler(const SamplerDesc& desc);
  // Validates (spirv-val) and reflects the module before the backend sees it.
  Shader createShader(const ShaderDesc& desc);
  Shader createShader(std::span<const uint32_t> spirv, std::string name);
  Pipeline createPipeline(const GraphicsPipelineDesc& desc);
  Pipeline createPipeline(const ComputePipelineDesc& desc);

  void destroy(Buffer h);
  void destroy(Texture h);
  void destroy(Sampler h);
  void destroy(Shader h);
  void destroy(Pipeline h);

  const BufferDesc& desc(Buffer h) const;
  const TextureDesc& desc(Texture h) const;
  const ShaderReflection& reflection(Shader h) const;
  // A pipeline's bindings (all stages merged) and push constant size.
  std::span<const BindingInfo> bindings(Pipeline h) const;

  // Host access. writeBuffer/writeTexture go in order with submitted work; readBuffer/
  // readTexture wait for all work that writes the resource, and return its contents.
  void writeBuffer(Buffer h, uint64_t offset, std::span<const std::byte> data);
  std::vector<std::byte> readBuffer(Buffer h, uint64_t offset = 0, uint64_t size = kWholeSize);
  // data: tightly packed texels of the region (width*height*layerCount).
  void writeTexture(Texture h, std::span<const std::byte> data, const BufferTextureCopy& region = {});
  ImageData readTexture(Texture h, uint32_t mip = 0, uint32_t layer = 0);
  // Upload/Readback buffers: the persistently mapped bytes. Reading a Readback buffer's bytes
  // is valid after wait() on the submission that wrote it.
  std::span<std::byte> map(Buffer h);

  CommandList commands(std::string_view name = {}, const CommandOptions& options = {});
  SubmitId submit(CommandList&& commands);
  void wait(SubmitId id);
  void waitIdle();
  // Per-pass timestamps of a submission (waits for it). Empty when the list was recorded
  // without CommandOptions::timestamps or the device has no timestamps. Those of the last 64
  // submissions with timestamps are kept; asking for an older one throws Error.
  std::vector<PassTiming> timings(SubmitId id);

  // Validation-layer / debug-output messages since the last call.
  std::vector<std::string> takeMessages();

  struct Impl;

 private:
  friend class CommandList;
  friend backend::Driver& driverOf(Device& device);
  std::unique_ptr<Impl> impl_;
};

}  // namespace squall::rhi
