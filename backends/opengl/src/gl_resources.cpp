// Buffers, textures and samplers.
//
// Host-visible memory: on 4.5, Upload and Readback buffers are persistently and coherently
// mapped (glBufferStorage + MAP_PERSISTENT | MAP_COHERENT), so flush/invalidate have nothing to
// do (the rhi's host barrier becomes GL_CLIENT_MAPPED_BUFFER_BARRIER_BIT, and the fence wait
// precedes every host read). GL 3.3 has no persistent mappings: the host gets a shadow copy,
// flushMapped uploads the written range (glBufferSubData, ordered after earlier GL commands) and
// invalidateMapped reads the range back (glGetBufferSubData, after the writing submission).
#include <squall/rhi/types.h>

#include "gl_internal.h"

namespace squall::backends::opengl {

GLBuffer::~GLBuffer() {
  ctx->current();
  if (mapped && ctx->gl45 && memory != rhi::Memory::Device) {
    ctx->gl.BindBuffer(GL_COPY_WRITE_BUFFER, id);
    ctx->gl.UnmapBuffer(GL_COPY_WRITE_BUFFER);
  }
  ctx->gl.DeleteBuffers(1, &id);
}

GLTexture::~GLTexture() {
  ctx->current();
  for (const auto& [range, view] : layerViews) ctx->gl.DeleteTextures(1, &view);
  ctx->gl.DeleteTextures(1, &id);
}

GLSampler::~GLSampler() {
  ctx->current();
  ctx->gl.DeleteSamplers(1, &id);
}

std::unique_ptr<rb::BufferObject> createBuffer(const std::shared_ptr<Context>& ctx, const rhi::BufferDesc& desc) {
  ctx->current();
  const GL& gl = ctx->gl;
  ctx->clearErrors();
  auto b = std::make_unique<GLBuffer>();
  b->ctx = ctx;
  b->size = desc.size;
  b->memory = desc.memory;
  b->name = desc.name;
  gl.GenBuffers(1, &b->id);
  gl.BindBuffer(GL_COPY_WRITE_BUFFER, b->id);
  const bool host = desc.memory != rhi::Memory::Device;
  const auto size = static_cast<GLsizeiptr>(desc.size);
  if (ctx->gl45) {
    const GLbitfield mapBits = GL_MAP_READ_BIT | GL_MAP_WRITE_BIT | GL_MAP_PERSISTENT_BIT | GL_MAP_COHERENT_BIT;
    gl.BufferStorage(GL_COPY_WRITE_BUFFER, size, nullptr, host ? mapBits : GL_DYNAMIC_STORAGE_BIT);
    if (host) b->mapped = static_cast<std::byte*>(gl.MapBufferRange(GL_COPY_WRITE_BUFFER, 0, size, mapBits));
  } else {
    gl.BufferData(GL_COPY_WRITE_BUFFER, size, nullptr,
                  desc.memory == rhi::Memory::Readback ? GL_STREAM_READ
                  : desc.memory == rhi::Memory::Upload ? GL_STREAM_DRAW
                                                       : GL_DYNAMIC_DRAW);
    if (host) {
      b->shadow.resize(desc.size);
      b->mapped = b->shadow.data();
    }
  }
  const GLenum err = gl.GetError();
  if (err != GL_NO_ERROR || (host && !b->mapped)) {
    ctx->clearErrors();
    throw Error("cannot create " + describeObject("buffer", desc.name) + " of " + std::to_string(desc.size) +
                " bytes: " + (err != GL_NO_ERROR ? glErrorName(err) : "glMapBufferRange returned null"));
  }
  ctx->label(GL_BUFFER, b->id, desc.name);
  return b;
}

std::unique_ptr<rb::TextureObject> createTexture(const std::shared_ptr<Context>& ctx, const rhi::TextureDesc& desc) {
  ctx->current();
  const GL& gl = ctx->gl;
  ctx->clearErrors();
  auto t = std::make_unique<GLTexture>();
  t->ctx = ctx;
  t->desc = desc;
  t->target = textureTarget(desc.type);
  t->fmt = toGL(desc.format);
  t->maxLevel = GLint(desc.mips) - 1;
  gl.GenTextures(1, &t->id);
  gl.ActiveTexture(GL_TEXTURE0);
  gl.BindTexture(t->target, t->id);
  const auto w = GLsizei(desc.width), h = GLsizei(desc.height), mips = GLsizei(desc.mips);
  if (ctx->gl45) {
    switch (desc.type) {
      case rhi::TextureType::Tex2D:
      case rhi::TextureType::Cube: gl.TexStorage2D(t->target, mips, t->fmt.internal, w, h); break;
      case rhi::TextureType::Tex2DArray: gl.TexStorage3D(t->target, mips, t->fmt.internal, w, h, GLsizei(desc.layers)); break;
      case rhi::TextureType::Tex3D: gl.TexStorage3D(t->target, mips, t->fmt.internal, w, h, GLsizei(desc.depth)); break;
    }
  } else {
    for (uint32_t m = 0; m < desc.mips; ++m) {
      const rb::MipSize size = rb::mipSize(desc, m);
      const auto mw = GLsizei(size.width), mh = GLsizei(size.height);
      const auto level = GLint(m), internal = GLint(t->fmt.internal);
      switch (desc.type) {
        case rhi::TextureType::Tex2D:
          gl.TexImage2D(t->target, level, internal, mw, mh, 0, t->fmt.format, t->fmt.type, nullptr);
          break;
        case rhi::TextureType::Cube:
          for (GLenum face = 0; face < 6; ++face)
            gl.TexImage2D(GL_TEXTURE_CUBE_MAP_POSITIVE_X + face, level, internal, mw, mh, 0, t->fmt.format, t->fmt.type,
                          nullptr);
          break;
        case rhi::TextureType::Tex2DArray:
          gl.TexImage3D(t->target, level, internal, mw, mh, GLsizei(desc.layers), 0, t->fmt.format, t->fmt.type, nullptr);
          break;
        case rhi::TextureType::Tex3D:
          gl.TexImage3D(t->target, level, internal, mw, mh, GLsizei(size.depth), 0, t->fmt.format, t->fmt.type,
                        nullptr);
          break;
      }
    }
  }
  gl.TexParameteri(t->target, GL_TEXTURE_BASE_LEVEL, 0);
  gl.TexParameteri(t->target, GL_TEXTURE_MAX_LEVEL, t->maxLevel);
  const GLenum err = gl.GetError();
  gl.BindTexture(t->target, 0);
  if (err != GL_NO_ERROR) {
    ctx->clearErrors();
    throw Error("cannot create " + describeObject("texture", desc.name) + " (" + rhi::formatInfo(desc.format).name +
                " " + std::to_string(desc.width) + "x" + std::to_string(desc.height) + "): " + glErrorName(err));
  }
  ctx->label(GL_TEXTURE, t->id, desc.name);
  return t;
}

std::unique_ptr<rb::SamplerObject> createSampler(const std::shared_ptr<Context>& ctx, const rhi::SamplerDesc& desc) {
  ctx->current();
  const GL& gl = ctx->gl;
  auto s = std::make_unique<GLSampler>();
  s->ctx = ctx;
  gl.GenSamplers(1, &s->id);
  const bool minLinear = desc.minFilter == rhi::Filter::Linear, mipLinear = desc.mipFilter == rhi::Filter::Linear;
  // Vulkan always applies the mipmap mode; GL's *_MIPMAP_* minifying filters are the same.
  const GLenum minFilter = minLinear ? (mipLinear ? GL_LINEAR_MIPMAP_LINEAR : GL_LINEAR_MIPMAP_NEAREST)
                                     : (mipLinear ? GL_NEAREST_MIPMAP_LINEAR : GL_NEAREST_MIPMAP_NEAREST);
  gl.SamplerParameteri(s->id, GL_TEXTURE_MIN_FILTER, GLint(minFilter));
  gl.SamplerParameteri(s->id, GL_TEXTURE_MAG_FILTER, desc.magFilter == rhi::Filter::Linear ? GL_LINEAR : GL_NEAREST);
  gl.SamplerParameteri(s->id, GL_TEXTURE_WRAP_S, GLint(toGLWrap(desc.addressU)));
  gl.SamplerParameteri(s->id, GL_TEXTURE_WRAP_T, GLint(toGLWrap(desc.addressV)));
  gl.SamplerParameteri(s->id, GL_TEXTURE_WRAP_R, GLint(toGLWrap(desc.addressW)));
  gl.SamplerParameterf(s->id, GL_TEXTURE_MIN_LOD, desc.minLod);
  gl.SamplerParameterf(s->id, GL_TEXTURE_MAX_LOD, desc.maxLod);
  if (desc.compare) {
    gl.SamplerParameteri(s->id, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
    gl.SamplerParameteri(s->id, GL_TEXTURE_COMPARE_FUNC, GLint(toGL(desc.compareOp)));
  }
  ctx->label(GL_SAMPLER, s->id, desc.name);
  ctx->checkErrors("createSampler " + desc.name);
  return s;
}

}  // namespace squall::backends::opengl
