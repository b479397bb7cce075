// squall Vulkan backend — the Encoder: records one submission into one command buffer.
#include "vulkan_internal.h"

#include <algorithm>
#include <cmath>

namespace squall::backends::vulkan {

namespace {

VulkanBuffer* buf(rb::BufferObject* b) { return static_cast<VulkanBuffer*>(b); }
VulkanTexture* tex(rb::TextureObject* t) { return static_cast<VulkanTexture*>(t); }

// A colour or depth attachment: one mip, one layer (a 2D view of a 3D texture's slice).
VkImageView attachmentView(VulkanTexture* t, uint32_t mip, uint32_t layer) {
  return t->view(VK_IMAGE_VIEW_TYPE_2D, mip, 1, layer, 1);
}

VkAttachmentLoadOp toVk(rhi::LoadOp op) {
  switch (op) {
    case rhi::LoadOp::Clear: return VK_ATTACHMENT_LOAD_OP_CLEAR;
    case rhi::LoadOp::Load: return VK_ATTACHMENT_LOAD_OP_LOAD;
    case rhi::LoadOp::DontCare: return VK_ATTACHMENT_LOAD_OP_DONT_CARE;
  }
  return VK_ATTACHMENT_LOAD_OP_LOAD;
}

VkAttachmentStoreOp toVk(rhi::StoreOp op) {
  return op == rhi::StoreOp::Store ? VK_ATTACHMENT_STORE_OP_STORE : VK_ATTACHMENT_STORE_OP_DONT_CARE;
}

VkClearColorValue clearColor(rhi::Format f, const std::array<float, 4>& c) {
  VkClearColorValue v{};
  const rhi::FormatKind kind = rhi::formatInfo(f).kind;
  for (int i = 0; i < 4; ++i) {
    if (kind == rhi::FormatKind::Uint) {
      const float x = std::isnan(c[i]) ? 0.0f : std::clamp(c[i], 0.0f, 4294967295.0f);
      v.uint32[i] = x >= 4294967295.0f ? 0xFFFFFFFFu : static_cast<uint32_t>(x);
    } else if (kind == rhi::FormatKind::Sint) {
      const float x = std::isnan(c[i]) ? 0.0f : std::clamp(c[i], -2147483648.0f, 2147483520.0f);
      v.int32[i] = static_cast<int32_t>(x);
    } else {
      v.float32[i] = c[i];
    }
  }
  return v;
}

// The view a shader binding sees. The shader's declared dimensionality (from reflection)
// decides the view type, so that e.g. a sampler2D over one layer of an array texture works.
VkImageViewType viewTypeFor(rhi::TextureType shaderType, const VulkanTexture* t, uint32_t& baseLayer,
                            uint32_t& layerCount) {
  using rhi::TextureType;
  if (t->desc.type == TextureType::Tex3D || shaderType == TextureType::Tex3D) {
    baseLayer = 0;
    layerCount = 1;
    return VK_IMAGE_VIEW_TYPE_3D;
  }
  switch (shaderType) {
    case TextureType::Cube:
      layerCount = 6;
      if (baseLayer + 6 > t->arrayLayers) baseLayer = 0;
      return VK_IMAGE_VIEW_TYPE_CUBE;
    case TextureType::Tex2DArray:
      return VK_IMAGE_VIEW_TYPE_2D_ARRAY;
    case TextureType::Tex2D:
    case TextureType::Tex3D:
      break;
  }
  layerCount = 1;
  return VK_IMAGE_VIEW_TYPE_2D;
}

}  // namespace

VulkanEncoder::VulkanEncoder(VulkanDriver* driver, std::unique_ptr<Frame> frame)
    : driver_(driver), ctx_(&driver->context()), frame_(std::move(frame)), cmd_(frame_->cmd) {
  VkCommandBufferBeginInfo bi = vkStruct<VkCommandBufferBeginInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO);
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  check(vkBeginCommandBuffer(cmd_, &bi), "vkBeginCommandBuffer", describeObject("submission", frame_->name));
  if (frame_->timestampCount) vkCmdResetQueryPool(cmd_, frame_->queries, 0, frame_->timestampCount);
}

VulkanEncoder::~VulkanEncoder() {
  if (frame_) driver_->recycle(std::move(frame_));  // dropped without submit
}

std::unique_ptr<Frame> VulkanEncoder::finish() {
  check(vkEndCommandBuffer(cmd_), "vkEndCommandBuffer", describeObject("submission", frame_->name));
  return std::move(frame_);
}

void VulkanEncoder::barrier(const rb::Barrier& b) {
  VkPipelineStageFlags src = 0, dst = 0;
  bufferBarriers_.clear();
  imageBarriers_.clear();
  // Access masks only with a stage that performs them (geometry may be masked off the device).
  auto masks = [&](const rb::Dependency& d, VkAccessFlags& srcAccess, VkAccessFlags& dstAccess) {
    const VkPipelineStageFlags s = toVkPipelineStages(d.srcStages) & ctx_->stageMask;
    const VkPipelineStageFlags t = toVkPipelineStages(d.dstStages) & ctx_->stageMask;
    srcAccess = s ? toVkAccess(d.srcAccess) : 0;
    dstAccess = t ? toVkAccess(d.dstAccess) : 0;
    src |= s;
    dst |= t;
  };
  for (const rb::BufferBarrier& x : b.buffers) {
    VkBufferMemoryBarrier v = vkStruct<VkBufferMemoryBarrier>(VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER);
    masks(x.dependency, v.srcAccessMask, v.dstAccessMask);
    v.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    v.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    v.buffer = buf(x.buffer)->buffer;
    v.offset = 0;
    v.size = VK_WHOLE_SIZE;
    bufferBarriers_.push_back(v);
  }
  for (const rb::TextureBarrier& x : b.textures) {
    const VulkanTexture* t = tex(x.texture);
    VkImageMemoryBarrier v = vkStruct<VkImageMemoryBarrier>(VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER);
    masks(x.dependency, v.srcAccessMask, v.dstAccessMask);
    v.oldLayout = toVk(x.oldLayout);
    v.newLayout = toVk(x.newLayout);
    v.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    v.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    v.image = t->image;
    // A 3D texture's one tracked layer is its whole depth: Vulkan's array layer 0.
    v.subresourceRange = {t->aspect, x.baseMip, x.mipCount, t->desc.type == rhi::TextureType::Tex3D ? 0u : x.baseLayer,
                          t->desc.type == rhi::TextureType::Tex3D ? 1u : x.layerCount};
    imageBarriers_.push_back(v);
  }
  if (!src) src = VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT;
  if (!dst) dst = VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT;
  vkCmdPipelineBarrier(cmd_, src, dst, 0, 0, nullptr, static_cast<uint32_t>(bufferBarriers_.size()),
                       bufferBarriers_.data(), static_cast<uint32_t>(imageBarriers_.size()), imageBarriers_.data());
}

void VulkanEncoder::beginTimedPass(std::string_view name, uint32_t timestampIndex) {
  ctx_->beginLabel(cmd_, name);
  if (timestampIndex < frame_->timestampCount)
    vkCmdWriteTimestamp(cmd_, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, frame_->queries, timestampIndex);
}

void VulkanEncoder::endTimedPass(uint32_t timestampIndex) {
  if (timestampIndex < frame_->timestampCount)
    vkCmdWriteTimestamp(cmd_, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, frame_->queries, timestampIndex);
  ctx_->endLabel(cmd_);
}

void VulkanEncoder::beginRenderPass(const rb::ResolvedRenderPass& pass) {
  std::array<VkRenderingAttachmentInfo, 8> small{};
  std::vector<VkRenderingAttachmentInfo> large;
  VkRenderingAttachmentInfo* colors = small.data();
  if (pass.colors.size() > small.size()) {
    large.resize(pass.colors.size());
    colors = large.data();
  }
  for (size_t i = 0; i < pass.colors.size(); ++i) {
    const rb::ResolvedAttachment& a = pass.colors[i];
    VkRenderingAttachmentInfo& c = colors[i];
    c = vkStruct<VkRenderingAttachmentInfo>(VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO);
    c.imageView = attachmentView(tex(a.texture), a.mip, a.layer);
    c.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    c.loadOp = toVk(a.load);
    c.storeOp = toVk(a.store);
    c.clearValue.color = clearColor(a.format, a.clear);
  }
  VkRenderingAttachmentInfo depth = vkStruct<VkRenderingAttachmentInfo>(VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO);
  if (pass.depth.texture) {
    const rb::ResolvedAttachment& a = pass.depth;
    depth.imageView = attachmentView(tex(a.texture), a.mip, a.layer);
    depth.imageLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
    depth.loadOp = toVk(a.load);
    depth.storeOp = toVk(a.store);
    depth.clearValue.depthStencil = {a.clear[0], 0};
  }
  VkRenderingInfo ri = vkStruct<VkRenderingInfo>(VK_STRUCTURE_TYPE_RENDERING_INFO);
  ri.renderArea = {{0, 0}, {pass.width, pass.height}};
  ri.layerCount = 1;
  ri.colorAttachmentCount = static_cast<uint32_t>(pass.colors.size());
  ri.pColorAttachments = colors;
  ri.pDepthAttachment = pass.depth.texture ? &depth : nullptr;

  renderPassLabel_ = ctx_->debugNames && !pass.name.empty();
  if (renderPassLabel_) ctx_->beginLabel(cmd_, pass.name);
  ctx_->cmdBeginRendering(cmd_, &ri);
  inRenderPass_ = true;

  const VkViewport vp{0.0f, 0.0f, float(pass.width), float(pass.height), 0.0f, 1.0f};
  vkCmdSetViewport(cmd_, 0, 1, &vp);
  const VkRect2D sc{{0, 0}, {pass.width, pass.height}};
  vkCmdSetScissor(cmd_, 0, 1, &sc);
}

void VulkanEncoder::endRenderPass() {
  ctx_->cmdEndRendering(cmd_);
  inRenderPass_ = false;
  if (renderPassLabel_) ctx_->endLabel(cmd_);
  renderPassLabel_ = false;
}

void VulkanEncoder::setPipeline(rb::PipelineObject* pipeline) {
  pipeline_ = static_cast<VulkanPipeline*>(pipeline);
  vkCmdBindPipeline(cmd_, pipeline_->bindPoint, pipeline_->pipeline);
}

void VulkanEncoder::setViewport(const rhi::Viewport& v) {
  const VkViewport vp{v.x, v.y, v.width, v.height, v.minDepth, v.maxDepth};
  vkCmdSetViewport(cmd_, 0, 1, &vp);
}

void VulkanEncoder::setScissor(const rhi::Rect& r) {
  const VkRect2D sc{{r.x, r.y}, {r.width, r.height}};
  vkCmdSetScissor(cmd_, 0, 1, &sc);
}

void VulkanEncoder::setVertexBuffer(uint32_t slot, rb::BufferObject* buffer, uint64_t offset) {
  const VkBuffer b = buf(buffer)->buffer;
  const VkDeviceSize o = offset;
  vkCmdBindVertexBuffers(cmd_, slot, 1, &b, &o);
}

void VulkanEncoder::setIndexBuffer(rb::BufferObject* buffer, rhi::IndexType type, uint64_t offset) {
  vkCmdBindIndexBuffer(cmd_, buf(buffer)->buffer, offset,
                       type == rhi::IndexType::Uint16 ? VK_INDEX_TYPE_UINT16 : VK_INDEX_TYPE_UINT32);
}

VkDescriptorSet VulkanEncoder::allocateSet(VkDescriptorSetLayout layout) {
  Frame& f = *frame_;
  for (;;) {
    bool fresh = false;
    if (f.descriptorPool >= f.descriptorPools.size()) {
      driver_->newDescriptorPool(f);
      fresh = true;
    }
    VkDescriptorSetAllocateInfo ai = vkStruct<VkDescriptorSetAllocateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO);
    ai.descriptorPool = f.descriptorPools[f.descriptorPool];
    ai.descriptorSetCount = 1;
    ai.pSetLayouts = &layout;
    VkDescriptorSet set = VK_NULL_HANDLE;
    const VkResult r = vkAllocateDescriptorSets(ctx_->device, &ai, &set);
    if (r == VK_SUCCESS) return set;
    if ((r == VK_ERROR_OUT_OF_POOL_MEMORY || r == VK_ERROR_FRAGMENTED_POOL) && !fresh) {
      ++f.descriptorPool;  // this pool is full: continue in the next (or a new) one
      continue;
    }
    fail("vkAllocateDescriptorSets", describeObject("pipeline", pipeline_ ? pipeline_->name : ""), r);
  }
}

void VulkanEncoder::setBindings(std::span<const rb::ResolvedBinding> bindings) {
  VulkanPipeline* p = pipeline_;
  if (!p || bindings.empty()) return;
  const size_t n = bindings.size();
  writes_.resize(n);
  bufferInfos_.resize(n);
  imageInfos_.resize(n);

  std::array<VkDescriptorSet, rhi::kMaxBindingSets> sets{};
  const uint32_t setCount = static_cast<uint32_t>(std::min<size_t>(p->setLayouts.size(), sets.size()));

  size_t info = 0;  // index into p->bindings (same order as `bindings` normally)
  for (size_t i = 0; i < n; ++i) {
    const rb::ResolvedBinding& b = bindings[i];
    if (b.set >= setCount) {
      throw Error("binding (set " + std::to_string(b.set) + ", binding " + std::to_string(b.binding) +
                  ") is outside the layout of pipeline '" + p->name + "'");
    }
    if (!sets[b.set]) sets[b.set] = allocateSet(p->setLayouts[b.set]);
    VkWriteDescriptorSet& w = writes_[i];
    w = vkStruct<VkWriteDescriptorSet>(VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET);
    w.dstSet = sets[b.set];
    w.dstBinding = b.binding;
    w.descriptorCount = 1;
    w.descriptorType = toVk(b.type);
    switch (b.type) {
      case rhi::BindingType::UniformBuffer:
      case rhi::BindingType::StorageBuffer: {
        bufferInfos_[i] = {buf(b.buffer)->buffer, b.offset, b.size};
        w.pBufferInfo = &bufferInfos_[i];
        break;
      }
      case rhi::BindingType::SampledTexture:
      case rhi::BindingType::StorageTexture: {
        // The shader's declared texture type, from the pipeline's reflection.
        if (info >= p->bindings.size() || p->bindings[info].set != b.set || p->bindings[info].binding != b.binding) {
          info = 0;
          while (info < p->bindings.size() &&
                 (p->bindings[info].set != b.set || p->bindings[info].binding != b.binding))
            ++info;
        }
        VulkanTexture* t = tex(b.texture);
        const rhi::TextureType shaderType = info < p->bindings.size() ? p->bindings[info].textureType : t->desc.type;
        VkDescriptorImageInfo& ii = imageInfos_[i];
        ii.imageLayout = toVk(b.layout);
        if (b.type == rhi::BindingType::SampledTexture) {
          uint32_t baseLayer = b.range.baseLayer, layerCount = b.range.layerCount;
          const VkImageViewType vt = viewTypeFor(shaderType, t, baseLayer, layerCount);
          ii.imageView = t->view(vt, b.range.baseMip, b.range.mipCount, baseLayer, layerCount);
          ii.sampler = b.sampler ? static_cast<VulkanSampler*>(b.sampler)->sampler : VK_NULL_HANDLE;
        } else {
          uint32_t baseLayer = shaderType == rhi::TextureType::Tex2D ? b.range.baseLayer : 0;
          if (baseLayer >= t->arrayLayers) baseLayer = 0;
          uint32_t layerCount = t->arrayLayers - baseLayer;
          const VkImageViewType vt = viewTypeFor(shaderType, t, baseLayer, layerCount);
          ii.imageView = t->view(vt, b.range.baseMip, 1, baseLayer, layerCount);
          ii.sampler = VK_NULL_HANDLE;
        }
        w.pImageInfo = &ii;
        break;
      }
    }
    ++info;
  }
  vkUpdateDescriptorSets(ctx_->device, static_cast<uint32_t>(n), writes_.data(), 0, nullptr);

  // Bind each contiguous run of sets that have bindings.
  for (uint32_t s = 0; s < setCount;) {
    if (!sets[s]) {
      ++s;
      continue;
    }
    uint32_t e = s;
    while (e < setCount && sets[e]) ++e;
    vkCmdBindDescriptorSets(cmd_, p->bindPoint, p->layout, s, e - s, &sets[s], 0, nullptr);
    s = e;
  }
}

void VulkanEncoder::pushConstants(uint32_t offset, std::span<const std::byte> data) {
  if (!pipeline_ || !pipeline_->pushStages || data.empty()) return;
  vkCmdPushConstants(cmd_, pipeline_->layout, pipeline_->pushStages, offset,
                     static_cast<uint32_t>(data.size()), data.data());
}

void VulkanEncoder::draw(uint32_t vertexCount, uint32_t instanceCount, uint32_t firstVertex,
                         uint32_t firstInstance) {
  vkCmdDraw(cmd_, vertexCount, instanceCount, firstVertex, firstInstance);
}

void VulkanEncoder::drawIndexed(uint32_t indexCount, uint32_t instanceCount, uint32_t firstIndex,
                                int32_t vertexOffset, uint32_t firstInstance) {
  vkCmdDrawIndexed(cmd_, indexCount, instanceCount, firstIndex, vertexOffset, firstInstance);
}

void VulkanEncoder::drawIndirect(rb::BufferObject* args, uint64_t offset, uint32_t drawCount,
                                 uint32_t stride) {
  vkCmdDrawIndirect(cmd_, buf(args)->buffer, offset, drawCount, stride);
}

void VulkanEncoder::drawIndexedIndirect(rb::BufferObject* args, uint64_t offset, uint32_t drawCount,
                                        uint32_t stride) {
  vkCmdDrawIndexedIndirect(cmd_, buf(args)->buffer, offset, drawCount, stride);
}

void VulkanEncoder::dispatch(uint32_t x, uint32_t y, uint32_t z) { vkCmdDispatch(cmd_, x, y, z); }

void VulkanEncoder::dispatchIndirect(rb::BufferObject* args, uint64_t offset) {
  vkCmdDispatchIndirect(cmd_, buf(args)->buffer, offset);
}

void VulkanEncoder::copyBuffer(rb::BufferObject* src, uint64_t srcOffset, rb::BufferObject* dst,
                               uint64_t dstOffset, uint64_t size) {
  const VkBufferCopy r{srcOffset, dstOffset, size};
  vkCmdCopyBuffer(cmd_, buf(src)->buffer, buf(dst)->buffer, 1, &r);
}

namespace {

// Buffer <-> image region; for 3D textures "layers" are z slices.
VkBufferImageCopy bufferImageRegion(const VulkanTexture* t, const rhi::BufferTextureCopy& c) {
  const bool is3D = t->desc.type == rhi::TextureType::Tex3D;
  VkBufferImageCopy r{};
  r.bufferOffset = c.bufferOffset;
  r.bufferRowLength = 0;  // tightly packed
  r.bufferImageHeight = 0;
  r.imageSubresource = {t->aspect, c.mip, is3D ? 0u : c.layer, is3D ? 1u : c.layerCount};
  r.imageOffset = {int32_t(c.x), int32_t(c.y), is3D ? int32_t(c.layer) : 0};
  r.imageExtent = {c.width, c.height, is3D ? c.layerCount : 1u};
  return r;
}

}  // namespace

void VulkanEncoder::copyBufferToTexture(rb::BufferObject* src, rb::TextureObject* dst,
                                        const rhi::BufferTextureCopy& region) {
  VulkanTexture* t = tex(dst);
  const VkBufferImageCopy r = bufferImageRegion(t, region);
  vkCmdCopyBufferToImage(cmd_, buf(src)->buffer, t->image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &r);
}

void VulkanEncoder::copyTextureToBuffer(rb::TextureObject* src, rb::BufferObject* dst,
                                        const rhi::BufferTextureCopy& region) {
  VulkanTexture* t = tex(src);
  const VkBufferImageCopy r = bufferImageRegion(t, region);
  vkCmdCopyImageToBuffer(cmd_, t->image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, buf(dst)->buffer, 1, &r);
}

void VulkanEncoder::copyTexture(rb::TextureObject* srcObj, rb::TextureObject* dstObj,
                                const rhi::TextureCopy& c) {
  VulkanTexture* s = tex(srcObj);
  VulkanTexture* d = tex(dstObj);
  const bool s3 = s->desc.type == rhi::TextureType::Tex3D;
  const bool d3 = d->desc.type == rhi::TextureType::Tex3D;
  const uint32_t layers = std::max(1u, c.layerCount);
  VkImageCopy r{};
  r.srcSubresource = {s->aspect, c.srcMip, s3 ? 0u : c.srcLayer, s3 ? 1u : layers};
  r.dstSubresource = {d->aspect, c.dstMip, d3 ? 0u : c.dstLayer, d3 ? 1u : layers};
  r.srcOffset = {int32_t(c.srcX), int32_t(c.srcY), s3 ? int32_t(c.srcLayer) : 0};
  r.dstOffset = {int32_t(c.dstX), int32_t(c.dstY), d3 ? int32_t(c.dstLayer) : 0};
  // Between a 3D and a 2D (array) image, the 2D side's layers meet the 3D side's slices.
  r.extent = {c.width, c.height, (s3 || d3) ? layers : 1u};
  vkCmdCopyImage(cmd_, s->image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, d->image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                 1, &r);
}

void VulkanEncoder::fillBuffer(rb::BufferObject* dst, uint64_t offset, uint64_t size, uint32_t value) {
  vkCmdFillBuffer(cmd_, buf(dst)->buffer, offset, size, value);
}

}  // namespace squall::backends::vulkan
