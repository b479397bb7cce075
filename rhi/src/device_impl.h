// Internals of rhi::Device: handle pools, the recorded command stream, the hazard tracker.
#pragma once

#include <squall/rhi/backend_support.h>
#include <squall/rhi/device.h>
#include <squall/rhi/driver.h>

#include <deque>
#include <memory>
#include <string>
#include <variant>
#include <vector>

namespace squall::rhi {

// ---------------------------------------------------------------------------------------------
// Hazard tracking (hazards.cpp). Per buffer and per texture subresource (mip, layer): the last
// write and what has been made visible since, and the stages that read since the last write;
// per texture subresource also its layout.
struct ResourceState {
  uint32_t writeStages = 0, writeAccess = 0;
  uint32_t readStages = 0;
  uint32_t visibleStages = 0, visibleAccess = 0;
};
// Adds to `dependency` what an access of (stages, access) needs after the accesses recorded in
// `state`, and records it.
void trackAccess(ResourceState& state, uint32_t stages, uint32_t access, backend::Dependency& dependency);
inline bool empty(const backend::Dependency& d) { return d.srcStages == 0 && d.dstStages == 0; }

struct SubresourceState {
  ResourceState hazards;
  backend::Layout layout = backend::Layout::Undefined;
};
// A texture's subresources, mip-major. A 3D texture has one layer (its slices move together).
struct TextureTrack {
  uint32_t mips = 1, layers = 1;
  std::vector<SubresourceState> sub;
  void reset(uint32_t mipCount, uint32_t layerCount) {
    mips = mipCount;
    layers = layerCount;
    sub.assign(size_t(mips) * layers, {});
  }
  SubresourceState& at(uint32_t mip, uint32_t layer) { return sub[size_t(mip) * layers + layer]; }
};

// Collects the accesses of one command (or one render pass, whose accesses are hoisted before
// it) and turns them into the barrier it needs: one entry per resource that needs one, texture
// entries per run of subresources with the same dependency and layouts. Uses of one resource
// within the group are merged first (they happen at once); a texture whose overlapping uses
// need different layouts gets General for all its subresources the group touches. Scratch
// storage is kept between groups (no allocation once warm).
class BarrierBuilder {
 public:
  void addBuffer(ResourceState& state, backend::BufferObject* object, uint32_t stages, uint32_t access);
  // overwrites: the use writes the whole subresource without reading it (a cleared attachment),
  // so a layout transition may discard its contents.
  void addTexture(TextureTrack& track, backend::TextureObject* object, const TextureRange& range, uint32_t stages,
                  uint32_t access, backend::Layout layout, bool overwrites = false);
  // Resolves what was added against each resource's state (and updates it); the spans stay
  // valid until the next add. Empty when nothing needs a barrier.
  backend::Barrier build();
  static bool empty(const backend::Barrier& b) { return b.buffers.empty() && b.textures.empty(); }

 private:
  struct BufferUse {
    ResourceState* state;
    backend::BufferObject* object;
    uint32_t stages, access;
  };
  struct SubUse {
    uint32_t stages = 0, access = 0;
    backend::Layout layout = backend::Layout::Undefined;
    bool used = false, overwrites = true;
  };
  struct TextureUse {
    TextureTrack* track;
    backend::TextureObject* object;
    size_t first;  // into subUses_, track->mips * track->layers of them
    bool conflict;
  };
  std::vector<BufferUse> bufferUses_;
  std::vector<TextureUse> textureUses_;
  std::vector<SubUse> subUses_;
  std::vector<backend::BufferBarrier> buffers_;
  std::vector<backend::TextureBarrier> textures_;
};

// ---------------------------------------------------------------------------------------------
// Handle pools with generation counters.
template <class T>
struct Slot {
  T value{};
  std::string name;
  uint32_t generation = 1;
  bool alive = false;
  SubmitId lastUse = 0;
  ResourceState state;
  uint32_t destroyedGeneration = 0;
  std::string destroyedName;
};

template <class T, class H>
class Pool {
 public:
  explicit Pool(const char* kind) : kind_(kind) {}

  H add(T value, std::string name) {
    uint32_t index;
    if (free_.size() > 64 || (!free_.empty() && slots_.size() > 1024)) {  // delay reuse: better stale-handle reports
      index = free_.front();
      free_.pop_front();
    } else {
      index = uint32_t(slots_.size());
      slots_.emplace_back();
    }
    Slot<T>& s = slots_[index];
    s.value = std::move(value);
    s.name = std::move(name);
    s.alive = true;
    s.lastUse = 0;
    s.state = {};
    return H{index, s.generation};
  }

  Slot<T>& get(H h) {
    if (!h) throw Error(std::string("no ") + kind_ + " given (null handle)");
    if (h.index >= slots_.size() || h.generation > slots_[h.index].generation)
      throw Error(std::string("invalid ") + kind_ + " handle #" + std::to_string(h.index) + " (never created by this device)");
    Slot<T>& s = slots_[h.index];
    if (!s.alive || s.generation != h.generation) {
      std::string what = std::string("stale ") + kind_ + " handle #" + std::to_string(h.index) + " generation " +
                         std::to_string(h.generation) + ": the " + kind_;
      if (h.generation == s.destroyedGeneration) what += " '" + s.destroyedName + "'";
      throw Error(what + " was destroyed");
    }
    return s;
  }
  const Slot<T>& get(H h) const { return const_cast<Pool*>(this)->get(h); }

  // Marks the slot dead and returns its value (for deferred destruction).
  T remove(H h) {
    Slot<T>& s = get(h);
    s.alive = false;
    s.destroyedGeneration = s.generation;
    s.destroyedName = std::move(s.name);
    ++s.generation;
    free_.push_back(h.index);
    return std::move(s.value);
  }

  template <class F>
  void forEachAlive(F&& f) {
    for (auto& s : slots_)
      if (s.alive) f(s);
  }

 private:
  const char* kind_;
  std::deque<Slot<T>> slots_;  // a deque: references to slots stay valid as the pool grows
  std::deque<uint32_t> free_;
};

struct BufferRec {
  BufferDesc desc;
  std::unique_ptr<backend::BufferObject> object;
  std::byte* mapped = nullptr;
};
struct TextureRec {
  TextureDesc desc;
  std::unique_ptr<backend::TextureObject> object;
  TextureTrack track;  // hazards and layouts per subresource (Slot::state is unused for textures)
};
struct SamplerRec {
  SamplerDesc desc;
  std::unique_ptr<backend::SamplerObject> object;
};
struct ShaderRec {
  ShaderReflection reflection;
  std::unique_ptr<backend::ShaderObject> object;
};
struct PipelineRec {
  bool compute = false;
  std::vector<ColorTargetState> colorTargets;
  Format depthFormat = Format::Undefined;
  std::vector<VertexBufferLayout> vertexBuffers;
  std::vector<BindingInfo> bindings;
  uint32_t pushConstantSize = 0;
  std::unique_ptr<backend::PipelineObject> object;
};

// ---------------------------------------------------------------------------------------------
// The recorded command stream. Handles are kept as handles and resolved at submit, after a
// check that every resource the list references is still alive.
struct ResourceRef {
  bool texture = false;
  uint32_t index = 0, generation = 0;
};

struct AccessRecord {
  ResourceRef resource;
  uint32_t stages = 0, access = 0;
  TextureRange range;  // textures: the subresources touched (for feedback-loop checks)
  backend::Layout layout = backend::Layout::Undefined;  // textures: the layout this use needs
  bool overwrites = false;  // textures: written whole without being read (a cleared attachment)
};

// One entry of a binding table snapshot: what is bound at (set, binding) for a draw/dispatch.
struct Bound {
  uint32_t set = 0, binding = 0;
  BindingType type = BindingType::UniformBuffer;
  Buffer buffer;            // or none with uniformData: the stream's transient data
  bool uniformData = false;
  uint64_t offset = 0, size = 0;
  Texture texture;
  Sampler sampler;
  TextureRange range;
};

// The recorded commands, one per entry of commands.inc. Those it declares SQUALL_RECORDED are
// the rhi's own, here; the others' fields are the list's.
namespace cmd {
struct BeginRenderPass {
  uint32_t desc = 0;  // into CommandStream::renderPasses (kept out of the stream: commands stay small)
  uint32_t width = 0, height = 0;
  uint32_t timestamp = 0;
  uint32_t firstAccess = 0, accessCount = 0;  // every access of the pass, hoisted before it
};
struct EndRenderPass {
  uint32_t timestamp = 0;
};
struct BeginPass {
  uint32_t timestamp = 0;  // its name is CommandStream::passNames[timestamp]
};
struct EndPass {
  uint32_t timestamp = 0;
};
struct Barrier {  // accesses of the next command, outside render passes
  uint32_t firstAccess = 0, accessCount = 0;
};
struct SetBindings {
  uint32_t first = 0, count = 0;  // into CommandStream::bound
};
struct PushConstants {
  uint32_t offset = 0;
  uint32_t dataOffset = 0, size = 0;  // into CommandStream::data
};
#define SQUALL_COMMAND(Name, method, ...) \
  struct Name {                           \
    SQUALL_COMMAND_FIELDS(__VA_ARGS__)    \
  };
#include <squall/rhi/commands.inc>
// How draws are recorded: consecutive cmd::Draw with nothing between them (the same validated
// state) are one run, CommandStream::draws[first, first + count), 16 bytes a draw instead of a
// Command each; the walker hands each to Encoder::draw in order (commands.inc's Draw).
struct Draws {
  uint32_t first = 0, count = 0;
};
}  // namespace cmd

template <class First, class... Commands>
using VariantOfRest = std::variant<Commands...>;
using Command = VariantOfRest<void
#define SQUALL_COMMAND(Name, method, ...) , cmd::Name
#define SQUALL_RECORDED(Name) , cmd::Name
#include <squall/rhi/commands.inc>
                              , cmd::Draws>;
// Commands are kept small (what is large or variable-sized lives beside them in the stream):
// every command is written once when recorded and read once when walked.
static_assert(sizeof(Command) <= 72, "a recorded command grew: keep large fields out of line");

struct CommandStream {
  std::string name;
  bool timestamps = false;  // CommandOptions::timestamps
  std::vector<Command> commands;
  size_t recorded = 0;  // commands recorded, each draw of a run counted (CommandList::commandCount)
  std::vector<cmd::Draw> draws;  // of the cmd::Draws runs
  std::vector<RenderPassDesc> renderPasses;  // of the cmd::BeginRenderPass commands
  std::vector<AccessRecord> accesses;
  std::vector<Bound> bound;
  std::vector<std::byte> data;  // push constants, uniform data, updateBuffer sources
  std::vector<std::string> passNames;  // per timestamp pair
  std::vector<ResourceRef> buffers, textures;  // every buffer/texture referenced (may repeat)
  std::vector<Sampler> samplers;
  std::vector<Pipeline> pipelines;

  // Recording state.
  bool inRenderPass = false, inPass = false;
  std::string currentPass;
  std::vector<Format> passColorFormats;
  Format passDepthFormat = Format::Undefined;
  size_t renderPassCommand = 0;
  Pipeline pipeline;
  // A draw may take the last validated draw's state as it is: set by a draw that validated the
  // pipeline against the pass and recorded its bindings and vertex buffers, cleared by whatever
  // could change that outcome (setPipeline, render pass begin/end, bindings, vertex buffers, a
  // failed call). pipelineSlot: the current pipeline's slot (set by setPipeline; a pool's slots
  // never move), looked up without the pool's checks while its generation is the handle's.
  bool drawReady = false;
  const Slot<PipelineRec>* pipelineSlot = nullptr;
  std::vector<Bound> table;  // what is bound, by (set, binding), sorted
  bool bindingsDirty = true;
  std::vector<AccessRecord> bindingAccesses;  // of the last validated binding snapshot
  std::vector<Buffer> vertexBuffers;
  Buffer indexBuffer;
  IndexType indexType = IndexType::Uint32;
  uint64_t indexOffset = 0;
  bool geometryDirty = true;  // vertex buffers changed since their accesses were recorded
  bool indexDirty = true;     // the index buffer likewise

  // Empties the stream for reuse; its vectors keep their capacity (no allocation per list).
  void reset();
};

// ---------------------------------------------------------------------------------------------
struct Device::Impl {
  std::unique_ptr<backend::Driver> driver;
  Pool<BufferRec, Buffer> buffers{"buffer"};
  Pool<TextureRec, Texture> textures{"texture"};
  Pool<SamplerRec, Sampler> samplers{"sampler"};
  Pool<ShaderRec, Shader> shaders{"shader"};
  Pool<PipelineRec, Pipeline> pipelines{"pipeline"};
  SubmitId lastSubmitted = 0;
  backend::KeptTimings<std::vector<std::string>> passNames;  // of submissions with timestamps

  using Grave = std::variant<std::unique_ptr<backend::BufferObject>, std::unique_ptr<backend::TextureObject>,
                             std::unique_ptr<backend::SamplerObject>, std::unique_ptr<backend::ShaderObject>,
                             std::unique_ptr<backend::PipelineObject>>;
  std::deque<std::pair<SubmitId, Grave>> graveyard;

  void bury(SubmitId lastUse, Grave g) { graveyard.emplace_back(lastUse, std::move(g)); collect(); }
  void collect();  // frees what completed work no longer uses

  // Recycled per-submission storage: command streams and the upload buffers that carry a
  // list's transient data (uniforms, updateBuffer sources). A buffer is reusable once the
  // submission that read it has completed.
  std::vector<std::unique_ptr<CommandStream>> freeStreams;
  struct Transient {
    SubmitId busyUntil = 0;
    uint64_t size = 0;
    std::unique_ptr<backend::BufferObject> buffer;
  };
  std::vector<Transient> transients;
  Transient& acquireTransient(uint64_t size);
  BarrierBuilder barriers;  // the hazard tracker's scratch, reused by every submit

  Slot<BufferRec>& buffer(Buffer h) { return buffers.get(h); }
  Slot<TextureRec>& texture(Texture h) { return textures.get(h); }
};

}  // namespace squall::rhi
