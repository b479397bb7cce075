// The encoder: records a submission as a list of commands (each a closure holding what it
// needs: objects, a snapshot of the bindings), executed in order at submit.
#include <algorithm>
#include <cstring>

#include "cpu_internal.h"

namespace squall::backends::cpu {

namespace {

CpuBuffer& buf(be::BufferObject* b) { return *static_cast<CpuBuffer*>(b); }
CpuTexture& tex(be::TextureObject* t) { return *static_cast<CpuTexture*>(t); }

// Clears one mip/layer of a texture to a colour (float or integer by format).
void clearSlice(CpuTexture& t, uint32_t mip, uint32_t layer, const std::array<float, 4>& c) {
  const TextureData& d = t.data;
  std::vector<std::byte> texel(d.texelBytes);
  if (rhi::isIntegerFormat(d.format))
    squall::cpu::storeTexelUint(d.format, texel.data(), glm::uvec4(glm::ivec4(c[0], c[1], c[2], c[3])));
  else
    squall::cpu::storeTexelFloat(d.format, texel.data(), glm::vec4(c[0], c[1], c[2], c[3]));
  for (uint32_t y = 0; y < d.mipHeight(mip); ++y)
    for (uint32_t x = 0; x < d.mipWidth(mip); ++x) std::memcpy(d.texel(mip, layer, x, y), texel.data(), d.texelBytes);
}

}  // namespace

void CpuEncoder::execute() {
  for (auto& c : commands_) c();
}

Bindings& CpuEncoder::writableBindings() {
  if (bindingsShared_) {
    bindings_ = std::make_shared<Bindings>(*bindings_);
    bindingsShared_ = false;
  }
  return *bindings_;
}

void CpuEncoder::barrier(const be::Barrier&) {
  // Commands run one after another and each waits for its workers: every barrier holds.
}

void CpuEncoder::beginTimedPass(std::string_view, uint32_t i) {
  if (i < timestamps_.size()) commands_.push_back([this, i] { timestamps_[i] = timestampNow(); });
}
void CpuEncoder::endTimedPass(uint32_t i) {
  if (i < timestamps_.size()) commands_.push_back([this, i] { timestamps_[i] = timestampNow(); });
}

void CpuEncoder::beginRenderPass(const be::ResolvedRenderPass& pass) {
  draw_.width = pass.width;
  draw_.height = pass.height;
  draw_.viewport = {0, 0, float(pass.width), float(pass.height), 0, 1};
  draw_.scissor = {0, 0, pass.width, pass.height};
  draw_.colors.clear();
  for (const auto& a : pass.colors) draw_.colors.push_back({a.texture ? &tex(a.texture) : nullptr, a.mip, a.layer});
  draw_.depth = pass.depth.texture ? &tex(pass.depth.texture) : nullptr;
  draw_.depthMip = pass.depth.mip;
  draw_.depthLayer = pass.depth.layer;
  draw_.depthFormat = pass.depth.texture ? tex(pass.depth.texture).data.format : rhi::Format::Undefined;
  for (const auto& a : pass.colors)
    if (a.load == rhi::LoadOp::Clear)
      commands_.push_back([t = &tex(a.texture), a] { clearSlice(*t, a.mip, a.layer, a.clear); });
  if (pass.depth.texture && pass.depth.load == rhi::LoadOp::Clear)
    commands_.push_back([t = &tex(pass.depth.texture), a = pass.depth] { clearSlice(*t, a.mip, a.layer, a.clear); });
}
void CpuEncoder::endRenderPass() {}

void CpuEncoder::setPipeline(be::PipelineObject* pipeline) {
  pipeline_ = static_cast<CpuPipeline*>(pipeline);
  draw_.pipeline = pipeline_;
}
void CpuEncoder::setViewport(const rhi::Viewport& v) { draw_.viewport = v; }
void CpuEncoder::setScissor(const rhi::Rect& r) { draw_.scissor = r; }
void CpuEncoder::setVertexBuffer(uint32_t slot, be::BufferObject* buffer, uint64_t offset) {
  if (slot >= draw_.vertexBuffers.size()) throw Error("cpu backend: vertex buffer slot " + std::to_string(slot));
  draw_.vertexBuffers[slot] = {buffer ? &buf(buffer) : nullptr, offset};
}
void CpuEncoder::setIndexBuffer(be::BufferObject* buffer, rhi::IndexType type, uint64_t offset) {
  draw_.indexBuffer = {buffer ? &buf(buffer) : nullptr, type, offset};
}

void CpuEncoder::setBindings(std::span<const be::ResolvedBinding> bindings) {
  Bindings& b = writableBindings();
  b.buffers = {};
  b.textures = {};
  for (const auto& r : bindings) {
    const uint32_t s = Bindings::slot(r.set, r.binding);
    if (r.buffer) {
      CpuBuffer& cb = buf(r.buffer);
      b.buffers[s] = {cb.memory.data() + r.offset, size_t(r.size), cb.name.c_str()};
    } else if (r.texture) {
      CpuTexture& t = tex(r.texture);
      squall::cpu::TextureBinding& tb = b.textures[s];
      tb.texture = &t.data;
      tb.name = t.name.c_str();
      if (r.sampler) tb.sampler = static_cast<CpuSampler*>(r.sampler)->desc;
      tb.baseMip = r.range.baseMip;
      tb.mipCount = r.type == rhi::BindingType::StorageTexture ? 1 : r.range.mipCount;
      tb.baseLayer = r.range.baseLayer;
      tb.layerCount = r.range.layerCount;
    }
  }
}

void CpuEncoder::pushConstants(uint32_t offset, std::span<const std::byte> data) {
  Bindings& b = writableBindings();
  if (offset + data.size() > sizeof b.pushData) throw Error("cpu backend: push constants beyond 256 bytes");
  std::memcpy(b.pushData + offset, data.data(), data.size());
}

std::shared_ptr<DrawState> CpuEncoder::drawState() {
  auto s = std::make_shared<DrawState>(draw_);
  s->bindings = bindings_;
  bindingsShared_ = true;
  return s;
}

void CpuEncoder::recordDraw(const DrawCall& call) {
  commands_.push_back([this, s = drawState(), call] { runDraw(*s, call); });
}

void CpuEncoder::draw(uint32_t vertexCount, uint32_t instanceCount, uint32_t firstVertex, uint32_t firstInstance) {
  recordDraw({false, vertexCount, instanceCount, firstVertex, firstInstance, 0});
}
void CpuEncoder::drawIndexed(uint32_t indexCount, uint32_t instanceCount, uint32_t firstIndex, int32_t vertexOffset,
                             uint32_t firstInstance) {
  recordDraw({true, indexCount, instanceCount, firstIndex, firstInstance, vertexOffset});
}
void CpuEncoder::drawIndirect(be::BufferObject* args, uint64_t offset, uint32_t drawCount, uint32_t stride) {
  commands_.push_back([this, s = drawState(), a = &buf(args), offset, drawCount, stride] {
    for (uint32_t i = 0; i < drawCount; ++i) {
      rhi::DrawIndirectArgs d;
      std::memcpy(&d, a->memory.data() + offset + uint64_t(i) * stride, sizeof d);
      runDraw(*s, {false, d.vertexCount, d.instanceCount, d.firstVertex, d.firstInstance, 0});
    }
  });
}
void CpuEncoder::drawIndexedIndirect(be::BufferObject* args, uint64_t offset, uint32_t drawCount, uint32_t stride) {
  commands_.push_back([this, s = drawState(), a = &buf(args), offset, drawCount, stride] {
    for (uint32_t i = 0; i < drawCount; ++i) {
      rhi::DrawIndexedIndirectArgs d;
      std::memcpy(&d, a->memory.data() + offset + uint64_t(i) * stride, sizeof d);
      runDraw(*s, {true, d.indexCount, d.instanceCount, d.firstIndex, d.firstInstance, d.vertexOffset});
    }
  });
}

void CpuEncoder::runDispatch(const CpuPipeline& p, const std::shared_ptr<Bindings>& b, glm::uvec3 groups) {
  const uint32_t total = groups.x * groups.y * groups.z;
  if (total == 0) return;
  const ShaderModule& m = *p.cs->module;
  Device& d = device_;
  d.pool.parallelFor(total, [&](uint32_t first, uint32_t count) {
    squall::cpu::runWorkgroups(m, *b, groups, first, count, d.diagnostics);
  });
}

void CpuEncoder::dispatch(uint32_t x, uint32_t y, uint32_t z) {
  bindingsShared_ = true;
  commands_.push_back([this, p = pipeline_, b = bindings_, x, y, z] { runDispatch(*p, b, glm::uvec3(x, y, z)); });
}

void CpuEncoder::dispatchIndirect(be::BufferObject* args, uint64_t offset) {
  bindingsShared_ = true;
  commands_.push_back([this, p = pipeline_, b = bindings_, a = &buf(args), offset] {
    rhi::DispatchIndirectArgs g;
    std::memcpy(&g, a->memory.data() + offset, sizeof g);
    runDispatch(*p, b, glm::uvec3(g.x, g.y, g.z));
  });
}

void CpuEncoder::copyBuffer(be::BufferObject* src, uint64_t srcOffset, be::BufferObject* dst, uint64_t dstOffset,
                            uint64_t size) {
  commands_.push_back([s = &buf(src), d = &buf(dst), srcOffset, dstOffset, size] {
    std::memmove(d->memory.data() + dstOffset, s->memory.data() + srcOffset, size);
  });
}

void CpuEncoder::copyBufferToTexture(be::BufferObject* src, be::TextureObject* dst,
                                     const rhi::BufferTextureCopy& region) {
  commands_.push_back([b = &buf(src), t = &tex(dst), r = region] {
    const TextureData& d = t->data;
    const size_t row = size_t(r.width) * d.texelBytes;
    const std::byte* from = b->memory.data() + r.bufferOffset;
    for (uint32_t l = 0; l < r.layerCount; ++l)
      for (uint32_t y = 0; y < r.height; ++y, from += row) std::memcpy(d.texel(r.mip, r.layer + l, r.x, r.y + y), from, row);
  });
}

void CpuEncoder::copyTextureToBuffer(be::TextureObject* src, be::BufferObject* dst,
                                     const rhi::BufferTextureCopy& region) {
  commands_.push_back([b = &buf(dst), t = &tex(src), r = region] {
    const TextureData& d = t->data;
    const size_t row = size_t(r.width) * d.texelBytes;
    std::byte* to = b->memory.data() + r.bufferOffset;
    for (uint32_t l = 0; l < r.layerCount; ++l)
      for (uint32_t y = 0; y < r.height; ++y, to += row) std::memcpy(to, d.texel(r.mip, r.layer + l, r.x, r.y + y), row);
  });
}

void CpuEncoder::copyTexture(be::TextureObject* src, be::TextureObject* dst, const rhi::TextureCopy& region) {
  commands_.push_back([s = &tex(src), d = &tex(dst), r = region] {
    const size_t row = size_t(r.width) * s->data.texelBytes;
    for (uint32_t l = 0; l < r.layerCount; ++l)
      for (uint32_t y = 0; y < r.height; ++y)
        std::memmove(d->data.texel(r.dstMip, r.dstLayer + l, r.dstX, r.dstY + y),
                     s->data.texel(r.srcMip, r.srcLayer + l, r.srcX, r.srcY + y), row);
  });
}

void CpuEncoder::fillBuffer(be::BufferObject* dst, uint64_t offset, uint64_t size, uint32_t value) {
  commands_.push_back([d = &buf(dst), offset, size, value] {
    std::byte* p = d->memory.data() + offset;
    for (uint64_t i = 0; i + 4 <= size; i += 4) std::memcpy(p + i, &value, 4);
  });
}

}  // namespace squall::backends::cpu
