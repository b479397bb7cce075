// squall Vulkan backend — internal types shared by the backend's sources.
//
// Layout of the backend:
//   vulkan_instance.cpp   the Context and the VkDevice (the instance, its debug messenger and
//                         the physical device come from platforms/context/vulkan)
//   vulkan_format.cpp     format / enum mappings and the capabilities report
//   vulkan_memory.cpp     device memory: blocks per memory type, resources placed in them
//   vulkan_resources.cpp  buffers, textures (+ cached views), samplers
//   vulkan_pipeline.cpp   shader modules, descriptor set layouts, pipelines
//   vulkan_encoder.cpp    the Encoder: one command buffer per submission
//   vulkan_driver.cpp     the Driver: objects, submissions, fences, timestamps, entry()
//
// Images start in VK_IMAGE_LAYOUT_UNDEFINED; the rhi's hazard tracker keeps each subresource's
// layout and hands the backend per-image and per-buffer barriers with the transitions each use
// needs (driver.h: Barrier). Attachments, copies and descriptors use the layouts the tracker
// chose (attachments and copies always their optimal layouts; descriptors as ResolvedBinding
// says).
#pragma once

#include <squall/platforms/vulkan_instance.h>
#include <squall/rhi/backend_support.h>
#include <squall/rhi/driver.h>

#include "vulkan_memory.h"

#include <vulkan/vulkan.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace squall::backends::vulkan {

namespace rb = rhi::backend;

// A zeroed Vulkan structure with its sType set (brace-initialising only sType trips
// -Wmissing-field-initializers).
template <class T>
T vkStruct(VkStructureType type) {
  T t{};
  t.sType = type;
  return t;
}

// ---------------------------------------------------------------------------------------------
// Errors.
using platforms::vulkan::resultName;
// Throws squall::Error "<call> failed for <what>: <VK_ERROR_...>".
using platforms::vulkan::fail;
inline void check(VkResult r, const char* call, std::string_view what) {
  if (r != VK_SUCCESS) fail(call, what, r);
}
// "texture 'name'" (or "texture (unnamed)").
std::string describeObject(std::string_view kind, std::string_view name);

// ---------------------------------------------------------------------------------------------
// Mappings (vulkan_format.cpp).
VkFormat toVk(rhi::Format f);
VkFormat toVk(rhi::VertexFormat f);
VkCompareOp toVk(rhi::CompareOp op);
VkBlendFactor toVk(rhi::BlendFactor f);
VkBlendOp toVk(rhi::BlendOp op);
VkPrimitiveTopology toVk(rhi::Topology t);
VkCullModeFlags toVk(rhi::CullMode c);
VkFrontFace toVk(rhi::FrontFace f);
VkFilter toVkFilter(rhi::Filter f);
VkSamplerMipmapMode toVkMipmap(rhi::Filter f);
VkSamplerAddressMode toVk(rhi::AddressMode a);
VkDescriptorType toVk(rhi::BindingType t);
VkShaderStageFlags toVkStages(uint32_t shaderStages);  // rhi::ShaderStage bits
VkPipelineStageFlags toVkPipelineStages(uint32_t stages);  // rb::Stage bits
VkAccessFlags toVkAccess(uint32_t access);                 // rb::Access bits
VkImageAspectFlags aspectOf(rhi::Format f);
VkImageLayout toVk(rb::Layout layout);

// ---------------------------------------------------------------------------------------------
struct VulkanTexture;

// The instance, device and everything the objects need; shared (shared_ptr) by the driver and
// every object so that destruction order never leaves an object without its device.
struct Context {
  std::unique_ptr<platforms::vulkan::Instance> platform;  // the instance and its messenger
  VkInstance instance = VK_NULL_HANDLE;                   // platform->handle()
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  VkQueue queue = VK_NULL_HANDLE;
  uint32_t queueFamily = 0;
  uint32_t apiVersion = 0;  // of the device as used (min of instance and device)
  uint32_t timestampValidBits = 0;
  VkPhysicalDeviceProperties props{};
  VkPhysicalDeviceMemoryProperties memProps{};
  VkDeviceSize maxMemoryAllocationSize = 0;  // Vulkan 1.1 maintenance3
  // Every buffer's and image's memory (vulkan_memory.h); created with the device, freed before it.
  std::unique_ptr<MemoryBacking> memoryBacking;
  std::unique_ptr<MemoryAllocator> memory;
  bool validation = false;
  // Pipeline stages barriers may name (geometry only with the geometryShader feature).
  VkPipelineStageFlags stageMask = ~0u;

  // VK_EXT_debug_utils (instance extension): the platform's messenger always when present;
  // names and labels only with DeviceDesc::debugNames.
  bool debugNames = false;
  PFN_vkSetDebugUtilsObjectNameEXT setObjectName = nullptr;
  PFN_vkCmdBeginDebugUtilsLabelEXT cmdBeginLabel = nullptr;
  PFN_vkCmdEndDebugUtilsLabelEXT cmdEndLabel = nullptr;

  // Dynamic rendering: core in 1.3, VK_KHR_dynamic_rendering on 1.2.
  PFN_vkCmdBeginRenderingKHR cmdBeginRendering = nullptr;
  PFN_vkCmdEndRenderingKHR cmdEndRendering = nullptr;

  std::mutex messagesMutex;
  std::vector<std::string> messages;

  Context() = default;
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;
  ~Context();

  void name(VkObjectType type, uint64_t handle, std::string_view name) const;
  template <class T>
  void name(VkObjectType type, T handle, std::string_view n) const {
    if (debugNames && !n.empty()) name(type, reinterpret_cast<uint64_t>(handle), n);
  }
  void beginLabel(VkCommandBuffer cmd, std::string_view label) const;
  void endLabel(VkCommandBuffer cmd) const;
};

// Creates the instance (through the platform) and the device; fills info and the parts of caps
// that come from device features and limits (vulkan_instance.cpp). Formats are filled by
// fillFormatCaps.
std::shared_ptr<Context> createContext(const rhi::DeviceDesc& desc, rhi::DeviceInfo& info,
                                       rhi::Capabilities& caps);
void fillFormatCaps(const Context& ctx, rhi::Capabilities& caps);

// ---------------------------------------------------------------------------------------------
// Objects (vulkan_resources.cpp, vulkan_pipeline.cpp).
struct VulkanBuffer final : rb::BufferObject {
  std::shared_ptr<Context> ctx;
  VkBuffer buffer = VK_NULL_HANDLE;
  Allocation memory;  // a range of a block, or a dedicated VkDeviceMemory
  VkDeviceSize size = 0;
  std::byte* mapped = nullptr;
  bool coherent = true;
  std::string name;
  ~VulkanBuffer() override;
};

struct VulkanTexture final : rb::TextureObject {
  std::shared_ptr<Context> ctx;
  VkImage image = VK_NULL_HANDLE;
  Allocation memory;
  rhi::TextureDesc desc;
  VkFormat format = VK_FORMAT_UNDEFINED;
  VkImageAspectFlags aspect = 0;
  uint32_t arrayLayers = 1;  // Vulkan array layers (6 for cubes, 1 for 3D)

  struct View {
    VkImageViewType type;
    uint32_t baseMip, mipCount, baseLayer, layerCount;
    VkImageView view;
  };
  std::mutex viewsMutex;
  std::vector<View> views;

  // The cached view (created on first use).
  VkImageView view(VkImageViewType type, uint32_t baseMip, uint32_t mipCount, uint32_t baseLayer,
                   uint32_t layerCount);
  ~VulkanTexture() override;
};

struct VulkanSampler final : rb::SamplerObject {
  std::shared_ptr<Context> ctx;
  VkSampler sampler = VK_NULL_HANDLE;
  ~VulkanSampler() override;
};

struct VulkanShader final : rb::ShaderObject {
  std::shared_ptr<Context> ctx;
  VkShaderModule module = VK_NULL_HANDLE;
  VkShaderStageFlagBits stage = VK_SHADER_STAGE_VERTEX_BIT;
  std::string name;
  ~VulkanShader() override;
};

struct VulkanPipeline final : rb::PipelineObject {
  std::shared_ptr<Context> ctx;
  VkPipeline pipeline = VK_NULL_HANDLE;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  std::vector<VkDescriptorSetLayout> setLayouts;  // one per set 0..max used (gaps: empty)
  VkPipelineBindPoint bindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  VkShaderStageFlags pushStages = 0;
  std::vector<rhi::BindingInfo> bindings;  // sorted by (set, binding)
  std::string name;
  ~VulkanPipeline() override;
};

std::unique_ptr<rb::BufferObject> createBuffer(const std::shared_ptr<Context>& ctx,
                                               const rhi::BufferDesc& desc);
std::unique_ptr<rb::TextureObject> createTexture(const std::shared_ptr<Context>& ctx,
                                                 const rhi::TextureDesc& desc);
std::unique_ptr<rb::SamplerObject> createSampler(const std::shared_ptr<Context>& ctx,
                                                 const rhi::SamplerDesc& desc);
std::unique_ptr<rb::ShaderObject> createShader(const std::shared_ptr<Context>& ctx,
                                               std::span<const uint32_t> words,
                                               const rhi::ShaderReflection& reflection);
std::unique_ptr<rb::PipelineObject> createGraphicsPipeline(
    const std::shared_ptr<Context>& ctx, const rhi::GraphicsPipelineDesc& desc, VulkanShader* vs,
    VulkanShader* gs, VulkanShader* fs, std::span<const rhi::BindingInfo> bindings,
    uint32_t pushConstantSize);
std::unique_ptr<rb::PipelineObject> createComputePipeline(
    const std::shared_ptr<Context>& ctx, const rhi::ComputePipelineDesc& desc, VulkanShader* cs,
    std::span<const rhi::BindingInfo> bindings, uint32_t pushConstantSize);

// ---------------------------------------------------------------------------------------------
// Submissions.

// Everything one submission owns; recycled through the driver's free list.
struct Frame {
  VkCommandPool pool = VK_NULL_HANDLE;
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  VkFence fence = VK_NULL_HANDLE;
  std::vector<VkDescriptorPool> descriptorPools;
  size_t descriptorPool = 0;  // the pool allocations currently come from
  VkQueryPool queries = VK_NULL_HANDLE;
  uint32_t queryCapacity = 0;
  uint32_t timestampCount = 0;
  std::string name;
};

class VulkanDriver;

class VulkanEncoder final : public rb::Encoder {
 public:
  VulkanEncoder(VulkanDriver* driver, std::unique_ptr<Frame> frame);
  ~VulkanEncoder() override;

#include <squall/rhi/encoder_overrides.inc>

  // Ends recording and hands the frame back (Driver::submit).
  std::unique_ptr<Frame> finish();

 private:
  VkDescriptorSet allocateSet(VkDescriptorSetLayout layout);

  VulkanDriver* driver_;
  Context* ctx_;
  std::unique_ptr<Frame> frame_;
  VkCommandBuffer cmd_;
  VulkanPipeline* pipeline_ = nullptr;
  bool inRenderPass_ = false;
  bool renderPassLabel_ = false;
  // Scratch reused by setBindings (no allocation once warm).
  std::vector<VkWriteDescriptorSet> writes_;
  std::vector<VkDescriptorBufferInfo> bufferInfos_;
  std::vector<VkDescriptorImageInfo> imageInfos_;
  std::vector<VkBufferMemoryBarrier> bufferBarriers_;  // scratch of barrier()
  std::vector<VkImageMemoryBarrier> imageBarriers_;
};

class VulkanDriver final : public rb::Driver {
 public:
  explicit VulkanDriver(const rhi::DeviceDesc& desc);
  ~VulkanDriver() override;

  const rhi::DeviceInfo& info() const override { return info_; }
  const rhi::Capabilities& caps() const override { return caps_; }

  std::unique_ptr<rb::BufferObject> createBuffer(const rhi::BufferDesc& desc) override;
  std::byte* mappedPointer(rb::BufferObject* buffer) override;
  void invalidateMapped(rb::BufferObject* buffer, uint64_t offset, uint64_t size) override;
  void flushMapped(rb::BufferObject* buffer, uint64_t offset, uint64_t size) override;
  std::unique_ptr<rb::TextureObject> createTexture(const rhi::TextureDesc& desc) override;
  std::unique_ptr<rb::SamplerObject> createSampler(const rhi::SamplerDesc& desc) override;
  std::unique_ptr<rb::ShaderObject> createShader(std::span<const uint32_t> words,
                                                 const rhi::ShaderReflection& reflection) override;
  std::unique_ptr<rb::PipelineObject> createGraphicsPipeline(
      const rhi::GraphicsPipelineDesc& desc, rb::ShaderObject* vs, rb::ShaderObject* gs,
      rb::ShaderObject* fs, std::span<const rhi::BindingInfo> bindings,
      uint32_t pushConstantSize) override;
  std::unique_ptr<rb::PipelineObject> createComputePipeline(
      const rhi::ComputePipelineDesc& desc, rb::ShaderObject* cs,
      std::span<const rhi::BindingInfo> bindings, uint32_t pushConstantSize) override;

  std::unique_ptr<rb::Encoder> begin(std::string_view name, uint32_t timestampCount) override;
  rhi::SubmitId submit(std::unique_ptr<rb::Encoder> encoder) override;
  rhi::SubmitId completed() override;
  void wait(rhi::SubmitId serial) override;
  std::vector<uint64_t> timestamps(rhi::SubmitId serial) override;
  std::vector<std::string> takeMessages() override;
  MemoryReport memoryReport() override;

  Context& context() { return *ctx_; }
  // An encoder that is dropped without submit returns its frame here.
  void recycle(std::unique_ptr<Frame> frame);
  // Descriptor pool creation for a frame (grows on exhaustion).
  VkDescriptorPool newDescriptorPool(Frame& frame);

 private:
  std::unique_ptr<Frame> acquireFrame();
  void retire(rhi::SubmitId serial, std::unique_ptr<Frame> frame);  // fence signalled: harvest, recycle
  void destroyFrame(Frame& frame);

  rhi::DeviceInfo info_;  // (declared before ctx_: createContext fills them)
  rhi::Capabilities caps_;
  std::shared_ptr<Context> ctx_;
  std::vector<std::unique_ptr<Frame>> free_;
  rb::InFlight<Frame> inFlight_;
  rb::KeptTimings<std::vector<uint64_t>> timestamps_;
};

}  // namespace squall::backends::vulkan
