// squall OpenGL backend — internal types shared by the backend's sources.
//
// Layout of the backend:
//   gl_loader.cpp     the table of GL entry points, loaded through the context's GetProcAddress
//   gl_format.cpp     format / enum mappings and the capabilities report
//   gl_resources.cpp  buffers (persistent mappings or shadow copies), textures, samplers
//   gl_shader.cpp     SPIR-V -> GLSL (SPIRV-Cross) with bindings remapped, programs
//   gl_encoder.cpp    the Encoder: executes GL calls as the rhi hands them over
//   gl_driver.cpp     the Driver: context, debug output, fences, timestamps, entries
//
// Conventions (matching Vulkan's, see types.h): squall renders only into framebuffer objects, so
// GL's window origin (lower left) is texel row 0 of the attachment, which is the row Vulkan calls
// y = 0 (top). NDC y = -1 lands on row 0 in both APIs with GL's default LOWER_LEFT clip origin,
// and gl_FragCoord.y = row + 0.5 in both, so images need no flip at all. What differs:
//   * depth: NDC z in [0, 1] — glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE) on 4.5; on 3.3
//     SPIRV-Cross rewrites z = 2z - w in the last pre-rasterization stage (fixup_clipspace);
//   * winding: Vulkan computes the signed area with a minus sign in framebuffer coordinates,
//     GL without it in window coordinates; both have y growing with the row, so Vulkan's
//     counter-clockwise is GL's clockwise (glFrontFace is inverted). (GL_UPPER_LEFT would move
//     NDC y = -1 to the last row: D3D's convention in memory, not Vulkan's.)
//   * flat outputs: Vulkan takes them from a primitive's first vertex, GL by default from its
//     last: glProvokingVertex(GL_FIRST_VERTEX_CONVENTION), core since 3.2 (found by amber's
//     draw_grid.amber, whose flat colour differed on GL).
#pragma once

#include <squall/platforms/gl_context.h>
#include <squall/rhi/backend_support.h>
#include <squall/rhi/driver.h>

#define GL_GLEXT_PROTOTYPES 1  // only for decltype of the entry points below; nothing links them
#include <GL/glcorearb.h>

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace squall::backends::opengl {

namespace rb = rhi::backend;

// ---------------------------------------------------------------------------------------------
// Entry points. Core 3.3 ones are required on both entries, 4.x ones on the 4.5 entry, KHR_debug
// ones are optional (no debug output without them).
#define SQ_GL_CORE33(X)                                                                              \
  X(GetError) X(GetIntegerv) X(GetIntegeri_v) X(GetInteger64v) X(GetFloatv) X(GetString) X(GetStringi) \
  X(Enable) X(Disable) X(Enablei) X(Disablei) X(Flush) X(Finish) X(PixelStorei)                     \
  X(GenBuffers) X(DeleteBuffers) X(BindBuffer) X(BufferData) X(BufferSubData) X(GetBufferSubData)   \
  X(BindBufferRange) X(CopyBufferSubData)                                                           \
  X(GenTextures) X(DeleteTextures) X(BindTexture) X(ActiveTexture) X(TexParameteri) X(TexImage2D)   \
  X(TexImage3D) X(TexSubImage2D) X(TexSubImage3D) X(GetTexImage)                                    \
  X(GenSamplers) X(DeleteSamplers) X(BindSampler) X(SamplerParameteri) X(SamplerParameterf)         \
  X(CreateShader) X(ShaderSource) X(CompileShader) X(GetShaderiv) X(GetShaderInfoLog) X(DeleteShader) \
  X(CreateProgram) X(AttachShader) X(DetachShader) X(LinkProgram) X(GetProgramiv) X(GetProgramInfoLog) \
  X(DeleteProgram) X(UseProgram) X(GetUniformBlockIndex) X(UniformBlockBinding) X(GetUniformLocation) \
  X(Uniform1i) X(GetActiveUniformBlockiv)                                                           \
  X(GenVertexArrays) X(DeleteVertexArrays) X(BindVertexArray) X(VertexAttribPointer)                \
  X(VertexAttribIPointer) X(VertexAttribDivisor) X(EnableVertexAttribArray) X(DisableVertexAttribArray) \
  X(GenFramebuffers) X(DeleteFramebuffers) X(BindFramebuffer) X(FramebufferTexture2D)              \
  X(FramebufferTextureLayer) X(CheckFramebufferStatus) X(DrawBuffers) X(ReadBuffer) X(ClearBufferfv) \
  X(ClearBufferiv) X(ClearBufferuiv) X(Viewport) X(DepthRange) X(Scissor) X(ColorMaski) X(DepthMask) \
  X(DepthFunc) X(CullFace) X(FrontFace) X(BlendFuncSeparate) X(BlendEquationSeparate) X(PolygonOffset) \
  X(DrawArraysInstanced) X(DrawElementsInstancedBaseVertex)                                        \
  X(GenQueries) X(DeleteQueries) X(QueryCounter) X(GetQueryObjectui64v) X(GetQueryiv)              \
  X(FenceSync) X(ClientWaitSync) X(DeleteSync) X(ProvokingVertex) X(PointParameteri)

#define SQ_GL_CORE45(X)                                                                              \
  X(BufferStorage) X(MapBufferRange) X(UnmapBuffer) X(ClearBufferSubData) X(TexStorage2D) X(TexStorage3D) \
  X(GetTextureSubImage) X(CopyImageSubData) X(BlendFuncSeparatei) X(BlendEquationSeparatei)         \
  X(ViewportIndexedf) X(DrawArraysIndirect) X(DrawElementsIndirect) X(MultiDrawArraysIndirect)      \
  X(MultiDrawElementsIndirect) X(DispatchCompute) X(DispatchComputeIndirect) X(MemoryBarrier)       \
  X(BindImageTexture) X(ClipControl) X(DrawArraysInstancedBaseInstance)                \
  X(DrawElementsInstancedBaseVertexBaseInstance) X(GetInternalformativ) X(InvalidateFramebuffer) \
  X(TextureView)

#define SQ_GL_DEBUG(X) X(DebugMessageCallback) X(DebugMessageControl) X(ObjectLabel) X(PushDebugGroup) X(PopDebugGroup)

struct GL {
#define SQ_GL_MEMBER(name) decltype(&::gl##name) name = nullptr;
  SQ_GL_CORE33(SQ_GL_MEMBER)
  SQ_GL_CORE45(SQ_GL_MEMBER)
  SQ_GL_DEBUG(SQ_GL_MEMBER)
#undef SQ_GL_MEMBER
};
// Loads the table; throws Error naming the first required entry point the context lacks.
void loadGL(GL& gl, const platforms::gl::Context& ctx, bool gl45);

// ---------------------------------------------------------------------------------------------
// The context and what every object needs; shared (shared_ptr) by the driver and the objects.
struct Context {
  std::unique_ptr<platforms::gl::Context> platform;
  GL gl;
  bool gl45 = true;        // the 4.5 entry (false: the 3.3 stand-in restricts itself to 3.3 core)
  bool debugOutput = false;  // KHR_debug output on (DeviceDesc::validation)
  bool debugNames = false;   // object labels and debug groups
  std::vector<std::string> messages;
  GLuint vao = 0;  // the one vertex array object (core profiles need one bound to draw)
  uint32_t enabledAttribs = 0;  // attribute arrays enabled in it (bit per location)
  bool drawParameters = false;  // 4.5 with ARB_shader_draw_parameters: gl_BaseInstanceARB
  GLuint scratchUnit = 0;       // the texture unit copies bind to (the last; no pipeline's slot)

  Context() = default;
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;
  ~Context();

  void current() { platform->makeCurrent(); }
  // Drains glGetError; each error becomes a message (with validation on) naming `where`.
  void checkErrors(std::string_view where);
  // Drains glGetError silently (after a failure that is reported as an Error).
  void clearErrors();
  void label(GLenum type, GLuint id, std::string_view name) const;
};

[[noreturn]] void fail(std::string_view what);
using rb::describeObject;
const char* glErrorName(GLenum e);

// ---------------------------------------------------------------------------------------------
// Formats and enums (gl_format.cpp).
struct GLFormat {
  GLenum internal = 0, format = 0, type = 0;
};
GLFormat toGL(rhi::Format f);
GLenum toGL(rhi::CompareOp op);
GLenum toGL(rhi::BlendFactor f);
GLenum toGL(rhi::BlendOp op);
GLenum toGL(rhi::Topology t);
GLenum toGLWrap(rhi::AddressMode a);
struct GLVertexFormat {
  GLint components;
  GLenum type;
  bool normalized;
  bool integer;
};
GLVertexFormat toGL(rhi::VertexFormat f);
GLenum textureTarget(rhi::TextureType t);
// Fills the capabilities from the context (limits, features, formats).
void fillCaps(Context& ctx, rhi::Capabilities& caps);

// ---------------------------------------------------------------------------------------------
// Objects (gl_resources.cpp, gl_shader.cpp).
struct GLBuffer final : rb::BufferObject {
  std::shared_ptr<Context> ctx;
  GLuint id = 0;
  uint64_t size = 0;
  rhi::Memory memory = rhi::Memory::Device;
  std::byte* mapped = nullptr;        // persistent mapping (4.5) or shadow.data() (3.3)
  std::vector<std::byte> shadow;      // 3.3: host copy, synchronised in flush/invalidateMapped
  std::string name;
  ~GLBuffer() override;
};

struct GLTexture final : rb::TextureObject {
  std::shared_ptr<Context> ctx;
  GLuint id = 0;
  GLenum target = GL_TEXTURE_2D;
  GLFormat fmt;
  rhi::TextureDesc desc;
  GLint baseLevel = 0, maxLevel = 1000;  // current GL_TEXTURE_BASE/MAX_LEVEL
  // Views over a sub-range of an array's layers (4.5 only), by {baseMip, mipCount, baseLayer,
  // layerCount}; deleted with the texture.
  std::map<std::array<uint32_t, 4>, GLuint> layerViews;
  uint32_t layers() const {  // GL layers: array layers, 6 cube faces, 3D depth at mip 0
    return desc.type == rhi::TextureType::Cube ? 6u : desc.type == rhi::TextureType::Tex2DArray ? desc.layers : 1u;
  }
  ~GLTexture() override;
};

struct GLSampler final : rb::SamplerObject {
  std::shared_ptr<Context> ctx;
  GLuint id = 0;
  ~GLSampler() override;
};

struct GLShader final : rb::ShaderObject {
  std::vector<uint32_t> words;
  rhi::ShaderReflection reflection;
  std::string glsl;  // the translation with the module's own bindings (checked at load time)
};

// Where one (set, binding) of a pipeline lives in GL.
struct GLSlot {
  uint32_t set = 0, binding = 0;
  rhi::BindingType type = rhi::BindingType::UniformBuffer;
  GLuint index = 0;  // UBO binding, SSBO binding, texture unit or image unit
};

struct GLPipeline final : rb::PipelineObject {
  std::shared_ptr<Context> ctx;
  GLuint program = 0;
  bool compute = false;
  std::string name;
  std::vector<GLSlot> slots;  // sorted by (set, binding), as the bindings
  uint32_t pushConstantSize = 0;
  uint32_t pushBlockSize = 0;  // GL_UNIFORM_BLOCK_DATA_SIZE of the push constant block
  GLint baseInstanceLocation = -1;
  // Graphics state.
  rhi::GraphicsPipelineDesc desc;
  GLenum mode = GL_TRIANGLES;
  ~GLPipeline() override;
};

constexpr GLuint kPushConstantBinding = 0;  // the reserved UBO binding of push constants

std::unique_ptr<rb::BufferObject> createBuffer(const std::shared_ptr<Context>& ctx, const rhi::BufferDesc& desc);
std::unique_ptr<rb::TextureObject> createTexture(const std::shared_ptr<Context>& ctx, const rhi::TextureDesc& desc);
std::unique_ptr<rb::SamplerObject> createSampler(const std::shared_ptr<Context>& ctx, const rhi::SamplerDesc& desc);
std::unique_ptr<rb::ShaderObject> createShader(const std::shared_ptr<Context>& ctx, std::span<const uint32_t> words,
                                               const rhi::ShaderReflection& reflection);
std::unique_ptr<rb::PipelineObject> createGraphicsPipeline(const std::shared_ptr<Context>& ctx,
                                                           const rhi::GraphicsPipelineDesc& desc, GLShader* vs,
                                                           GLShader* gs, GLShader* fs,
                                                           std::span<const rhi::BindingInfo> bindings,
                                                           uint32_t pushConstantSize);
std::unique_ptr<rb::PipelineObject> createComputePipeline(const std::shared_ptr<Context>& ctx,
                                                          const rhi::ComputePipelineDesc& desc, GLShader* cs,
                                                          std::span<const rhi::BindingInfo> bindings,
                                                          uint32_t pushConstantSize);

// ---------------------------------------------------------------------------------------------
// Submissions.
struct Frame {
  std::string name;
  std::vector<GLuint> queries;   // timestamps, indexed as written (0: none)
  std::vector<bool> written;
  GLsync fence = nullptr;
};

class GLDriver;

class GLEncoder final : public rb::Encoder {
 public:
  GLEncoder(GLDriver* driver, std::unique_ptr<Frame> frame);
  ~GLEncoder() override;

#include <squall/rhi/encoder_overrides.inc>

  std::unique_ptr<Frame> finish();

 private:
  void applyPipelineState();
  void prepareDraw(uint32_t firstInstance);
  void uploadPushConstants();

  GLDriver* driver_;
  Context* ctx_;
  const GL& gl_;
  std::unique_ptr<Frame> frame_;
  GLPipeline* pipeline_ = nullptr;
  bool stateDirty_ = true;     // the pipeline's fixed-function state must be (re)applied
  bool verticesDirty_ = true;  // attribute pointers must be (re)specified
  uint32_t attribFirstInstance_ = 0;
  GLuint fbo_ = 0;
  rb::ResolvedRenderPass pass_;
  bool renderPassGroup_ = false;
  struct VertexBinding {
    GLBuffer* buffer = nullptr;
    uint64_t offset = 0;
  };
  std::array<VertexBinding, 32> vertexBuffers_{};
  GLBuffer* indexBuffer_ = nullptr;
  GLenum indexType_ = GL_UNSIGNED_SHORT;
  uint64_t indexOffset_ = 0;
  std::array<std::byte, 256> push_{};
  bool pushDirty_ = false;
};

class GLDriver final : public rb::Driver {
 public:
  GLDriver(const rhi::DeviceDesc& desc, bool gl45);
  ~GLDriver() override;

  const rhi::DeviceInfo& info() const override { return info_; }
  const rhi::Capabilities& caps() const override { return caps_; }

  std::unique_ptr<rb::BufferObject> createBuffer(const rhi::BufferDesc& desc) override;
  std::byte* mappedPointer(rb::BufferObject* buffer) override;
  void invalidateMapped(rb::BufferObject* buffer, uint64_t offset, uint64_t size) override;
  void flushMapped(rb::BufferObject* buffer, uint64_t offset, uint64_t size) override;
  std::unique_ptr<rb::TextureObject> createTexture(const rhi::TextureDesc& desc) override;
  std::unique_ptr<rb::SamplerObject> createSampler(const rhi::SamplerDesc& desc) override;
  std::unique_ptr<rb::ShaderObject> createShader(std::span<const uint32_t> words,
                                                 const rhi::ShaderReflection& reflection) override;
  std::unique_ptr<rb::PipelineObject> createGraphicsPipeline(const rhi::GraphicsPipelineDesc& desc,
                                                             rb::ShaderObject* vs, rb::ShaderObject* gs,
                                                             rb::ShaderObject* fs,
                                                             std::span<const rhi::BindingInfo> bindings,
                                                             uint32_t pushConstantSize) override;
  std::unique_ptr<rb::PipelineObject> createComputePipeline(const rhi::ComputePipelineDesc& desc,
                                                            rb::ShaderObject* cs,
                                                            std::span<const rhi::BindingInfo> bindings,
                                                            uint32_t pushConstantSize) override;

  std::unique_ptr<rb::Encoder> begin(std::string_view name, uint32_t timestampCount) override;
  rhi::SubmitId submit(std::unique_ptr<rb::Encoder> encoder) override;
  rhi::SubmitId completed() override;
  void wait(rhi::SubmitId serial) override;
  std::vector<uint64_t> timestamps(rhi::SubmitId serial) override;
  std::vector<std::string> takeMessages() override;

  Context& context() { return *ctx_; }
  // The push constant ring: a uniform buffer sub-allocated per upload.
  GLuint pushRing() const { return pushRing_; }
  uint64_t allocatePush(uint32_t size);

 private:
  void retire(rhi::SubmitId serial, std::unique_ptr<Frame> f);

  std::shared_ptr<Context> ctx_;
  rhi::DeviceInfo info_;
  rhi::Capabilities caps_;
  rb::InFlight<Frame> inFlight_;
  rb::KeptTimings<std::vector<uint64_t>> timestamps_;
  GLuint pushRing_ = 0;
  uint64_t pushRingSize_ = 0, pushRingHead_ = 0;
};

}  // namespace squall::backends::opengl
