// The process's C heap on lavapipe (src/vulkan_host_heap.h): the rule that decides, and the
// effect on a thread other than the main one (where lavapipe replays command buffers): memory
// that thread frees and allocates again, in the pattern of llvmpipe's scenes, is not faulted in
// again.
#include <gtest/gtest.h>
#include <squall/test/device.h>
#include <sys/resource.h>

#include <cstdlib>
#include <cstring>
#include <thread>
#include <vector>

#include "vulkan_host_heap.h"

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define SQUALL_HOST_HEAP_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define SQUALL_HOST_HEAP_SANITIZED 1
#endif
#endif

namespace squall::backends::vulkan {
namespace {

TEST(VulkanHostHeap, OnlyLlvmpipeAndNeverAgainstTheUsersChoice) {
#if defined(__GLIBC__)
  EXPECT_TRUE(decideHostHeap(VK_DRIVER_ID_MESA_LLVMPIPE, nullptr, nullptr).apply);
  EXPECT_TRUE(decideHostHeap(VK_DRIVER_ID_MESA_LLVMPIPE, "1", "glibc.rtld.nns=2").apply);
  EXPECT_FALSE(decideHostHeap(VK_DRIVER_ID_MESA_RADV, nullptr, nullptr).apply);
  EXPECT_FALSE(decideHostHeap(VK_DRIVER_ID_NVIDIA_PROPRIETARY, nullptr, nullptr).apply);
  const HostHeapDecision off = decideHostHeap(VK_DRIVER_ID_MESA_LLVMPIPE, "0", nullptr);
  EXPECT_FALSE(off.apply);
  EXPECT_EQ(off.reason, "SQUALL_VK_HOST_HEAP=0");
  EXPECT_FALSE(decideHostHeap(VK_DRIVER_ID_MESA_LLVMPIPE, nullptr, "glibc.malloc.arena_max=1").apply);
#else
  EXPECT_FALSE(decideHostHeap(VK_DRIVER_ID_MESA_LLVMPIPE, nullptr, nullptr).apply);
#endif
}

// Minor page faults of the calling thread (getrusage(2), RUSAGE_THREAD); unused where the test
// skips (the sanitizers' builds).
[[maybe_unused]] long threadMinorFaults() {
  rusage u{};
  getrusage(RUSAGE_THREAD, &u);
  return u.ru_minflt;
}

TEST(VulkanHostHeap, MemoryFreedOnAnotherThreadIsNotFaultedInAgain) {
#if !defined(__GLIBC__) || defined(SQUALL_HOST_HEAP_SANITIZED)
  GTEST_SKIP() << "glibc's allocator only (the sanitizers replace it)";
#else
  auto device = test::validatedDevice("vulkan");
  const std::string driver = device->info().driver;
  if (driver.find("llvmpipe") == std::string::npos) GTEST_SKIP() << "not llvmpipe: " << driver;

  // The pattern of llvmpipe's binned scenes: 256 blocks of 64 KiB (lp_scene.h, DATA_BLOCK_SIZE)
  // allocated and written, then all freed, once per scene. Without the setting glibc trims the
  // freed 16 MiB from the arena's top (past its trim threshold: 128 KiB, or twice the largest
  // mmap()ed block freed so far) and the next scene faults the 4,096 pages in again; with it
  // they stay in the arena and the next scene faults (nearly) nothing.
  constexpr size_t kBlock = size_t(64) << 10;
  constexpr int kBlocks = 256;
  constexpr long kPages = long(kBlock / 4096) * kBlocks;
  long last = -1;
  std::thread t([&] {
    std::vector<unsigned char*> blocks(kBlocks);
    for (int scene = 0; scene < 3; ++scene) {
      const long before = threadMinorFaults();
      for (auto& b : blocks) {
        b = static_cast<unsigned char*>(std::malloc(kBlock));
        ASSERT_NE(b, nullptr);
        std::memset(b, scene + 1, kBlock);  // touch every page
      }
      last = threadMinorFaults() - before;
      for (auto* b : blocks) std::free(b);
    }
  });
  t.join();
  // A refault is most of the pages; a few may come from the arena's own bookkeeping.
  EXPECT_LT(last, kPages / 8) << "pages faulted in again by the third scene: " << last << " of " << kPages;
#endif
}

}  // namespace
}  // namespace squall::backends::vulkan
