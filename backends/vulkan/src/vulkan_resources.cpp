// squall Vulkan backend — buffers, textures (and their cached views), samplers, memory.
//
// Memory: one VkDeviceMemory per buffer or image. That is simple and fine for squall's object
// counts, but note VkPhysicalDeviceLimits::maxMemoryAllocationCount (4096 on some drivers, the
// spec minimum): a scene with thousands of resources would need a sub-allocator here.
#include "vulkan_internal.h"

#include <algorithm>

namespace squall::backends::vulkan {

namespace {

VkDeviceMemory allocate(Context& ctx, const VkMemoryRequirements& req, rhi::Memory memory,
                        std::string_view what, bool& hostVisible, bool& coherent) {
  uint32_t type = ~0u;
  switch (memory) {
    case rhi::Memory::Device:
      type = ctx.findMemoryType(req.memoryTypeBits, 0, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
      break;
    case rhi::Memory::Upload:
      type = ctx.findMemoryType(req.memoryTypeBits,
                                VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT, 0);
      break;
    case rhi::Memory::Readback:
      type = ctx.findMemoryType(req.memoryTypeBits,
                                VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_CACHED_BIT,
                                VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
      if (type == ~0u) type = ctx.findMemoryType(req.memoryTypeBits, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT, 0);
      break;
  }
  if (type == ~0u) throw Error("no suitable Vulkan memory type for " + std::string(what));
  const VkMemoryPropertyFlags flags = ctx.memProps.memoryTypes[type].propertyFlags;
  hostVisible = flags & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT;
  coherent = flags & VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;

  VkMemoryAllocateInfo mai = vkStruct<VkMemoryAllocateInfo>(VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO);
  mai.allocationSize = req.size;
  mai.memoryTypeIndex = type;
  VkDeviceMemory mem = VK_NULL_HANDLE;
  check(vkAllocateMemory(ctx.device, &mai, nullptr, &mem), "vkAllocateMemory", what);
  return mem;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Buffers.

VulkanBuffer::~VulkanBuffer() {
  VkDevice d = ctx->device;
  if (buffer) vkDestroyBuffer(d, buffer, nullptr);
  if (memory) vkFreeMemory(d, memory, nullptr);  // unmaps implicitly
}

std::unique_ptr<rb::BufferObject> createBuffer(const std::shared_ptr<Context>& ctx,
                                               const rhi::BufferDesc& desc) {
  const std::string what = describeObject("buffer", desc.name);
  auto b = std::make_unique<VulkanBuffer>();
  b->ctx = ctx;
  b->name = desc.name;
  b->size = std::max<uint64_t>(desc.size, 4);

  VkBufferCreateInfo bci = vkStruct<VkBufferCreateInfo>(VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO);
  bci.size = b->size;
  bci.usage = VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  if (desc.usage & rhi::kBufferVertex) bci.usage |= VK_BUFFER_USAGE_VERTEX_BUFFER_BIT;
  if (desc.usage & rhi::kBufferIndex) bci.usage |= VK_BUFFER_USAGE_INDEX_BUFFER_BIT;
  if (desc.usage & rhi::kBufferUniform) bci.usage |= VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT;
  if (desc.usage & rhi::kBufferStorage) bci.usage |= VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
  if (desc.usage & rhi::kBufferIndirect) bci.usage |= VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT;
  bci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  check(vkCreateBuffer(ctx->device, &bci, nullptr, &b->buffer), "vkCreateBuffer", what);

  VkMemoryRequirements req{};
  vkGetBufferMemoryRequirements(ctx->device, b->buffer, &req);
  bool hostVisible = false;
  b->memory = allocate(*ctx, req, desc.memory, what, hostVisible, b->coherent);
  b->allocationSize = req.size;
  check(vkBindBufferMemory(ctx->device, b->buffer, b->memory, 0), "vkBindBufferMemory", what);
  if (desc.memory != rhi::Memory::Device && hostVisible) {
    void* p = nullptr;
    check(vkMapMemory(ctx->device, b->memory, 0, VK_WHOLE_SIZE, 0, &p), "vkMapMemory", what);
    b->mapped = static_cast<std::byte*>(p);
  }
  ctx->name(VK_OBJECT_TYPE_BUFFER, b->buffer, desc.name);
  ctx->name(VK_OBJECT_TYPE_DEVICE_MEMORY, b->memory, desc.name);
  return b;
}

// ---------------------------------------------------------------------------------------------
// Textures.

VulkanTexture::~VulkanTexture() {
  {
    std::lock_guard lock(ctx->pendingMutex);
    auto it = std::find(ctx->pendingInit.begin(), ctx->pendingInit.end(), this);
    if (it != ctx->pendingInit.end()) {
      ctx->pendingInit.erase(it);  // never reached the GPU
    } else if (initSerial > ctx->completedSerial.load()) {
      // Its layout transition may still be executing: free it once that submission completed.
      Retired r;
      r.serial = initSerial;
      r.image = image;
      r.memory = memory;
      for (const View& v : views) r.views.push_back(v.view);
      ctx->retired.push_back(std::move(r));
      return;
    }
  }
  VkDevice d = ctx->device;
  for (const View& v : views) vkDestroyImageView(d, v.view, nullptr);
  if (image) vkDestroyImage(d, image, nullptr);
  if (memory) vkFreeMemory(d, memory, nullptr);
}

VkImageView VulkanTexture::view(VkImageViewType type, uint32_t baseMip, uint32_t mipCount,
                                uint32_t baseLayer, uint32_t layerCount) {
  std::lock_guard lock(viewsMutex);
  for (const View& v : views) {
    if (v.type == type && v.baseMip == baseMip && v.mipCount == mipCount && v.baseLayer == baseLayer &&
        v.layerCount == layerCount)
      return v.view;
  }
  VkImageViewCreateInfo vci = vkStruct<VkImageViewCreateInfo>(VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO);
  vci.image = image;
  vci.viewType = type;
  vci.format = format;
  vci.subresourceRange = {aspect, baseMip, mipCount, baseLayer, layerCount};
  // A 2D view of a 3D texture's slice is for attachments only: without
  // VK_EXT_image_2d_view_of_3d it must not carry the image's sampled/storage usage.
  auto usage = vkStruct<VkImageViewUsageCreateInfo>(VK_STRUCTURE_TYPE_IMAGE_VIEW_USAGE_CREATE_INFO);
  if (desc.type == rhi::TextureType::Tex3D &&
      (type == VK_IMAGE_VIEW_TYPE_2D || type == VK_IMAGE_VIEW_TYPE_2D_ARRAY)) {
    usage.usage = rhi::isDepthFormat(desc.format) ? VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT
                                                  : VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT;
    vci.pNext = &usage;
  }
  VkImageView view = VK_NULL_HANDLE;
  check(vkCreateImageView(ctx->device, &vci, nullptr, &view), "vkCreateImageView",
        describeObject("texture", desc.name));
  if (ctx->debugNames && !desc.name.empty()) {
    ctx->name(VK_OBJECT_TYPE_IMAGE_VIEW, view,
              desc.name + ".view[mip " + std::to_string(baseMip) + "+" + std::to_string(mipCount) +
                  ", layer " + std::to_string(baseLayer) + "+" + std::to_string(layerCount) + "]");
  }
  views.push_back({type, baseMip, mipCount, baseLayer, layerCount, view});
  return view;
}

std::unique_ptr<rb::TextureObject> createTexture(const std::shared_ptr<Context>& ctx,
                                                 const rhi::TextureDesc& desc) {
  const std::string what = describeObject("texture", desc.name);
  auto t = std::make_unique<VulkanTexture>();
  t->ctx = ctx;
  t->desc = desc;
  t->format = toVk(desc.format);
  t->aspect = aspectOf(desc.format);
  const bool is3D = desc.type == rhi::TextureType::Tex3D;
  const bool isCube = desc.type == rhi::TextureType::Cube;
  t->arrayLayers = isCube ? 6u : desc.type == rhi::TextureType::Tex2DArray ? std::max(1u, desc.layers) : 1u;
  if (isCube) t->desc.layers = 6;

  VkImageCreateInfo ici = vkStruct<VkImageCreateInfo>(VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO);
  ici.imageType = is3D ? VK_IMAGE_TYPE_3D : VK_IMAGE_TYPE_2D;
  ici.format = t->format;
  ici.extent = {std::max(1u, desc.width), std::max(1u, desc.height), is3D ? std::max(1u, desc.depth) : 1u};
  ici.mipLevels = std::max(1u, desc.mips);
  ici.arrayLayers = t->arrayLayers;
  ici.samples = VK_SAMPLE_COUNT_1_BIT;
  ici.tiling = VK_IMAGE_TILING_OPTIMAL;
  ici.usage = VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
  if (desc.usage & rhi::kTextureSampled) ici.usage |= VK_IMAGE_USAGE_SAMPLED_BIT;
  if (desc.usage & rhi::kTextureStorage) ici.usage |= VK_IMAGE_USAGE_STORAGE_BIT;
  if (desc.usage & rhi::kTextureRenderTarget) {
    ici.usage |= rhi::isDepthFormat(desc.format) ? VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT
                                                 : VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT;
  }
  if (isCube) ici.flags |= VK_IMAGE_CREATE_CUBE_COMPATIBLE_BIT;
  // Rendering into a slice of a 3D texture goes through a 2D view of that slice (core 1.1).
  if (is3D && (desc.usage & rhi::kTextureRenderTarget)) ici.flags |= VK_IMAGE_CREATE_2D_ARRAY_COMPATIBLE_BIT;
  ici.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  ici.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  check(vkCreateImage(ctx->device, &ici, nullptr, &t->image), "vkCreateImage", what);

  VkMemoryRequirements req{};
  vkGetImageMemoryRequirements(ctx->device, t->image, &req);
  bool hostVisible = false, coherent = false;
  try {
    t->memory = allocate(*ctx, req, rhi::Memory::Device, what, hostVisible, coherent);
    check(vkBindImageMemory(ctx->device, t->image, t->memory, 0), "vkBindImageMemory", what);
  } catch (...) {
    vkDestroyImage(ctx->device, t->image, nullptr);
    if (t->memory) vkFreeMemory(ctx->device, t->memory, nullptr);
    t->image = VK_NULL_HANDLE;
    t->memory = VK_NULL_HANDLE;
    throw;
  }
  ctx->name(VK_OBJECT_TYPE_IMAGE, t->image, desc.name);
  ctx->name(VK_OBJECT_TYPE_DEVICE_MEMORY, t->memory, desc.name);
  {
    std::lock_guard lock(ctx->pendingMutex);
    ctx->pendingInit.push_back(t.get());
  }
  return t;
}

// ---------------------------------------------------------------------------------------------
// Samplers.

VulkanSampler::~VulkanSampler() {
  if (sampler) vkDestroySampler(ctx->device, sampler, nullptr);
}

std::unique_ptr<rb::SamplerObject> createSampler(const std::shared_ptr<Context>& ctx,
                                                 const rhi::SamplerDesc& desc) {
  auto s = std::make_unique<VulkanSampler>();
  s->ctx = ctx;
  VkSamplerCreateInfo sci = vkStruct<VkSamplerCreateInfo>(VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO);
  sci.magFilter = toVkFilter(desc.magFilter);
  sci.minFilter = toVkFilter(desc.minFilter);
  sci.mipmapMode = toVkMipmap(desc.mipFilter);
  sci.addressModeU = toVk(desc.addressU);
  sci.addressModeV = toVk(desc.addressV);
  sci.addressModeW = toVk(desc.addressW);
  sci.compareEnable = desc.compare ? VK_TRUE : VK_FALSE;
  sci.compareOp = toVk(desc.compareOp);
  sci.minLod = desc.minLod;
  sci.maxLod = desc.maxLod;
  sci.borderColor = VK_BORDER_COLOR_FLOAT_TRANSPARENT_BLACK;
  check(vkCreateSampler(ctx->device, &sci, nullptr, &s->sampler), "vkCreateSampler",
        describeObject("sampler", desc.name));
  ctx->name(VK_OBJECT_TYPE_SAMPLER, s->sampler, desc.name);
  return s;
}

}  // namespace squall::backends::vulkan
