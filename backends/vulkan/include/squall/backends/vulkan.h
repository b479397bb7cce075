// squall — the Vulkan backend's entry point (used by backends/registry.cpp only).
#pragma once

#include <squall/rhi/driver.h>

namespace squall::backends::vulkan {

rhi::backend::BackendEntry entry();

}  // namespace squall::backends::vulkan
