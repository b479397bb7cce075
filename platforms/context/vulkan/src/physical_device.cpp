// The choice of the physical device: what squall needs of one, $SQUALL_VULKAN_DEVICE, and the
// preference of discrete over integrated over virtual over CPU devices.
#include <squall/rhi/types.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <string>
#include <vector>

#include "platform_internal.h"

namespace squall::platforms::vulkan {
namespace {

std::vector<VkExtensionProperties> deviceExtensions(VkPhysicalDevice pd) {
  uint32_t n = 0;
  if (vkEnumerateDeviceExtensionProperties(pd, nullptr, &n, nullptr) != VK_SUCCESS) return {};
  std::vector<VkExtensionProperties> list(n);
  if (vkEnumerateDeviceExtensionProperties(pd, nullptr, &n, list.data()) < 0) return {};
  list.resize(n);
  return list;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// What a physical device offers squall; `why` says why it is unusable when it is.
struct Candidate {
  PhysicalDevice device;
  std::string why;
};

Candidate inspect(VkPhysicalDevice pd, uint32_t instanceApi) {
  Candidate cand;
  PhysicalDevice& c = cand.device;
  c.handle = pd;
  vkGetPhysicalDeviceProperties(pd, &c.props);
  c.apiVersion = std::min(instanceApi, c.props.apiVersion);
  if (VK_API_VERSION_MAJOR(c.apiVersion) == 1 && VK_API_VERSION_MINOR(c.apiVersion) < 2) {
    cand.why = "Vulkan " + versionString(c.props.apiVersion) + " < 1.2";
    return cand;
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
    cand.why = "no queue family with both graphics and compute";
    return cand;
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
    cand.why = "no dynamic rendering (Vulkan 1.2 device without VK_KHR_dynamic_rendering)";
    return cand;
  }
  vkGetPhysicalDeviceFeatures2(pd, &f2);
  if (!dyn.dynamicRendering) cand.why = "dynamicRendering feature not supported";
  return cand;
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

}  // namespace

PhysicalDevice choosePhysicalDevice(VkInstance instance, uint32_t instanceApi) {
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
      s += "\n  [" + std::to_string(i) + "] " + cands[i].device.props.deviceName;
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
        if (lower(c.device.props.deviceName).find(lower(want)) != std::string::npos) {
          pick = &c;
          break;
        }
    }
    if (!pick) throw Error("SQUALL_VULKAN_DEVICE='" + want + "' matches no Vulkan device; devices:" + listing());
    if (!pick->why.empty())
      throw Error("SQUALL_VULKAN_DEVICE='" + want + "' selects '" + pick->device.props.deviceName +
                  "', which squall cannot use: " + pick->why);
    return pick->device;
  }

  const Candidate* best = nullptr;
  for (const auto& c : cands) {
    if (!c.why.empty()) continue;
    if (!best || typeRank(c.device.props.deviceType) < typeRank(best->device.props.deviceType)) best = &c;
  }
  if (!best) throw Error("no usable Vulkan device (squall needs Vulkan 1.2 with dynamic rendering):" + listing());
  return best->device;
}

}  // namespace squall::platforms::vulkan
