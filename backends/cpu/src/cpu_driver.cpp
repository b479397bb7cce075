// The Driver: capabilities, objects, synchronous submissions, the worker pool, the entry.
#include <squall/backends/cpu.h>
#include <squall/rhi/backend_support.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <utility>

#include "cpu_internal.h"
#include "jit/jit.h"

namespace squall::backends::cpu {

// ---------------------------------------------------------------------------------------------
CpuTexture::CpuTexture(const rhi::TextureDesc& d) : name(d.name) {
  data.format = d.format;
  data.type = d.type;
  data.width = d.width;
  data.height = d.height;
  data.depth = d.type == rhi::TextureType::Tex3D ? d.depth : 1;
  data.layers = d.type == rhi::TextureType::Cube ? 6 : d.type == rhi::TextureType::Tex2DArray ? d.layers : 1;
  data.mips = d.mips;
  data.texelBytes = rhi::formatInfo(d.format).bytesPerTexel;
  if (d.mips > data.mipOffset.size()) throw Error("cpu backend: texture '" + d.name + "' has more than 16 mips");
  size_t bytes = 0;
  for (uint32_t m = 0; m < d.mips; ++m) {
    data.mipOffset[m] = bytes;
    bytes += size_t(data.mipWidth(m)) * data.mipHeight(m) * data.mipLayers(m) * data.texelBytes;
  }
  memory = std::make_unique<Memory>(bytes);
  data.bytes = memory->data();
}

// ---------------------------------------------------------------------------------------------
WorkerPool::WorkerPool(uint32_t threads) {
  for (uint32_t i = 1; i < threads; ++i) workers_.emplace_back([this] { work(); });
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (auto& t : workers_) t.join();
}

void WorkerPool::runChunks() {
  for (;;) {
    uint32_t first;
    {
      std::lock_guard lock(mutex_);
      if (next_ >= items_) return;
      first = next_;
      next_ += chunk_;
    }
    const uint32_t count = std::min(chunk_, items_ - first);
    try {
      (*job_)(first, count);
    } catch (...) {
      std::lock_guard lock(mutex_);
      if (!error_) error_ = std::current_exception();
    }
  }
}

void WorkerPool::work() {
  uint64_t seen = 0;
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      ++busy_;
    }
    runChunks();
    {
      std::lock_guard lock(mutex_);
      --busy_;
    }
    done_.notify_all();
  }
}

void WorkerPool::parallelFor(uint32_t items, const std::function<void(uint32_t, uint32_t)>& fn) {
  if (items == 0) return;
  if (workers_.empty() || items == 1) {
    fn(0, items);
    return;
  }
  {
    std::lock_guard lock(mutex_);
    job_ = &fn;
    items_ = items;
    next_ = 0;
    // Several chunks per thread balance uneven work; the split never changes results.
    chunk_ = std::max<uint32_t>(1, items / (threads() * 4));
    error_ = nullptr;
    ++generation_;
  }
  wake_.notify_all();
  runChunks();
  std::unique_lock lock(mutex_);
  done_.wait(lock, [&] { return busy_ == 0 && next_ >= items_; });
  job_ = nullptr;
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

// ---------------------------------------------------------------------------------------------
namespace {

uint32_t threadCount() {
  if (const char* env = std::getenv("SQUALL_CPU_THREADS"); env && *env) {
    char* end = nullptr;
    const long n = std::strtol(env, &end, 10);
    if (*end != 0 || n < 1 || n > 256)
      throw Error(std::string("SQUALL_CPU_THREADS='") + env + "': expected a thread count from 1 to 256");
    return uint32_t(n);
  }
  const uint32_t hw = std::thread::hardware_concurrency();
  return hw ? hw : 1;
}

uint64_t nowNs() {
  return uint64_t(std::chrono::duration_cast<std::chrono::nanoseconds>(
                      std::chrono::steady_clock::now().time_since_epoch())
                      .count());
}

rhi::Capabilities capabilities() {
  using rhi::Format;
  rhi::Capabilities c;
  // What the backend executes today: compute (any workgroup size, shared memory, barriers,
  // atomics on buffers and images), draws of triangles (vertex + fragment), indirect commands,
  // geometry shaders, sampling, copies, fills and host access; storage writes and atomics from
  // vertex, geometry and fragment shaders (helper lanes write nothing: shader.h's
  // detail::helperInvocation); lines (the diamond-exit rule) and points (raster/lines_points.cpp).
  c.compute = true;
  c.vertexStores = true;
  c.fragmentStores = true;
  c.linesAndPoints = true;
  c.geometryShader = true;
  c.storageBuffers = true;
  c.drawIndirect = true;
  c.multiDrawIndirect = true;
  c.drawIndirectFirstInstance = true;
  c.indirectIndexOffset = true;
  c.textureLayerRanges = true;
  c.timestamps = true;
  for (size_t f = 1; f < rhi::kFormatCount; ++f) {
    const auto kind = rhi::formatInfo(Format(f)).kind;
    c.formats[f] |= rhi::kFormatSampled;
    if (kind != rhi::FormatKind::Uint && kind != rhi::FormatKind::Sint) c.formats[f] |= rhi::kFormatFilter;
    if (kind == rhi::FormatKind::Depth) {
      c.formats[f] |= rhi::kFormatDepthTarget;
    } else {
      c.formats[f] |= rhi::kFormatRenderTarget;
      if (kind != rhi::FormatKind::Uint && kind != rhi::FormatKind::Sint) c.formats[f] |= rhi::kFormatBlend;
    }
  }
  for (Format f : {Format::R8Unorm, Format::RG8Unorm, Format::RGBA8Unorm, Format::R16F, Format::RG16F,
                   Format::RGBA16F, Format::R32F, Format::RG32F, Format::RGBA32F, Format::R32Uint,
                   Format::R32Sint, Format::RG32Uint, Format::RGBA32Uint})
    c.formats[size_t(f)] |= rhi::kFormatStorage;
  c.formats[size_t(Format::R32Uint)] |= rhi::kFormatStorageAtomic;
  c.formats[size_t(Format::R32Sint)] |= rhi::kFormatStorageAtomic;
  auto& l = c.limits;
  l.maxTexture2D = 16384;
  l.maxTexture3D = 2048;
  l.maxTextureCube = 16384;
  l.maxTextureLayers = 2048;
  l.maxColorTargets = 8;
  l.maxVertexAttributes = 16;
  l.maxVertexBuffers = 16;
  l.maxBufferSize = uint64_t(1) << 32;
  l.maxUniformBufferRange = 1u << 16;
  l.maxStorageBufferRange = uint64_t(1) << 31;
  l.maxPushConstantSize = sizeof(Bindings::pushData);
  l.uniformBufferAlignment = 16;
  l.storageBufferAlignment = 16;
  l.maxWorkgroupSize = {1024, 1024, 64};
  l.maxWorkgroupInvocations = 1024;
  l.maxWorkgroupCount = {65535, 65535, 65535};
  l.maxSharedMemory = 32768;
  l.maxGeometryOutputVertices = 256;
  l.maxViewportSize = 16384;
  l.pointSizeRange = {raster::kMinPointSize, raster::kMaxPointSize};
  l.timestampPeriodNs = 1;
  return c;
}

class CpuDriver final : public be::Driver {
 public:
  explicit CpuDriver(const rhi::DeviceDesc& desc)
      : device_(threadCount()), caps_(capabilities()), pipelineCache_(desc.pipelineCache) {
    info_.backend = "cpu";
    info_.deviceName = "squall CPU emulation (" + std::to_string(device_.pool.threads()) + " threads)";
    info_.driver = "squall CPU runtime";
    info_.api = "SPIR-V as C++ (SPIRV-Cross C++ backend, build time or compiled at run time)";
    // The backend's own checks (out-of-bounds accesses, barriers not reached by every
    // invocation) are its validation layer: on with validation, reported as messages.
    info_.validation = desc.validation;
    device_.diagnostics.enabled = desc.validation;
  }

  const rhi::DeviceInfo& info() const override { return info_; }
  const rhi::Capabilities& caps() const override { return caps_; }

  std::unique_ptr<be::BufferObject> createBuffer(const rhi::BufferDesc& desc) override {
    return std::make_unique<CpuBuffer>(desc);
  }
  std::byte* mappedPointer(be::BufferObject* buffer) override { return static_cast<CpuBuffer*>(buffer)->memory.data(); }
  void invalidateMapped(be::BufferObject*, uint64_t, uint64_t) override {}  // one coherent memory
  void flushMapped(be::BufferObject*, uint64_t, uint64_t) override {}
  std::unique_ptr<be::TextureObject> createTexture(const rhi::TextureDesc& desc) override {
    return std::make_unique<CpuTexture>(desc);
  }
  std::unique_ptr<be::SamplerObject> createSampler(const rhi::SamplerDesc& desc) override {
    return std::make_unique<CpuSampler>(desc);
  }
  std::unique_ptr<be::ShaderObject> createShader(std::span<const uint32_t> words,
                                                 const rhi::ShaderReflection& reflection) override {
    // A build-time translation, else translated, compiled and loaded now (src/jit, cached on disk).
    const ShaderModule* m = jit::obtain(words, reflection.name, pipelineCache_);
    auto s = std::make_unique<CpuShader>();
    s->reflection = reflection;
    s->named = *m;
    s->named.name = s->reflection.name.c_str();
    return s;
  }
  std::unique_ptr<be::PipelineObject> createGraphicsPipeline(const rhi::GraphicsPipelineDesc& desc, be::ShaderObject* vs,
                                                             be::ShaderObject* gs, be::ShaderObject* fs,
                                                             std::span<const rhi::BindingInfo>, uint32_t) override {
    // Triangles, lines and points, from the topology or a geometry shader's output (raster/).
    auto p = std::make_unique<CpuPipeline>();
    p->vs = static_cast<CpuShader*>(vs);
    p->fs = static_cast<CpuShader*>(fs);
    p->gs = static_cast<CpuShader*>(gs);
    p->desc = desc;
    p->raster = raster::resolvePipeline(desc, *p->vs, p->gs, p->fs);
    p->name = desc.name;
    return p;
  }
  std::unique_ptr<be::PipelineObject> createComputePipeline(const rhi::ComputePipelineDesc& desc, be::ShaderObject* cs,
                                                            std::span<const rhi::BindingInfo>, uint32_t) override {
    auto p = std::make_unique<CpuPipeline>();
    p->compute = true;
    p->cs = static_cast<CpuShader*>(cs);
    p->name = desc.name;
    return p;
  }

  std::unique_ptr<be::Encoder> begin(std::string_view, uint32_t timestampCount) override {
    return std::make_unique<CpuEncoder>(device_, timestampCount);
  }
  rhi::SubmitId submit(std::unique_ptr<be::Encoder> encoder) override {
    // Synchronous: the work is done when submit returns (its workgroups spread over the pool),
    // so a submission is retired as soon as it ran, or failed.
    auto* e = static_cast<CpuEncoder*>(encoder.release());
    const rhi::SubmitId id = inFlight_.push(std::unique_ptr<CpuEncoder>(e));
    auto retire = [&](bool ran) {
      inFlight_.retireCompleted([](const CpuEncoder&) { return true; },
                                [&](rhi::SubmitId serial, std::unique_ptr<CpuEncoder> done) {
                                  if (ran && !done->timestamps().empty())
                                    timestamps_.keep(serial, std::move(done->timestamps()));
                                });
    };
    try {
      e->execute();
    } catch (...) {
      retire(false);
      throw;
    }
    retire(true);
    return id;
  }
  rhi::SubmitId completed() override { return inFlight_.completed(); }
  void wait(rhi::SubmitId) override {}
  std::vector<uint64_t> timestamps(rhi::SubmitId serial) override {
    const std::vector<uint64_t>* ts = timestamps_.find(serial);
    return ts ? *ts : std::vector<uint64_t>{};
  }
  std::vector<std::string> takeMessages() override { return device_.diagnostics.take(); }

 private:
  Device device_;
  rhi::DeviceInfo info_;
  rhi::Capabilities caps_;
  be::InFlight<CpuEncoder> inFlight_;
  be::KeptTimings<std::vector<uint64_t>> timestamps_;
  std::string pipelineCache_;  // DeviceDesc::pipelineCache (empty: the default folder)
};

}  // namespace

uint64_t timestampNow() { return nowNs(); }

rhi::backend::BackendEntry entry() {
  return {"cpu", [](const rhi::DeviceDesc& desc) -> std::unique_ptr<rhi::backend::Driver> {
            return std::make_unique<CpuDriver>(desc);
          }};
}

}  // namespace squall::backends::cpu
