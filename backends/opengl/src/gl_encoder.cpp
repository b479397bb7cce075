// The Encoder: GL executes in order, so each call is made as the rhi hands it over (the rhi
// calls an encoder at submit time, in recording order); Driver::submit adds the fence.
#include <squall/rhi/types.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "gl_internal.h"

namespace squall::backends::opengl {

namespace {

const void* offsetPtr(uint64_t offset) { return reinterpret_cast<const void*>(static_cast<uintptr_t>(offset)); }
void* offsetPtrMut(uint64_t offset) { return reinterpret_cast<void*>(static_cast<uintptr_t>(offset)); }

GLBuffer* buf(rb::BufferObject* b) { return static_cast<GLBuffer*>(b); }
GLTexture* tex(rb::TextureObject* t) { return static_cast<GLTexture*>(t); }

// glMemoryBarrier bits that make incoherent (shader) writes visible to the given accesses.
GLbitfield memoryBarrierBits(uint32_t dstAccess) {
  GLbitfield bits = 0;
  if (dstAccess & rb::kAccessIndirectRead) bits |= GL_COMMAND_BARRIER_BIT;
  if (dstAccess & rb::kAccessIndexRead) bits |= GL_ELEMENT_ARRAY_BARRIER_BIT;
  if (dstAccess & rb::kAccessVertexRead) bits |= GL_VERTEX_ATTRIB_ARRAY_BARRIER_BIT;
  if (dstAccess & rb::kAccessUniformRead) bits |= GL_UNIFORM_BARRIER_BIT;
  if (dstAccess & rb::kAccessShaderRead)
    bits |= GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT;
  if (dstAccess & rb::kAccessShaderWrite) bits |= GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT;
  if (dstAccess & (rb::kAccessColorRead | rb::kAccessColorWrite | rb::kAccessDepthRead | rb::kAccessDepthWrite))
    bits |= GL_FRAMEBUFFER_BARRIER_BIT;
  if (dstAccess & (rb::kAccessTransferRead | rb::kAccessTransferWrite))
    bits |= GL_PIXEL_BUFFER_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT;
  if (dstAccess & (rb::kAccessHostRead | rb::kAccessHostWrite)) bits |= GL_CLIENT_MAPPED_BUFFER_BARRIER_BIT;
  return bits;
}

// Reads a whole mip level of one GL image (2D, a cube face, or all layers/slices) to the host.
std::vector<std::byte> readLevel(const GL& gl, GLTexture& t, uint32_t mip, uint32_t face) {
  const uint32_t bpp = rhi::formatInfo(t.desc.format).bytesPerTexel;
  const rb::MipSize size = rb::mipSize(t.desc, mip);
  const uint32_t depth = t.desc.type == rhi::TextureType::Tex2DArray ? t.desc.layers : size.depth;
  std::vector<std::byte> out(size_t(size.width) * size.height * depth * bpp);
  const GLenum target = t.desc.type == rhi::TextureType::Cube ? GL_TEXTURE_CUBE_MAP_POSITIVE_X + face : t.target;
  gl.BindTexture(t.target, t.id);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl.GetTexImage(target, GLint(mip), t.fmt.format, t.fmt.type, out.data());
  return out;
}

// The region (x, y, w, h, layers from `layer`) of a level read with readLevel, tightly packed.
void extract(const GLTexture& t, uint32_t mip, const std::vector<std::byte>& level, uint32_t x, uint32_t y,
             uint32_t w, uint32_t h, uint32_t layer, std::byte* out) {
  const size_t bpp = rhi::formatInfo(t.desc.format).bytesPerTexel;
  const rb::MipSize size = rb::mipSize(t.desc, mip);
  const size_t rowBytes = size_t(size.width) * bpp, slice = rowBytes * size.height;
  for (uint32_t r = 0; r < h; ++r)
    std::memcpy(out + size_t(r) * w * bpp, level.data() + layer * slice + (y + r) * rowBytes + x * bpp, w * bpp);
}

void uploadRegion(const GL& gl, GLTexture& t, uint32_t mip, uint32_t x, uint32_t y, uint32_t layer, uint32_t w,
                  uint32_t h, uint32_t layers, const void* data) {
  const size_t slice = size_t(w) * h * rhi::formatInfo(t.desc.format).bytesPerTexel;
  gl.BindTexture(t.target, t.id);
  gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
  switch (t.desc.type) {
    case rhi::TextureType::Tex2D:
      gl.TexSubImage2D(GL_TEXTURE_2D, GLint(mip), GLint(x), GLint(y), GLsizei(w), GLsizei(h), t.fmt.format, t.fmt.type,
                       data);
      break;
    case rhi::TextureType::Cube:
      for (uint32_t i = 0; i < layers; ++i)
        gl.TexSubImage2D(GL_TEXTURE_CUBE_MAP_POSITIVE_X + layer + i, GLint(mip), GLint(x), GLint(y), GLsizei(w),
                         GLsizei(h), t.fmt.format, t.fmt.type, static_cast<const std::byte*>(data) + i * slice);
      break;
    case rhi::TextureType::Tex2DArray:
    case rhi::TextureType::Tex3D:
      gl.TexSubImage3D(t.target, GLint(mip), GLint(x), GLint(y), GLint(layer), GLsizei(w), GLsizei(h),
                       GLsizei(layers), t.fmt.format, t.fmt.type, data);
      break;
  }
}

}  // namespace

GLEncoder::GLEncoder(GLDriver* driver, std::unique_ptr<Frame> frame)
    : driver_(driver), ctx_(&driver->context()), gl_(driver->context().gl), frame_(std::move(frame)) {
  ctx_->current();
  gl_.BindVertexArray(ctx_->vao);
}

GLEncoder::~GLEncoder() {
  if (fbo_) {
    gl_.BindFramebuffer(GL_FRAMEBUFFER, 0);
    gl_.DeleteFramebuffers(1, &fbo_);
  }
  if (frame_) {  // never submitted
    if (!frame_->queries.empty()) gl_.DeleteQueries(GLsizei(frame_->queries.size()), frame_->queries.data());
  }
}

std::unique_ptr<Frame> GLEncoder::finish() { return std::move(frame_); }

void GLEncoder::barrier(const rb::Barrier& b) {
  // GL orders everything except incoherent writes (storage buffers and images from shaders), and
  // has no layouts: each resource that a shader wrote adds the bits of how it is used next, a
  // buffer's as a buffer, a texture's as a texture.
  if (!ctx_->gl45) return;
  constexpr GLbitfield kBufferBits = GL_COMMAND_BARRIER_BIT | GL_ELEMENT_ARRAY_BARRIER_BIT |
                                     GL_VERTEX_ATTRIB_ARRAY_BARRIER_BIT | GL_UNIFORM_BARRIER_BIT |
                                     GL_SHADER_STORAGE_BARRIER_BIT | GL_PIXEL_BUFFER_BARRIER_BIT |
                                     GL_BUFFER_UPDATE_BARRIER_BIT | GL_CLIENT_MAPPED_BUFFER_BARRIER_BIT;
  constexpr GLbitfield kTextureBits = GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT |
                                      GL_FRAMEBUFFER_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT |
                                      GL_PIXEL_BUFFER_BARRIER_BIT;
  GLbitfield bits = 0;
  for (const rb::BufferBarrier& x : b.buffers)
    if (x.dependency.srcAccess & rb::kAccessShaderWrite) bits |= memoryBarrierBits(x.dependency.dstAccess) & kBufferBits;
  for (const rb::TextureBarrier& x : b.textures)
    if (x.dependency.srcAccess & rb::kAccessShaderWrite)
      bits |= memoryBarrierBits(x.dependency.dstAccess) & kTextureBits;
  if (bits) gl_.MemoryBarrier(bits);
}

void GLEncoder::beginTimedPass(std::string_view name, uint32_t timestampIndex) {
  if (ctx_->debugNames && gl_.PushDebugGroup) {
    gl_.PushDebugGroup(GL_DEBUG_SOURCE_APPLICATION, 0, GLsizei(name.size()), name.data());
    renderPassGroup_ = true;
  }
  if (timestampIndex < frame_->queries.size()) {
    gl_.QueryCounter(frame_->queries[timestampIndex], GL_TIMESTAMP);
    frame_->written[timestampIndex] = true;
  }
}

void GLEncoder::endTimedPass(uint32_t timestampIndex) {
  if (timestampIndex < frame_->queries.size()) {
    gl_.QueryCounter(frame_->queries[timestampIndex], GL_TIMESTAMP);
    frame_->written[timestampIndex] = true;
  }
  if (renderPassGroup_) {
    gl_.PopDebugGroup();
    renderPassGroup_ = false;
  }
}

void GLEncoder::beginRenderPass(const rb::ResolvedRenderPass& pass) {
  gl_.GenFramebuffers(1, &fbo_);
  gl_.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
  auto attach = [&](const rb::ResolvedAttachment& a, GLenum point) {
    GLTexture* t = tex(a.texture);
    switch (t->desc.type) {
      case rhi::TextureType::Tex2D:
        gl_.FramebufferTexture2D(GL_FRAMEBUFFER, point, GL_TEXTURE_2D, t->id, GLint(a.mip));
        break;
      case rhi::TextureType::Cube:
        gl_.FramebufferTexture2D(GL_FRAMEBUFFER, point, GL_TEXTURE_CUBE_MAP_POSITIVE_X + a.layer, t->id, GLint(a.mip));
        break;
      default:
        gl_.FramebufferTextureLayer(GL_FRAMEBUFFER, point, t->id, GLint(a.mip), GLint(a.layer));
        break;
    }
  };
  std::vector<GLenum> drawBuffers;
  for (size_t i = 0; i < pass.colors.size(); ++i) {
    attach(pass.colors[i], GLenum(GL_COLOR_ATTACHMENT0 + i));
    drawBuffers.push_back(GLenum(GL_COLOR_ATTACHMENT0 + i));
  }
  if (pass.depth.texture) attach(pass.depth, GL_DEPTH_ATTACHMENT);
  if (drawBuffers.empty()) drawBuffers.push_back(GL_NONE);
  gl_.DrawBuffers(GLsizei(drawBuffers.size()), drawBuffers.data());
  const GLenum status = gl_.CheckFramebufferStatus(GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    gl_.BindFramebuffer(GL_FRAMEBUFFER, 0);
    gl_.DeleteFramebuffers(1, &fbo_);
    fbo_ = 0;
    ctx_->clearErrors();
    char hex[16];
    std::snprintf(hex, sizeof hex, "0x%04x", status);
    throw Error("render pass '" + std::string(pass.name) + "': the GL framebuffer of its attachments is incomplete (" +
                hex + ")");
  }
  pass_.colors = pass.colors;
  pass_.depth = pass.depth;

  // Clears ignore the scissor in Vulkan and write every channel.
  gl_.Disable(GL_SCISSOR_TEST);
  for (size_t i = 0; i < pass.colors.size(); ++i) {
    const auto& a = pass.colors[i];
    if (a.load != rhi::LoadOp::Clear) continue;
    const auto di = GLint(i);
    gl_.ColorMaski(GLuint(i), GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    const rhi::FormatKind kind = rhi::formatInfo(a.format).kind;
    if (kind == rhi::FormatKind::Uint) {
      GLuint v[4];
      for (int c = 0; c < 4; ++c) v[c] = GLuint(std::llround(std::max(0.0f, a.clear[c])));
      gl_.ClearBufferuiv(GL_COLOR, di, v);
    } else if (kind == rhi::FormatKind::Sint) {
      GLint v[4];
      for (int c = 0; c < 4; ++c) v[c] = GLint(std::llround(a.clear[c]));
      gl_.ClearBufferiv(GL_COLOR, di, v);
    } else {
      gl_.ClearBufferfv(GL_COLOR, di, a.clear.data());
    }
  }
  if (pass.depth.texture && pass.depth.load == rhi::LoadOp::Clear) {
    gl_.DepthMask(GL_TRUE);
    const GLfloat d = pass.depth.clear[0];
    gl_.ClearBufferfv(GL_DEPTH, 0, &d);
  }
  gl_.Enable(GL_SCISSOR_TEST);
  stateDirty_ = true;
  setViewport({0, 0, float(pass.width), float(pass.height), 0, 1});
  setScissor({0, 0, pass.width, pass.height});
}

void GLEncoder::endRenderPass() {
  if (ctx_->gl45) {
    std::vector<GLenum> discard;
    for (size_t i = 0; i < pass_.colors.size(); ++i)
      if (pass_.colors[i].store == rhi::StoreOp::DontCare) discard.push_back(GLenum(GL_COLOR_ATTACHMENT0 + i));
    if (pass_.depth.texture && pass_.depth.store == rhi::StoreOp::DontCare) discard.push_back(GL_DEPTH_ATTACHMENT);
    if (!discard.empty()) gl_.InvalidateFramebuffer(GL_FRAMEBUFFER, GLsizei(discard.size()), discard.data());
  }
  gl_.BindFramebuffer(GL_FRAMEBUFFER, 0);
  gl_.DeleteFramebuffers(1, &fbo_);
  fbo_ = 0;
  pass_.colors.clear();
  pass_.depth = {};
}

void GLEncoder::setPipeline(rb::PipelineObject* pipeline) {
  pipeline_ = static_cast<GLPipeline*>(pipeline);
  gl_.UseProgram(pipeline_->program);
  stateDirty_ = true;
  verticesDirty_ = true;
  pushDirty_ = true;
}

void GLEncoder::setViewport(const rhi::Viewport& v) {
  // Framebuffer row 0 is GL's window y = 0: the viewport needs no flip (gl_internal.h).
  if (gl_.ViewportIndexedf)
    gl_.ViewportIndexedf(0, v.x, v.y, v.width, v.height);
  else
    gl_.Viewport(GLint(std::lround(v.x)), GLint(std::lround(v.y)), GLsizei(std::lround(v.width)),
                 GLsizei(std::lround(v.height)));
  gl_.DepthRange(v.minDepth, v.maxDepth);
}

void GLEncoder::setScissor(const rhi::Rect& r) { gl_.Scissor(r.x, r.y, GLsizei(r.width), GLsizei(r.height)); }

void GLEncoder::setVertexBuffer(uint32_t slot, rb::BufferObject* buffer, uint64_t offset) {
  if (slot >= vertexBuffers_.size()) throw Error("OpenGL backend: vertex buffer slot " + std::to_string(slot) + " out of range");
  vertexBuffers_[slot] = {buf(buffer), offset};
  verticesDirty_ = true;
}

void GLEncoder::setIndexBuffer(rb::BufferObject* buffer, rhi::IndexType type, uint64_t offset) {
  indexBuffer_ = buf(buffer);
  indexType_ = type == rhi::IndexType::Uint16 ? GL_UNSIGNED_SHORT : GL_UNSIGNED_INT;
  indexOffset_ = offset;
  gl_.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, indexBuffer_->id);  // vertex array state
}

void GLEncoder::setBindings(std::span<const rb::ResolvedBinding> bindings) {
  if (!pipeline_) return;
  const auto& slots = pipeline_->slots;
  for (size_t i = 0; i < bindings.size(); ++i) {
    const auto& b = bindings[i];
    const GLSlot* slot = i < slots.size() && slots[i].set == b.set && slots[i].binding == b.binding ? &slots[i] : nullptr;
    if (!slot) {
      auto it = std::find_if(slots.begin(), slots.end(),
                             [&](const GLSlot& s) { return s.set == b.set && s.binding == b.binding; });
      if (it == slots.end()) continue;
      slot = &*it;
    }
    switch (b.type) {
      case rhi::BindingType::UniformBuffer:
        gl_.BindBufferRange(GL_UNIFORM_BUFFER, slot->index, buf(b.buffer)->id, GLintptr(b.offset), GLsizeiptr(b.size));
        break;
      case rhi::BindingType::StorageBuffer:
        gl_.BindBufferRange(GL_SHADER_STORAGE_BUFFER, slot->index, buf(b.buffer)->id, GLintptr(b.offset),
                            GLsizeiptr(b.size));
        break;
      case rhi::BindingType::SampledTexture: {
        GLTexture* t = tex(b.texture);
        gl_.ActiveTexture(GL_TEXTURE0 + slot->index);
        gl_.BindSampler(slot->index, b.sampler ? static_cast<GLSampler*>(b.sampler)->id : 0);
        if (t->desc.type == rhi::TextureType::Tex2DArray && (b.range.baseLayer != 0 || b.range.layerCount != t->layers())) {
          // A sub-range of an array's layers (cube and 3D textures are sampled whole): a view,
          // which the rhi allows only where the caps say so.
          const std::array<uint32_t, 4> key{b.range.baseMip, b.range.mipCount, b.range.baseLayer, b.range.layerCount};
          auto [it, added] = t->layerViews.try_emplace(key, 0);
          if (added) {
            gl_.GenTextures(1, &it->second);
            gl_.TextureView(it->second, t->target, t->id, t->fmt.internal, key[0], key[1], key[2], key[3]);
          }
          gl_.BindTexture(t->target, it->second);
          break;
        }
        gl_.BindTexture(t->target, t->id);
        // The mip range of the binding: the texture's base/max level (GL 3.3 has no views).
        const auto base = GLint(b.range.baseMip), max = GLint(b.range.baseMip + b.range.mipCount) - 1;
        if (base != t->baseLevel) gl_.TexParameteri(t->target, GL_TEXTURE_BASE_LEVEL, t->baseLevel = base);
        if (max != t->maxLevel) gl_.TexParameteri(t->target, GL_TEXTURE_MAX_LEVEL, t->maxLevel = max);
        break;
      }
      case rhi::BindingType::StorageTexture: {
        GLTexture* t = tex(b.texture);
        const bool layered = t->desc.type != rhi::TextureType::Tex2D;
        gl_.BindImageTexture(slot->index, t->id, GLint(b.range.baseMip), layered ? GL_TRUE : GL_FALSE, 0, GL_READ_WRITE,
                             t->fmt.internal);
        break;
      }
    }
  }
}

void GLEncoder::pushConstants(uint32_t offset, std::span<const std::byte> data) {
  if (offset + data.size() > push_.size()) throw Error("OpenGL backend: push constants beyond 256 bytes");
  std::memcpy(push_.data() + offset, data.data(), data.size());
  pushDirty_ = true;
}

void GLEncoder::uploadPushConstants() {
  if (!pushDirty_ || !pipeline_ || pipeline_->pushBlockSize == 0) return;
  const uint32_t size = std::min<uint32_t>(pipeline_->pushBlockSize, uint32_t(push_.size()));
  const uint64_t off = driver_->allocatePush(size);
  gl_.BindBuffer(GL_COPY_WRITE_BUFFER, driver_->pushRing());
  gl_.BufferSubData(GL_COPY_WRITE_BUFFER, GLintptr(off), GLsizeiptr(size), push_.data());
  gl_.BindBufferRange(GL_UNIFORM_BUFFER, kPushConstantBinding, driver_->pushRing(), GLintptr(off),
                      GLsizeiptr(pipeline_->pushBlockSize));
  pushDirty_ = false;
}

void GLEncoder::applyPipelineState() {
  const rhi::GraphicsPipelineDesc& d = pipeline_->desc;
  if (d.cull == rhi::CullMode::None) {
    gl_.Disable(GL_CULL_FACE);
  } else {
    gl_.Enable(GL_CULL_FACE);
    gl_.CullFace(d.cull == rhi::CullMode::Front ? GL_FRONT : GL_BACK);
  }
  // Vulkan's counter-clockwise is GL's clockwise here (see gl_internal.h).
  gl_.FrontFace(d.frontFace == rhi::FrontFace::CounterClockwise ? GL_CW : GL_CCW);
  if (d.depth.format != rhi::Format::Undefined && d.depth.test) {
    gl_.Enable(GL_DEPTH_TEST);
    gl_.DepthFunc(toGL(d.depth.compare));
  } else {
    gl_.Disable(GL_DEPTH_TEST);
  }
  gl_.DepthMask(d.depth.write ? GL_TRUE : GL_FALSE);
  if (d.depth.biasConstant != 0.0f || d.depth.biasSlope != 0.0f) {
    gl_.Enable(GL_POLYGON_OFFSET_FILL);
    gl_.Enable(GL_POLYGON_OFFSET_LINE);
    gl_.Enable(GL_POLYGON_OFFSET_POINT);
    gl_.PolygonOffset(d.depth.biasSlope, d.depth.biasConstant);
  } else {
    gl_.Disable(GL_POLYGON_OFFSET_FILL);
    gl_.Disable(GL_POLYGON_OFFSET_LINE);
    gl_.Disable(GL_POLYGON_OFFSET_POINT);
  }
  bool globalSet = false;
  for (size_t i = 0; i < d.colorTargets.size(); ++i) {
    const rhi::BlendState& b = d.colorTargets[i].blend;
    const auto gi = GLuint(i);
    gl_.ColorMaski(gi, (b.writeMask & 1) != 0, (b.writeMask & 2) != 0, (b.writeMask & 4) != 0, (b.writeMask & 8) != 0);
    if (!b.enabled) {
      gl_.Disablei(GL_BLEND, gi);
      continue;
    }
    gl_.Enablei(GL_BLEND, gi);
    if (gl_.BlendFuncSeparatei) {
      gl_.BlendFuncSeparatei(gi, toGL(b.srcColor), toGL(b.dstColor), toGL(b.srcAlpha), toGL(b.dstAlpha));
      gl_.BlendEquationSeparatei(gi, toGL(b.colorOp), toGL(b.alphaOp));
    } else if (!globalSet) {  // 3.3: one function for all targets (checked at pipeline creation)
      gl_.BlendFuncSeparate(toGL(b.srcColor), toGL(b.dstColor), toGL(b.srcAlpha), toGL(b.dstAlpha));
      gl_.BlendEquationSeparate(toGL(b.colorOp), toGL(b.alphaOp));
      globalSet = true;
    }
  }
  stateDirty_ = false;
}

void GLEncoder::prepareDraw(uint32_t firstInstance) {
  if (stateDirty_) applyPipelineState();
  const rhi::VertexLayout& layout = pipeline_->desc.vertexLayout;
  bool instanced = false;
  for (const auto& b : layout.buffers) instanced |= b.perInstance;
  if (verticesDirty_ || (instanced && !ctx_->gl45 && firstInstance != attribFirstInstance_)) {
    uint32_t want = 0;
    for (const auto& a : layout.attributes) {
      const VertexBinding& vb = vertexBuffers_[a.buffer];
      if (!vb.buffer || a.buffer >= layout.buffers.size()) continue;
      const rhi::VertexBufferLayout& bl = layout.buffers[a.buffer];
      // 4.5 draws with a base instance (GL applies it to instanced attributes). 3.3 has no
      // base instance draws: the first instance is applied to the per-instance attributes here.
      const uint64_t skip = ctx_->gl45 ? 0 : uint64_t(firstInstance) * bl.stride;
      const uint64_t off = vb.offset + a.offset + (bl.perInstance ? skip : 0);
      const GLVertexFormat f = toGL(a.format);
      gl_.BindBuffer(GL_ARRAY_BUFFER, vb.buffer->id);
      if (f.integer)
        gl_.VertexAttribIPointer(a.location, f.components, f.type, GLsizei(bl.stride), offsetPtr(off));
      else
        gl_.VertexAttribPointer(a.location, f.components, f.type, f.normalized ? GL_TRUE : GL_FALSE, GLsizei(bl.stride),
                                offsetPtr(off));
      gl_.VertexAttribDivisor(a.location, bl.perInstance ? 1 : 0);
      want |= 1u << a.location;
    }
    const uint32_t change = want ^ ctx_->enabledAttribs;
    for (uint32_t loc = 0; loc < 32; ++loc) {
      if (!(change & (1u << loc))) continue;
      if (want & (1u << loc))
        gl_.EnableVertexAttribArray(loc);
      else
        gl_.DisableVertexAttribArray(loc);
    }
    ctx_->enabledAttribs = want;
    attribFirstInstance_ = firstInstance;
    verticesDirty_ = false;
  }
  if (pipeline_->baseInstanceLocation >= 0) gl_.Uniform1i(pipeline_->baseInstanceLocation, GLint(firstInstance));
  uploadPushConstants();
}

void GLEncoder::draw(uint32_t vertexCount, uint32_t instanceCount, uint32_t firstVertex, uint32_t firstInstance) {
  prepareDraw(firstInstance);
  if (ctx_->gl45)
    gl_.DrawArraysInstancedBaseInstance(pipeline_->mode, GLint(firstVertex), GLsizei(vertexCount),
                                        GLsizei(instanceCount), firstInstance);
  else
    gl_.DrawArraysInstanced(pipeline_->mode, GLint(firstVertex), GLsizei(vertexCount), GLsizei(instanceCount));
}

void GLEncoder::drawIndexed(uint32_t indexCount, uint32_t instanceCount, uint32_t firstIndex, int32_t vertexOffset,
                            uint32_t firstInstance) {
  prepareDraw(firstInstance);
  const uint64_t size = indexType_ == GL_UNSIGNED_SHORT ? 2 : 4;
  const void* indices = offsetPtr(indexOffset_ + firstIndex * size);
  if (ctx_->gl45)
    gl_.DrawElementsInstancedBaseVertexBaseInstance(pipeline_->mode, GLsizei(indexCount), indexType_, indices,
                                                    GLsizei(instanceCount), vertexOffset, firstInstance);
  else
    gl_.DrawElementsInstancedBaseVertex(pipeline_->mode, GLsizei(indexCount), indexType_, indices,
                                        GLsizei(instanceCount), vertexOffset);
}

void GLEncoder::drawIndirect(rb::BufferObject* args, uint64_t offset, uint32_t drawCount, uint32_t stride) {
  prepareDraw(0);
  gl_.BindBuffer(GL_DRAW_INDIRECT_BUFFER, buf(args)->id);
  if (drawCount == 1)
    gl_.DrawArraysIndirect(pipeline_->mode, offsetPtr(offset));
  else
    gl_.MultiDrawArraysIndirect(pipeline_->mode, offsetPtr(offset), GLsizei(drawCount), GLsizei(stride));
}

void GLEncoder::drawIndexedIndirect(rb::BufferObject* args, uint64_t offset, uint32_t drawCount, uint32_t stride) {
  // GL's indirect firstIndex counts from the start of the element buffer: there is no place for
  // the index buffer's offset.
  if (indexOffset_ != 0)
    throw Error("OpenGL: an indexed indirect draw needs its index buffer bound at offset 0 (GL has no index buffer "
                "offset for indirect draws); it is bound at " + std::to_string(indexOffset_));
  prepareDraw(0);
  gl_.BindBuffer(GL_DRAW_INDIRECT_BUFFER, buf(args)->id);
  if (drawCount == 1)
    gl_.DrawElementsIndirect(pipeline_->mode, indexType_, offsetPtr(offset));
  else
    gl_.MultiDrawElementsIndirect(pipeline_->mode, indexType_, offsetPtr(offset), GLsizei(drawCount), GLsizei(stride));
}

void GLEncoder::dispatch(uint32_t x, uint32_t y, uint32_t z) {
  uploadPushConstants();
  gl_.DispatchCompute(x, y, z);
}

void GLEncoder::dispatchIndirect(rb::BufferObject* args, uint64_t offset) {
  uploadPushConstants();
  gl_.BindBuffer(GL_DISPATCH_INDIRECT_BUFFER, buf(args)->id);
  gl_.DispatchComputeIndirect(GLintptr(offset));
}

void GLEncoder::copyBuffer(rb::BufferObject* src, uint64_t srcOffset, rb::BufferObject* dst, uint64_t dstOffset,
                           uint64_t size) {
  gl_.BindBuffer(GL_COPY_READ_BUFFER, buf(src)->id);
  gl_.BindBuffer(GL_COPY_WRITE_BUFFER, buf(dst)->id);
  gl_.CopyBufferSubData(GL_COPY_READ_BUFFER, GL_COPY_WRITE_BUFFER, GLintptr(srcOffset), GLintptr(dstOffset),
                        GLsizeiptr(size));
}

void GLEncoder::copyBufferToTexture(rb::BufferObject* src, rb::TextureObject* dst,
                                    const rhi::BufferTextureCopy& r) {
  GLTexture* t = tex(dst);
  gl_.ActiveTexture(GL_TEXTURE0 + ctx_->scratchUnit);
  gl_.BindBuffer(GL_PIXEL_UNPACK_BUFFER, buf(src)->id);
  uploadRegion(gl_, *t, r.mip, r.x, r.y, r.layer, r.width, r.height, r.layerCount, offsetPtr(r.bufferOffset));
  gl_.BindBuffer(GL_PIXEL_UNPACK_BUFFER, 0);
  gl_.BindTexture(t->target, 0);
}

void GLEncoder::copyTextureToBuffer(rb::TextureObject* src, rb::BufferObject* dst,
                                    const rhi::BufferTextureCopy& r) {
  GLTexture* t = tex(src);
  const size_t bpp = rhi::formatInfo(t->desc.format).bytesPerTexel;
  const size_t slice = size_t(r.width) * r.height * bpp;
  if (gl_.GetTextureSubImage) {
    gl_.BindBuffer(GL_PIXEL_PACK_BUFFER, buf(dst)->id);
    gl_.PixelStorei(GL_PACK_ALIGNMENT, 1);
    gl_.GetTextureSubImage(t->id, GLint(r.mip), GLint(r.x), GLint(r.y), GLint(r.layer), GLsizei(r.width),
                           GLsizei(r.height), GLsizei(r.layerCount), t->fmt.format, t->fmt.type,
                           GLsizei(slice * r.layerCount), offsetPtrMut(r.bufferOffset));
    gl_.BindBuffer(GL_PIXEL_PACK_BUFFER, 0);
    return;
  }
  // 3.3: no sub-image reads; the level goes through the host (synchronous, correct).
  gl_.ActiveTexture(GL_TEXTURE0 + ctx_->scratchUnit);
  std::vector<std::byte> out(slice * r.layerCount);
  const bool cube = t->desc.type == rhi::TextureType::Cube;
  std::vector<std::byte> level;
  for (uint32_t i = 0; i < r.layerCount; ++i) {
    if (cube || i == 0) level = readLevel(gl_, *t, r.mip, cube ? r.layer + i : 0);
    extract(*t, r.mip, level, r.x, r.y, r.width, r.height, cube ? 0 : r.layer + i, out.data() + i * slice);
  }
  gl_.BindTexture(t->target, 0);
  gl_.BindBuffer(GL_COPY_WRITE_BUFFER, buf(dst)->id);
  gl_.BufferSubData(GL_COPY_WRITE_BUFFER, GLintptr(r.bufferOffset), GLsizeiptr(out.size()), out.data());
}

void GLEncoder::copyTexture(rb::TextureObject* src, rb::TextureObject* dst, const rhi::TextureCopy& region) {
  GLTexture* s = tex(src);
  GLTexture* d = tex(dst);
  const auto& r = region;
  if (gl_.CopyImageSubData) {
    gl_.CopyImageSubData(s->id, s->target, GLint(r.srcMip), GLint(r.srcX), GLint(r.srcY), GLint(r.srcLayer), d->id,
                         d->target, GLint(r.dstMip), GLint(r.dstX), GLint(r.dstY), GLint(r.dstLayer), GLsizei(r.width),
                         GLsizei(r.height), GLsizei(r.layerCount));
    return;
  }
  gl_.ActiveTexture(GL_TEXTURE0 + ctx_->scratchUnit);
  const size_t slice = size_t(r.width) * r.height * rhi::formatInfo(s->desc.format).bytesPerTexel;
  std::vector<std::byte> out(slice * r.layerCount);
  const bool cube = s->desc.type == rhi::TextureType::Cube;
  std::vector<std::byte> level;
  for (uint32_t i = 0; i < r.layerCount; ++i) {
    if (cube || i == 0) level = readLevel(gl_, *s, r.srcMip, cube ? r.srcLayer + i : 0);
    extract(*s, r.srcMip, level, r.srcX, r.srcY, r.width, r.height, cube ? 0 : r.srcLayer + i, out.data() + i * slice);
  }
  gl_.BindTexture(s->target, 0);
  uploadRegion(gl_, *d, r.dstMip, r.dstX, r.dstY, r.dstLayer, r.width, r.height, r.layerCount, out.data());
  gl_.BindTexture(d->target, 0);
}

void GLEncoder::fillBuffer(rb::BufferObject* dst, uint64_t offset, uint64_t size, uint32_t value) {
  gl_.BindBuffer(GL_COPY_WRITE_BUFFER, buf(dst)->id);
  if (gl_.ClearBufferSubData) {
    gl_.ClearBufferSubData(GL_COPY_WRITE_BUFFER, GL_R32UI, GLintptr(offset), GLsizeiptr(size), GL_RED_INTEGER,
                           GL_UNSIGNED_INT, &value);
    return;
  }
  std::vector<uint32_t> data(size / 4, value);
  gl_.BufferSubData(GL_COPY_WRITE_BUFFER, GLintptr(offset), GLsizeiptr(size), data.data());
}

}  // namespace squall::backends::opengl
