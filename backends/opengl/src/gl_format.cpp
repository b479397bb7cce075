// Format and enum mappings, and the capabilities report (from the context, never assumed).
#include <algorithm>

#include "gl_internal.h"

namespace squall::backends::opengl {

using rhi::Format;

GLFormat toGL(Format f) {
  switch (f) {
    case Format::R8Unorm: return {GL_R8, GL_RED, GL_UNSIGNED_BYTE};
    case Format::R8Snorm: return {GL_R8_SNORM, GL_RED, GL_BYTE};
    case Format::RG8Unorm: return {GL_RG8, GL_RG, GL_UNSIGNED_BYTE};
    case Format::RG8Snorm: return {GL_RG8_SNORM, GL_RG, GL_BYTE};
    case Format::RGBA8Unorm: return {GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE};
    case Format::RGBA8Srgb: return {GL_SRGB8_ALPHA8, GL_RGBA, GL_UNSIGNED_BYTE};
    case Format::R16F: return {GL_R16F, GL_RED, GL_HALF_FLOAT};
    case Format::RG16F: return {GL_RG16F, GL_RG, GL_HALF_FLOAT};
    case Format::RGBA16F: return {GL_RGBA16F, GL_RGBA, GL_HALF_FLOAT};
    // Vulkan's B10G11R11_UFLOAT_PACK32: R in bits 0..10, as GL's UNSIGNED_INT_10F_11F_11F_REV.
    case Format::R11G11B10F: return {GL_R11F_G11F_B10F, GL_RGB, GL_UNSIGNED_INT_10F_11F_11F_REV};
    case Format::R32F: return {GL_R32F, GL_RED, GL_FLOAT};
    case Format::RG32F: return {GL_RG32F, GL_RG, GL_FLOAT};
    case Format::RGBA32F: return {GL_RGBA32F, GL_RGBA, GL_FLOAT};
    case Format::R32Uint: return {GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT};
    case Format::R32Sint: return {GL_R32I, GL_RED_INTEGER, GL_INT};
    case Format::RG32Uint: return {GL_RG32UI, GL_RG_INTEGER, GL_UNSIGNED_INT};
    case Format::RGBA32Uint: return {GL_RGBA32UI, GL_RGBA_INTEGER, GL_UNSIGNED_INT};
    case Format::D16Unorm: return {GL_DEPTH_COMPONENT16, GL_DEPTH_COMPONENT, GL_UNSIGNED_SHORT};
    case Format::D32F: return {GL_DEPTH_COMPONENT32F, GL_DEPTH_COMPONENT, GL_FLOAT};
    default: return {};
  }
}

GLenum toGL(rhi::CompareOp op) {
  switch (op) {
    case rhi::CompareOp::Never: return GL_NEVER;
    case rhi::CompareOp::Less: return GL_LESS;
    case rhi::CompareOp::Equal: return GL_EQUAL;
    case rhi::CompareOp::LessEqual: return GL_LEQUAL;
    case rhi::CompareOp::Greater: return GL_GREATER;
    case rhi::CompareOp::NotEqual: return GL_NOTEQUAL;
    case rhi::CompareOp::GreaterEqual: return GL_GEQUAL;
    case rhi::CompareOp::Always: return GL_ALWAYS;
  }
  return GL_ALWAYS;
}

GLenum toGL(rhi::BlendFactor f) {
  switch (f) {
    case rhi::BlendFactor::Zero: return GL_ZERO;
    case rhi::BlendFactor::One: return GL_ONE;
    case rhi::BlendFactor::SrcColor: return GL_SRC_COLOR;
    case rhi::BlendFactor::OneMinusSrcColor: return GL_ONE_MINUS_SRC_COLOR;
    case rhi::BlendFactor::DstColor: return GL_DST_COLOR;
    case rhi::BlendFactor::OneMinusDstColor: return GL_ONE_MINUS_DST_COLOR;
    case rhi::BlendFactor::SrcAlpha: return GL_SRC_ALPHA;
    case rhi::BlendFactor::OneMinusSrcAlpha: return GL_ONE_MINUS_SRC_ALPHA;
    case rhi::BlendFactor::DstAlpha: return GL_DST_ALPHA;
    case rhi::BlendFactor::OneMinusDstAlpha: return GL_ONE_MINUS_DST_ALPHA;
  }
  return GL_ONE;
}

GLenum toGL(rhi::BlendOp op) {
  switch (op) {
    case rhi::BlendOp::Add: return GL_FUNC_ADD;
    case rhi::BlendOp::Subtract: return GL_FUNC_SUBTRACT;
    case rhi::BlendOp::ReverseSubtract: return GL_FUNC_REVERSE_SUBTRACT;
    case rhi::BlendOp::Min: return GL_MIN;
    case rhi::BlendOp::Max: return GL_MAX;
  }
  return GL_FUNC_ADD;
}

GLenum toGL(rhi::Topology t) {
  switch (t) {
    case rhi::Topology::Triangles: return GL_TRIANGLES;
    case rhi::Topology::TriangleStrip: return GL_TRIANGLE_STRIP;
    case rhi::Topology::Lines: return GL_LINES;
    case rhi::Topology::LineStrip: return GL_LINE_STRIP;
    case rhi::Topology::Points: return GL_POINTS;
  }
  return GL_TRIANGLES;
}

GLenum toGLWrap(rhi::AddressMode a) {
  switch (a) {
    case rhi::AddressMode::Repeat: return GL_REPEAT;
    case rhi::AddressMode::ClampToEdge: return GL_CLAMP_TO_EDGE;
    case rhi::AddressMode::MirroredRepeat: return GL_MIRRORED_REPEAT;
  }
  return GL_REPEAT;
}

GLVertexFormat toGL(rhi::VertexFormat f) {
  switch (f) {
    case rhi::VertexFormat::Float: return {1, GL_FLOAT, false, false};
    case rhi::VertexFormat::Float2: return {2, GL_FLOAT, false, false};
    case rhi::VertexFormat::Float3: return {3, GL_FLOAT, false, false};
    case rhi::VertexFormat::Float4: return {4, GL_FLOAT, false, false};
    case rhi::VertexFormat::UByte4Norm: return {4, GL_UNSIGNED_BYTE, true, false};
    case rhi::VertexFormat::Uint: return {1, GL_UNSIGNED_INT, false, true};
    case rhi::VertexFormat::Uint2: return {2, GL_UNSIGNED_INT, false, true};
    case rhi::VertexFormat::Uint4: return {4, GL_UNSIGNED_INT, false, true};
    case rhi::VertexFormat::Int: return {1, GL_INT, false, true};
    case rhi::VertexFormat::Int4: return {4, GL_INT, false, true};
  }
  return {4, GL_FLOAT, false, false};
}

GLenum textureTarget(rhi::TextureType t) {
  switch (t) {
    case rhi::TextureType::Tex2D: return GL_TEXTURE_2D;
    case rhi::TextureType::Tex2DArray: return GL_TEXTURE_2D_ARRAY;
    case rhi::TextureType::Tex3D: return GL_TEXTURE_3D;
    case rhi::TextureType::Cube: return GL_TEXTURE_CUBE_MAP;
  }
  return GL_TEXTURE_2D;
}

namespace {

uint32_t getU(const GL& gl, GLenum e) {
  GLint v = 0;
  gl.GetIntegerv(e, &v);
  return v > 0 ? uint32_t(v) : 0u;
}

// Formats GLSL can name in an image layout qualifier (storage images), of squall's set.
bool glslImageFormat(Format f) {
  switch (f) {
    case Format::R8Unorm: case Format::R8Snorm: case Format::RG8Unorm: case Format::RG8Snorm:
    case Format::RGBA8Unorm: case Format::R16F: case Format::RG16F: case Format::RGBA16F:
    case Format::R11G11B10F: case Format::R32F: case Format::RG32F: case Format::RGBA32F:
    case Format::R32Uint: case Format::R32Sint: case Format::RG32Uint: case Format::RGBA32Uint:
      return true;
    default:
      return false;
  }
}

// GL 4.3+: what the implementation says (glGetInternalformativ).
uint32_t queriedFormatCaps(const GL& gl, Format f) {
  const GLFormat g = toGL(f);
  auto q = [&](GLenum pname) {
    GLint v = GL_NONE;
    gl.GetInternalformativ(GL_TEXTURE_2D, g.internal, pname, 1, &v);
    return v;
  };
  auto full = [&](GLenum pname) { return q(pname) == GL_FULL_SUPPORT; };
  if (q(GL_INTERNALFORMAT_SUPPORTED) != GL_TRUE) return 0;
  uint32_t caps = 0;
  const bool depth = rhi::isDepthFormat(f), integer = rhi::isIntegerFormat(f);
  if (full(GL_FRAGMENT_TEXTURE)) caps |= rhi::kFormatSampled;
  // Integer textures are never filtered in GL (incomplete with a linear filter).
  if (!integer && full(GL_FILTER)) caps |= rhi::kFormatFilter;
  if (depth) {
    if (q(GL_DEPTH_RENDERABLE) == GL_TRUE) caps |= rhi::kFormatDepthTarget;  // a boolean query
    return caps;
  }
  if (full(GL_FRAMEBUFFER_RENDERABLE)) {
    caps |= rhi::kFormatRenderTarget;
    if (!integer && full(GL_FRAMEBUFFER_BLEND)) caps |= rhi::kFormatBlend;
  }
  if (glslImageFormat(f) && full(GL_SHADER_IMAGE_LOAD) && full(GL_SHADER_IMAGE_STORE)) {
    caps |= rhi::kFormatStorage;
    // GLSL's imageAtomic* take r32ui / r32i images only.
    if (f == Format::R32Uint || f == Format::R32Sint) caps |= rhi::kFormatStorageAtomic;
  }
  return caps;
}

// GL 3.3 core has no format queries: the formats its specification requires (table 3.12 of the
// 3.3 spec; snorm formats are texturable but not required to be colour-renderable).
uint32_t requiredFormatCaps33(Format f) {
  using namespace rhi;
  const FormatKind kind = formatInfo(f).kind;
  switch (kind) {
    case FormatKind::Depth: return kFormatSampled | kFormatFilter | kFormatDepthTarget;
    case FormatKind::Snorm: return kFormatSampled | kFormatFilter;
    case FormatKind::Uint: case FormatKind::Sint: return kFormatSampled | kFormatRenderTarget;
    case FormatKind::None: return 0;
    default: return kFormatSampled | kFormatFilter | kFormatRenderTarget | kFormatBlend;
  }
}

}  // namespace

void fillCaps(Context& ctx, rhi::Capabilities& caps) {
  const GL& gl = ctx.gl;
  rhi::Limits& l = caps.limits;
  l.maxTexture2D = getU(gl, GL_MAX_TEXTURE_SIZE);
  l.maxTexture3D = getU(gl, GL_MAX_3D_TEXTURE_SIZE);
  l.maxTextureCube = getU(gl, GL_MAX_CUBE_MAP_TEXTURE_SIZE);
  l.maxTextureLayers = getU(gl, GL_MAX_ARRAY_TEXTURE_LAYERS);
  l.maxColorTargets = std::min(getU(gl, GL_MAX_DRAW_BUFFERS), getU(gl, GL_MAX_COLOR_ATTACHMENTS));
  l.maxVertexAttributes = std::min(getU(gl, GL_MAX_VERTEX_ATTRIBS), 32u);
  // Vertex buffer slots are squall's (each attribute points into its slot's buffer): as many
  // slots as attributes.
  l.maxVertexBuffers = l.maxVertexAttributes;
  // GL has no buffer size limit query; squall's buffers are sized with GLsizeiptr (and an
  // allocation the implementation cannot make is GL_OUT_OF_MEMORY, reported).
  l.maxBufferSize = 1ull << 31;
  l.maxUniformBufferRange = getU(gl, GL_MAX_UNIFORM_BLOCK_SIZE);
  // Push constants are a uniform block at a reserved binding: Vulkan's guaranteed 128 bytes.
  l.maxPushConstantSize = std::min(128u, l.maxUniformBufferRange);
  l.uniformBufferAlignment = std::max(4u, getU(gl, GL_UNIFORM_BUFFER_OFFSET_ALIGNMENT));
  l.maxGeometryOutputVertices = getU(gl, GL_MAX_GEOMETRY_OUTPUT_VERTICES);
  GLint dims[2] = {0, 0};
  gl.GetIntegerv(GL_MAX_VIEWPORT_DIMS, dims);
  l.maxViewportSize = uint32_t(std::min(dims[0], dims[1]));
  caps.geometryShader = l.maxGeometryOutputVertices > 0;
  caps.linesAndPoints = true;  // core since GL 1.0
  GLfloat pointSizes[2] = {1, 1};
  gl.GetFloatv(GL_POINT_SIZE_RANGE, pointSizes);  // core profile: no ALIASED_ range
  l.pointSizeRange = {pointSizes[0], pointSizes[1]};

  GLint bits = 0;
  gl.GetQueryiv(GL_TIMESTAMP, GL_QUERY_COUNTER_BITS, &bits);
  caps.timestamps = bits > 0;
  l.timestampPeriodNs = caps.timestamps ? 1.0 : 0.0;

  if (ctx.gl45) {
    caps.textureLayerRanges = true;  // glTextureView (4.3) over the texture's immutable storage
    caps.compute = true;
    caps.drawIndirect = true;
    caps.multiDrawIndirect = true;
    // GL applies an indirect command's baseInstance to instanced attributes but not to
    // gl_InstanceID. SPIRV-Cross's gl_InstanceIndex is gl_InstanceID + gl_BaseInstanceARB with
    // ARB_shader_draw_parameters, else + a uniform the host sets, which a first instance read
    // from GPU memory cannot reach.
    caps.drawIndirectFirstInstance = ctx.drawParameters;
    caps.storageBuffers = getU(gl, GL_MAX_COMPUTE_SHADER_STORAGE_BLOCKS) > 0;
    caps.vertexStores = getU(gl, GL_MAX_VERTEX_SHADER_STORAGE_BLOCKS) > 0 &&
                        (!caps.geometryShader || getU(gl, GL_MAX_GEOMETRY_SHADER_STORAGE_BLOCKS) > 0);
    caps.fragmentStores = getU(gl, GL_MAX_FRAGMENT_SHADER_STORAGE_BLOCKS) > 0;
    l.maxStorageBufferRange = getU(gl, GL_MAX_SHADER_STORAGE_BLOCK_SIZE);
    l.storageBufferAlignment = std::max(4u, getU(gl, GL_SHADER_STORAGE_BUFFER_OFFSET_ALIGNMENT));
    for (int i = 0; i < 3; ++i) {
      GLint v = 0;
      gl.GetIntegeri_v(GL_MAX_COMPUTE_WORK_GROUP_SIZE, i, &v);
      l.maxWorkgroupSize[i] = uint32_t(v);
      gl.GetIntegeri_v(GL_MAX_COMPUTE_WORK_GROUP_COUNT, i, &v);
      l.maxWorkgroupCount[i] = uint32_t(v);
    }
    l.maxWorkgroupInvocations = getU(gl, GL_MAX_COMPUTE_WORK_GROUP_INVOCATIONS);
    l.maxSharedMemory = getU(gl, GL_MAX_COMPUTE_SHARED_MEMORY_SIZE);
  }
  for (size_t i = 1; i < rhi::kFormatCount; ++i) {
    const Format f = static_cast<Format>(i);
    caps.formats[i] = ctx.gl45 ? queriedFormatCaps(gl, f) : requiredFormatCaps33(f);
  }
}

}  // namespace squall::backends::opengl
