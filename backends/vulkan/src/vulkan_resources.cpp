// squall Vulkan backend — buffers, textures (and their cached views), samplers. Their memory
// comes from the context's MemoryAllocator (vulkan_memory.h): ranges of shared blocks.
#include "vulkan_internal.h"

#include <algorithm>

namespace squall::backends::vulkan {

namespace {

// The resource's requirements, with the driver's wish for a dedicated allocation (core 1.1).
MemoryRequest requestFor(VkDevice device, VkBuffer buffer, VkImage image) {
  MemoryRequest r;
  auto dedicated = vkStruct<VkMemoryDedicatedRequirements>(VK_STRUCTURE_TYPE_MEMORY_DEDICATED_REQUIREMENTS);
  auto req = vkStruct<VkMemoryRequirements2>(VK_STRUCTURE_TYPE_MEMORY_REQUIREMENTS_2);
  req.pNext = &dedicated;
  if (buffer) {
    auto info = vkStruct<VkBufferMemoryRequirementsInfo2>(VK_STRUCTURE_TYPE_BUFFER_MEMORY_REQUIREMENTS_INFO_2);
    info.buffer = buffer;
    vkGetBufferMemoryRequirements2(device, &info, &req);
  } else {
    auto info = vkStruct<VkImageMemoryRequirementsInfo2>(VK_STRUCTURE_TYPE_IMAGE_MEMORY_REQUIREMENTS_INFO_2);
    info.image = image;
    vkGetImageMemoryRequirements2(device, &info, &req);
  }
  r.requirements = req.memoryRequirements;
  r.requiresDedicated = dedicated.requiresDedicatedAllocation;
  r.prefersDedicated = dedicated.prefersDedicatedAllocation;
  r.buffer = buffer;
  r.image = image;
  r.tiling = buffer ? Tiling::Linear : Tiling::Optimal;
  return r;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Buffers.

VulkanBuffer::~VulkanBuffer() {
  VkDevice d = ctx->device;
  if (buffer) vkDestroyBuffer(d, buffer, nullptr);
  ctx->memory->free(memory);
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

  MemoryRequest request = requestFor(ctx->device, b->buffer, VK_NULL_HANDLE);
  request.usage = desc.memory;
  request.what = what;
  b->memory = ctx->memory->allocate(request);  // (on a throw, ~VulkanBuffer destroys the buffer)
  b->coherent = b->memory.coherent;
  check(vkBindBufferMemory(ctx->device, b->buffer, b->memory.memory, b->memory.offset), "vkBindBufferMemory", what);
  if (desc.memory != rhi::Memory::Device) b->mapped = b->memory.mapped;
  ctx->name(VK_OBJECT_TYPE_BUFFER, b->buffer, desc.name);
  if (b->memory.dedicated) ctx->name(VK_OBJECT_TYPE_DEVICE_MEMORY, b->memory.memory, desc.name);
  return b;
}

// ---------------------------------------------------------------------------------------------
// Textures.

VulkanTexture::~VulkanTexture() {
  VkDevice d = ctx->device;
  for (const View& v : views) vkDestroyImageView(d, v.view, nullptr);
  if (image) vkDestroyImage(d, image, nullptr);
  ctx->memory->free(memory);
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

  try {
    MemoryRequest request = requestFor(ctx->device, VK_NULL_HANDLE, t->image);
    request.what = what;
    t->memory = ctx->memory->allocate(request);
    check(vkBindImageMemory(ctx->device, t->image, t->memory.memory, t->memory.offset), "vkBindImageMemory", what);
  } catch (...) {
    vkDestroyImage(ctx->device, t->image, nullptr);
    ctx->memory->free(t->memory);
    t->image = VK_NULL_HANDLE;
    t->memory = {};
    throw;
  }
  ctx->name(VK_OBJECT_TYPE_IMAGE, t->image, desc.name);
  if (t->memory.dedicated) ctx->name(VK_OBJECT_TYPE_DEVICE_MEMORY, t->memory.memory, desc.name);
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
