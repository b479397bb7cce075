// The headless Vulkan instance: no surface extension, any physical device that renders.
#include <squall/rhi/types.h>

#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include "platform_internal.h"

namespace squall::platforms::vulkan {
namespace {

std::vector<VkExtensionProperties> instanceExtensions(const char* layer) {
  uint32_t n = 0;
  if (vkEnumerateInstanceExtensionProperties(layer, &n, nullptr) != VK_SUCCESS) return {};
  std::vector<VkExtensionProperties> list(n);
  if (vkEnumerateInstanceExtensionProperties(layer, &n, list.data()) < 0) return {};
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

class HeadlessInstance final : public Instance {
 public:
  explicit HeadlessInstance(const InstanceDesc& desc) : onMessage_(desc.onMessage) {}
  ~HeadlessInstance() override {
    if (messenger_ && destroyMessenger_) destroyMessenger_(instance_, messenger_, nullptr);
    if (instance_) vkDestroyInstance(instance_, nullptr);
  }
  HeadlessInstance(const HeadlessInstance&) = delete;
  HeadlessInstance& operator=(const HeadlessInstance&) = delete;

  // Apart from the constructor so that a failure after vkCreateInstance destroys what exists
  // (the caller's unique_ptr runs the destructor), and so that the messenger's user data (this)
  // has its final address.
  void create(bool validation);

  VkInstance handle() const override { return instance_; }
  uint32_t apiVersion() const override { return apiVersion_; }
  bool validation() const override { return validation_; }
  const DebugUtils& debugUtils() const override { return debugUtils_; }
  PhysicalDevice choosePhysicalDevice() const override {
    return vulkan::choosePhysicalDevice(instance_, apiVersion_);
  }

 private:
  static VKAPI_ATTR VkBool32 VKAPI_CALL onDebugMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                       VkDebugUtilsMessageTypeFlagsEXT /*types*/,
                                                       const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                       void* user) {
    if (!(severity & (VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                      VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT)))
      return VK_FALSE;
    auto* self = static_cast<HeadlessInstance*>(user);
    if (!self->onMessage_) return VK_FALSE;
    std::string line = data->pMessageIdName ? data->pMessageIdName : "(no message id)";
    line += ": ";
    line += data->pMessage ? data->pMessage : "";
    std::replace(line.begin(), line.end(), '\n', ' ');
    self->onMessage_(std::move(line));
    return VK_FALSE;
  }

  std::function<void(std::string)> onMessage_;
  VkInstance instance_ = VK_NULL_HANDLE;
  uint32_t apiVersion_ = 0;
  bool validation_ = false;
  DebugUtils debugUtils_;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  PFN_vkDestroyDebugUtilsMessengerEXT destroyMessenger_ = nullptr;
};

void HeadlessInstance::create(bool validation) {
  uint32_t loaderApi = VK_API_VERSION_1_0;
  if (vkEnumerateInstanceVersion(&loaderApi) != VK_SUCCESS) loaderApi = VK_API_VERSION_1_0;
  if (VK_API_VERSION_MAJOR(loaderApi) == 1 && VK_API_VERSION_MINOR(loaderApi) < 2)
    throw Error("the Vulkan loader supports only Vulkan " + versionString(loaderApi) + "; squall needs 1.2");
  apiVersion_ = std::min(loaderApi, static_cast<uint32_t>(VK_API_VERSION_1_3));

  const auto exts = instanceExtensions(nullptr);
  std::vector<const char*> enabledExts;
  const bool debugUtils = hasExtension(exts, VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  if (debugUtils) enabledExts.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  const bool portability = hasExtension(exts, VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME);
  if (portability) enabledExts.push_back(VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME);

  std::vector<const char*> layers;
  const char* kValidation = "VK_LAYER_KHRONOS_validation";
  bool validationFeatures = false;
  if (validation && hasLayer(kValidation)) {
    layers.push_back(kValidation);
    validation_ = true;
    if (hasExtension(instanceExtensions(kValidation), VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME)) {
      validationFeatures = true;
      enabledExts.push_back(VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME);
    }
  }

  VkApplicationInfo app = vkStruct<VkApplicationInfo>(VK_STRUCTURE_TYPE_APPLICATION_INFO);
  app.pApplicationName = "squall";
  app.pEngineName = "squall";
  app.apiVersion = apiVersion_;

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
  mci.pUserData = this;

  // Synchronization validation proves the rhi's automatic barriers.
  const VkValidationFeatureEnableEXT enables[] = {VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
  VkValidationFeaturesEXT vf = vkStruct<VkValidationFeaturesEXT>(VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT);
  vf.enabledValidationFeatureCount = 1;
  vf.pEnabledValidationFeatures = enables;

  const void* chain = nullptr;
  if (debugUtils) {
    mci.pNext = chain;
    chain = &mci;
  }
  if (validationFeatures) {
    vf.pNext = chain;
    chain = &vf;
  }
  ici.pNext = chain;

  VkResult r = vkCreateInstance(&ici, nullptr, &instance_);
  if (r == VK_ERROR_INCOMPATIBLE_DRIVER) {
    instance_ = VK_NULL_HANDLE;
    throw Error(
        "no Vulkan ICD found: vkCreateInstance returned VK_ERROR_INCOMPATIBLE_DRIVER; install "
        "mesa-vulkan-drivers or set VK_ICD_FILENAMES");
  }
  if (r != VK_SUCCESS) {
    instance_ = VK_NULL_HANDLE;
    fail("vkCreateInstance", "", r);
  }

  if (debugUtils) {
    auto gip = [&](const char* n) { return vkGetInstanceProcAddr(instance_, n); };
    auto createMessenger = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(gip("vkCreateDebugUtilsMessengerEXT"));
    destroyMessenger_ = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(gip("vkDestroyDebugUtilsMessengerEXT"));
    debugUtils_.setObjectName = reinterpret_cast<PFN_vkSetDebugUtilsObjectNameEXT>(gip("vkSetDebugUtilsObjectNameEXT"));
    debugUtils_.cmdBeginLabel = reinterpret_cast<PFN_vkCmdBeginDebugUtilsLabelEXT>(gip("vkCmdBeginDebugUtilsLabelEXT"));
    debugUtils_.cmdEndLabel = reinterpret_cast<PFN_vkCmdEndDebugUtilsLabelEXT>(gip("vkCmdEndDebugUtilsLabelEXT"));
    if (createMessenger) {
      mci.pNext = nullptr;
      if (VkResult mr = createMessenger(instance_, &mci, nullptr, &messenger_); mr != VK_SUCCESS)
        fail("vkCreateDebugUtilsMessengerEXT", "the debug messenger", mr);
    }
  }
}

}  // namespace

std::unique_ptr<Instance> createHeadlessInstance(const InstanceDesc& desc) {
  auto instance = std::make_unique<HeadlessInstance>(desc);
  instance->create(desc.validation);
  return instance;
}

}  // namespace squall::platforms::vulkan
