// squall Vulkan backend — the process's C heap on lavapipe (issue #20).
//
// lavapipe (Mesa's llvmpipe behind Vulkan) replays command buffers on its own queue thread, so
// llvmpipe's per-draw scratch memory (the draw module's shaded vertices, the binned scene's
// 64 KiB data blocks) comes from one of glibc's per-thread arenas. glibc hands the freed top of
// such an arena back to the kernel (madvise(MADV_DONTNEED) past M_TRIM_THRESHOLD) and then
// faults it in again, zeroed, at the next draw: on this machine about 2,000-4,600 page faults
// a frame more than OpenGL on the same llvmpipe, whose draws run on the application's thread.
// Fixed thresholds keep that memory in the process. See the README, "Vulkan against OpenGL on
// the same llvmpipe (issue #20)", for the profile and the measured effect.
#pragma once

#include <vulkan/vulkan.h>

#include <string>

namespace squall::backends::vulkan {

struct HostHeapDecision {
  bool apply = false;
  std::string reason;  // why (not): for `squall devices` and the tests
};

// The rule, without side effects: apply on llvmpipe (VK_DRIVER_ID_MESA_LLVMPIPE) only, unless
// SQUALL_VK_HOST_HEAP=0 (`squallEnv`, the variable's value or null) or the user's GLIBC_TUNABLES
// (`glibcTunables`) already sets a glibc.malloc tunable, or the C library is not glibc.
HostHeapDecision decideHostHeap(VkDriverId driver, const char* squallEnv, const char* glibcTunables);

// The thresholds set (bytes): M_MMAP_THRESHOLD at glibc's largest (DEFAULT_MMAP_THRESHOLD_MAX,
// 32 MiB on 64-bit: allocations below it come from the arenas), M_TRIM_THRESHOLD 256 MiB.
inline constexpr int kHostHeapMmapThreshold = 32 << 20;
inline constexpr int kHostHeapTrimThreshold = 256 << 20;

// Applies the decision for this device's driver once per process (mallopt; later devices
// change nothing) and returns it. Reads SQUALL_VK_HOST_HEAP and GLIBC_TUNABLES.
HostHeapDecision keepHostHeapFor(VkDriverId driver);

}  // namespace squall::backends::vulkan
