#pragma once

#include <squall/platforms/vulkan_instance.h>

#include <cstdint>
#include <memory>
#include <vector>

namespace squall::platforms::vulkan {

// The physical device squall runs on among those of `instance` (see
// Instance::choosePhysicalDevice); physical_device.cpp.
PhysicalDevice choosePhysicalDevice(VkInstance instance, uint32_t instanceApi);

std::unique_ptr<Instance> createHeadlessInstance(const InstanceDesc& desc);  // headless_instance.cpp

bool hasExtension(const std::vector<VkExtensionProperties>& list, const char* name);

// A Vulkan struct, zeroed, with its sType.
template <class T>
T vkStruct(VkStructureType type) {
  T t{};
  t.sType = type;
  return t;
}

}  // namespace squall::platforms::vulkan
