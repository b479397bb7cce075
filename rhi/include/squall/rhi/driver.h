// squall rhi — the one list of what a backend implements.
//
// This header is for backends only; techniques never include it. The rhi Device owns handles,
// validates every call, tracks hazards and lifetimes, and hands each backend only valid,
// resolved work:
//   * objects: create/destroy of buffers, textures, samplers, shaders, pipelines — each backend
//     derives its own object types from the empty bases below;
//   * submissions: the rhi walks a recorded CommandList and calls an Encoder with resolved
//     objects and the barriers it computed; Driver::submit then executes it.
// A new backend starts as a Driver whose methods throw "not implemented" and grows from there.
#pragma once

#include <squall/rhi/reflection.h>
#include <squall/rhi/types.h>

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace squall::rhi::backend {

struct BufferObject {
  virtual ~BufferObject() = default;
};
struct TextureObject {
  virtual ~TextureObject() = default;
};
struct SamplerObject {
  virtual ~SamplerObject() = default;
};
struct ShaderObject {
  virtual ~ShaderObject() = default;
};
struct PipelineObject {
  virtual ~PipelineObject() = default;
};

// Pipeline stages and memory accesses, as Vulkan's synchronization model names them. The rhi's
// hazard tracker computes barriers in these terms; GL maps them to glMemoryBarrier bits, the
// CPU backend to a join of its workers.
enum Stage : uint32_t {
  kStageDrawIndirect = 1u << 0,
  kStageVertexInput = 1u << 1,
  kStageVertexShader = 1u << 2,
  kStageGeometryShader = 1u << 3,
  kStageFragmentShader = 1u << 4,
  kStageDepthTests = 1u << 5,  // early and late fragment tests
  kStageColorOutput = 1u << 6,
  kStageComputeShader = 1u << 7,
  kStageTransfer = 1u << 8,
  kStageHost = 1u << 9,
};

enum Access : uint32_t {
  kAccessIndirectRead = 1u << 0,
  kAccessIndexRead = 1u << 1,
  kAccessVertexRead = 1u << 2,
  kAccessUniformRead = 1u << 3,
  kAccessShaderRead = 1u << 4,   // sampled textures, storage reads
  kAccessShaderWrite = 1u << 5,  // storage writes
  kAccessColorRead = 1u << 6,
  kAccessColorWrite = 1u << 7,
  kAccessDepthRead = 1u << 8,
  kAccessDepthWrite = 1u << 9,
  kAccessTransferRead = 1u << 10,
  kAccessTransferWrite = 1u << 11,
  kAccessHostRead = 1u << 12,
  kAccessHostWrite = 1u << 13,
};
constexpr uint32_t kWriteAccesses = kAccessShaderWrite | kAccessColorWrite | kAccessDepthWrite |
                                    kAccessTransferWrite | kAccessHostWrite;

// A global memory + execution dependency: everything in srcStages that did srcAccess happens
// before, and is visible to, dstAccess in dstStages. (All images stay in one general layout on
// Vulkan, so no per-image transitions are needed; see docs/hazards.md.)
struct Barrier {
  uint32_t srcStages = 0, srcAccess = 0;
  uint32_t dstStages = 0, dstAccess = 0;
};

struct ResolvedAttachment {
  TextureObject* texture = nullptr;
  Format format = Format::Undefined;
  uint32_t mip = 0, layer = 0;
  LoadOp load = LoadOp::Clear;
  StoreOp store = StoreOp::Store;
  std::array<float, 4> clear{};
};

struct ResolvedRenderPass {
  std::string_view name;
  uint32_t width = 0, height = 0;  // of the attachments' mip level
  std::vector<ResolvedAttachment> colors;
  ResolvedAttachment depth;  // texture == nullptr: none
};

// One binding of the bound pipeline's layout, resolved to objects.
struct ResolvedBinding {
  uint32_t set = 0, binding = 0;
  BindingType type = BindingType::UniformBuffer;
  BufferObject* buffer = nullptr;  // buffers
  uint64_t offset = 0, size = 0;   // buffers: size is never "whole"; always resolved
  TextureObject* texture = nullptr;  // textures
  SamplerObject* sampler = nullptr;  // sampled textures
  TextureRange range;  // sampled: mips/layers (resolved, no ~0u); storage: baseMip is the mip
};

struct ResolvedCopy {
  BufferObject* buffer = nullptr;
  TextureObject* texture = nullptr;
  BufferTextureCopy region;  // width/height resolved
};

// Records one submission. The rhi calls these in recording order; all arguments are valid.
class Encoder {
 public:
  virtual ~Encoder() = default;
  virtual void barrier(const Barrier& b) = 0;
  virtual void beginTimedPass(std::string_view name, uint32_t timestampIndex) = 0;  // writes ts
  virtual void endTimedPass(uint32_t timestampIndex) = 0;                          // writes ts
  virtual void beginRenderPass(const ResolvedRenderPass& pass) = 0;
  virtual void endRenderPass() = 0;
  virtual void setPipeline(PipelineObject* pipeline) = 0;
  virtual void setViewport(const Viewport& v) = 0;
  virtual void setScissor(const Rect& r) = 0;
  virtual void setVertexBuffer(uint32_t slot, BufferObject* buffer, uint64_t offset) = 0;
  virtual void setIndexBuffer(BufferObject* buffer, IndexType type, uint64_t offset) = 0;
  // The full binding table of the current pipeline, sorted by (set, binding).
  virtual void setBindings(std::span<const ResolvedBinding> bindings) = 0;
  virtual void pushConstants(uint32_t offset, std::span<const std::byte> data) = 0;
  virtual void draw(uint32_t vertexCount, uint32_t instanceCount, uint32_t firstVertex,
                    uint32_t firstInstance) = 0;
  virtual void drawIndexed(uint32_t indexCount, uint32_t instanceCount, uint32_t firstIndex,
                           int32_t vertexOffset, uint32_t firstInstance) = 0;
  virtual void drawIndirect(BufferObject* args, uint64_t offset, uint32_t drawCount, uint32_t stride) = 0;
  virtual void drawIndexedIndirect(BufferObject* args, uint64_t offset, uint32_t drawCount,
                                   uint32_t stride) = 0;
  virtual void dispatch(uint32_t x, uint32_t y, uint32_t z) = 0;
  virtual void dispatchIndirect(BufferObject* args, uint64_t offset) = 0;
  virtual void copyBuffer(BufferObject* src, uint64_t srcOffset, BufferObject* dst, uint64_t dstOffset,
                          uint64_t size) = 0;
  virtual void copyBufferToTexture(const ResolvedCopy& copy) = 0;
  virtual void copyTextureToBuffer(const ResolvedCopy& copy) = 0;
  virtual void copyTexture(TextureObject* src, TextureObject* dst, const TextureCopy& region) = 0;
  virtual void fillBuffer(BufferObject* dst, uint64_t offset, uint64_t size, uint32_t value) = 0;
};

class Driver {
 public:
  virtual ~Driver() = default;

  virtual const DeviceInfo& info() const = 0;
  virtual const Capabilities& caps() const = 0;

  // Objects. Descriptors are already validated against caps(). Names are for debug tools.
  virtual std::unique_ptr<BufferObject> createBuffer(const BufferDesc& desc) = 0;
  // Host-visible buffers (Memory::Upload / Readback): a pointer valid for the buffer's life.
  virtual std::byte* mappedPointer(BufferObject* buffer) = 0;
  // A Readback buffer's mapped range must be made visible to the host (cache invalidate) after
  // the writing submission completed, and an Upload buffer's written range flushed.
  virtual void invalidateMapped(BufferObject* buffer, uint64_t offset, uint64_t size) = 0;
  virtual void flushMapped(BufferObject* buffer, uint64_t offset, uint64_t size) = 0;
  // A new texture's contents are undefined; it is ready for any of its usages.
  virtual std::unique_ptr<TextureObject> createTexture(const TextureDesc& desc) = 0;
  virtual std::unique_ptr<SamplerObject> createSampler(const SamplerDesc& desc) = 0;
  // words are valid SPIR-V (spirv-val passed) and reflection is theirs.
  virtual std::unique_ptr<ShaderObject> createShader(std::span<const uint32_t> words,
                                                     const ShaderReflection& reflection) = 0;
  // bindings: the union of the stages' bindings, stage bits merged, sorted by (set, binding).
  virtual std::unique_ptr<PipelineObject> createGraphicsPipeline(
      const GraphicsPipelineDesc& desc, ShaderObject* vs, ShaderObject* gs, ShaderObject* fs,
      std::span<const BindingInfo> bindings, uint32_t pushConstantSize) = 0;
  virtual std::unique_ptr<PipelineObject> createComputePipeline(
      const ComputePipelineDesc& desc, ShaderObject* cs, std::span<const BindingInfo> bindings,
      uint32_t pushConstantSize) = 0;

  // Submissions. begin() returns an encoder for one submission with room for timestampCount
  // timestamps (0 when the device has none: begin/endTimedPass then only label the pass);
  // submit() executes it (asynchronously) and returns its serial: 1, 2, 3, ...
  virtual std::unique_ptr<Encoder> begin(std::string_view name, uint32_t timestampCount) = 0;
  virtual SubmitId submit(std::unique_ptr<Encoder> encoder) = 0;
  // The highest serial whose work has completed (all serials below it have too).
  virtual SubmitId completed() = 0;
  virtual void wait(SubmitId serial) = 0;
  // Timestamps of a completed submission, in ns, indexed as written.
  virtual std::vector<uint64_t> timestamps(SubmitId serial) = 0;

  // Validation/debug messages the API reported since the last call (empty when validation is
  // off). Each message is one line, starting with its message id.
  virtual std::vector<std::string> takeMessages() = 0;
};

// How each backend plugs in: a name and a factory (see backends/registry.cpp).
struct BackendEntry {
  const char* name;
  // Creates the driver or throws Error saying why it cannot exist here (no ICD, no context...).
  std::unique_ptr<Driver> (*create)(const DeviceDesc& desc);
  // The DeviceDesc::platform values it accepts, comma-separated, default first ("": none).
  const char* platforms = "";
};

}  // namespace squall::rhi::backend

namespace squall::rhi {
class Device;
// The driver behind a device: for backend-specific tools and benchmarks only, never techniques.
backend::Driver& driverOf(Device& device);
}  // namespace squall::rhi
