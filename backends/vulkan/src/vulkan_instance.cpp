// squall Vulkan backend — the VkDevice on the physical device the platform chose, its info and
// capabilities; the Context. (The instance and the choice: platforms/context/vulkan.)
#include "vulkan_host_heap.h"
#include "vulkan_internal.h"

#include <string>

namespace squall::backends::vulkan {

// ---------------------------------------------------------------------------------------------
// Errors.

std::string describeObject(std::string_view kind, std::string_view name) {
  std::string s(kind);
  if (name.empty()) return s + " (unnamed)";
  s += " '";
  s += name;
  s += "'";
  return s;
}

// ---------------------------------------------------------------------------------------------
// Context.

Context::~Context() {
  if (device) {
    vkDeviceWaitIdle(device);
    memory.reset();
    vkDestroyDevice(device, nullptr);
  }
  // Before the messages go: the validation layer may report while the instance is destroyed.
  platform.reset();
}

void Context::name(VkObjectType type, uint64_t handle, std::string_view n) const {
  if (!setObjectName || !handle) return;
  std::string s(n);  // null-terminated copy
  VkDebugUtilsObjectNameInfoEXT info = vkStruct<VkDebugUtilsObjectNameInfoEXT>(VK_STRUCTURE_TYPE_DEBUG_UTILS_OBJECT_NAME_INFO_EXT);
  info.objectType = type;
  info.objectHandle = handle;
  info.pObjectName = s.c_str();
  setObjectName(device, &info);
}

void Context::beginLabel(VkCommandBuffer cmd, std::string_view label) const {
  if (!debugNames || !cmdBeginLabel) return;
  std::string s(label);
  VkDebugUtilsLabelEXT l = vkStruct<VkDebugUtilsLabelEXT>(VK_STRUCTURE_TYPE_DEBUG_UTILS_LABEL_EXT);
  l.pLabelName = s.c_str();
  cmdBeginLabel(cmd, &l);
}

void Context::endLabel(VkCommandBuffer cmd) const {
  if (!debugNames || !cmdEndLabel) return;
  cmdEndLabel(cmd);
}

// ---------------------------------------------------------------------------------------------
// Device.

namespace {

class DeviceMemoryBacking final : public MemoryBacking {
 public:
  explicit DeviceMemoryBacking(VkDevice device) : device_(device) {}
  VkResult allocate(uint32_t type, VkDeviceSize size, const void* pNext, VkDeviceMemory* out) override {
    VkMemoryAllocateInfo mai = vkStruct<VkMemoryAllocateInfo>(VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO);
    mai.pNext = pNext;
    mai.allocationSize = size;
    mai.memoryTypeIndex = type;
    return vkAllocateMemory(device_, &mai, nullptr, out);
  }
  void free(VkDeviceMemory memory) override { vkFreeMemory(device_, memory, nullptr); }
  VkResult map(VkDeviceMemory memory, void** out) override {
    return vkMapMemory(device_, memory, 0, VK_WHOLE_SIZE, 0, out);
  }

 private:
  VkDevice device_;
};

}  // namespace

std::shared_ptr<Context> createContext(const rhi::DeviceDesc& desc, rhi::DeviceInfo& info,
                                       rhi::Capabilities& caps) {
  auto ctx = std::make_shared<Context>();

  // --- Instance and physical device: platforms/context/vulkan.
  Context* c = ctx.get();
  ctx->platform = platforms::vulkan::createInstance(
      {.validation = desc.validation, .onMessage = [c](std::string line) {
         std::lock_guard lock(c->messagesMutex);
         c->messages.push_back(std::move(line));
       }});
  ctx->instance = ctx->platform->handle();
  ctx->validation = ctx->platform->validation();
  const platforms::vulkan::DebugUtils& du = ctx->platform->debugUtils();
  ctx->setObjectName = du.setObjectName;
  ctx->cmdBeginLabel = du.cmdBeginLabel;
  ctx->cmdEndLabel = du.cmdEndLabel;
  ctx->debugNames = desc.debugNames && ctx->setObjectName && ctx->cmdBeginLabel && ctx->cmdEndLabel;

  // --- Physical device.
  const platforms::vulkan::PhysicalDevice cand = ctx->platform->choosePhysicalDevice();
  ctx->physical = cand.handle;
  ctx->props = cand.props;
  ctx->apiVersion = cand.apiVersion;
  ctx->queueFamily = cand.queueFamily;
  ctx->timestampValidBits = cand.timestampValidBits;
  vkGetPhysicalDeviceMemoryProperties(ctx->physical, &ctx->memProps);
  const bool is13 = VK_API_VERSION_MINOR(ctx->apiVersion) >= 3 || VK_API_VERSION_MAJOR(ctx->apiVersion) > 1;

  VkPhysicalDeviceFeatures2 supported = vkStruct<VkPhysicalDeviceFeatures2>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2);
  vkGetPhysicalDeviceFeatures2(ctx->physical, &supported);
  const VkPhysicalDeviceFeatures& sf = supported.features;

  // Properties: driver (1.2 core) and maintenance4 (1.3 core: maxBufferSize).
  VkPhysicalDeviceDriverProperties driverProps = vkStruct<VkPhysicalDeviceDriverProperties>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES);
  VkPhysicalDeviceMaintenance4Properties m4 = vkStruct<VkPhysicalDeviceMaintenance4Properties>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_4_PROPERTIES);
  VkPhysicalDeviceProperties2 p2 = vkStruct<VkPhysicalDeviceProperties2>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2);
  VkPhysicalDeviceMaintenance3Properties m3 = vkStruct<VkPhysicalDeviceMaintenance3Properties>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_3_PROPERTIES);
  p2.pNext = &m3;
  m3.pNext = &driverProps;
  if (is13) driverProps.pNext = &m4;
  vkGetPhysicalDeviceProperties2(ctx->physical, &p2);
  ctx->maxMemoryAllocationSize = m3.maxMemoryAllocationSize;

  // --- Device.
  VkPhysicalDeviceFeatures enabled{};
  enabled.geometryShader = sf.geometryShader;
  enabled.multiDrawIndirect = sf.multiDrawIndirect;
  enabled.drawIndirectFirstInstance = sf.drawIndirectFirstInstance;
  enabled.vertexPipelineStoresAndAtomics = sf.vertexPipelineStoresAndAtomics;
  enabled.fragmentStoresAndAtomics = sf.fragmentStoresAndAtomics;
  // Harmless ones that shaders and per-target blend states rely on.
  enabled.independentBlend = sf.independentBlend;
  enabled.imageCubeArray = sf.imageCubeArray;
  enabled.fullDrawIndexUint32 = sf.fullDrawIndexUint32;
  enabled.shaderStorageImageExtendedFormats = sf.shaderStorageImageExtendedFormats;
  enabled.shaderStorageImageReadWithoutFormat = sf.shaderStorageImageReadWithoutFormat;
  enabled.shaderStorageImageWriteWithoutFormat = sf.shaderStorageImageWriteWithoutFormat;
  enabled.shaderImageGatherExtended = sf.shaderImageGatherExtended;
  enabled.shaderClipDistance = sf.shaderClipDistance;

  VkPhysicalDeviceDynamicRenderingFeatures dyn = vkStruct<VkPhysicalDeviceDynamicRenderingFeatures>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DYNAMIC_RENDERING_FEATURES);
  dyn.dynamicRendering = VK_TRUE;
  VkPhysicalDeviceFeatures2 f2 = vkStruct<VkPhysicalDeviceFeatures2>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2);
  f2.features = enabled;
  f2.pNext = &dyn;

  std::vector<const char*> devExts;
  if (cand.dynamicRenderingExt) devExts.push_back(VK_KHR_DYNAMIC_RENDERING_EXTENSION_NAME);
  if (cand.portabilitySubset) devExts.push_back("VK_KHR_portability_subset");

  const float priority = 1.0f;
  VkDeviceQueueCreateInfo qci = vkStruct<VkDeviceQueueCreateInfo>(VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO);
  qci.queueFamilyIndex = ctx->queueFamily;
  qci.queueCount = 1;
  qci.pQueuePriorities = &priority;

  VkDeviceCreateInfo dci = vkStruct<VkDeviceCreateInfo>(VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO);
  dci.pNext = &f2;
  dci.queueCreateInfoCount = 1;
  dci.pQueueCreateInfos = &qci;
  dci.enabledExtensionCount = static_cast<uint32_t>(devExts.size());
  dci.ppEnabledExtensionNames = devExts.data();
  check(vkCreateDevice(ctx->physical, &dci, nullptr, &ctx->device), "vkCreateDevice",
        describeObject("device", ctx->props.deviceName));
  vkGetDeviceQueue(ctx->device, ctx->queueFamily, 0, &ctx->queue);
  // On lavapipe: keep llvmpipe's per-draw scratch memory in the process (vulkan_host_heap.h).
  keepHostHeapFor(driverProps.driverID);
  ctx->memoryBacking = std::make_unique<DeviceMemoryBacking>(ctx->device);
  ctx->memory = std::make_unique<MemoryAllocator>(*ctx->memoryBacking, ctx->memProps, ctx->props.limits,
                                                  ctx->maxMemoryAllocationSize);

  auto gdp = [&](const char* n) { return vkGetDeviceProcAddr(ctx->device, n); };
  ctx->cmdBeginRendering = reinterpret_cast<PFN_vkCmdBeginRenderingKHR>(
      gdp(cand.dynamicRenderingExt ? "vkCmdBeginRenderingKHR" : "vkCmdBeginRendering"));
  ctx->cmdEndRendering = reinterpret_cast<PFN_vkCmdEndRenderingKHR>(
      gdp(cand.dynamicRenderingExt ? "vkCmdEndRenderingKHR" : "vkCmdEndRendering"));
  if (!ctx->cmdBeginRendering || !ctx->cmdEndRendering)
    throw Error(std::string("Vulkan device '") + ctx->props.deviceName +
                "' reports dynamic rendering but vkGetDeviceProcAddr finds no vkCmdBeginRendering");

  if (!enabled.geometryShader) ctx->stageMask &= ~VkPipelineStageFlags(VK_PIPELINE_STAGE_GEOMETRY_SHADER_BIT);

  // --- Info.
  info.backend = "vulkan";
  info.deviceName = ctx->props.deviceName;
  info.driver = std::string(driverProps.driverName) + " " + driverProps.driverInfo;
  info.api = "Vulkan " + platforms::vulkan::versionString(ctx->props.apiVersion);
  info.validation = ctx->validation;

  // --- Capabilities.
  const VkPhysicalDeviceLimits& L = ctx->props.limits;
  caps.compute = true;
  caps.drawIndirect = true;
  caps.storageBuffers = true;
  caps.geometryShader = enabled.geometryShader;
  caps.multiDrawIndirect = enabled.multiDrawIndirect;
  caps.drawIndirectFirstInstance = enabled.drawIndirectFirstInstance;
  caps.vertexStores = enabled.vertexPipelineStoresAndAtomics;
  caps.fragmentStores = enabled.fragmentStoresAndAtomics;
  caps.timestamps = L.timestampComputeAndGraphics && ctx->timestampValidBits > 0;
  caps.textureLayerRanges = true;  // image views over any layer range
  caps.linesAndPoints = true;      // core Vulkan
  caps.indirectIndexOffset = true;  // vkCmdBindIndexBuffer's offset applies to indirect draws

  rhi::Limits& lim = caps.limits;
  lim.maxTexture2D = L.maxImageDimension2D;
  lim.maxTexture3D = L.maxImageDimension3D;
  lim.maxTextureCube = L.maxImageDimensionCube;
  lim.maxTextureLayers = L.maxImageArrayLayers;
  lim.maxColorTargets = L.maxColorAttachments;
  lim.maxVertexAttributes = L.maxVertexInputAttributes;
  lim.maxVertexBuffers = L.maxVertexInputBindings;
  lim.maxBufferSize = is13 ? m4.maxBufferSize : L.maxStorageBufferRange;
  lim.maxUniformBufferRange = L.maxUniformBufferRange;
  lim.maxStorageBufferRange = L.maxStorageBufferRange;
  lim.maxPushConstantSize = L.maxPushConstantsSize;
  lim.uniformBufferAlignment = static_cast<uint32_t>(L.minUniformBufferOffsetAlignment);
  lim.storageBufferAlignment = static_cast<uint32_t>(L.minStorageBufferOffsetAlignment);
  for (int i = 0; i < 3; ++i) {
    lim.maxWorkgroupSize[i] = L.maxComputeWorkGroupSize[i];
    lim.maxWorkgroupCount[i] = L.maxComputeWorkGroupCount[i];
  }
  lim.maxWorkgroupInvocations = L.maxComputeWorkGroupInvocations;
  lim.maxSharedMemory = L.maxComputeSharedMemorySize;
  lim.maxGeometryOutputVertices = enabled.geometryShader ? L.maxGeometryOutputVertices : 0;
  lim.maxViewportSize = L.maxViewportDimensions[0];
  lim.pointSizeRange = {L.pointSizeRange[0], L.pointSizeRange[1]};
  lim.timestampPeriodNs = caps.timestamps ? static_cast<double>(L.timestampPeriod) : 0.0;

  fillFormatCaps(*ctx, caps);
  // Storage images of the "extended" formats need shaderStorageImageExtendedFormats in shaders.
  if (!enabled.shaderStorageImageExtendedFormats) {
    using F = rhi::Format;
    for (F f : {F::R8Unorm, F::R8Snorm, F::RG8Unorm, F::RG8Snorm, F::R16F, F::RG16F, F::R11G11B10F,
                F::RG32F, F::RG32Uint})
      caps.formats[static_cast<size_t>(f)] &= ~(rhi::kFormatStorage | rhi::kFormatStorageAtomic);
  }
  return ctx;
}

}  // namespace squall::backends::vulkan
