// squall rhi — the backend interface: what a backend implements, and nothing a technique sees.
//
// This header belongs to the squall_rhi_backend target, which backends (and the tools and tests
// that reach a backend's driver) link; squall_techniques cannot include it (the build holds it:
// tests/toolchain/layers). The rhi Device owns handles, validates every call, tracks hazards and
// lifetimes, and hands each backend only valid, resolved work:
//   * objects: create/destroy of buffers, textures, samplers, shaders, pipelines — each backend
//     derives its own object types from the empty bases below;
//   * submissions: the rhi walks a recorded CommandList and calls an Encoder with resolved
//     objects and the barriers it computed (the commands: commands.inc); Driver::submit then
//     executes it.
// What every backend keeps the same way (serials of submissions in flight, the timestamps kept,
// mip extents) is in backend_support.h. A new backend starts as a Driver whose methods throw
// "not implemented" and grows from there.
#pragma once

#include <squall/rhi/reflection.h>
#include <squall/rhi/types.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace squall::rhi::backend {

struct BufferObject {
  virtual ~BufferObject() = default;
};
struct TextureObject {
  virtual ~TextureObject() = default;
};
struct SamplerObject {
  virtual ~SamplerObject() = default;
};
struct ShaderObject {
  virtual ~ShaderObject() = default;
};
struct PipelineObject {
  virtual ~PipelineObject() = default;
};

// Pipeline stages and memory accesses, as Vulkan's synchronization model names them. The rhi's
// hazard tracker computes barriers in these terms, per resource; GL maps them to glMemoryBarrier
// bits, the CPU backend to nothing (its commands run one after another).
enum Stage : uint32_t {
  kStageDrawIndirect = 1u << 0,
  kStageVertexInput = 1u << 1,
  kStageVertexShader = 1u << 2,
  kStageGeometryShader = 1u << 3,
  kStageFragmentShader = 1u << 4,
  kStageDepthTests = 1u << 5,  // early and late fragment tests
  kStageColorOutput = 1u << 6,
  kStageComputeShader = 1u << 7,
  kStageTransfer = 1u << 8,
  kStageHost = 1u << 9,
};

enum Access : uint32_t {
  kAccessIndirectRead = 1u << 0,
  kAccessIndexRead = 1u << 1,
  kAccessVertexRead = 1u << 2,
  kAccessUniformRead = 1u << 3,
  kAccessShaderRead = 1u << 4,   // sampled textures, storage reads
  kAccessShaderWrite = 1u << 5,  // storage writes
  kAccessColorRead = 1u << 6,
  kAccessColorWrite = 1u << 7,
  kAccessDepthRead = 1u << 8,
  kAccessDepthWrite = 1u << 9,
  kAccessTransferRead = 1u << 10,
  kAccessTransferWrite = 1u << 11,
  kAccessHostRead = 1u << 12,
  kAccessHostWrite = 1u << 13,
};
constexpr uint32_t kWriteAccesses = kAccessShaderWrite | kAccessColorWrite | kAccessDepthWrite |
                                    kAccessTransferWrite | kAccessHostWrite;

// What a use of a texture subresource needs its layout to be (Vulkan's image layouts; GL and the
// CPU backend have none). The rhi's hazard tracker keeps each subresource's layout and moves it
// with the barrier before the use: attachments are in ColorAttachment/DepthAttachment, sampled
// textures in ShaderRead, copies in TransferSrc/TransferDst, storage images in General (and so
// is a subresource that one command or render pass uses in two ways at once, e.g. sampled and
// as a storage image).
enum class Layout : uint8_t {
  Undefined,  // a new texture, or contents about to be overwritten whole (cleared attachment)
  General,
  ColorAttachment,
  DepthAttachment,
  ShaderRead,
  TransferSrc,
  TransferDst,
};

// A memory + execution dependency: everything in srcStages that did srcAccess happens before,
// and is visible to, dstAccess in dstStages.
struct Dependency {
  uint32_t srcStages = 0, srcAccess = 0;
  uint32_t dstStages = 0, dstAccess = 0;
};

// One resource's part of a barrier: a whole buffer...
struct BufferBarrier {
  BufferObject* buffer = nullptr;
  Dependency dependency;
};
// ...or a range of a texture's subresources (for 3D textures the one layer is all slices), with
// the layout they leave (oldLayout; Undefined: the contents may be discarded) and enter.
struct TextureBarrier {
  TextureObject* texture = nullptr;
  Dependency dependency;
  uint32_t baseMip = 0, mipCount = 1, baseLayer = 0, layerCount = 1;
  Layout oldLayout = Layout::Undefined, newLayout = Layout::General;
};

// What the next command (or render pass) needs: exactly the resources it uses that an earlier
// command wrote, read or left in another layout. Never empty when an Encoder gets it.
struct Barrier {
  std::span<const BufferBarrier> buffers;
  std::span<const TextureBarrier> textures;
};

struct ResolvedAttachment {
  TextureObject* texture = nullptr;
  Format format = Format::Undefined;
  uint32_t mip = 0, layer = 0;
  LoadOp load = LoadOp::Clear;
  StoreOp store = StoreOp::Store;
  std::array<float, 4> clear{};
};

struct ResolvedRenderPass {
  std::string_view name;
  uint32_t width = 0, height = 0;  // of the attachments' mip level
  std::vector<ResolvedAttachment> colors;
  ResolvedAttachment depth;  // texture == nullptr: none
};

// One binding of the bound pipeline's layout, resolved to objects.
struct ResolvedBinding {
  uint32_t set = 0, binding = 0;
  BindingType type = BindingType::UniformBuffer;
  BufferObject* buffer = nullptr;  // buffers
  uint64_t offset = 0, size = 0;   // buffers: size is never "whole"; always resolved
  TextureObject* texture = nullptr;  // textures
  SamplerObject* sampler = nullptr;  // sampled textures
  TextureRange range;  // sampled: mips/layers (resolved, no ~0u); storage: baseMip is the mip
  Layout layout = Layout::General;  // textures: the layout the range is in (the barrier before put it there)
};

// The type an Encoder method receives for a parameter that commands.inc declares as T: a
// handle becomes the backend's object, a scalar is passed by value, a struct by reference.
template <class T>
struct ArgOf {
  using type = std::conditional_t<std::is_scalar_v<T>, T, const T&>;
};
template <>
struct ArgOf<Buffer> {
  using type = BufferObject*;
};
template <>
struct ArgOf<Texture> {
  using type = TextureObject*;
};
template <>
struct ArgOf<Pipeline> {
  using type = PipelineObject*;
};
template <class T>
struct ArgOf<std::span<T>> {
  using type = std::span<T>;
};
template <>
struct ArgOf<std::string_view> {
  using type = std::string_view;
};
template <class T>
using Arg = typename ArgOf<T>::type;

// Expansions of a commands.inc parameter list, "(Type, name), ...":
//   SQUALL_ENCODER_PARAMS   Arg<Type> name, ...   (an Encoder method's parameters)
//   SQUALL_COMMAND_FIELDS   Type name{}; ...      (a recorded command's fields)
//   SQUALL_COMMAND_ARGS     resolve(c.name), ...  (a walker's call, from a recorded command c)
#define SQUALL_ENCODER_PARAMS(...) \
  SQUALL_DETAIL_MAP(SQUALL_DETAIL_PARAM, SQUALL_DETAIL_COMMA __VA_OPT__(, ) __VA_ARGS__)
#define SQUALL_COMMAND_FIELDS(...) \
  SQUALL_DETAIL_MAP(SQUALL_DETAIL_FIELD, SQUALL_DETAIL_NONE __VA_OPT__(, ) __VA_ARGS__)
#define SQUALL_COMMAND_ARGS(...) \
  SQUALL_DETAIL_MAP(SQUALL_DETAIL_RESOLVE, SQUALL_DETAIL_COMMA __VA_OPT__(, ) __VA_ARGS__)
#define SQUALL_DETAIL_PARAM(Type, name) ::squall::rhi::backend::Arg<Type> name
#define SQUALL_DETAIL_FIELD(Type, name) Type name{};
#define SQUALL_DETAIL_RESOLVE(Type, name) resolve(c.name)
#define SQUALL_DETAIL_COMMA() ,
#define SQUALL_DETAIL_NONE()
// SQUALL_DETAIL_MAP(f, sep, pairs...): f(Type, name) for each pair, sep() between two.
#define SQUALL_DETAIL_MAP(f, sep, ...) \
  SQUALL_DETAIL_CAT(SQUALL_DETAIL_MAP_, SQUALL_DETAIL_COUNT(__VA_ARGS__))(f, sep __VA_OPT__(, ) __VA_ARGS__)
#define SQUALL_DETAIL_COUNT(...) SQUALL_DETAIL_COUNT_(__VA_ARGS__ __VA_OPT__(, ) 6, 5, 4, 3, 2, 1, 0)
#define SQUALL_DETAIL_COUNT_(a, b, c, d, e, f, n, ...) n
#define SQUALL_DETAIL_CAT(a, b) SQUALL_DETAIL_CAT_(a, b)
#define SQUALL_DETAIL_CAT_(a, b) a##b
#define SQUALL_DETAIL_MAP_0(f, sep)
#define SQUALL_DETAIL_MAP_1(f, sep, p) f p
#define SQUALL_DETAIL_MAP_2(f, sep, p, ...) f p sep() SQUALL_DETAIL_MAP_1(f, sep, __VA_ARGS__)
#define SQUALL_DETAIL_MAP_3(f, sep, p, ...) f p sep() SQUALL_DETAIL_MAP_2(f, sep, __VA_ARGS__)
#define SQUALL_DETAIL_MAP_4(f, sep, p, ...) f p sep() SQUALL_DETAIL_MAP_3(f, sep, __VA_ARGS__)
#define SQUALL_DETAIL_MAP_5(f, sep, p, ...) f p sep() SQUALL_DETAIL_MAP_4(f, sep, __VA_ARGS__)
#define SQUALL_DETAIL_MAP_6(f, sep, p, ...) f p sep() SQUALL_DETAIL_MAP_5(f, sep, __VA_ARGS__)

// Records one submission. The rhi calls these in recording order, with valid arguments (what
// each may assume: commands.inc). Every method is one entry of commands.inc.
class Encoder {
 public:
  virtual ~Encoder() = default;
#define SQUALL_ENCODER_CALL(method, ...) virtual void method(SQUALL_ENCODER_PARAMS(__VA_ARGS__)) = 0;
#include <squall/rhi/commands.inc>
};

class Driver {
 public:
  virtual ~Driver() = default;

  virtual const DeviceInfo& info() const = 0;
  virtual const Capabilities& caps() const = 0;

  // Objects. Descriptors are already validated against caps(). Names are for debug tools.
  virtual std::unique_ptr<BufferObject> createBuffer(const BufferDesc& desc) = 0;
  // Host-visible buffers (Memory::Upload / Readback): a pointer valid for the buffer's life.
  virtual std::byte* mappedPointer(BufferObject* buffer) = 0;
  // A Readback buffer's mapped range must be made visible to the host (cache invalidate) after
  // the writing submission completed, and an Upload buffer's written range flushed.
  virtual void invalidateMapped(BufferObject* buffer, uint64_t offset, uint64_t size) = 0;
  virtual void flushMapped(BufferObject* buffer, uint64_t offset, uint64_t size) = 0;
  // A new texture's contents are undefined; it is ready for any of its usages.
  virtual std::unique_ptr<TextureObject> createTexture(const TextureDesc& desc) = 0;
  virtual std::unique_ptr<SamplerObject> createSampler(const SamplerDesc& desc) = 0;
  // words are valid SPIR-V (spirv-val passed) and reflection is theirs.
  virtual std::unique_ptr<ShaderObject> createShader(std::span<const uint32_t> words,
                                                     const ShaderReflection& reflection) = 0;
  // bindings: the union of the stages' bindings, stage bits merged, sorted by (set, binding).
  virtual std::unique_ptr<PipelineObject> createGraphicsPipeline(
      const GraphicsPipelineDesc& desc, ShaderObject* vs, ShaderObject* gs, ShaderObject* fs,
      std::span<const BindingInfo> bindings, uint32_t pushConstantSize) = 0;
  virtual std::unique_ptr<PipelineObject> createComputePipeline(
      const ComputePipelineDesc& desc, ShaderObject* cs, std::span<const BindingInfo> bindings,
      uint32_t pushConstantSize) = 0;

  // Submissions. begin() returns an encoder for one submission with room for timestampCount
  // timestamps (0 when the device has none: begin/endTimedPass then only label the pass);
  // submit() executes it (asynchronously) and returns its serial: 1, 2, 3, ...
  virtual std::unique_ptr<Encoder> begin(std::string_view name, uint32_t timestampCount) = 0;
  virtual SubmitId submit(std::unique_ptr<Encoder> encoder) = 0;
  // The highest serial whose work has completed (all serials below it have too).
  virtual SubmitId completed() = 0;
  virtual void wait(SubmitId serial) = 0;
  // Timestamps of a submission, in ns, indexed as written (waits for it; empty when it was begun
  // with no timestamps). Kept for the submissions KeptTimings keeps (backend_support.h); asking
  // for an older one throws Error.
  virtual std::vector<uint64_t> timestamps(SubmitId serial) = 0;

  // Validation/debug messages the API reported since the last call (empty when validation is
  // off). Each message is one line, starting with its message id.
  virtual std::vector<std::string> takeMessages() = 0;

  // What the backend holds of the device's own memory allocations (Vulkan: VkDeviceMemory
  // objects, the blocks resources are placed in). A backend that does not manage device memory
  // itself (GL, cpu) reports none.
  struct MemoryReport {
    bool managed = false;     // false: the fields below mean nothing
    uint64_t allocations = 0;  // live device-memory allocations: blocks + dedicated
    uint64_t blocks = 0, blockBytes = 0;
    uint64_t dedicated = 0, dedicatedBytes = 0;
    uint64_t resources = 0, usedBytes = 0;  // resources placed and the bytes they take
  };
  virtual MemoryReport memoryReport() { return {}; }
};

// How each backend plugs in: a name and a factory (see backends/registry.cpp).
struct BackendEntry {
  const char* name;
  // Creates the driver or throws Error saying why it cannot exist here (no ICD, no context...).
  std::unique_ptr<Driver> (*create)(const DeviceDesc& desc);
  // The DeviceDesc::platform values it accepts, comma-separated, default first ("": none).
  const char* platforms = "";
};

}  // namespace squall::rhi::backend

namespace squall::rhi {
class Device;
// The driver behind a device: for backend-specific tools and benchmarks only, never techniques.
backend::Driver& driverOf(Device& device);
}  // namespace squall::rhi
