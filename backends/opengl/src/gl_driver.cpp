// The Driver: context creation and debug output, objects, submissions (fences), timestamps, and
// the two registry entries.
#include <squall/backends/opengl.h>
#include <squall/rhi/types.h>

#include <algorithm>
#include <cstdio>
#include <cstring>

#include "gl_internal.h"

namespace squall::backends::opengl {

namespace {
constexpr uint64_t kPushRingSize = 1u << 20;

const char* debugTypeName(GLenum t) {
  switch (t) {
    case GL_DEBUG_TYPE_ERROR: return "error";
    case GL_DEBUG_TYPE_DEPRECATED_BEHAVIOR: return "deprecated";
    case GL_DEBUG_TYPE_UNDEFINED_BEHAVIOR: return "undefined behaviour";
    case GL_DEBUG_TYPE_PORTABILITY: return "portability";
    case GL_DEBUG_TYPE_PERFORMANCE: return "performance";
    default: return "other";
  }
}

void APIENTRY debugCallback(GLenum source, GLenum type, GLuint id, GLenum severity, GLsizei length,
                              const GLchar* message, const void* user) {
  // High and medium severity, and every error (whatever severity the driver gives it).
  if (severity != GL_DEBUG_SEVERITY_HIGH && severity != GL_DEBUG_SEVERITY_MEDIUM && type != GL_DEBUG_TYPE_ERROR) return;
  auto* ctx = static_cast<Context*>(const_cast<void*>(user));
  // The GLSL compiler's info log of a shader that compiled gets an id of its own, so that the
  // test allow-list can name it: Mesa sends its warnings on SPIRV-Cross's generated code (e.g.
  // "`n' used uninitialized") with high severity in debug contexts. A shader that fails to
  // compile is an Error with the log.
  if (source == GL_DEBUG_SOURCE_SHADER_COMPILER && type != GL_DEBUG_TYPE_ERROR) {
    ctx->messages.push_back("GL-shader-compiler-info: " + std::string(message, length >= 0 ? size_t(length) : std::strlen(message)));
    return;
  }
  std::string text(message, length >= 0 ? size_t(length) : std::strlen(message));
  std::replace(text.begin(), text.end(), '\n', ' ');
  while (!text.empty() && text.back() == ' ') text.pop_back();
  char head[96];
  std::snprintf(head, sizeof head, "GL-%u [%s, %s] ", id, debugTypeName(type),
                severity == GL_DEBUG_SEVERITY_HIGH ? "high" : severity == GL_DEBUG_SEVERITY_MEDIUM ? "medium" : "low");
  ctx->messages.push_back(head + text);
}

bool hasExtension(const GL& gl, const char* name) {
  GLint n = 0;
  gl.GetIntegerv(GL_NUM_EXTENSIONS, &n);
  for (GLint i = 0; i < n; ++i)
    if (std::strcmp(reinterpret_cast<const char*>(gl.GetStringi(GL_EXTENSIONS, GLuint(i))), name) == 0) return true;
  return false;
}

std::string str(const GL& gl, GLenum e) {
  const auto* s = reinterpret_cast<const char*>(gl.GetString(e));
  return s ? s : "";
}

}  // namespace

[[noreturn]] void fail(std::string_view what) { throw Error(std::string(what)); }

const char* glErrorName(GLenum e) {
  switch (e) {
    case GL_NO_ERROR: return "GL_NO_ERROR";
    case GL_INVALID_ENUM: return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE: return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION: return "GL_INVALID_OPERATION";
    case GL_INVALID_FRAMEBUFFER_OPERATION: return "GL_INVALID_FRAMEBUFFER_OPERATION";
    case GL_OUT_OF_MEMORY: return "GL_OUT_OF_MEMORY";
    case GL_STACK_OVERFLOW: return "GL_STACK_OVERFLOW";
    case GL_STACK_UNDERFLOW: return "GL_STACK_UNDERFLOW";
    default: return "GL error";
  }
}

Context::~Context() {
  if (!platform) return;
  platform->makeCurrent();
  if (vao) gl.DeleteVertexArrays(1, &vao);
}

void Context::checkErrors(std::string_view where) {
  for (int i = 0; i < 16; ++i) {
    const GLenum e = gl.GetError();
    if (e == GL_NO_ERROR) return;
    if (debugOutput) messages.push_back(std::string("GL-error ") + glErrorName(e) + " after " + std::string(where));
  }
}

void Context::clearErrors() {
  for (int i = 0; i < 16 && gl.GetError() != GL_NO_ERROR; ++i) {
  }
}

void Context::label(GLenum type, GLuint id, std::string_view name) const {
  if (debugNames && gl.ObjectLabel && !name.empty()) gl.ObjectLabel(type, id, GLsizei(name.size()), name.data());
}

// ---------------------------------------------------------------------------------------------

GLDriver::GLDriver(const rhi::DeviceDesc& desc, bool gl45) : ctx_(std::make_shared<Context>()) {
  const int major = gl45 ? 4 : 3, minor = gl45 ? 5 : 3;
  ctx_->platform = platforms::gl::createContext({desc.platform, major, minor, desc.validation});
  ctx_->gl45 = gl45;
  GL& gl = ctx_->gl;
  loadGL(gl, *ctx_->platform, gl45);
  GLint haveMajor = 0, haveMinor = 0;
  gl.GetIntegerv(GL_MAJOR_VERSION, &haveMajor);
  gl.GetIntegerv(GL_MINOR_VERSION, &haveMinor);
  if (haveMajor * 10 + haveMinor < major * 10 + minor)
    throw Error(ctx_->platform->platformName() + " gave an OpenGL " + std::to_string(haveMajor) + "." +
                std::to_string(haveMinor) + " context where " + std::to_string(major) + "." + std::to_string(minor) +
                " core was asked for");
  GLint profile = 0;
  gl.GetIntegerv(GL_CONTEXT_PROFILE_MASK, &profile);
  if (!(profile & GL_CONTEXT_CORE_PROFILE_BIT))
    throw Error(ctx_->platform->platformName() + " gave no core profile context");

  // Debug output (KHR_debug: core in 4.3, an extension on 3.3 platforms). OSMesa has no debug
  // context flag; GL_DEBUG_OUTPUT is enabled on the context either way.
  const bool khrDebug = gl.DebugMessageCallback && (gl45 || hasExtension(gl, "GL_KHR_debug"));
  if (!khrDebug) {
    gl.DebugMessageCallback = nullptr;
    gl.DebugMessageControl = nullptr;
    gl.ObjectLabel = nullptr;
    gl.PushDebugGroup = nullptr;
    gl.PopDebugGroup = nullptr;
  }
  if (desc.validation && khrDebug) {
    gl.Enable(GL_DEBUG_OUTPUT);
    gl.Enable(GL_DEBUG_OUTPUT_SYNCHRONOUS);
    gl.DebugMessageCallback(debugCallback, ctx_.get());
    gl.DebugMessageControl(GL_DONT_CARE, GL_DONT_CARE, GL_DONT_CARE, 0, nullptr, GL_TRUE);
    ctx_->debugOutput = true;
  }
  ctx_->debugNames = desc.debugNames && khrDebug;

  gl.GenVertexArrays(1, &ctx_->vao);
  gl.BindVertexArray(ctx_->vao);
  gl.Enable(GL_FRAMEBUFFER_SRGB);           // Vulkan always encodes sRGB attachments
  gl.Enable(GL_TEXTURE_CUBE_MAP_SEAMLESS);  // Vulkan's cube sampling is seamless
  gl.Enable(GL_PROGRAM_POINT_SIZE);         // point size from gl_PointSize, as in Vulkan
  // gl_PointCoord's t grows with the framebuffer row, as Vulkan's does: framebuffer row 0 is
  // GL's window y = 0 here (gl_internal.h), so the sprite origin is GL's lower left (GL 4.6,
  // "Point Rasterization": t = 1/2 + (y_f + 1/2 - y_w) / size with LOWER_LEFT).
  gl.PointParameteri(GL_POINT_SPRITE_COORD_ORIGIN, GL_LOWER_LEFT);
  gl.Enable(GL_SCISSOR_TEST);               // Vulkan always scissors
  gl.ProvokingVertex(GL_FIRST_VERTEX_CONVENTION);  // flat outputs from the first vertex, as in Vulkan
  if (gl45) gl.ClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE);  // origin: see gl_internal.h
  GLint units = 0;
  gl.GetIntegerv(GL_MAX_COMBINED_TEXTURE_IMAGE_UNITS, &units);
  ctx_->scratchUnit = GLuint(std::max(units, 1) - 1);

  ctx_->drawParameters = gl45 && hasExtension(gl, "GL_ARB_shader_draw_parameters");
  fillCaps(*ctx_, caps_);
  gl.GenBuffers(1, &pushRing_);
  gl.BindBuffer(GL_COPY_WRITE_BUFFER, pushRing_);
  gl.BufferData(GL_COPY_WRITE_BUFFER, GLsizeiptr(kPushRingSize), nullptr, GL_STREAM_DRAW);
  pushRingSize_ = kPushRingSize;
  ctx_->label(GL_BUFFER, pushRing_, "squall push constants");

  info_.backend = gl45 ? "opengl" : "opengl33";
  info_.deviceName = str(gl, GL_RENDERER);
  info_.driver = str(gl, GL_VENDOR) + ", OpenGL " + str(gl, GL_VERSION);
  info_.api = std::string(gl45 ? "OpenGL 4.5 core" : "OpenGL 3.3 core") + " (" + ctx_->platform->platformName() + ")";
  info_.validation = ctx_->debugOutput;
  ctx_->checkErrors("context creation");
}

GLDriver::~GLDriver() {
  ctx_->current();
  wait(inFlight_.lastSubmitted());
  inFlight_.drain([&](rhi::SubmitId serial, std::unique_ptr<Frame> f) { retire(serial, std::move(f)); });
  if (pushRing_) ctx_->gl.DeleteBuffers(1, &pushRing_);
  if (ctx_->debugOutput) {
    ctx_->gl.DebugMessageCallback(nullptr, nullptr);
    ctx_->gl.Disable(GL_DEBUG_OUTPUT);
  }
}

uint64_t GLDriver::allocatePush(uint32_t size) {
  const uint64_t align = std::max<uint64_t>(caps_.limits.uniformBufferAlignment, 16);
  uint64_t off = (pushRingHead_ + align - 1) / align * align;
  if (off + size > pushRingSize_) off = 0;  // GL orders the rewrite after earlier draws
  pushRingHead_ = off + size;
  return off;
}

std::unique_ptr<rb::BufferObject> GLDriver::createBuffer(const rhi::BufferDesc& desc) {
  return opengl::createBuffer(ctx_, desc);
}

std::byte* GLDriver::mappedPointer(rb::BufferObject* buffer) { return static_cast<GLBuffer*>(buffer)->mapped; }

void GLDriver::invalidateMapped(rb::BufferObject* buffer, uint64_t offset, uint64_t size) {
  auto* b = static_cast<GLBuffer*>(buffer);
  if (ctx_->gl45 || b->shadow.empty() || size == 0 || offset >= b->size) return;  // coherent mapping
  size = std::min(size, b->size - offset);
  ctx_->current();
  ctx_->gl.BindBuffer(GL_COPY_READ_BUFFER, b->id);
  ctx_->gl.GetBufferSubData(GL_COPY_READ_BUFFER, GLintptr(offset), GLsizeiptr(size), b->shadow.data() + offset);
  ctx_->checkErrors("reading back " + describeObject("buffer", b->name));
}

void GLDriver::flushMapped(rb::BufferObject* buffer, uint64_t offset, uint64_t size) {
  auto* b = static_cast<GLBuffer*>(buffer);
  if (ctx_->gl45 || b->shadow.empty() || size == 0 || offset >= b->size) return;  // coherent mapping
  // Readback buffers are written by the GPU; uploading their shadow would overwrite that.
  if (b->memory != rhi::Memory::Upload) return;
  size = std::min(size, b->size - offset);
  ctx_->current();
  ctx_->gl.BindBuffer(GL_COPY_WRITE_BUFFER, b->id);
  ctx_->gl.BufferSubData(GL_COPY_WRITE_BUFFER, GLintptr(offset), GLsizeiptr(size), b->shadow.data() + offset);
  ctx_->checkErrors("uploading " + describeObject("buffer", b->name));
}

std::unique_ptr<rb::TextureObject> GLDriver::createTexture(const rhi::TextureDesc& desc) {
  return opengl::createTexture(ctx_, desc);
}

std::unique_ptr<rb::SamplerObject> GLDriver::createSampler(const rhi::SamplerDesc& desc) {
  return opengl::createSampler(ctx_, desc);
}

std::unique_ptr<rb::ShaderObject> GLDriver::createShader(std::span<const uint32_t> words,
                                                         const rhi::ShaderReflection& reflection) {
  return opengl::createShader(ctx_, words, reflection);
}

std::unique_ptr<rb::PipelineObject> GLDriver::createGraphicsPipeline(const rhi::GraphicsPipelineDesc& desc,
                                                                     rb::ShaderObject* vs, rb::ShaderObject* gs,
                                                                     rb::ShaderObject* fs,
                                                                     std::span<const rhi::BindingInfo> bindings,
                                                                     uint32_t pushConstantSize) {
  return opengl::createGraphicsPipeline(ctx_, desc, static_cast<GLShader*>(vs), static_cast<GLShader*>(gs),
                                        static_cast<GLShader*>(fs), bindings, pushConstantSize);
}

std::unique_ptr<rb::PipelineObject> GLDriver::createComputePipeline(const rhi::ComputePipelineDesc& desc,
                                                                    rb::ShaderObject* cs,
                                                                    std::span<const rhi::BindingInfo> bindings,
                                                                    uint32_t pushConstantSize) {
  return opengl::createComputePipeline(ctx_, desc, static_cast<GLShader*>(cs), bindings, pushConstantSize);
}

// ---------------------------------------------------------------------------------------------
// Submissions.

std::unique_ptr<rb::Encoder> GLDriver::begin(std::string_view name, uint32_t timestampCount) {
  ctx_->current();
  auto f = std::make_unique<Frame>();
  f->name.assign(name);
  if (caps_.timestamps && timestampCount) {
    f->queries.resize(timestampCount);
    f->written.assign(timestampCount, false);
    ctx_->gl.GenQueries(GLsizei(timestampCount), f->queries.data());
  }
  return std::make_unique<GLEncoder>(this, std::move(f));
}

rhi::SubmitId GLDriver::submit(std::unique_ptr<rb::Encoder> encoder) {
  auto* enc = dynamic_cast<GLEncoder*>(encoder.get());
  if (!enc) throw Error("OpenGL driver: submit() got an encoder of another backend");
  ctx_->current();
  std::unique_ptr<Frame> f = enc->finish();
  encoder.reset();
  f->fence = ctx_->gl.FenceSync(GL_SYNC_GPU_COMMANDS_COMPLETE, 0);
  ctx_->gl.Flush();
  ctx_->checkErrors("submission '" + f->name + "'");
  return inFlight_.push(std::move(f));
}

void GLDriver::retire(rhi::SubmitId serial, std::unique_ptr<Frame> f) {
  const GL& gl = ctx_->gl;
  if (!f->queries.empty()) {
    std::vector<uint64_t> ns(f->queries.size(), 0);
    for (size_t i = 0; i < f->queries.size(); ++i) {
      if (!f->written[i]) continue;
      GLuint64 v = 0;
      gl.GetQueryObjectui64v(f->queries[i], GL_QUERY_RESULT, &v);
      ns[i] = v;
    }
    gl.DeleteQueries(GLsizei(f->queries.size()), f->queries.data());
    timestamps_.keep(serial, std::move(ns));
  }
  if (f->fence) gl.DeleteSync(f->fence);
}

rhi::SubmitId GLDriver::completed() {
  ctx_->current();
  return inFlight_.retireCompleted(
      [&](const Frame& f) {
        const GLenum r = ctx_->gl.ClientWaitSync(f.fence, 0, 0);
        if (r == GL_WAIT_FAILED) throw Error("glClientWaitSync failed for " + describeObject("submission", f.name));
        return r != GL_TIMEOUT_EXPIRED;
      },
      [&](rhi::SubmitId serial, std::unique_ptr<Frame> f) { retire(serial, std::move(f)); });
}

void GLDriver::wait(rhi::SubmitId serial) {
  ctx_->current();
  inFlight_.forEachUpTo(serial, [&](rhi::SubmitId, const Frame& f) {
    for (;;) {
      const GLenum r = ctx_->gl.ClientWaitSync(f.fence, GL_SYNC_FLUSH_COMMANDS_BIT, 1000000000ull);
      if (r == GL_ALREADY_SIGNALED || r == GL_CONDITION_SATISFIED) break;
      if (r == GL_WAIT_FAILED) throw Error("glClientWaitSync failed for " + describeObject("submission", f.name));
    }
  });
  completed();
}

std::vector<uint64_t> GLDriver::timestamps(rhi::SubmitId serial) {
  if (serial > completed()) wait(serial);
  const std::vector<uint64_t>* ts = timestamps_.find(serial);
  return ts ? *ts : std::vector<uint64_t>{};
}

std::vector<std::string> GLDriver::takeMessages() {
  ctx_->current();
  ctx_->checkErrors("the last call");
  std::vector<std::string> out;
  out.swap(ctx_->messages);
  return out;
}

// ---------------------------------------------------------------------------------------------
// Entry points.

rhi::backend::BackendEntry entry45() {
  return {"opengl", [](const rhi::DeviceDesc& desc) -> std::unique_ptr<rhi::backend::Driver> {
            return std::make_unique<GLDriver>(desc, true);
          }, platforms::gl::platformList()};
}

rhi::backend::BackendEntry entry33() {
  return {"opengl33", [](const rhi::DeviceDesc& desc) -> std::unique_ptr<rhi::backend::Driver> {
            return std::make_unique<GLDriver>(desc, false);
          }, platforms::gl::platformList()};
}

}  // namespace squall::backends::opengl
