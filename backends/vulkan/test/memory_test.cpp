// The Vulkan backend's device memory (src/vulkan_memory.h): the placement arithmetic against
// hand-computed offsets, the allocator against a fake heap, and a churn of 100,000 resources on
// the real device.
#include <squall/rhi/driver.h>
#include <squall/test/device.h>

#include "vulkan_memory.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <map>
#include <random>

namespace squall::backends::vulkan {
namespace {

// ---------------------------------------------------------------------------------------------
// BlockSpace: every expected offset below is worked out by hand in the comment beside it.

TEST(BlockSpace, OffsetsAreAlignedAndPaddingIsReused) {
  BlockSpace s(1024, 1);
  EXPECT_EQ(s.allocate(100, 1, Tiling::Linear), 0u);
  // The only free range is [100, 1024): 100 rounded up to 256.
  EXPECT_EQ(s.allocate(10, 256, Tiling::Linear), 256u);
  // Free: [100, 256) (156 bytes, the padding) and [266, 1024) (758): the smaller fits best.
  EXPECT_EQ(s.allocate(50, 4, Tiling::Linear), 100u);
  // Free: [150, 256) and [266, 1024); 8-byte alignment of 150 is 152, and 152 + 100 <= 256.
  EXPECT_EQ(s.allocate(100, 8, Tiling::Linear), 152u);
  EXPECT_EQ(s.usedBytes(), 260u);
  EXPECT_EQ(s.allocationCount(), 4u);
  // 758 bytes are left in one range; 759 do not fit anywhere.
  EXPECT_EQ(s.allocate(759, 1, Tiling::Linear), std::nullopt);
  EXPECT_EQ(s.allocate(758, 2, Tiling::Linear), 266u);
}

TEST(BlockSpace, LinearAndOptimalResourcesNeverShareAGranularityPage) {
  BlockSpace s(4096, 1024);
  EXPECT_EQ(s.allocate(100, 16, Tiling::Linear), 0u);
  // [0, 100) is linear on page 0: an optimal image moves to page 1.
  EXPECT_EQ(s.allocate(100, 16, Tiling::Optimal), 1024u);
  // Best fit is [100, 1024): 112 (16-aligned) after a linear neighbour, ends at 211 on page 0,
  // and the optimal neighbour starts on page 1.
  EXPECT_EQ(s.allocate(100, 16, Tiling::Linear), 112u);
  // [212, 1024) holds 800 bytes from 224, but page 0 has a linear range: 1024 is taken, so it
  // goes after the optimal image at 1024 (ends at 1123): 1136 (16-aligned).
  EXPECT_EQ(s.allocate(800, 16, Tiling::Optimal), 1136u);
}

TEST(BlockSpace, ALinearRangeKeepsOffTheNextOptimalNeighboursPage) {
  BlockSpace s(4096, 1024);
  EXPECT_EQ(s.allocate(512, 512, Tiling::Optimal), 0u);
  EXPECT_EQ(s.allocate(512, 512, Tiling::Optimal), 512u);
  EXPECT_EQ(s.allocate(1024, 512, Tiling::Optimal), 1024u);
  s.free(0);  // free: [0, 512), before the optimal image at 512 on page 0; and [2048, 4096)
  // [0, 256) would fit best, but it shares page 0 with the optimal image at 512: the linear
  // range goes to 2048 (page 2, after the optimal image ending at 2047 on page 1).
  EXPECT_EQ(s.allocate(256, 16, Tiling::Linear), 2048u);
  // An optimal one fits best at 0 (same tiling as its neighbour).
  EXPECT_EQ(s.allocate(256, 16, Tiling::Optimal), 0u);
}

TEST(BlockSpace, FreedRangesCoalesceWithTheirNeighbours) {
  BlockSpace s(1000, 1);
  EXPECT_EQ(s.allocate(100, 1, Tiling::Linear), 0u);
  EXPECT_EQ(s.allocate(100, 1, Tiling::Linear), 100u);
  EXPECT_EQ(s.allocate(100, 1, Tiling::Linear), 200u);
  EXPECT_EQ(s.freeRangeCount(), 1u);  // [300, 1000)
  s.free(100);
  EXPECT_EQ(s.freeRangeCount(), 2u);  // [100, 200), [300, 1000)
  s.free(0);
  EXPECT_EQ(s.freeRangeCount(), 2u);  // [0, 200), [300, 1000)
  EXPECT_EQ(s.allocate(200, 1, Tiling::Linear), 0u);  // the merged range, exactly
  s.free(0);
  s.free(200);
  EXPECT_EQ(s.freeRangeCount(), 1u);
  EXPECT_TRUE(s.empty());
  EXPECT_EQ(s.allocate(1000, 1, Tiling::Linear), 0u);  // the whole block again
}

TEST(BlockSpace, FreeingWhatWasNeverAllocatedIsAnError) {
  BlockSpace s(1000, 1);
  EXPECT_EQ(s.allocate(100, 1, Tiling::Linear), 0u);
  EXPECT_THROW(s.free(50), Error);
  EXPECT_THROW(s.free(100), Error);  // the free range after it
  s.free(0);
  EXPECT_THROW(s.free(0), Error);  // twice
}

// ---------------------------------------------------------------------------------------------
// MemoryAllocator on a fake heap.

class FakeHeap final : public MemoryBacking {
 public:
  explicit FakeHeap(VkDeviceSize capacity) : capacity_(capacity) {}
  VkResult allocate(uint32_t type, VkDeviceSize size, const void* pNext, VkDeviceMemory* out) override {
    if (used_ + size > capacity_) return VK_ERROR_OUT_OF_DEVICE_MEMORY;
    used_ += size;
    ++next_;
    live_[next_] = {type, size, pNext != nullptr};
    *out = reinterpret_cast<VkDeviceMemory>(next_ * 16);
    return VK_SUCCESS;
  }
  void free(VkDeviceMemory m) override {
    auto it = live_.find(reinterpret_cast<uint64_t>(m) / 16);
    ASSERT_NE(it, live_.end()) << "freed twice or never allocated";
    used_ -= it->second.size;
    live_.erase(it);
  }
  VkResult map(VkDeviceMemory, void** out) override {
    *out = &mapped_;  // never written through
    return VK_SUCCESS;
  }
  struct Memory {
    uint32_t type;
    VkDeviceSize size;
    bool dedicatedInfo;
  };
  std::map<uint64_t, Memory> live_;
  VkDeviceSize used_ = 0;

 private:
  VkDeviceSize capacity_;
  uint64_t next_ = 0;
  std::byte mapped_{};
};

// Two memory types on one 1 GiB heap: device-local, and host-visible but not coherent.
struct FakeDevice {
  VkPhysicalDeviceMemoryProperties props{};
  VkPhysicalDeviceLimits limits{};
  FakeDevice() {
    props.memoryHeapCount = 1;
    props.memoryHeaps[0] = {VkDeviceSize(1) << 30, VK_MEMORY_HEAP_DEVICE_LOCAL_BIT};
    props.memoryTypeCount = 2;
    props.memoryTypes[0] = {VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, 0};
    props.memoryTypes[1] = {VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_CACHED_BIT, 0};
    limits.bufferImageGranularity = 1024;
    limits.nonCoherentAtomSize = 256;
  }
};

MemoryRequest request(VkDeviceSize size, VkDeviceSize alignment, rhi::Memory usage = rhi::Memory::Device,
                      std::string_view what = "buffer 'b'") {
  MemoryRequest r;
  r.requirements = {size, alignment, 0x3};
  r.usage = usage;
  r.what = what;
  return r;
}

TEST(MemoryAllocator, SmallResourcesShareOneBlockAndEmptyBlocksAreReleased) {
  FakeDevice dev;
  FakeHeap heap(VkDeviceSize(1) << 30);
  MemoryAllocator a(heap, dev.props, dev.limits, 0);
  ASSERT_EQ(a.blockSizeOf(0), MemoryAllocator::kBlockSize);  // 64 MiB: a 1 GiB heap is not small
  std::vector<Allocation> all;
  // 64 MiB / 256 KiB = 256 resources per block: 600 of them need three blocks.
  for (int i = 0; i < 600; ++i) all.push_back(a.allocate(request(256 << 10, 256)));
  MemoryStats s = a.stats();
  EXPECT_EQ(s.blocks, 3u);
  EXPECT_EQ(s.allocations, 3u);
  EXPECT_EQ(s.dedicated, 0u);
  EXPECT_EQ(s.resources, 600u);
  EXPECT_EQ(s.usedBytes, 600u * (256 << 10));
  EXPECT_EQ(heap.live_.size(), 3u);
  for (int i = 0; i < 600; ++i) EXPECT_EQ(all[i].offset, VkDeviceSize(i % 256) * (256 << 10)) << i;
  for (auto& x : all) a.free(x);
  s = a.stats();
  EXPECT_EQ(s.blocks, 1u);  // one empty block kept for the next resource
  EXPECT_EQ(s.resources, 0u);
  EXPECT_EQ(s.usedBytes, 0u);
  EXPECT_EQ(heap.live_.size(), 1u);
}

TEST(MemoryAllocator, LargeResourcesAndThoseTheDriverAsksForGetTheirOwnMemory) {
  FakeDevice dev;
  FakeHeap heap(VkDeviceSize(1) << 30);
  MemoryAllocator a(heap, dev.props, dev.limits, 0);
  Allocation big = a.allocate(request(MemoryAllocator::kBlockSize / 2 + 1, 256));  // over half a block
  EXPECT_TRUE(big.dedicated);
  EXPECT_EQ(big.offset, 0u);
  EXPECT_FALSE(heap.live_.begin()->second.dedicatedInfo);  // our choice: no dedicated info needed
  MemoryRequest r = request(4096, 256, rhi::Memory::Device, "texture 't'");
  r.prefersDedicated = true;
  Allocation asked = a.allocate(r);
  EXPECT_TRUE(asked.dedicated);
  EXPECT_TRUE(heap.live_.rbegin()->second.dedicatedInfo);  // the driver's: VkMemoryDedicatedAllocateInfo
  EXPECT_EQ(a.stats().dedicated, 2u);
  EXPECT_EQ(a.stats().blocks, 0u);
  a.free(big);
  a.free(asked);
  EXPECT_EQ(a.stats().allocations, 0u);
  EXPECT_TRUE(heap.live_.empty());
}

TEST(MemoryAllocator, NonCoherentRangesAreWholeAtoms) {
  FakeDevice dev;
  FakeHeap heap(VkDeviceSize(1) << 30);
  MemoryAllocator a(heap, dev.props, dev.limits, 0);
  // Type 1 is host-visible, not coherent: 100 bytes become one 256-byte atom, and the next
  // resource starts on the next atom although it only needs 4-byte alignment.
  Allocation x = a.allocate(request(100, 4, rhi::Memory::Readback));
  Allocation y = a.allocate(request(100, 4, rhi::Memory::Readback));
  EXPECT_EQ(x.type, 1u);
  EXPECT_FALSE(x.coherent);
  EXPECT_EQ(x.size, 256u);
  EXPECT_EQ(x.offset, 0u);
  EXPECT_EQ(y.offset, 256u);
  // Device memory keeps the resource's own size and alignment.
  Allocation z = a.allocate(request(100, 4));
  Allocation w = a.allocate(request(100, 4));
  EXPECT_EQ(z.type, 0u);
  EXPECT_EQ(w.offset, 100u);
  for (auto* p : {&x, &y, &z, &w}) a.free(*p);
}

TEST(MemoryAllocator, AnAllocationThatCannotBeSatisfiedIsAnErrorNamingTheResourceAndSizes) {
  FakeDevice dev;
  FakeHeap heap(VkDeviceSize(100) << 20);  // the driver gives out only 100 MiB
  MemoryAllocator a(heap, dev.props, dev.limits, 0);
  try {
    a.allocate(request(VkDeviceSize(2) << 30, 256, rhi::Memory::Device, "texture 'huge'"));
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("texture 'huge'"), std::string::npos) << m;
    EXPECT_NE(m.find("2147483648 bytes"), std::string::npos) << m;
    EXPECT_NE(m.find("larger than the whole heap"), std::string::npos) << m;
    EXPECT_NE(m.find("1024.0 MiB"), std::string::npos) << m;  // the heap's size
  }
  // Fits the heap's size, but the driver has run out: the block is halved down to what the
  // resource needs, and then it is an error saying so.
  Allocation first = a.allocate(request(60 << 20, 256));  // dedicated (over half a block)
  try {
    a.allocate(request(10 << 20, 256, rhi::Memory::Device, "buffer 'late'"));
    // 40 MiB are left: a 64 MiB block is refused, a 32 MiB one is given.
  } catch (const Error& e) {
    ADD_FAILURE() << e.what();
  }
  EXPECT_EQ(heap.live_.rbegin()->second.size, VkDeviceSize(32) << 20);
  try {
    a.allocate(request(30 << 20, 256, rhi::Memory::Device, "buffer 'last'"));
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("buffer 'last'"), std::string::npos) << m;
    EXPECT_NE(m.find(std::to_string(30 << 20) + " bytes (alignment 256)"), std::string::npos) << m;
    EXPECT_NE(m.find("VK_ERROR_OUT_OF_DEVICE_MEMORY"), std::string::npos) << m;
    EXPECT_NE(m.find("1 dedicated allocations (60.0 MiB)"), std::string::npos) << m;
  }
  a.free(first);
}

TEST(MemoryAllocator, TheDevicesAllocationCountLimitIsAnErrorNamingIt) {
  FakeDevice dev;
  dev.limits.maxMemoryAllocationCount = 2;
  FakeHeap heap(VkDeviceSize(1) << 30);
  MemoryAllocator a(heap, dev.props, dev.limits, 0);
  // One block (64 MiB) and one dedicated allocation are the two the device allows.
  Allocation small = a.allocate(request(1 << 20, 256));
  Allocation big = a.allocate(request(40 << 20, 256));
  ASSERT_TRUE(big.dedicated);
  // More resources in the block need no new allocation.
  Allocation more = a.allocate(request(1 << 20, 256));
  EXPECT_EQ(more.memory, small.memory);
  try {
    a.allocate(request(40 << 20, 256, rhi::Memory::Device, "texture 'third'"));
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("texture 'third'"), std::string::npos) << m;
    EXPECT_NE(m.find("allows 2 live allocations (maxMemoryAllocationCount)"), std::string::npos) << m;
  }
  EXPECT_EQ(heap.live_.size(), 2u);
  for (auto* x : {&small, &big, &more}) a.free(*x);
}

// ---------------------------------------------------------------------------------------------
// On the device: 100,000 buffers and textures of mixed sizes created and destroyed, a window
// of them alive at a time, their contents checked now and then (an overlap of two resources'
// memory would show as another resource's bytes).

TEST(VulkanMemory, ChurnOfAHundredThousandResourcesStaysInAFewAllocations) {
  auto device = test::validatedDevice("vulkan");
  rhi::backend::Driver& driver = rhi::driverOf(*device);
  // The bound: 64 live resources of at most 1 MiB (buffers) or 512 KiB with mips (textures)
  // fit two 64 MiB blocks; four leaves room for fragmentation. Far under the 4096 some
  // drivers allow, and under the 100,000 a resource per allocation would need.
  constexpr uint64_t kBound = 4;
  constexpr int kResources = 100000, kWindow = 64, kCheckEvery = 10000;
  std::mt19937 rng(20);
  struct Live {
    bool texture;
    rhi::Buffer buffer;
    rhi::Texture tex;
    uint32_t id;
  };
  std::vector<Live> live;
  uint64_t most = 0;
  auto destroyOne = [&](size_t i) {
    if (live[i].texture) device->destroy(live[i].tex);
    else device->destroy(live[i].buffer);
    live[i] = live.back();
    live.pop_back();
  };
  for (int n = 0; n < kResources; ++n) {
    Live l{};
    l.id = uint32_t(n);
    l.texture = n % 2 == 1;
    if (l.texture) {
      const uint32_t side = 4u << (rng() % 7);  // 4 .. 256 texels
      l.tex = device->createTexture({.format = rng() % 2 ? rhi::Format::RGBA8Unorm : rhi::Format::R32F,
                                     .width = side,
                                     .height = side / uint32_t(1 + rng() % 2),
                                     .mips = 1 + uint32_t(rng() % 3),
                                     .usage = rhi::kTextureSampled,
                                     .name = "churn texture " + std::to_string(n)});
    } else {
      const uint64_t size = 16ull << (rng() % 17);  // 16 B .. 1 MiB
      l.buffer = device->createBuffer({.size = size, .usage = rhi::kBufferStorage, .name = "churn buffer " + std::to_string(n)});
    }
    live.push_back(l);
    most = std::max(most, driver.memoryReport().allocations);
    if (live.size() > kWindow) destroyOne(rng() % live.size());

    if (n % kCheckEvery == kCheckEvery - 1) {
      // Every live buffer filled with its own id, then all read back.
      auto cmd = device->commands("churn fill");
      for (const Live& x : live)
        if (!x.texture) cmd.fillBuffer(x.buffer, 0, rhi::kWholeSize, x.id);
      device->wait(device->submit(std::move(cmd)));
      for (const Live& x : live) {
        if (x.texture) continue;
        const auto bytes = device->readBuffer(x.buffer);
        for (size_t i = 0; i + 4 <= bytes.size(); i += 4) {
          uint32_t v;
          std::memcpy(&v, bytes.data() + i, 4);
          ASSERT_EQ(v, x.id) << "buffer " << x.id << " byte " << i << " holds another resource's value";
        }
      }
    }
  }
  EXPECT_LE(most, kBound) << "live VkDeviceMemory allocations over the churn";
  RecordProperty("most_live_allocations", std::to_string(most));
  std::printf("at most %llu live VkDeviceMemory allocations for %d resources\n", (unsigned long long)most, kResources);
  const auto during = driver.memoryReport();
  EXPECT_EQ(during.resources, live.size());
  while (!live.empty()) destroyOne(live.size() - 1);
  device->waitIdle();
  const auto after = driver.memoryReport();
  EXPECT_TRUE(after.managed);
  EXPECT_EQ(after.resources, 0u);
  EXPECT_EQ(after.usedBytes, 0u);
  EXPECT_EQ(after.dedicated, 0u);
  EXPECT_LE(after.blocks, 1u);  // one empty block kept (one memory type on lavapipe)
}

}  // namespace
}  // namespace squall::backends::vulkan
