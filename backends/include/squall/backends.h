// squall — creating a device from a backend name.
//
// The backends compiled into this build are listed once, in backends/registry.cpp. Nothing else
// in squall (techniques, tests, CLI) names a backend type.
#pragma once

#include <squall/rhi/device.h>

#include <memory>
#include <string>
#include <vector>

namespace squall {

// Names of the backends built in, in order of preference ("vulkan", "opengl", "cpu").
std::vector<std::string> builtinBackends();

// The platforms a backend can create its context on (DeviceDesc::platform), default first;
// empty when it has no choice. Throws Error for an unknown backend.
std::vector<std::string> backendPlatforms(const std::string& backend);

// Creates a device on the named backend (desc.backend empty: the first that can be created).
// Throws Error listing the backends built in when the name is unknown, and saying why when the
// backend exists but cannot run here (no Vulkan ICD, no GL context...).
std::unique_ptr<rhi::Device> createDevice(const rhi::DeviceDesc& desc = {});

}  // namespace squall
