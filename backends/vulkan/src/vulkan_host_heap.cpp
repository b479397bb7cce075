// squall Vulkan backend — the process's C heap on lavapipe (see vulkan_host_heap.h).
#include "vulkan_host_heap.h"

#include <cstdlib>
#include <mutex>
#include <string_view>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace squall::backends::vulkan {

HostHeapDecision decideHostHeap(VkDriverId driver, const char* squallEnv, const char* glibcTunables) {
#if !defined(__GLIBC__)
  (void)driver;
  (void)squallEnv;
  (void)glibcTunables;
  return {false, "not glibc"};
#else
  if (driver != VK_DRIVER_ID_MESA_LLVMPIPE) return {false, "not llvmpipe"};
  if (squallEnv && std::string_view(squallEnv) == "0") return {false, "SQUALL_VK_HOST_HEAP=0"};
  // glibc's tunables (glibc.malloc.*) are the user's choice: leave them.
  if (glibcTunables && std::string_view(glibcTunables).find("glibc.malloc.") != std::string_view::npos)
    return {false, "GLIBC_TUNABLES sets glibc.malloc"};
  return {true, "llvmpipe: mmap threshold 32 MiB, trim threshold 256 MiB"};
#endif
}

HostHeapDecision keepHostHeapFor(VkDriverId driver) {
  const HostHeapDecision d = decideHostHeap(driver, std::getenv("SQUALL_VK_HOST_HEAP"), std::getenv("GLIBC_TUNABLES"));
#if defined(__GLIBC__)
  if (d.apply) {
    static std::once_flag once;
    std::call_once(once, [] {
      // mallopt(3): setting either threshold also turns off glibc's dynamic adjustment of both
      // (which otherwise lowers them back as soon as a large block is freed). Under ASan and
      // TSan, whose allocators replace malloc, the call changes nothing.
      mallopt(M_MMAP_THRESHOLD, kHostHeapMmapThreshold);
      mallopt(M_TRIM_THRESHOLD, kHostHeapTrimThreshold);
    });
  }
#endif
  return d;
}

}  // namespace squall::backends::vulkan
