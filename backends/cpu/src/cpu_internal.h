// Internals of the CPU backend: objects, the worker pool, the encoder.
#pragma once

#include <squall/cpu/execution.h>
#include <squall/rhi/driver.h>

#include <array>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "raster/pipeline.h"

namespace squall::backends::cpu {

namespace rhi = squall::rhi;
namespace be = squall::rhi::backend;
using squall::cpu::Bindings;
using squall::cpu::Diagnostics;
using squall::cpu::ShaderModule;
using squall::cpu::TextureData;

// 16-byte aligned host memory (every access a shader makes is at most vec4-aligned).
struct Memory {
  std::unique_ptr<std::max_align_t[]> storage;
  size_t size = 0;
  explicit Memory(size_t bytes)
      : storage(new std::max_align_t[(bytes + sizeof(std::max_align_t) - 1) / sizeof(std::max_align_t) + 1]()),
        size(bytes) {}
  std::byte* data() const { return reinterpret_cast<std::byte*>(storage.get()); }
};

struct CpuBuffer final : be::BufferObject {
  explicit CpuBuffer(const rhi::BufferDesc& d) : memory(d.size), name(d.name) {}
  Memory memory;
  std::string name;
};

struct CpuTexture final : be::TextureObject {
  explicit CpuTexture(const rhi::TextureDesc& d);
  TextureData data;
  std::unique_ptr<Memory> memory;
  std::string name;
};

struct CpuSampler final : be::SamplerObject {
  explicit CpuSampler(const rhi::SamplerDesc& d) : desc(d) {}
  rhi::SamplerDesc desc;
};

struct CpuShader final : be::ShaderObject {
  // The registered module, named as this shader (identical SPIR-V shares one translation).
  ShaderModule named{};
  const ShaderModule* module = &named;
  rhi::ShaderReflection reflection;
};

struct CpuPipeline final : be::PipelineObject {
  bool compute = false;
  const CpuShader* cs = nullptr;
  const CpuShader* vs = nullptr;
  const CpuShader* fs = nullptr;
  const CpuShader* gs = nullptr;
  rhi::GraphicsPipelineDesc desc;
  raster::ResolvedPipeline raster;  // graphics: what draws need, resolved at creation
  std::string name;
};

// What a draw needs, captured when it is recorded.
struct DrawState {
  const CpuPipeline* pipeline = nullptr;
  std::shared_ptr<Bindings> bindings;
  struct VertexBuffer {
    CpuBuffer* buffer = nullptr;
    uint64_t offset = 0;
  };
  std::array<VertexBuffer, 16> vertexBuffers{};
  struct IndexBuffer {
    CpuBuffer* buffer = nullptr;
    rhi::IndexType type = rhi::IndexType::Uint32;
    uint64_t offset = 0;
  } indexBuffer;
  rhi::Viewport viewport;
  rhi::Rect scissor;
  uint32_t width = 0, height = 0;
  struct Target {
    CpuTexture* texture = nullptr;
    uint32_t mip = 0, layer = 0;
  };
  std::vector<Target> colors;
  CpuTexture* depth = nullptr;
  uint32_t depthMip = 0, depthLayer = 0;
  rhi::Format depthFormat = rhi::Format::Undefined;
};

struct DrawCall {
  bool indexed = false;
  uint32_t count = 0, instanceCount = 1, first = 0, firstInstance = 0;
  int32_t vertexOffset = 0;
};

// Workers that run a range of independent items (workgroups) in parallel. Items are split in
// contiguous chunks; which thread runs an item never changes what it computes.
class WorkerPool {
 public:
  explicit WorkerPool(uint32_t threads);
  ~WorkerPool();
  uint32_t threads() const { return uint32_t(workers_.size()) + 1; }
  // Runs fn(first, count) over [0, items) on every thread (the caller's included); rethrows
  // the first exception any chunk threw.
  void parallelFor(uint32_t items, const std::function<void(uint32_t, uint32_t)>& fn);

 private:
  void work();
  void runChunks();
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(uint32_t, uint32_t)>* job_ = nullptr;
  uint32_t items_ = 0, chunk_ = 1;
  uint32_t next_ = 0, busy_ = 0;
  uint64_t generation_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

uint64_t timestampNow();  // ns, steady clock

struct Device;  // the driver's shared state seen by encoders

// One submission: the recorded commands, executed in order by submit().
class CpuEncoder final : public be::Encoder {
 public:
  CpuEncoder(Device& device, uint32_t timestampCount) : device_(device), timestamps_(timestampCount, 0) {}
  void execute();
  std::vector<uint64_t>& timestamps() { return timestamps_; }

#include <squall/rhi/encoder_overrides.inc>

 private:
  void runDispatch(const CpuPipeline& p, const std::shared_ptr<Bindings>& b, glm::uvec3 groups);
  void runDraw(const DrawState& s, const DrawCall& call);  // raster/draw.cpp
  void recordDraw(const DrawCall& call);
  std::shared_ptr<DrawState> drawState();
  Device& device_;
  std::vector<std::function<void()>> commands_;
  std::vector<uint64_t> timestamps_;
  // Recording state.
  CpuPipeline* pipeline_ = nullptr;
  std::shared_ptr<Bindings> bindings_ = std::make_shared<Bindings>();
  bool bindingsShared_ = false;  // a recorded command holds bindings_: copy before changing it
  DrawState draw_;               // vertex/index buffers, viewport, scissor, targets
  std::shared_ptr<DrawState> drawShared_;  // draw_ as last captured (null: changed since)
  Bindings& writableBindings();
};

struct Device {
  WorkerPool pool;
  Diagnostics diagnostics;
  explicit Device(uint32_t threads) : pool(threads) {}
};

}  // namespace squall::backends::cpu
