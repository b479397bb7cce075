// The seam's entry point and the Vulkan errors shared by the platform and the backend.
#include <squall/platforms/vulkan_instance.h>
#include <squall/rhi/types.h>

#include <algorithm>
#include <cstring>
#include <string>

#include "platform_internal.h"

namespace squall::platforms::vulkan {

std::unique_ptr<Instance> createInstance(const InstanceDesc& desc) { return createHeadlessInstance(desc); }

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

bool hasExtension(const std::vector<VkExtensionProperties>& list, const char* name) {
  return std::any_of(list.begin(), list.end(),
                     [&](const VkExtensionProperties& e) { return std::strcmp(e.extensionName, name) == 0; });
}

std::string versionString(uint32_t v) {
  return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v)) +
         "." + std::to_string(VK_API_VERSION_PATCH(v));
}

}  // namespace squall::platforms::vulkan
