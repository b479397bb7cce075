// squall — the CPU-emulation backend's entry point (used by backends/registry.cpp only).
#pragma once

#include <squall/rhi/driver.h>

namespace squall::backends::cpu {

// "cpu": shaders run as the C++ they were translated to at build time. The worker thread count
// is SQUALL_CPU_THREADS (default: the machine's hardware threads).
rhi::backend::BackendEntry entry();

}  // namespace squall::backends::cpu
