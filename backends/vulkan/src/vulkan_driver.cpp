// squall Vulkan backend — the Driver: objects, submissions, fences, timestamps; entry().
#include <squall/backends/vulkan.h>
#include <squall/backends/vulkan_native.h>

#include "vulkan_internal.h"

#include <cmath>

namespace squall::backends::vulkan {

namespace {
constexpr uint32_t kDescriptorPoolSets = 1024;
}  // namespace

VulkanDriver::VulkanDriver(const rhi::DeviceDesc& desc) : ctx_(createContext(desc, info_, caps_)) {}

VulkanDriver::~VulkanDriver() {
  if (ctx_->device) vkDeviceWaitIdle(ctx_->device);
  inFlight_.drain([&](rhi::SubmitId, std::unique_ptr<Frame> f) { destroyFrame(*f); });
  for (auto& f : free_) destroyFrame(*f);
  free_.clear();
  // The device and instance go with the last object holding the context.
}

// ---------------------------------------------------------------------------------------------
// Objects.

std::unique_ptr<rb::BufferObject> VulkanDriver::createBuffer(const rhi::BufferDesc& desc) {
  return vulkan::createBuffer(ctx_, desc);
}

std::byte* VulkanDriver::mappedPointer(rb::BufferObject* buffer) {
  return static_cast<VulkanBuffer*>(buffer)->mapped;
}

namespace {

// The nonCoherentAtomSize-aligned range covering [offset, offset + size) of a buffer's mapping,
// in its VkDeviceMemory (the allocator aligns non-coherent ranges to whole atoms, so the range
// never reaches into a neighbour's).
VkMappedMemoryRange mappedRange(const Context& ctx, const VulkanBuffer& b, uint64_t offset, uint64_t size) {
  const VkDeviceSize atom = std::max<VkDeviceSize>(1, ctx.props.limits.nonCoherentAtomSize);
  const Allocation& m = b.memory;
  VkMappedMemoryRange r = vkStruct<VkMappedMemoryRange>(VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE);
  r.memory = m.memory;
  const uint64_t begin = m.offset + std::min<uint64_t>(offset, m.size);
  const uint64_t end = size == ~0ull || offset + size >= m.size ? m.offset + m.size : m.offset + offset + size;
  r.offset = begin / atom * atom;
  const VkDeviceSize alignedEnd = (end + atom - 1) / atom * atom;
  r.size = alignedEnd >= m.memorySize ? VK_WHOLE_SIZE : alignedEnd - r.offset;
  return r;
}

}  // namespace

void VulkanDriver::invalidateMapped(rb::BufferObject* buffer, uint64_t offset, uint64_t size) {
  auto* b = static_cast<VulkanBuffer*>(buffer);
  if (b->coherent || !b->mapped || size == 0) return;
  const VkMappedMemoryRange r = mappedRange(*ctx_, *b, offset, size);
  check(vkInvalidateMappedMemoryRanges(ctx_->device, 1, &r), "vkInvalidateMappedMemoryRanges",
        describeObject("buffer", b->name));
}

void VulkanDriver::flushMapped(rb::BufferObject* buffer, uint64_t offset, uint64_t size) {
  auto* b = static_cast<VulkanBuffer*>(buffer);
  if (b->coherent || !b->mapped || size == 0) return;
  const VkMappedMemoryRange r = mappedRange(*ctx_, *b, offset, size);
  check(vkFlushMappedMemoryRanges(ctx_->device, 1, &r), "vkFlushMappedMemoryRanges",
        describeObject("buffer", b->name));
}

std::unique_ptr<rb::TextureObject> VulkanDriver::createTexture(const rhi::TextureDesc& desc) {
  return vulkan::createTexture(ctx_, desc);
}

std::unique_ptr<rb::SamplerObject> VulkanDriver::createSampler(const rhi::SamplerDesc& desc) {
  return vulkan::createSampler(ctx_, desc);
}

std::unique_ptr<rb::ShaderObject> VulkanDriver::createShader(std::span<const uint32_t> words,
                                                             const rhi::ShaderReflection& reflection) {
  return vulkan::createShader(ctx_, words, reflection);
}

std::unique_ptr<rb::PipelineObject> VulkanDriver::createGraphicsPipeline(
    const rhi::GraphicsPipelineDesc& desc, rb::ShaderObject* vs, rb::ShaderObject* gs,
    rb::ShaderObject* fs, std::span<const rhi::BindingInfo> bindings, uint32_t pushConstantSize) {
  return vulkan::createGraphicsPipeline(ctx_, desc, static_cast<VulkanShader*>(vs),
                                        static_cast<VulkanShader*>(gs), static_cast<VulkanShader*>(fs),
                                        bindings, pushConstantSize);
}

std::unique_ptr<rb::PipelineObject> VulkanDriver::createComputePipeline(
    const rhi::ComputePipelineDesc& desc, rb::ShaderObject* cs, std::span<const rhi::BindingInfo> bindings,
    uint32_t pushConstantSize) {
  return vulkan::createComputePipeline(ctx_, desc, static_cast<VulkanShader*>(cs), bindings, pushConstantSize);
}

// ---------------------------------------------------------------------------------------------
// Frames.

std::unique_ptr<Frame> VulkanDriver::acquireFrame() {
  if (!free_.empty()) {
    auto f = std::move(free_.back());
    free_.pop_back();
    return f;
  }
  auto f = std::make_unique<Frame>();
  const std::string what = "a submission's command buffer";
  try {
    VkCommandPoolCreateInfo pci = vkStruct<VkCommandPoolCreateInfo>(VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO);
    pci.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
    pci.queueFamilyIndex = ctx_->queueFamily;
    check(vkCreateCommandPool(ctx_->device, &pci, nullptr, &f->pool), "vkCreateCommandPool", what);
    VkCommandBufferAllocateInfo ai = vkStruct<VkCommandBufferAllocateInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO);
    ai.commandPool = f->pool;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    check(vkAllocateCommandBuffers(ctx_->device, &ai, &f->cmd), "vkAllocateCommandBuffers", what);
    VkFenceCreateInfo fci = vkStruct<VkFenceCreateInfo>(VK_STRUCTURE_TYPE_FENCE_CREATE_INFO);
    check(vkCreateFence(ctx_->device, &fci, nullptr, &f->fence), "vkCreateFence", what);
  } catch (...) {
    destroyFrame(*f);
    throw;
  }
  return f;
}

void VulkanDriver::destroyFrame(Frame& f) {
  VkDevice d = ctx_->device;
  for (VkDescriptorPool p : f.descriptorPools) vkDestroyDescriptorPool(d, p, nullptr);
  f.descriptorPools.clear();
  if (f.queries) vkDestroyQueryPool(d, f.queries, nullptr);
  if (f.fence) vkDestroyFence(d, f.fence, nullptr);
  if (f.pool) vkDestroyCommandPool(d, f.pool, nullptr);  // frees its command buffers
  f.queries = VK_NULL_HANDLE;
  f.fence = VK_NULL_HANDLE;
  f.pool = VK_NULL_HANDLE;
}

VkDescriptorPool VulkanDriver::newDescriptorPool(Frame& frame) {
  const VkDescriptorPoolSize sizes[] = {
      {VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, kDescriptorPoolSets * 2},
      {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, kDescriptorPoolSets * 2},
      {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, kDescriptorPoolSets * 2},
      {VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, kDescriptorPoolSets},
  };
  VkDescriptorPoolCreateInfo ci = vkStruct<VkDescriptorPoolCreateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO);
  ci.maxSets = kDescriptorPoolSets;
  ci.poolSizeCount = static_cast<uint32_t>(std::size(sizes));
  ci.pPoolSizes = sizes;
  VkDescriptorPool pool = VK_NULL_HANDLE;
  check(vkCreateDescriptorPool(ctx_->device, &ci, nullptr, &pool), "vkCreateDescriptorPool",
        describeObject("submission", frame.name));
  frame.descriptorPools.push_back(pool);
  return pool;
}

void VulkanDriver::recycle(std::unique_ptr<Frame> f) {
  vkResetCommandPool(ctx_->device, f->pool, 0);
  for (VkDescriptorPool p : f->descriptorPools) vkResetDescriptorPool(ctx_->device, p, 0);
  f->descriptorPool = 0;
  f->timestampCount = 0;
  free_.push_back(std::move(f));
}

void VulkanDriver::retire(rhi::SubmitId serial, std::unique_ptr<Frame> f) {
  if (f->timestampCount) {
    std::vector<uint64_t> raw(size_t(f->timestampCount) * 2);
    // The fence has signalled, so every written query is available; unwritten ones read 0.
    const VkResult r = vkGetQueryPoolResults(
        ctx_->device, f->queries, 0, f->timestampCount, raw.size() * sizeof(uint64_t), raw.data(),
        2 * sizeof(uint64_t), VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WITH_AVAILABILITY_BIT);
    if (r != VK_SUCCESS && r != VK_NOT_READY)
      fail("vkGetQueryPoolResults", describeObject("submission", f->name), r);
    const uint64_t mask = ctx_->timestampValidBits >= 64 ? ~0ull : ((1ull << ctx_->timestampValidBits) - 1);
    const double period = ctx_->props.limits.timestampPeriod;
    std::vector<uint64_t> ns(f->timestampCount);
    for (uint32_t i = 0; i < f->timestampCount; ++i) {
      const bool available = raw[2 * i + 1] != 0;
      ns[i] = available ? static_cast<uint64_t>(std::llround(double(raw[2 * i] & mask) * period)) : 0;
    }
    timestamps_.keep(serial, std::move(ns));
  }
  check(vkResetFences(ctx_->device, 1, &f->fence), "vkResetFences", describeObject("submission", f->name));
  recycle(std::move(f));
}

// ---------------------------------------------------------------------------------------------
// Submissions.

std::unique_ptr<rb::Encoder> VulkanDriver::begin(std::string_view name, uint32_t timestampCount) {
  auto f = acquireFrame();
  f->name.assign(name);
  f->timestampCount = caps_.timestamps ? timestampCount : 0;
  if (f->timestampCount > f->queryCapacity) {
    if (f->queries) vkDestroyQueryPool(ctx_->device, f->queries, nullptr);
    f->queries = VK_NULL_HANDLE;
    f->queryCapacity = 0;
    VkQueryPoolCreateInfo qci = vkStruct<VkQueryPoolCreateInfo>(VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO);
    qci.queryType = VK_QUERY_TYPE_TIMESTAMP;
    qci.queryCount = std::max(f->timestampCount, 32u);
    const VkResult r = vkCreateQueryPool(ctx_->device, &qci, nullptr, &f->queries);
    if (r != VK_SUCCESS) {
      recycle(std::move(f));
      fail("vkCreateQueryPool", describeObject("submission", name), r);
    }
    f->queryCapacity = qci.queryCount;
  }
  if (ctx_->debugNames && !f->name.empty()) ctx_->name(VK_OBJECT_TYPE_COMMAND_BUFFER, f->cmd, f->name);
  return std::make_unique<VulkanEncoder>(this, std::move(f));
}

rhi::SubmitId VulkanDriver::submit(std::unique_ptr<rb::Encoder> encoder) {
  auto* enc = dynamic_cast<VulkanEncoder*>(encoder.get());
  if (!enc) throw Error("Vulkan driver: submit() got an encoder of another backend");
  std::unique_ptr<Frame> f = enc->finish();
  encoder.reset();
  VkSubmitInfo si = vkStruct<VkSubmitInfo>(VK_STRUCTURE_TYPE_SUBMIT_INFO);
  si.commandBufferCount = 1;
  si.pCommandBuffers = &f->cmd;
  const VkResult r = vkQueueSubmit(ctx_->queue, 1, &si, f->fence);
  if (r != VK_SUCCESS) {
    const std::string what = describeObject("submission", f->name);
    recycle(std::move(f));
    fail("vkQueueSubmit", what, r);
  }
  return inFlight_.push(std::move(f));
}

rhi::SubmitId VulkanDriver::completed() {
  return inFlight_.retireCompleted(
      [&](const Frame& f) {
        const VkResult r = vkGetFenceStatus(ctx_->device, f.fence);
        if (r == VK_NOT_READY) return false;
        if (r != VK_SUCCESS) fail("vkGetFenceStatus", describeObject("submission", f.name), r);
        return true;
      },
      [&](rhi::SubmitId serial, std::unique_ptr<Frame> f) { retire(serial, std::move(f)); });
}

void VulkanDriver::wait(rhi::SubmitId serial) {
  std::vector<VkFence> fences;
  std::string name;
  inFlight_.forEachUpTo(serial, [&](rhi::SubmitId, const Frame& f) {
    fences.push_back(f.fence);
    name = f.name;
  });
  if (!fences.empty()) {
    const VkResult r = vkWaitForFences(ctx_->device, static_cast<uint32_t>(fences.size()), fences.data(),
                                       VK_TRUE, UINT64_MAX);
    if (r != VK_SUCCESS) fail("vkWaitForFences", describeObject("submission", name), r);
  }
  completed();
}

std::vector<uint64_t> VulkanDriver::timestamps(rhi::SubmitId serial) {
  if (serial > completed()) wait(serial);
  const std::vector<uint64_t>* ts = timestamps_.find(serial);
  return ts ? *ts : std::vector<uint64_t>{};
}

std::vector<std::string> VulkanDriver::takeMessages() {
  std::lock_guard lock(ctx_->messagesMutex);
  std::vector<std::string> out;
  out.swap(ctx_->messages);
  return out;
}

rb::Driver::MemoryReport VulkanDriver::memoryReport() {
  const MemoryStats m = ctx_->memory->stats();
  return {true, m.allocations, m.blocks, m.blockBytes, m.dedicated, m.dedicatedBytes, m.resources, m.usedBytes};
}

// ---------------------------------------------------------------------------------------------
// Entry points.

rhi::backend::BackendEntry entry() {
  return {"vulkan", [](const rhi::DeviceDesc& desc) -> std::unique_ptr<rhi::backend::Driver> {
            return std::make_unique<VulkanDriver>(desc);
          }};
}

NativeHandles nativeHandles(rhi::backend::Driver& driver) {
  auto* d = dynamic_cast<VulkanDriver*>(&driver);
  if (!d) throw Error("nativeHandles: the device is not a Vulkan device");
  const Context& c = d->context();
  return {c.instance, c.physical, c.device, c.queue, c.queueFamily};
}

}  // namespace squall::backends::vulkan
