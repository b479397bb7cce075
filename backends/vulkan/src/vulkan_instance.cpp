// squall Vulkan backend — instance, debug messenger, physical device choice and VkDevice.
#include "vulkan_internal.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>

namespace squall::backends::vulkan {

// ---------------------------------------------------------------------------------------------
// Errors.

const char* resultName(VkResult r) {
  switch (r) {
#define SQUALL_VK_RESULT(x) \
  case x: return #x;
    SQUALL_VK_RESULT(VK_SUCCESS)
    SQUALL_VK_RESULT(VK_NOT_READY)
    SQUALL_VK_RESULT(VK_TIMEOUT)
    SQUALL_VK_RESULT(VK_EVENT_SET)
    SQUALL_VK_RESULT(VK_EVENT_RESET)
    SQUALL_VK_RESULT(VK_INCOMPLETE)
    SQUALL_VK_RESULT(VK_ERROR_OUT_OF_HOST_MEMORY)
    SQUALL_VK_RESULT(VK_ERROR_OUT_OF_DEVICE_MEMORY)
    SQUALL_VK_RESULT(VK_ERROR_INITIALIZATION_FAILED)
    SQUALL_VK_RESULT(VK_ERROR_DEVICE_LOST)
    SQUALL_VK_RESULT(VK_ERROR_MEMORY_MAP_FAILED)
    SQUALL_VK_RESULT(VK_ERROR_LAYER_NOT_PRESENT)
    SQUALL_VK_RESULT(VK_ERROR_EXTENSION_NOT_PRESENT)
    SQUALL_VK_RESULT(VK_ERROR_FEATURE_NOT_PRESENT)
    SQUALL_VK_RESULT(VK_ERROR_INCOMPATIBLE_DRIVER)
    SQUALL_VK_RESULT(VK_ERROR_TOO_MANY_OBJECTS)
    SQUALL_VK_RESULT(VK_ERROR_FORMAT_NOT_SUPPORTED)
    SQUALL_VK_RESULT(VK_ERROR_FRAGMENTED_POOL)
    SQUALL_VK_RESULT(VK_ERROR_UNKNOWN)
    SQUALL_VK_RESULT(VK_ERROR_OUT_OF_POOL_MEMORY)
    SQUALL_VK_RESULT(VK_ERROR_INVALID_EXTERNAL_HANDLE)
    SQUALL_VK_RESULT(VK_ERROR_FRAGMENTATION)
    SQUALL_VK_RESULT(VK_ERROR_INVALID_OPAQUE_CAPTURE_ADDRESS)
    SQUALL_VK_RESULT(VK_PIPELINE_COMPILE_REQUIRED)
    SQUALL_VK_RESULT(VK_ERROR_VALIDATION_FAILED_EXT)
    SQUALL_VK_RESULT(VK_ERROR_INVALID_SHADER_NV)
#undef SQUALL_VK_RESULT
    default: return "VkResult(unknown)";
  }
}

std::string describeObject(std::string_view kind, std::string_view name) {
  std::string s(kind);
  if (name.empty()) return s + " (unnamed)";
  s += " '";
  s += name;
  s += "'";
  return s;
}

void fail(std::string_view call, std::string_view what, VkResult r) {
  std::string msg(call);
  msg += " failed";
  if (!what.empty()) {
    msg += " for ";
    msg += what;
  }
  msg += ": ";
  msg += resultName(r);
  if (r >= 0) msg += " (" + std::to_string(static_cast<int>(r)) + ")";
  throw Error(msg);
}

// ---------------------------------------------------------------------------------------------
// Context.

Context::~Context() {
  if (device) {
    vkDeviceWaitIdle(device);
    destroyRetired(true);
    vkDestroyDevice(device, nullptr);
  }
  if (messenger && destroyMessenger) destroyMessenger(instance, messenger, nullptr);
  if (instance) vkDestroyInstance(instance, nullptr);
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

uint32_t Context::findMemoryType(uint32_t typeBits, VkMemoryPropertyFlags required,
                                 VkMemoryPropertyFlags preferred) const {
  uint32_t fallback = ~0u;
  for (uint32_t i = 0; i < memProps.memoryTypeCount; ++i) {
    if (!(typeBits & (1u << i))) continue;
    const VkMemoryPropertyFlags f = memProps.memoryTypes[i].propertyFlags;
    if ((f & required) != required) continue;
    if ((f & preferred) == preferred) return i;
    if (fallback == ~0u) fallback = i;
  }
  return fallback;
}

void Context::destroyRetired(bool all) {
  std::lock_guard lock(pendingMutex);
  const rhi::SubmitId done = completedSerial.load();
  auto keep = retired.begin();
  for (auto it = retired.begin(); it != retired.end(); ++it) {
    if (all || it->serial <= done) {
      for (VkImageView v : it->views) vkDestroyImageView(device, v, nullptr);
      vkDestroyImage(device, it->image, nullptr);
      vkFreeMemory(device, it->memory, nullptr);
    } else {
      *keep++ = std::move(*it);
    }
  }
  retired.erase(keep, retired.end());
}

// ---------------------------------------------------------------------------------------------
// Instance and device.
namespace {

VKAPI_ATTR VkBool32 VKAPI_CALL onDebugMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                              VkDebugUtilsMessageTypeFlagsEXT /*types*/,
                                              const VkDebugUtilsMessengerCallbackDataEXT* data,
                                              void* user) {
  if (!(severity & (VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                    VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT)))
    return VK_FALSE;
  auto* ctx = static_cast<Context*>(user);
  std::string line = data->pMessageIdName ? data->pMessageIdName : "(no message id)";
  line += ": ";
  line += data->pMessage ? data->pMessage : "";
  std::replace(line.begin(), line.end(), '\n', ' ');
  std::lock_guard lock(ctx->messagesMutex);
  ctx->messages.push_back(std::move(line));
  return VK_FALSE;
}

bool hasExtension(const std::vector<VkExtensionProperties>& list, const char* name) {
  return std::any_of(list.begin(), list.end(),
                     [&](const VkExtensionProperties& e) { return std::strcmp(e.extensionName, name) == 0; });
}

std::vector<VkExtensionProperties> instanceExtensions(const char* layer) {
  uint32_t n = 0;
  if (vkEnumerateInstanceExtensionProperties(layer, &n, nullptr) != VK_SUCCESS) return {};
  std::vector<VkExtensionProperties> list(n);
  if (vkEnumerateInstanceExtensionProperties(layer, &n, list.data()) < 0) return {};
  list.resize(n);
  return list;
}

std::vector<VkExtensionProperties> deviceExtensions(VkPhysicalDevice pd) {
  uint32_t n = 0;
  if (vkEnumerateDeviceExtensionProperties(pd, nullptr, &n, nullptr) != VK_SUCCESS) return {};
  std::vector<VkExtensionProperties> list(n);
  if (vkEnumerateDeviceExtensionProperties(pd, nullptr, &n, list.data()) < 0) return {};
  list.resize(n);
  return list;
}

bool hasLayer(const char* name) {
  uint32_t n = 0;
  if (vkEnumerateInstanceLayerProperties(&n, nullptr) != VK_SUCCESS) return false;
  std::vector<VkLayerProperties> layers(n);
  if (vkEnumerateInstanceLayerProperties(&n, layers.data()) < 0) return false;
  layers.resize(n);
  return std::any_of(layers.begin(), layers.end(),
                     [&](const VkLayerProperties& l) { return std::strcmp(l.layerName, name) == 0; });
}

std::string versionString(uint32_t v) {
  return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v)) +
         "." + std::to_string(VK_API_VERSION_PATCH(v));
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// What a physical device offers squall; `why` says why it is unusable when it is.
struct Candidate {
  VkPhysicalDevice pd = VK_NULL_HANDLE;
  VkPhysicalDeviceProperties props{};
  uint32_t apiVersion = 0;  // min(instance, device)
  uint32_t queueFamily = ~0u;
  uint32_t timestampValidBits = 0;
  bool dynamicRenderingExt = false;  // needs VK_KHR_dynamic_rendering (1.2 device)
  bool portabilitySubset = false;
  std::string why;
};

Candidate inspect(VkPhysicalDevice pd, uint32_t instanceApi) {
  Candidate c;
  c.pd = pd;
  vkGetPhysicalDeviceProperties(pd, &c.props);
  c.apiVersion = std::min(instanceApi, c.props.apiVersion);
  if (VK_API_VERSION_MAJOR(c.apiVersion) == 1 && VK_API_VERSION_MINOR(c.apiVersion) < 2) {
    c.why = "Vulkan " + versionString(c.props.apiVersion) + " < 1.2";
    return c;
  }
  uint32_t nq = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &nq, nullptr);
  std::vector<VkQueueFamilyProperties> families(nq);
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &nq, families.data());
  for (uint32_t i = 0; i < nq; ++i) {
    const VkQueueFlags need = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
    if ((families[i].queueFlags & need) == need && families[i].queueCount > 0) {
      c.queueFamily = i;
      c.timestampValidBits = families[i].timestampValidBits;
      break;
    }
  }
  if (c.queueFamily == ~0u) {
    c.why = "no queue family with both graphics and compute";
    return c;
  }
  const auto exts = deviceExtensions(pd);
  c.portabilitySubset = hasExtension(exts, "VK_KHR_portability_subset");
  const bool is13 = VK_API_VERSION_MINOR(c.apiVersion) >= 3 || VK_API_VERSION_MAJOR(c.apiVersion) > 1;
  VkPhysicalDeviceDynamicRenderingFeatures dyn = vkStruct<VkPhysicalDeviceDynamicRenderingFeatures>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DYNAMIC_RENDERING_FEATURES);
  VkPhysicalDeviceFeatures2 f2 = vkStruct<VkPhysicalDeviceFeatures2>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2);
  if (is13) {
    f2.pNext = &dyn;
  } else if (hasExtension(exts, VK_KHR_DYNAMIC_RENDERING_EXTENSION_NAME)) {
    c.dynamicRenderingExt = true;
    f2.pNext = &dyn;
  } else {
    c.why = "no dynamic rendering (Vulkan 1.2 device without VK_KHR_dynamic_rendering)";
    return c;
  }
  vkGetPhysicalDeviceFeatures2(pd, &f2);
  if (!dyn.dynamicRendering) c.why = "dynamicRendering feature not supported";
  return c;
}

int typeRank(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 0;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 1;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return 3;
    default: return 4;
  }
}

Candidate choose(VkInstance instance, uint32_t instanceApi) {
  uint32_t n = 0;
  VkResult r = vkEnumeratePhysicalDevices(instance, &n, nullptr);
  if (r != VK_SUCCESS && r != VK_INCOMPLETE) {
    throw Error(std::string("no Vulkan ICD found: vkEnumeratePhysicalDevices returned ") +
                resultName(r) + "; install mesa-vulkan-drivers or set VK_ICD_FILENAMES");
  }
  if (n == 0) {
    throw Error(
        "no Vulkan ICD found: vkEnumeratePhysicalDevices returned 0 devices; install "
        "mesa-vulkan-drivers or set VK_ICD_FILENAMES");
  }
  std::vector<VkPhysicalDevice> pds(n);
  r = vkEnumeratePhysicalDevices(instance, &n, pds.data());
  if (r < 0) fail("vkEnumeratePhysicalDevices", "", r);
  pds.resize(n);

  std::vector<Candidate> cands;
  for (VkPhysicalDevice pd : pds) cands.push_back(inspect(pd, instanceApi));
  auto listing = [&] {
    std::string s;
    for (size_t i = 0; i < cands.size(); ++i) {
      s += "\n  [" + std::to_string(i) + "] " + cands[i].props.deviceName;
      if (!cands[i].why.empty()) s += " (unusable: " + cands[i].why + ")";
    }
    return s;
  };

  if (const char* env = std::getenv("SQUALL_VULKAN_DEVICE"); env && *env) {
    const std::string want = env;
    const bool isIndex = std::all_of(want.begin(), want.end(), [](char ch) { return std::isdigit(static_cast<unsigned char>(ch)); });
    const Candidate* pick = nullptr;
    if (isIndex) {
      const size_t i = std::stoul(want);
      if (i < cands.size()) pick = &cands[i];
    } else {
      for (const auto& c : cands)
        if (lower(c.props.deviceName).find(lower(want)) != std::string::npos) {
          pick = &c;
          break;
        }
    }
    if (!pick) throw Error("SQUALL_VULKAN_DEVICE='" + want + "' matches no Vulkan device; devices:" + listing());
    if (!pick->why.empty())
      throw Error("SQUALL_VULKAN_DEVICE='" + want + "' selects '" + pick->props.deviceName +
                  "', which squall cannot use: " + pick->why);
    return *pick;
  }

  const Candidate* best = nullptr;
  for (const auto& c : cands) {
    if (!c.why.empty()) continue;
    if (!best || typeRank(c.props.deviceType) < typeRank(best->props.deviceType)) best = &c;
  }
  if (!best) throw Error("no usable Vulkan device (squall needs Vulkan 1.2 with dynamic rendering):" + listing());
  return *best;
}

}  // namespace

std::shared_ptr<Context> createContext(const rhi::DeviceDesc& desc, rhi::DeviceInfo& info,
                                       rhi::Capabilities& caps) {
  auto ctx = std::make_shared<Context>();

  // --- Instance.
  uint32_t loaderApi = VK_API_VERSION_1_0;
  if (vkEnumerateInstanceVersion(&loaderApi) != VK_SUCCESS) loaderApi = VK_API_VERSION_1_0;
  if (VK_API_VERSION_MAJOR(loaderApi) == 1 && VK_API_VERSION_MINOR(loaderApi) < 2)
    throw Error("the Vulkan loader supports only Vulkan " + versionString(loaderApi) + "; squall needs 1.2");
  const uint32_t instanceApi = std::min(loaderApi, static_cast<uint32_t>(VK_API_VERSION_1_3));

  const auto exts = instanceExtensions(nullptr);
  std::vector<const char*> enabledExts;
  ctx->debugUtils = hasExtension(exts, VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  if (ctx->debugUtils) enabledExts.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  const bool portability = hasExtension(exts, VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME);
  if (portability) enabledExts.push_back(VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME);

  std::vector<const char*> layers;
  const char* kValidation = "VK_LAYER_KHRONOS_validation";
  bool validationFeatures = false;
  if (desc.validation && hasLayer(kValidation)) {
    layers.push_back(kValidation);
    ctx->validation = true;
    if (hasExtension(instanceExtensions(kValidation), VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME)) {
      validationFeatures = true;
      enabledExts.push_back(VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME);
    }
  }

  VkApplicationInfo app = vkStruct<VkApplicationInfo>(VK_STRUCTURE_TYPE_APPLICATION_INFO);
  app.pApplicationName = "squall";
  app.pEngineName = "squall";
  app.apiVersion = instanceApi;

  VkInstanceCreateInfo ici = vkStruct<VkInstanceCreateInfo>(VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO);
  ici.pApplicationInfo = &app;
  ici.enabledExtensionCount = static_cast<uint32_t>(enabledExts.size());
  ici.ppEnabledExtensionNames = enabledExts.data();
  ici.enabledLayerCount = static_cast<uint32_t>(layers.size());
  ici.ppEnabledLayerNames = layers.data();
  if (portability) ici.flags |= VK_INSTANCE_CREATE_ENUMERATE_PORTABILITY_BIT_KHR;

  // Collect warnings and errors from instance creation on too.
  VkDebugUtilsMessengerCreateInfoEXT mci = vkStruct<VkDebugUtilsMessengerCreateInfoEXT>(VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT);
  mci.messageSeverity =
      VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  mci.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                    VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                    VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  mci.pfnUserCallback = onDebugMessage;
  mci.pUserData = ctx.get();

  // Synchronization validation proves the rhi's automatic barriers.
  const VkValidationFeatureEnableEXT enables[] = {VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
  VkValidationFeaturesEXT vf = vkStruct<VkValidationFeaturesEXT>(VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT);
  vf.enabledValidationFeatureCount = 1;
  vf.pEnabledValidationFeatures = enables;

  const void* chain = nullptr;
  if (ctx->debugUtils) {
    mci.pNext = chain;
    chain = &mci;
  }
  if (validationFeatures) {
    vf.pNext = chain;
    chain = &vf;
  }
  ici.pNext = chain;

  VkResult r = vkCreateInstance(&ici, nullptr, &ctx->instance);
  if (r == VK_ERROR_INCOMPATIBLE_DRIVER) {
    throw Error(
        "no Vulkan ICD found: vkCreateInstance returned VK_ERROR_INCOMPATIBLE_DRIVER; install "
        "mesa-vulkan-drivers or set VK_ICD_FILENAMES");
  }
  if (r != VK_SUCCESS) {
    ctx->instance = VK_NULL_HANDLE;
    fail("vkCreateInstance", "", r);
  }

  if (ctx->debugUtils) {
    auto gip = [&](const char* n) { return vkGetInstanceProcAddr(ctx->instance, n); };
    ctx->createMessenger = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(gip("vkCreateDebugUtilsMessengerEXT"));
    ctx->destroyMessenger = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(gip("vkDestroyDebugUtilsMessengerEXT"));
    ctx->setObjectName = reinterpret_cast<PFN_vkSetDebugUtilsObjectNameEXT>(gip("vkSetDebugUtilsObjectNameEXT"));
    ctx->cmdBeginLabel = reinterpret_cast<PFN_vkCmdBeginDebugUtilsLabelEXT>(gip("vkCmdBeginDebugUtilsLabelEXT"));
    ctx->cmdEndLabel = reinterpret_cast<PFN_vkCmdEndDebugUtilsLabelEXT>(gip("vkCmdEndDebugUtilsLabelEXT"));
    if (ctx->createMessenger) {
      mci.pNext = nullptr;
      check(ctx->createMessenger(ctx->instance, &mci, nullptr, &ctx->messenger),
            "vkCreateDebugUtilsMessengerEXT", "the debug messenger");
    }
    ctx->debugNames = desc.debugNames && ctx->setObjectName && ctx->cmdBeginLabel && ctx->cmdEndLabel;
  }

  // --- Physical device.
  const Candidate cand = choose(ctx->instance, instanceApi);
  ctx->physical = cand.pd;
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
  p2.pNext = &driverProps;
  if (is13) driverProps.pNext = &m4;
  vkGetPhysicalDeviceProperties2(ctx->physical, &p2);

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
  info.api = "Vulkan " + versionString(ctx->props.apiVersion);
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
