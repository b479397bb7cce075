// squall rhi — value types: handles, formats, descriptors, capabilities.
//
// Every descriptor is a plain struct whose zero (default) value is a sensible default, so a
// caller sets only what differs. Nothing here names a graphics API.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace squall {

// Every error squall reports: what was wrong and where (resource, shader, file, key).
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace squall

namespace squall::rhi {

// ---------------------------------------------------------------------------------------------
// Handles: a slot index and a generation. The generation of a destroyed slot is bumped, so a
// stale handle is detected (and reported with the resource's name), never dereferenced.
// generation 0 is never issued: a default-constructed handle is "none".
template <class Tag>
struct Handle {
  uint32_t index = 0;
  uint32_t generation = 0;
  explicit operator bool() const { return generation != 0; }
  friend bool operator==(Handle a, Handle b) { return a.index == b.index && a.generation == b.generation; }
  friend bool operator!=(Handle a, Handle b) { return !(a == b); }
};
using Buffer = Handle<struct BufferTag>;
using Texture = Handle<struct TextureTag>;
using Sampler = Handle<struct SamplerTag>;
using Shader = Handle<struct ShaderTag>;
using Pipeline = Handle<struct PipelineTag>;

// ---------------------------------------------------------------------------------------------
// Formats. The set is what squall's techniques and conformance suite use; each backend reports
// per format what it can do with it (FormatCaps).
enum class Format : uint8_t {
  Undefined,
  R8Unorm,
  R8Snorm,
  RG8Unorm,
  RG8Snorm,
  RGBA8Unorm,
  RGBA8Srgb,
  R16F,
  RG16F,
  RGBA16F,
  R11G11B10F,
  R32F,
  RG32F,
  RGBA32F,
  R32Uint,
  R32Sint,
  RG32Uint,
  RGBA32Uint,
  D16Unorm,
  D32F,
  Count
};
constexpr size_t kFormatCount = static_cast<size_t>(Format::Count);

enum class FormatKind : uint8_t { None, Unorm, Snorm, Srgb, Float, PackedFloat, Uint, Sint, Depth };

struct FormatInfo {
  const char* name;
  uint32_t bytesPerTexel;
  uint32_t channels;
  FormatKind kind;
};
const FormatInfo& formatInfo(Format f);
inline bool isDepthFormat(Format f) { return formatInfo(f).kind == FormatKind::Depth; }
inline bool isIntegerFormat(Format f) {
  return formatInfo(f).kind == FormatKind::Uint || formatInfo(f).kind == FormatKind::Sint;
}

// What a device can do with a format (bit flags).
enum FormatCaps : uint32_t {
  kFormatSampled = 1u << 0,       // sampled with texelFetch / nearest filtering
  kFormatFilter = 1u << 1,        // linear filtering
  kFormatStorage = 1u << 2,       // storage image (imageLoad/imageStore)
  kFormatStorageAtomic = 1u << 3, // imageAtomic*
  kFormatRenderTarget = 1u << 4,  // colour attachment
  kFormatBlend = 1u << 5,         // blending on a colour attachment
  kFormatDepthTarget = 1u << 6,   // depth attachment
};

// ---------------------------------------------------------------------------------------------
// Buffers.
enum BufferUsage : uint32_t {
  kBufferVertex = 1u << 0,
  kBufferIndex = 1u << 1,
  kBufferUniform = 1u << 2,
  kBufferStorage = 1u << 3,
  kBufferIndirect = 1u << 4,
  // Every buffer can be the source and destination of copies; no flag needed.
};

enum class Memory : uint8_t {
  Device,    // GPU-local; written with Device::writeBuffer or by the GPU
  Upload,    // host-visible, written through Device::map; read by the GPU
  Readback,  // host-visible and cached; written by the GPU, read through Device::map
};

struct BufferDesc {
  uint64_t size = 0;
  uint32_t usage = 0;  // BufferUsage bits
  Memory memory = Memory::Device;
  std::string name;
};

// ---------------------------------------------------------------------------------------------
// Textures.
enum class TextureType : uint8_t { Tex2D, Tex2DArray, Tex3D, Cube };

enum TextureUsage : uint32_t {
  kTextureSampled = 1u << 0,
  kTextureStorage = 1u << 1,
  kTextureRenderTarget = 1u << 2,  // colour or depth attachment, by format
};

struct TextureDesc {
  TextureType type = TextureType::Tex2D;
  Format format = Format::RGBA8Unorm;
  uint32_t width = 1;
  uint32_t height = 1;
  uint32_t depth = 1;   // Tex3D only
  uint32_t layers = 1;  // Tex2DArray only; a Cube always has 6
  uint32_t mips = 1;
  uint32_t usage = kTextureSampled;  // TextureUsage bits
  std::string name;
};

// The size of mip level `mip` of a texture dimension of `base` texels (never below 1).
constexpr uint32_t mipExtent(uint32_t base, uint32_t mip) { return base >> mip ? base >> mip : 1u; }

// A range of mips and layers (for 3D textures, layers are depth slices).
struct TextureRange {
  uint32_t baseMip = 0;
  uint32_t mipCount = ~0u;  // ~0u: to the last mip
  uint32_t baseLayer = 0;
  uint32_t layerCount = ~0u;
};

// ---------------------------------------------------------------------------------------------
// Samplers.
enum class Filter : uint8_t { Nearest, Linear };
enum class AddressMode : uint8_t { Repeat, ClampToEdge, MirroredRepeat };
enum class CompareOp : uint8_t { Never, Less, Equal, LessEqual, Greater, NotEqual, GreaterEqual, Always };

struct SamplerDesc {
  Filter minFilter = Filter::Nearest;
  Filter magFilter = Filter::Nearest;
  Filter mipFilter = Filter::Nearest;
  AddressMode addressU = AddressMode::Repeat;
  AddressMode addressV = AddressMode::Repeat;
  AddressMode addressW = AddressMode::Repeat;
  float minLod = 0.0f;
  float maxLod = 1000.0f;
  bool compare = false;  // depth-compare sampler (sampler2DShadow)
  CompareOp compareOp = CompareOp::LessEqual;
  std::string name;
};

// ---------------------------------------------------------------------------------------------
// Shaders: SPIR-V words. The stage comes from the module's entry point ("main").
struct ShaderDesc {
  const uint32_t* spirv = nullptr;
  size_t wordCount = 0;
  std::string name;
};

// ---------------------------------------------------------------------------------------------
// Pipelines.
enum class VertexFormat : uint8_t { Float, Float2, Float3, Float4, UByte4Norm, Uint, Uint2, Uint4, Int, Int4 };

struct VertexAttribute {
  uint32_t location = 0;
  VertexFormat format = VertexFormat::Float3;
  uint32_t offset = 0;
  uint32_t buffer = 0;  // vertex buffer slot
};

struct VertexBufferLayout {
  uint32_t stride = 0;
  bool perInstance = false;
};

struct VertexLayout {
  std::vector<VertexBufferLayout> buffers;
  std::vector<VertexAttribute> attributes;
};

enum class Topology : uint8_t { Triangles, TriangleStrip, Lines, LineStrip, Points };
enum class CullMode : uint8_t { None, Front, Back };
enum class FrontFace : uint8_t { CounterClockwise, Clockwise };

enum class BlendFactor : uint8_t {
  Zero, One, SrcColor, OneMinusSrcColor, DstColor, OneMinusDstColor,
  SrcAlpha, OneMinusSrcAlpha, DstAlpha, OneMinusDstAlpha,
};
enum class BlendOp : uint8_t { Add, Subtract, ReverseSubtract, Min, Max };

struct BlendState {
  bool enabled = false;
  BlendFactor srcColor = BlendFactor::One;
  BlendFactor dstColor = BlendFactor::Zero;
  BlendOp colorOp = BlendOp::Add;
  BlendFactor srcAlpha = BlendFactor::One;
  BlendFactor dstAlpha = BlendFactor::Zero;
  BlendOp alphaOp = BlendOp::Add;
  uint8_t writeMask = 0xF;  // bit 0 = R ... bit 3 = A
};

struct ColorTargetState {
  Format format = Format::RGBA8Unorm;
  BlendState blend;
};

struct DepthState {
  Format format = Format::Undefined;  // Undefined: no depth attachment
  bool test = false;
  bool write = false;
  CompareOp compare = CompareOp::Less;
  float biasConstant = 0.0f;
  float biasSlope = 0.0f;
};

struct GraphicsPipelineDesc {
  Shader vertex;
  Shader geometry;  // optional
  Shader fragment;  // optional (depth-only passes)
  VertexLayout vertexLayout;
  Topology topology = Topology::Triangles;
  CullMode cull = CullMode::None;
  FrontFace frontFace = FrontFace::CounterClockwise;
  std::vector<ColorTargetState> colorTargets;
  DepthState depth;
  std::string name;
};

struct ComputePipelineDesc {
  Shader compute;
  std::string name;
};

// ---------------------------------------------------------------------------------------------
// Render passes. Conventions (every backend): framebuffer row 0 is the top row, NDC y = -1 is
// the top edge, NDC depth range is [0, 1] — Vulkan's conventions.
enum class LoadOp : uint8_t { Clear, Load, DontCare };
enum class StoreOp : uint8_t { Store, DontCare };

struct ColorAttachment {
  Texture texture;
  uint32_t mip = 0;
  uint32_t layer = 0;  // array layer, cube face, or 3D slice
  LoadOp load = LoadOp::Clear;
  StoreOp store = StoreOp::Store;
  std::array<float, 4> clear{0, 0, 0, 0};  // integer formats: the values are converted
};

struct DepthAttachment {
  Texture texture;  // none: no depth
  uint32_t mip = 0;
  uint32_t layer = 0;
  LoadOp load = LoadOp::Clear;
  StoreOp store = StoreOp::Store;
  float clear = 1.0f;
};

struct RenderPassDesc {
  std::string name;
  std::vector<ColorAttachment> colors;
  DepthAttachment depth;
};

struct Viewport {
  float x = 0, y = 0, width = 0, height = 0;
  float minDepth = 0, maxDepth = 1;
};

struct Rect {
  int32_t x = 0, y = 0;
  uint32_t width = 0, height = 0;
};

enum class IndexType : uint8_t { Uint16, Uint32 };

// Copies between buffers and textures. Buffer data is tightly packed rows of texels.
struct BufferTextureCopy {
  uint64_t bufferOffset = 0;
  uint32_t mip = 0;
  uint32_t layer = 0;      // first array layer / cube face / 3D slice
  uint32_t layerCount = 1;
  uint32_t x = 0, y = 0;
  uint32_t width = 0, height = 0;  // 0: the whole mip
};

struct TextureCopy {
  uint32_t srcMip = 0, srcLayer = 0, srcX = 0, srcY = 0;
  uint32_t dstMip = 0, dstLayer = 0, dstX = 0, dstY = 0;
  uint32_t width = 0, height = 0;  // 0: the whole source mip
  uint32_t layerCount = 1;
};

// Indirect argument layouts (as in Vulkan, GL and D3D).
struct DrawIndirectArgs {
  uint32_t vertexCount, instanceCount, firstVertex, firstInstance;
};
struct DrawIndexedIndirectArgs {
  uint32_t indexCount, instanceCount, firstIndex;
  int32_t vertexOffset;
  uint32_t firstInstance;
};
struct DispatchIndirectArgs {
  uint32_t x, y, z;
};

// ---------------------------------------------------------------------------------------------
// What a device can do, reported honestly by its backend.
struct Limits {
  uint32_t maxTexture2D = 0;
  uint32_t maxTexture3D = 0;
  uint32_t maxTextureCube = 0;
  uint32_t maxTextureLayers = 0;
  uint32_t maxColorTargets = 0;
  uint32_t maxVertexAttributes = 0;
  uint32_t maxVertexBuffers = 0;
  uint64_t maxBufferSize = 0;
  uint32_t maxUniformBufferRange = 0;
  uint64_t maxStorageBufferRange = 0;
  uint32_t maxPushConstantSize = 0;
  uint32_t uniformBufferAlignment = 0;  // offset alignment of uniform bindings
  uint32_t storageBufferAlignment = 0;  // offset alignment of storage bindings
  std::array<uint32_t, 3> maxWorkgroupSize{0, 0, 0};
  uint32_t maxWorkgroupInvocations = 0;
  std::array<uint32_t, 3> maxWorkgroupCount{0, 0, 0};
  uint32_t maxSharedMemory = 0;
  uint32_t maxGeometryOutputVertices = 0;
  uint32_t maxViewportSize = 0;
  // The point sizes rasterized: gl_PointSize is clamped to [min, max] (Vulkan's pointSizeRange,
  // GL's POINT_SIZE_RANGE); {1, 1} where points are not rasterized.
  std::array<float, 2> pointSizeRange{1, 1};
  double timestampPeriodNs = 0;  // 0: no timestamps
};

struct Capabilities {
  // One bool per capability of capabilities.inc, false unless the backend reports it.
#define SQUALL_CAPABILITY(name, label) bool name = false;
#include <squall/rhi/capabilities.inc>
  std::array<uint32_t, kFormatCount> formats{};  // FormatCaps bits per Format
  Limits limits;

  uint32_t format(Format f) const { return formats[static_cast<size_t>(f)]; }
};

// Every capability, in the order of capabilities.inc: its name (the field's, as tier files
// spell it), a label for people (`squall devices`), and the field.
struct CapabilityField {
  const char* name;
  const char* label;
  bool Capabilities::*field;
};
inline constexpr CapabilityField kCapabilityFields[] = {
#define SQUALL_CAPABILITY(name, label) {#name, label, &Capabilities::name},
#include <squall/rhi/capabilities.inc>
};

struct DeviceInfo {
  std::string backend;     // "vulkan", "opengl", "cpu"
  std::string deviceName;  // e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"
  std::string driver;      // driver name and version
  std::string api;         // e.g. "Vulkan 1.3.230"
  bool validation = false; // the API's validation/debug layer is active
};

struct DeviceDesc {
  std::string backend;       // empty: the first backend that can be created here
  std::string platform;      // how its context comes to exist, for backends that have a choice
                             // (opengl: "osmesa" or "egl"; empty: the backend's default)
  bool validation = false;   // API validation (Vulkan layer, GL debug context)
  bool debugNames = true;    // name API objects (VK_EXT_debug_utils, KHR_debug labels)
  std::string pipelineCache; // cpu: the folder of shaders compiled at run time (SPIR-V with no
                             // build-time translation); empty: $XDG_CACHE_HOME/squall/cpu, else
                             // ~/.cache/squall/cpu. Not writable: kept in memory, with a note.
};

// Timestamps of one pass of a submission, in nanoseconds on the device's clock.
struct PassTiming {
  std::string name;
  uint64_t beginNs = 0;
  uint64_t endNs = 0;
};

using SubmitId = uint64_t;

// A texture slice read back to the host: tightly packed rows, top row first.
struct ImageData {
  Format format = Format::Undefined;
  uint32_t width = 0, height = 0;
  std::vector<std::byte> bytes;
  const std::byte* texel(uint32_t x, uint32_t y) const {
    return bytes.data() + (size_t(y) * width + x) * formatInfo(format).bytesPerTexel;
  }
};

const char* toString(TextureType t);
const char* toString(VertexFormat f);

}  // namespace squall::rhi
