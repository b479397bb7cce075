// squall Vulkan backend — device memory: resources placed in large VkDeviceMemory blocks.
//
// Why: drivers limit the number of live VkDeviceMemory objects (maxMemoryAllocationCount, 4096
// on many), and vkAllocateMemory is slow on GPUs. So each memory type gets blocks of
// kBlockSize (smaller on small heaps), and a resource takes a range of one:
//   * BlockSpace (no Vulkan in it, unit-tested alone) places ranges inside one block: the
//     resource's alignment, and bufferImageGranularity between a linear resource (buffers)
//     and an optimal-tiling image that would share a granularity page; freed ranges coalesce
//     with their free neighbours.
//   * MemoryAllocator picks the memory type, finds room in a block of that type (a new block
//     when none has room), gives a resource its own VkDeviceMemory when the driver asks for
//     that (VkMemoryDedicatedRequirements) or when it is larger than half a block, maps
//     host-visible blocks once for their life, and frees a block when it empties (keeping one
//     empty block per type, so that create/destroy churn does not reallocate).
// An allocation that cannot be satisfied throws Error naming the resource, its size and
// alignment, the memory type and heap, and what the allocator holds.
#pragma once

#include <squall/rhi/types.h>

#include <vulkan/vulkan.h>

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace squall::backends::vulkan {

// How a resource's memory is laid out, for bufferImageGranularity: buffers (and linear images)
// against optimal-tiling images.
enum class Tiling : uint8_t { Linear, Optimal };

// The ranges of one block: placement arithmetic only.
class BlockSpace {
 public:
  // granularity: bufferImageGranularity (a power of two; 1 when the device has none).
  BlockSpace(uint64_t size, uint64_t granularity);

  // The offset of a new range of `size` bytes (> 0) aligned to `alignment` (a power of two),
  // placed best-fit (the smallest free range it fits, then the lowest offset), or nothing when
  // no free range can hold it.
  std::optional<uint64_t> allocate(uint64_t size, uint64_t alignment, Tiling tiling);
  // Frees the range allocated at `offset` and merges it with free neighbours. Throws Error on an
  // offset that is not the start of an allocated range.
  void free(uint64_t offset);

  uint64_t size() const { return size_; }
  uint64_t usedBytes() const { return used_; }
  bool empty() const { return used_ == 0; }
  size_t allocationCount() const { return count_; }
  size_t freeRangeCount() const;  // after coalescing: 1 for an empty block

 private:
  struct Range {
    uint64_t size = 0;
    bool used = false;
    Tiling tiling = Tiling::Linear;
  };
  uint64_t size_, granularity_;
  uint64_t used_ = 0;
  size_t count_ = 0;
  std::map<uint64_t, Range> ranges_;  // offset -> range; they tile [0, size_) without gaps
};

// What the allocator needs from Vulkan: vkAllocateMemory / vkFreeMemory / vkMapMemory in the
// driver; a fake heap in the tests.
class MemoryBacking {
 public:
  virtual ~MemoryBacking() = default;
  // pNext: a VkMemoryDedicatedAllocateInfo for a dedicated allocation, else null.
  virtual VkResult allocate(uint32_t type, VkDeviceSize size, const void* pNext, VkDeviceMemory* out) = 0;
  virtual void free(VkDeviceMemory memory) = 0;
  virtual VkResult map(VkDeviceMemory memory, void** out) = 0;
};

// One resource's memory.
struct Allocation {
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkDeviceSize offset = 0, size = 0;  // inside memory
  std::byte* mapped = nullptr;        // host-visible types: the range's first byte
  uint32_t type = 0;
  bool coherent = true;
  bool dedicated = false;
  VkDeviceSize memorySize = 0;  // of the whole VkDeviceMemory (for flush/invalidate clamping)
  explicit operator bool() const { return memory != VK_NULL_HANDLE; }
};

struct MemoryRequest {
  VkMemoryRequirements requirements{};
  bool requiresDedicated = false, prefersDedicated = false;  // VkMemoryDedicatedRequirements
  VkBuffer buffer = VK_NULL_HANDLE;  // for a dedicated allocation: the resource it is for
  VkImage image = VK_NULL_HANDLE;
  Tiling tiling = Tiling::Linear;
  rhi::Memory usage = rhi::Memory::Device;
  std::string_view what;  // "texture 'name'": for errors
};

// Counts of what the allocator holds, for `squall bench` and the tests.
struct MemoryStats {
  uint64_t allocations = 0;    // live VkDeviceMemory objects: blocks + dedicated
  uint64_t blocks = 0, blockBytes = 0;
  uint64_t dedicated = 0, dedicatedBytes = 0;
  uint64_t resources = 0, usedBytes = 0;  // resources placed, and their bytes (in blocks and dedicated)
};

class MemoryAllocator {
 public:
  static constexpr VkDeviceSize kBlockSize = VkDeviceSize(64) << 20;

  // maxAllocationSize: VkPhysicalDeviceMaintenance3Properties (0: no limit).
  MemoryAllocator(MemoryBacking& backing, const VkPhysicalDeviceMemoryProperties& props,
                  const VkPhysicalDeviceLimits& limits, VkDeviceSize maxAllocationSize);
  ~MemoryAllocator();  // frees every block (resources must be gone)

  Allocation allocate(const MemoryRequest& request);
  void free(const Allocation& allocation);

  MemoryStats stats() const;
  // The memory type a request gets, or ~0u.
  uint32_t memoryType(uint32_t typeBits, rhi::Memory usage) const;
  VkDeviceSize blockSizeOf(uint32_t type) const;

 private:
  struct Block {
    VkDeviceMemory memory = VK_NULL_HANDLE;
    std::byte* mapped = nullptr;
    BlockSpace space;
  };
  uint64_t liveAllocations() const;  // blocks + dedicated
  // Throws when one more VkDeviceMemory would pass maxMemoryAllocationCount.
  void checkCount(const MemoryRequest& r, uint32_t type, VkDeviceSize size) const;
  [[noreturn]] void failAllocation(const MemoryRequest& r, uint32_t type, VkDeviceSize size, VkResult result,
                                   std::string_view why) const;
  uint32_t findType(uint32_t typeBits, VkMemoryPropertyFlags required, VkMemoryPropertyFlags preferred) const;

  MemoryBacking& backing_;
  VkPhysicalDeviceMemoryProperties props_;
  VkDeviceSize granularity_, atom_, maxAllocationSize_;
  uint32_t maxAllocationCount_;  // VkPhysicalDeviceLimits::maxMemoryAllocationCount (0: none)
  mutable std::mutex mutex_;
  std::vector<std::vector<std::unique_ptr<Block>>> blocks_;  // per memory type
  uint64_t dedicated_ = 0, dedicatedBytes_ = 0, resources_ = 0, usedBytes_ = 0;
};

}  // namespace squall::backends::vulkan
