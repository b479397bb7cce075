// squall — the Vulkan backend's native handles, for benchmarks that compare the rhi against raw
// Vulkan on the same instance and device. Techniques and tests never include this.
#pragma once

#include <squall/rhi/driver.h>

#include <vulkan/vulkan.h>

#include <cstdint>

namespace squall::rhi {
class Device;
// Defined by the rhi (declared in driver.h too): the backend driver behind a device.
backend::Driver& driverOf(Device& device);
}  // namespace squall::rhi

namespace squall::backends::vulkan {

struct NativeHandles {
  VkInstance instance;
  VkPhysicalDevice physicalDevice;
  VkDevice device;
  VkQueue queue;  // the one queue squall submits to: externally synchronize with the rhi's use
  uint32_t queueFamily;
};

// Throws squall::Error when the driver is not the Vulkan backend's.
NativeHandles nativeHandles(rhi::backend::Driver& driver);

inline NativeHandles nativeHandles(rhi::Device& device) { return nativeHandles(rhi::driverOf(device)); }

}  // namespace squall::backends::vulkan
