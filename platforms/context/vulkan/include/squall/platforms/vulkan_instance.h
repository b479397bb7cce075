// squall platforms — the Vulkan instance and the physical device, headless.
//
// How a Vulkan device comes to exist on a system, below the Vulkan backend (which knows nothing
// of the system it runs on), as gl_context.h is for GL contexts: the instance (the loader's API
// version up to 1.3, VK_EXT_debug_utils and VK_KHR_portability_enumeration where present, the
// Khronos validation layer with synchronization validation when asked for and installed), its
// debug messenger, and the choice of the physical device. The backend creates the VkDevice on
// the device chosen here, with the features it reports as capabilities.
//
// Headless: no surface extension is enabled and no device is asked to present. A platform with
// a window system is another Instance class (surface extensions at instance creation, a device
// and queue family that present to the surface) added beside headless_instance.cpp; the backend
// does not change.
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

namespace squall::platforms::vulkan {

struct InstanceDesc {
  // VK_LAYER_KHRONOS_validation with synchronization validation, where the layer is installed.
  bool validation = true;
  // Called with each warning and error that the debug messenger reports (those of instance
  // creation and destruction included), as one line starting with its message id; from any
  // thread the driver reports on. Unset: the messages are dropped.
  std::function<void(std::string message)> onMessage;
};

// A physical device squall can run on, and what creating its VkDevice needs.
struct PhysicalDevice {
  VkPhysicalDevice handle = VK_NULL_HANDLE;
  VkPhysicalDeviceProperties props{};
  uint32_t apiVersion = 0;           // min(instance, device)
  uint32_t queueFamily = ~0u;        // a family with graphics and compute
  uint32_t timestampValidBits = 0;   // of that family
  bool dynamicRenderingExt = false;  // a 1.2 device: VK_KHR_dynamic_rendering must be enabled
  bool portabilitySubset = false;    // VK_KHR_portability_subset must be enabled
};

// VK_EXT_debug_utils functions for object names and labels; null without the extension.
struct DebugUtils {
  PFN_vkSetDebugUtilsObjectNameEXT setObjectName = nullptr;
  PFN_vkCmdBeginDebugUtilsLabelEXT cmdBeginLabel = nullptr;
  PFN_vkCmdEndDebugUtilsLabelEXT cmdEndLabel = nullptr;
};

class Instance {
 public:
  // Destroys the messenger and the instance: every VkDevice made from it must be gone.
  virtual ~Instance() = default;
  virtual VkInstance handle() const = 0;
  // The instance's API version (what the loader supports, at most 1.3; at least 1.2).
  virtual uint32_t apiVersion() const = 0;
  // Whether the validation layer is on (asked for and installed).
  virtual bool validation() const = 0;
  virtual const DebugUtils& debugUtils() const = 0;
  // The device to run on: $SQUALL_VULKAN_DEVICE (an index or part of a name) when set, else
  // the first usable one of discrete, integrated, virtual, CPU. Usable: Vulkan 1.2 with dynamic
  // rendering and a queue family with graphics and compute. Throws Error saying why there is
  // none, listing every device with the reason it is unusable.
  virtual PhysicalDevice choosePhysicalDevice() const = 0;
};

// Throws squall::Error saying why there is no instance (no ICD: what to install; a loader older
// than 1.2).
std::unique_ptr<Instance> createInstance(const InstanceDesc& desc);

// ---------------------------------------------------------------------------------------------
// Vulkan results and versions in words, for the platform and the backend alike.

// "VK_ERROR_DEVICE_LOST", ...
const char* resultName(VkResult r);
// Throws squall::Error "<call> failed for <what>: <VK_ERROR_...>" (no " for" when what is empty).
[[noreturn]] void fail(std::string_view call, std::string_view what, VkResult r);
// "1.3.255"
std::string versionString(uint32_t apiVersion);

}  // namespace squall::platforms::vulkan
