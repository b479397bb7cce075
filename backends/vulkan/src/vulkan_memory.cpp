// squall Vulkan backend — device memory blocks and the placement of resources in them.
#include "vulkan_memory.h"

#include <squall/platforms/vulkan_instance.h>

#include <algorithm>
#include <bit>
#include <cstdio>

namespace squall::backends::vulkan {

namespace {

uint64_t alignUp(uint64_t v, uint64_t a) { return (v + a - 1) / a * a; }

std::string mib(uint64_t bytes) {
  char s[32];
  std::snprintf(s, sizeof s, "%.1f MiB", double(bytes) / double(1 << 20));
  return s;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// BlockSpace.

BlockSpace::BlockSpace(uint64_t size, uint64_t granularity)
    : size_(size), granularity_(std::max<uint64_t>(1, granularity)) {
  ranges_[0] = Range{size, false, Tiling::Linear};
}

size_t BlockSpace::freeRangeCount() const {
  return size_t(std::count_if(ranges_.begin(), ranges_.end(), [](const auto& r) { return !r.second.used; }));
}

std::optional<uint64_t> BlockSpace::allocate(uint64_t size, uint64_t alignment, Tiling tiling) {
  if (size == 0 || size > size_) return std::nullopt;
  alignment = std::max<uint64_t>(1, alignment);
  const auto page = [&](uint64_t offset) { return offset / granularity_; };
  auto best = ranges_.end();
  uint64_t bestStart = 0;
  for (auto it = ranges_.begin(); it != ranges_.end(); ++it) {
    const Range& r = it->second;
    if (r.used || r.size < size) continue;
    if (best != ranges_.end() && r.size >= best->second.size) continue;  // not a better fit
    const uint64_t begin = it->first, end = begin + r.size;
    uint64_t start = alignUp(begin, alignment);
    // A used neighbour of the other tiling on the same granularity page: move to the next page
    // (free ranges are coalesced, so a neighbour range is always a used one).
    if (it != ranges_.begin()) {
      const auto& [prevOffset, prev] = *std::prev(it);
      if (prev.tiling != tiling && page(prevOffset + prev.size - 1) == page(start))
        start = alignUp(start, std::max(alignment, granularity_));
    }
    if (start + size > end) continue;
    const auto next = std::next(it);
    if (next != ranges_.end() && next->second.tiling != tiling && page(start + size - 1) == page(next->first))
      continue;
    best = it;
    bestStart = start;
  }
  if (best == ranges_.end()) return std::nullopt;

  const uint64_t begin = best->first, end = begin + best->second.size;
  if (bestStart > begin) best->second.size = bestStart - begin;  // the padding stays free
  else ranges_.erase(best);
  ranges_[bestStart] = Range{size, true, tiling};
  if (bestStart + size < end) ranges_[bestStart + size] = Range{end - bestStart - size, false, Tiling::Linear};
  used_ += size;
  ++count_;
  return bestStart;
}

void BlockSpace::free(uint64_t offset) {
  auto it = ranges_.find(offset);
  if (it == ranges_.end() || !it->second.used)
    throw Error("device memory: no allocation starts at offset " + std::to_string(offset) + " of a " +
                std::to_string(size_) + "-byte block");
  it->second.used = false;
  used_ -= it->second.size;
  --count_;
  auto next = std::next(it);
  if (next != ranges_.end() && !next->second.used) {
    it->second.size += next->second.size;
    ranges_.erase(next);
  }
  if (it != ranges_.begin()) {
    auto prev = std::prev(it);
    if (!prev->second.used) {
      prev->second.size += it->second.size;
      ranges_.erase(it);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// MemoryAllocator.

MemoryAllocator::MemoryAllocator(MemoryBacking& backing, const VkPhysicalDeviceMemoryProperties& props,
                                 const VkPhysicalDeviceLimits& limits, VkDeviceSize maxAllocationSize)
    : backing_(backing),
      props_(props),
      granularity_(std::max<VkDeviceSize>(1, limits.bufferImageGranularity)),
      atom_(std::max<VkDeviceSize>(1, limits.nonCoherentAtomSize)),
      maxAllocationSize_(maxAllocationSize),
      maxAllocationCount_(limits.maxMemoryAllocationCount),
      blocks_(props.memoryTypeCount) {}

uint64_t MemoryAllocator::liveAllocations() const {
  uint64_t n = dedicated_;
  for (const auto& type : blocks_) n += type.size();
  return n;
}

void MemoryAllocator::checkCount(const MemoryRequest& r, uint32_t type, VkDeviceSize size) const {
  if (maxAllocationCount_ && liveAllocations() >= maxAllocationCount_)
    failAllocation(r, type, size, VK_SUCCESS,
                   "the device allows " + std::to_string(maxAllocationCount_) +
                       " live allocations (maxMemoryAllocationCount) and all are in use");
}

MemoryAllocator::~MemoryAllocator() {
  for (auto& type : blocks_)
    for (auto& b : type) backing_.free(b->memory);  // unmaps implicitly
}

VkDeviceSize MemoryAllocator::blockSizeOf(uint32_t type) const {
  const VkDeviceSize heap = props_.memoryHeaps[props_.memoryTypes[type].heapIndex].size;
  VkDeviceSize size = kBlockSize;
  // Small heaps (integrated or BAR memory): an eighth of the heap, as a power of two.
  if (heap && heap / 8 < size) size = std::max<VkDeviceSize>(VkDeviceSize(1) << 20, std::bit_floor(heap / 8));
  if (maxAllocationSize_) size = std::min(size, maxAllocationSize_);
  return size;
}

uint32_t MemoryAllocator::findType(uint32_t typeBits, VkMemoryPropertyFlags required,
                                   VkMemoryPropertyFlags preferred) const {
  uint32_t fallback = ~0u;
  for (uint32_t i = 0; i < props_.memoryTypeCount; ++i) {
    if (!(typeBits & (1u << i))) continue;
    const VkMemoryPropertyFlags f = props_.memoryTypes[i].propertyFlags;
    if ((f & required) != required) continue;
    if ((f & preferred) == preferred) return i;
    if (fallback == ~0u) fallback = i;
  }
  return fallback;
}

uint32_t MemoryAllocator::memoryType(uint32_t typeBits, rhi::Memory usage) const {
  switch (usage) {
    case rhi::Memory::Device:
      return findType(typeBits, 0, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    case rhi::Memory::Upload:
      return findType(typeBits, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT, 0);
    case rhi::Memory::Readback: {
      const uint32_t t = findType(typeBits, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_CACHED_BIT,
                                  VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
      return t != ~0u ? t : findType(typeBits, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT, 0);
    }
  }
  return ~0u;
}

void MemoryAllocator::failAllocation(const MemoryRequest& r, uint32_t type, VkDeviceSize size, VkResult result,
                                     std::string_view why) const {
  const uint32_t heap = props_.memoryTypes[type].heapIndex;
  std::string msg = "device memory for " + std::string(r.what) + ": " + std::to_string(r.requirements.size) +
                    " bytes (alignment " + std::to_string(r.requirements.alignment) + ") in memory type " +
                    std::to_string(type) + " of heap " + std::to_string(heap) + " (" +
                    mib(props_.memoryHeaps[heap].size) + "): " + std::string(why);
  if (result != VK_SUCCESS)
    msg += " (vkAllocateMemory of " + std::to_string(size) + " bytes: " + platforms::vulkan::resultName(result) + ")";
  uint64_t blocks = 0, bytes = 0;
  for (const auto& b : blocks_[type]) {
    ++blocks;
    bytes += b->space.usedBytes();
  }
  msg += "; this type holds " + std::to_string(blocks) + " blocks with " + mib(bytes) + " in use, and " +
         std::to_string(dedicated_) + " dedicated allocations (" + mib(dedicatedBytes_) + ") are live";
  throw Error(msg);
}

Allocation MemoryAllocator::allocate(const MemoryRequest& r) {
  std::lock_guard lock(mutex_);
  const uint32_t type = memoryType(r.requirements.memoryTypeBits, r.usage);
  if (type == ~0u)
    throw Error("device memory for " + std::string(r.what) + ": no memory type of the bits 0x" +
                [&] {
                  char s[16];
                  std::snprintf(s, sizeof s, "%x", r.requirements.memoryTypeBits);
                  return std::string(s);
                }() +
                " suits " +
                (r.usage == rhi::Memory::Device ? "device" : r.usage == rhi::Memory::Upload ? "upload" : "readback") +
                " memory");
  const VkMemoryPropertyFlags flags = props_.memoryTypes[type].propertyFlags;
  const bool hostVisible = flags & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT;
  const bool coherent = flags & VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
  const VkDeviceSize heapSize = props_.memoryHeaps[props_.memoryTypes[type].heapIndex].size;
  // Non-coherent memory is flushed and invalidated in whole atoms: keep neighbours out of ours.
  VkDeviceSize alignment = std::max<VkDeviceSize>(1, r.requirements.alignment);
  VkDeviceSize size = r.requirements.size;
  if (hostVisible && !coherent) {
    alignment = std::max(alignment, atom_);
    size = alignUp(size, atom_);
  }
  if (size == 0) failAllocation(r, type, 0, VK_SUCCESS, "a resource of no bytes");
  if (heapSize && size > heapSize) failAllocation(r, type, size, VK_SUCCESS, "larger than the whole heap");
  if (maxAllocationSize_ && size > maxAllocationSize_)
    failAllocation(r, type, size, VK_SUCCESS,
                   "larger than the device's maxMemoryAllocationSize of " + std::to_string(maxAllocationSize_));

  const VkDeviceSize blockSize = blockSizeOf(type);
  Allocation a;
  a.type = type;
  a.coherent = coherent || !hostVisible;
  a.size = size;

  if (r.requiresDedicated || r.prefersDedicated || size > blockSize / 2) {
    VkMemoryDedicatedAllocateInfo dai = {};
    dai.sType = VK_STRUCTURE_TYPE_MEMORY_DEDICATED_ALLOCATE_INFO;
    dai.buffer = r.buffer;
    dai.image = r.image;
    const bool named = r.requiresDedicated || r.prefersDedicated;
    checkCount(r, type, size);
    VkDeviceMemory mem = VK_NULL_HANDLE;
    const VkResult res = backing_.allocate(type, size, named ? &dai : nullptr, &mem);
    if (res != VK_SUCCESS) failAllocation(r, type, size, res, "the driver refused a dedicated allocation");
    void* p = nullptr;
    if (hostVisible) {
      const VkResult m = backing_.map(mem, &p);
      if (m != VK_SUCCESS) {
        backing_.free(mem);
        failAllocation(r, type, size, m, "vkMapMemory of a dedicated allocation failed");
      }
    }
    a.memory = mem;
    a.mapped = static_cast<std::byte*>(p);
    a.dedicated = true;
    a.memorySize = size;
    ++dedicated_;
    dedicatedBytes_ += size;
    ++resources_;
    usedBytes_ += size;
    return a;
  }

  auto place = [&](Block& b) -> bool {
    const auto offset = b.space.allocate(size, alignment, r.tiling);
    if (!offset) return false;
    a.memory = b.memory;
    a.offset = *offset;
    a.mapped = b.mapped ? b.mapped + *offset : nullptr;
    a.memorySize = b.space.size();
    ++resources_;
    usedBytes_ += size;
    return true;
  };
  for (auto& b : blocks_[type])
    if (place(*b)) return a;

  // No room: a new block (halved while the driver refuses, down to what this resource needs).
  checkCount(r, type, blockSize);
  VkDeviceSize tryBytes = blockSize;
  VkResult res = VK_SUCCESS;
  for (;;) {
    VkDeviceMemory mem = VK_NULL_HANDLE;
    res = backing_.allocate(type, tryBytes, nullptr, &mem);
    if (res == VK_SUCCESS) {
      void* p = nullptr;
      if (hostVisible) {
        const VkResult m = backing_.map(mem, &p);
        if (m != VK_SUCCESS) {
          backing_.free(mem);
          failAllocation(r, type, tryBytes, m, "vkMapMemory of a new block failed");
        }
      }
      auto block = std::make_unique<Block>(Block{mem, static_cast<std::byte*>(p), BlockSpace(tryBytes, granularity_)});
      Block& b = *block;
      blocks_[type].push_back(std::move(block));
      if (!place(b)) failAllocation(r, type, tryBytes, VK_SUCCESS, "it does not fit a new block");  // cannot happen
      return a;
    }
    if (res != VK_ERROR_OUT_OF_DEVICE_MEMORY && res != VK_ERROR_OUT_OF_HOST_MEMORY) break;
    const VkDeviceSize half = tryBytes / 2;
    if (half < alignUp(size, alignment) + alignment) break;
    tryBytes = half;
  }
  failAllocation(r, type, tryBytes, res, "no block has room and a new block could not be allocated");
}

void MemoryAllocator::free(const Allocation& a) {
  if (!a) return;
  std::lock_guard lock(mutex_);
  --resources_;
  usedBytes_ -= a.size;
  if (a.dedicated) {
    backing_.free(a.memory);
    --dedicated_;
    dedicatedBytes_ -= a.size;
    return;
  }
  auto& type = blocks_.at(a.type);
  auto it = std::find_if(type.begin(), type.end(), [&](const auto& b) { return b->memory == a.memory; });
  if (it == type.end()) throw Error("device memory: freeing a range of a block this allocator does not hold");
  (*it)->space.free(a.offset);
  if (!(*it)->space.empty()) return;
  // Keep one empty block per type for the next resource; release the others.
  const bool anotherEmpty = std::any_of(type.begin(), type.end(), [&](const auto& b) {
    return b.get() != it->get() && b->space.empty();
  });
  if (anotherEmpty) {
    backing_.free((*it)->memory);
    type.erase(it);
  }
}

MemoryStats MemoryAllocator::stats() const {
  std::lock_guard lock(mutex_);
  MemoryStats s;
  for (const auto& type : blocks_)
    for (const auto& b : type) {
      ++s.blocks;
      s.blockBytes += b->space.size();
    }
  s.dedicated = dedicated_;
  s.dedicatedBytes = dedicatedBytes_;
  s.allocations = s.blocks + s.dedicated;
  s.resources = resources_;
  s.usedBytes = usedBytes_;
  return s;
}

}  // namespace squall::backends::vulkan
