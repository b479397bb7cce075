// Recording: every call is validated here, against the device's resources and the bound
// pipeline's reflected layout, so a backend only ever sees valid work.
#include "device_impl.h"

#include <algorithm>
#include <cstring>

namespace squall::rhi {
namespace {

using namespace backend;

std::string quoted(const std::string& s) { return "'" + s + "'"; }

uint32_t layerCountOf(const TextureDesc& d) {
  return d.type == TextureType::Tex3D ? d.depth : d.type == TextureType::Cube ? 6 : d.layers;
}

uint32_t shaderStagesOf(uint32_t stageBits) {
  uint32_t s = 0;
  if (stageBits & kStageVertex) s |= backend::kStageVertexShader;
  if (stageBits & kStageGeometry) s |= backend::kStageGeometryShader;
  if (stageBits & kStageFragment) s |= backend::kStageFragmentShader;
  if (stageBits & kStageCompute) s |= backend::kStageComputeShader;
  return s;
}

bool overlaps(const TextureRange& a, const TextureRange& b) {
  auto hit = [](uint32_t a0, uint32_t an, uint32_t b0, uint32_t bn) { return a0 < b0 + bn && b0 < a0 + an; };
  return hit(a.baseMip, a.mipCount, b.baseMip, b.mipCount) && hit(a.baseLayer, a.layerCount, b.baseLayer, b.layerCount);
}

}  // namespace

CommandList::CommandList(Device* device, std::unique_ptr<CommandStream> stream, std::string name)
    : device_(device), stream_(std::move(stream)) {
  stream_->name = std::move(name);
}

void CommandStream::reset() {
  CommandStream fresh;
  auto keep = [](auto& from, auto& to) {
    from.clear();
    std::swap(from, to);
  };
  keep(commands, fresh.commands);
  keep(draws, fresh.draws);
  keep(renderPasses, fresh.renderPasses);
  keep(accesses, fresh.accesses);
  keep(bound, fresh.bound);
  keep(data, fresh.data);
  keep(buffers, fresh.buffers);
  keep(textures, fresh.textures);
  keep(samplers, fresh.samplers);
  keep(pipelines, fresh.pipelines);
  keep(table, fresh.table);
  keep(bindingAccesses, fresh.bindingAccesses);
  *this = std::move(fresh);
}
CommandList::CommandList(CommandList&&) noexcept = default;
CommandList& CommandList::operator=(CommandList&&) noexcept = default;
CommandList::~CommandList() = default;

std::string_view CommandList::name() const { return stream_ ? std::string_view(stream_->name) : "(submitted)"; }
size_t CommandList::commandCount() const {
  if (!stream_) return 0;
  size_t n = stream_->commands.size();
  for (const Command& c : stream_->commands)  // a run of draws is one entry: count its draws
    if (const auto* run = std::get_if<cmd::Draws>(&c)) n += size_t(run->count) - 1;
  return n;
}

// Helpers shared by the recording calls. A member-less struct with access to the internals.
struct Recorder {
  Device::Impl& dev;
  CommandStream& s;

  [[noreturn]] void fail(const std::string& what) const {
    std::string where = "command list " + quoted(s.name);
    if (!s.currentPass.empty()) where += ", pass " + quoted(s.currentPass);
    throw Error(where + ": " + what);
  }

  Slot<BufferRec>& buffer(Buffer h) {
    try {
      return dev.buffer(h);
    } catch (const Error& e) {
      fail(e.what());
    }
  }
  Slot<TextureRec>& texture(Texture h) {
    try {
      return dev.texture(h);
    } catch (const Error& e) {
      fail(e.what());
    }
  }

  ResourceRef ref(Buffer h) {
    s.buffers.push_back({false, h.index, h.generation});
    return s.buffers.back();
  }
  ResourceRef ref(Texture h) {
    s.textures.push_back({true, h.index, h.generation});
    return s.textures.back();
  }

  void needUsage(Slot<BufferRec>& b, uint32_t usage, const char* as) {
    if ((b.value.desc.usage & usage) != usage)
      fail("buffer " + quoted(b.name) + " is used as " + as + " but was not created with that usage");
  }

  void checkRange(Slot<BufferRec>& b, uint64_t offset, uint64_t size, const char* what) {
    const uint64_t total = b.value.desc.size;
    if (offset > total || size > total - offset)
      fail(std::string(what) + " of " + std::to_string(size) + " bytes at offset " + std::to_string(offset) +
           " is out of range of buffer " + quoted(b.name) + " (" + std::to_string(total) + " bytes)");
  }

  void outsideRenderPass(const char* what) {
    if (s.inRenderPass) fail(std::string(what) + " inside render pass " + quoted(s.currentPass) + "; end it first");
  }

  // Records an access. Inside a render pass accesses are hoisted before the pass, so one
  // resource may not be written and otherwise used (overlapping subresources) in one pass.
  void access(ResourceRef r, uint32_t stages, uint32_t acc, const TextureRange& range = {0, ~0u, 0, ~0u},
              Layout layout = Layout::Undefined, bool overwrites = false) {
    if (s.inRenderPass) {
      auto& begin = std::get<cmd::BeginRenderPass>(s.commands[s.renderPassCommand]);
      for (uint32_t i = begin.firstAccess; i < begin.firstAccess + begin.accessCount; ++i) {
        AccessRecord& a = s.accesses[i];
        if (a.resource.texture != r.texture || a.resource.index != r.index) continue;
        if (a.stages == stages && a.access == acc && a.layout == layout && a.range.baseMip == range.baseMip &&
            a.range.mipCount == range.mipCount && a.range.baseLayer == range.baseLayer &&
            a.range.layerCount == range.layerCount)
          return;  // the same use again (e.g. the same binding for the next draw)
        const bool writes = ((a.access | acc) & kWriteAccesses) != 0;
        if (writes && (!r.texture || overlaps(a.range, range))) {
          const std::string name = r.texture ? "texture " + quoted(dev.textures.get(Texture{r.index, r.generation}).name)
                                             : "buffer " + quoted(dev.buffers.get(Buffer{r.index, r.generation}).name);
          fail(name + " is written and used otherwise in the same render pass (no barrier can go inside a "
                      "render pass): split the pass, or use other mips/layers");
        }
      }
      s.accesses.push_back({r, stages, acc, range, layout, overwrites});
      ++begin.accessCount;
      return;
    }
    s.accesses.push_back({r, stages, acc, range, layout, overwrites});
  }

  // Brackets the accesses of one command outside a render pass: the barrier they need is
  // computed at submit and placed at the Barrier command.
  size_t beginCommandAccesses() {
    s.commands.push_back(cmd::Barrier{uint32_t(s.accesses.size()), 0});
    return s.commands.size() - 1;
  }
  void endCommandAccesses(size_t at) {
    auto& b = std::get<cmd::Barrier>(s.commands[at]);
    b.accessCount = uint32_t(s.accesses.size()) - b.firstAccess;
  }

  // The current pipeline's slot: the one setPipeline validated while that pipeline lives, else
  // the checked lookup (which throws the stale-handle error).
  const Slot<PipelineRec>& currentSlot() {
    const Slot<PipelineRec>* slot = s.pipelineSlot;
    if (slot && slot->alive && slot->generation == s.pipeline.generation) return *slot;
    return dev.pipelines.get(s.pipeline);
  }
  const PipelineRec* currentPipeline() { return s.pipeline ? &currentSlot().value : nullptr; }

  const Slot<PipelineRec>& pipelineSlot(bool compute) {
    if (!s.pipeline) fail(std::string(compute ? "dispatch" : "draw") + " with no pipeline set");
    const auto& p = currentSlot();
    if (p.value.compute != compute)
      fail(std::string(compute ? "dispatch" : "draw") + " with " + (compute ? "graphics" : "compute") + " pipeline " +
           quoted(p.name));
    return p;
  }

  // Snapshots and validates what the pipeline's layout needs, and records its accesses.
  void bindingAccess(ResourceRef r, uint32_t stages, uint32_t acc, const TextureRange& range = {0, ~0u, 0, ~0u},
                     Layout layout = Layout::Undefined) {
    s.bindingAccesses.push_back({r, stages, acc, range, layout, false});
    access(r, stages, acc, range, layout);
  }

  void flushBindings(const PipelineRec& p, const std::string& pipeName) {
    if (!s.bindingsDirty) return;
    s.bindingsDirty = false;
    s.bindingAccesses.clear();
    const uint32_t first = uint32_t(s.bound.size());
    for (const BindingInfo& info : p.bindings) {
      auto it = std::find_if(s.table.begin(), s.table.end(),
                             [&](const Bound& b) { return b.set == info.set && b.binding == info.binding; });
      const std::string what = toString(info.type) + std::string(" ") + quoted(info.name) + " (set " +
                               std::to_string(info.set) + ", binding " + std::to_string(info.binding) + ")";
      if (it == s.table.end()) fail("pipeline " + quoted(pipeName) + " needs " + what + " but nothing is bound there");
      Bound b = *it;
      b.type = info.type;  // a bound buffer becomes a uniform or storage binding by the layout
      const uint32_t stages = shaderStagesOf(info.stages);
      const bool isBuffer = info.type == BindingType::UniformBuffer || info.type == BindingType::StorageBuffer;
      const bool boundBuffer = b.buffer || b.uniformData;
      if (isBuffer != boundBuffer)
        fail(what + " of pipeline " + quoted(pipeName) + " has a " + (boundBuffer ? "buffer" : "texture") + " bound");
      if (isBuffer) {
        if (b.uniformData && info.type != BindingType::UniformBuffer)
          fail(what + ": setUniforms data can only back a uniform buffer");
        if (b.size < info.minSize)
          fail(what + " needs at least " + std::to_string(info.minSize) + " bytes; " + std::to_string(b.size) +
               " are bound");
        if (b.buffer) {
          auto& buf = buffer(b.buffer);
          const bool uniform = info.type == BindingType::UniformBuffer;
          needUsage(buf, uniform ? kBufferUniform : kBufferStorage, uniform ? "a uniform buffer" : "a storage buffer");
          const auto& lim = dev.driver->caps().limits;
          const uint32_t align = uniform ? lim.uniformBufferAlignment : lim.storageBufferAlignment;
          if (align && b.offset % align)
            fail(what + ": offset " + std::to_string(b.offset) + " of buffer " + quoted(buf.name) +
                 " is not a multiple of the device's " + std::to_string(align) + "-byte alignment");
          if (uniform && b.size > lim.maxUniformBufferRange)
            fail(what + ": " + std::to_string(b.size) + " bytes exceed the device's uniform range of " +
                 std::to_string(lim.maxUniformBufferRange));
          const uint32_t acc = uniform ? uint32_t(kAccessUniformRead)
                               : info.readOnly ? uint32_t(kAccessShaderRead)
                               : info.writeOnly ? uint32_t(kAccessShaderWrite)
                                                : uint32_t(kAccessShaderRead | kAccessShaderWrite);
          bindingAccess(ref(b.buffer), stages, acc);
        }
      } else {
        auto& tex = texture(b.texture);
        const TextureDesc& d = tex.value.desc;
        const bool sampled = info.type == BindingType::SampledTexture;
        if (sampled != bool(b.sampler))
          fail(what + " of pipeline " + quoted(pipeName) + " is bound as a " + (b.sampler ? "sampled" : "storage") +
               " texture");
        if (d.type != info.textureType)
          fail(what + " is a " + toString(info.textureType) + " texture but texture " + quoted(tex.name) + " is " +
               toString(d.type));
        const FormatKind kind = formatInfo(d.format).kind;
        const ScalarType texScalar = kind == FormatKind::Uint ? ScalarType::Uint
                                     : kind == FormatKind::Sint ? ScalarType::Int
                                                                : ScalarType::Float;
        if (texScalar != info.sampledType)
          fail(what + ": the shader reads " +
               (info.sampledType == ScalarType::Uint ? "uint" : info.sampledType == ScalarType::Int ? "int" : "float") +
               " texels but texture " + quoted(tex.name) + " is " + formatInfo(d.format).name);
        const uint32_t fcaps = dev.driver->caps().format(d.format);
        if (sampled) {
          if (!(d.usage & kTextureSampled))
            fail("texture " + quoted(tex.name) + " is bound to " + what + " but was not created with kTextureSampled");
          const auto& smp = dev.samplers.get(b.sampler);
          if (smp.value.desc.compare != info.depthCompare)
            fail(what + (info.depthCompare ? " is a shadow sampler and needs a compare sampler; sampler "
                                           : " is not a shadow sampler but sampler ") +
                 quoted(smp.name) + (smp.value.desc.compare ? " compares" : " does not compare"));
          const bool linear = smp.value.desc.minFilter == Filter::Linear || smp.value.desc.magFilter == Filter::Linear ||
                              smp.value.desc.mipFilter == Filter::Linear;
          if (linear && !(fcaps & kFormatFilter) && !info.depthCompare)
            fail("texture " + quoted(tex.name) + " (" + formatInfo(d.format).name +
                 ") cannot be linearly filtered on this device, but sampler " + quoted(smp.name) + " filters linearly");
          s.samplers.push_back(b.sampler);
          bindingAccess(ref(b.texture), stages, kAccessShaderRead, b.range, Layout::ShaderRead);
        } else {
          if (!(d.usage & kTextureStorage))
            fail("texture " + quoted(tex.name) + " is bound to " + what + " but was not created with kTextureStorage");
          if (info.storageFormat != Format::Undefined && info.storageFormat != d.format)
            fail(what + " declares format " + formatInfo(info.storageFormat).name + " but texture " + quoted(tex.name) +
                 " is " + formatInfo(d.format).name);
          const uint32_t acc = info.readOnly ? uint32_t(kAccessShaderRead)
                               : info.writeOnly ? uint32_t(kAccessShaderWrite)
                                                : uint32_t(kAccessShaderRead | kAccessShaderWrite);
          bindingAccess(ref(b.texture), stages, acc, b.range, Layout::General);
        }
      }
      s.bound.push_back(b);
    }
    s.commands.push_back(cmd::SetBindings{first, uint32_t(s.bound.size()) - first});
  }

  // A dispatch with the bindings of the previous one: the same accesses again (each dispatch
  // outside a render pass gets its own barrier), without validating the snapshot again.
  void bindingsForDispatch(const PipelineRec& p, const std::string& pipeName) {
    if (s.bindingsDirty) return flushBindings(p, pipeName);
    for (const AccessRecord& a : s.bindingAccesses) s.accesses.push_back(a);
  }

  void setBound(Bound b) {
    auto it = std::lower_bound(s.table.begin(), s.table.end(), b, [](const Bound& x, const Bound& y) {
      return x.set != y.set ? x.set < y.set : x.binding < y.binding;
    });
    if (it != s.table.end() && it->set == b.set && it->binding == b.binding) *it = b;
    else s.table.insert(it, b);
    s.bindingsDirty = true;
    s.drawReady = false;
  }

  const BindingInfo& byName(std::string_view name) {
    const PipelineRec* p = currentPipeline();
    if (!p) fail("binding " + quoted(std::string(name)) + " by name needs a pipeline set first");
    for (const auto& b : p->bindings)
      if (b.name == name) return b;
    std::string names;
    for (const auto& b : p->bindings) names += (names.empty() ? "" : ", ") + b.name;
    fail("pipeline " + quoted(dev.pipelines.get(s.pipeline).name) + " has no binding named " + quoted(std::string(name)) +
         " (it has: " + (names.empty() ? "none" : names) + ")");
  }

  uint32_t appendData(std::span<const std::byte> data, uint32_t align) {
    size_t off = (s.data.size() + align - 1) / align * align;
    s.data.resize(off + data.size());
    if (!data.empty()) std::memcpy(s.data.data() + off, data.data(), data.size());
    return uint32_t(off);
  }

  void drawState(bool indexed) {
    const Slot<PipelineRec>& slot = pipelineSlot(false);
    const PipelineRec& p = slot.value;
    if (!s.inRenderPass) fail("draw outside a render pass");
    const std::string& pipeName = slot.name;
    // The pipeline must match the pass's attachments (formats and count).
    if (p.colorTargets.size() != s.passColorFormats.size())
      fail("pipeline " + quoted(pipeName) + " has " + std::to_string(p.colorTargets.size()) +
           " colour targets but the pass has " + std::to_string(s.passColorFormats.size()));
    for (size_t i = 0; i < p.colorTargets.size(); ++i)
      if (p.colorTargets[i].format != s.passColorFormats[i])
        fail("pipeline " + quoted(pipeName) + " colour target " + std::to_string(i) + " is " +
             formatInfo(p.colorTargets[i].format).name + " but the pass's attachment is " +
             formatInfo(s.passColorFormats[i]).name);
    if (p.depthFormat != s.passDepthFormat)
      fail("pipeline " + quoted(pipeName) + " depth format " + formatInfo(p.depthFormat).name +
           " does not match the pass's depth attachment (" + formatInfo(s.passDepthFormat).name + ")");
    if (s.geometryDirty || (indexed && s.indexDirty)) {
      for (size_t slot = 0; slot < p.vertexBuffers.size(); ++slot) {
        if (slot >= s.vertexBuffers.size() || !s.vertexBuffers[slot])
          fail("pipeline " + quoted(pipeName) + " reads vertex buffer slot " + std::to_string(slot) +
               " but none is set");
        access(ref(s.vertexBuffers[slot]), kStageVertexInput, kAccessVertexRead);
      }
      if (indexed) {
        if (!s.indexBuffer) fail("indexed draw with no index buffer set");
        access(ref(s.indexBuffer), kStageVertexInput, kAccessIndexRead);
        s.indexDirty = false;
      }
      s.geometryDirty = false;
    }
    flushBindings(p, pipeName);
    // What a next draw would check again gives the same answer until the state changes.
    s.drawReady = true;
  }

  // Appends a draw to the run it continues, or starts a run. Nothing after this can fail.
  void appendDraw(const cmd::Draw& d) {
    cmd::Draws* run = s.commands.empty() ? nullptr : std::get_if<cmd::Draws>(&s.commands.back());
    s.draws.push_back(d);
    if (run) {
      ++run->count;
      return;
    }
    try {
      s.commands.push_back(cmd::Draws{uint32_t(s.draws.size() - 1), 1});
    } catch (...) {
      s.draws.pop_back();
      throw;
    }
  }

  void indirectDraw(Buffer args, uint64_t offset, uint32_t drawCount, uint32_t stride, bool indexed) {
    const auto& caps = dev.driver->caps();
    if (!caps.drawIndirect) fail("indirect draws are not supported by this device");
    if (drawCount > 1 && !caps.multiDrawIndirect) fail("multi-draw indirect is not supported by this device");
    drawState(indexed);
    if (indexed && s.indexOffset != 0 && !caps.indirectIndexOffset)
      fail("indexed indirect draw with the index buffer bound at offset " + std::to_string(s.indexOffset) +
           ": this device takes indirect indices from offset 0 only");
    auto& b = buffer(args);
    needUsage(b, kBufferIndirect, "indirect arguments");
    const uint32_t argsSize = indexed ? sizeof(DrawIndexedIndirectArgs) : sizeof(DrawIndirectArgs);
    if (offset % 4 || stride % 4 || stride < argsSize) fail("indirect offset/stride misaligned");
    checkRange(b, offset, uint64_t(stride) * (drawCount ? drawCount - 1 : 0) + argsSize,
               indexed ? "indexed indirect draw" : "indirect draw");
    access(ref(args), kStageDrawIndirect, kAccessIndirectRead);
    if (indexed) s.commands.push_back(cmd::DrawIndexedIndirect{args, offset, drawCount, stride});
    else s.commands.push_back(cmd::DrawIndirect{args, offset, drawCount, stride});
  }
};

// Undoes what a recording call appended when it throws: nothing is half-recorded. The sizes are
// taken before the call and restored only when it throws (a try block costs nothing on the way
// through: no per-command exception bookkeeping).
struct Checkpoint {
  CommandStream& s;
  size_t commands = s.commands.size(), draws = s.draws.size(), renderPasses = s.renderPasses.size(),
         accesses = s.accesses.size(), bound = s.bound.size(), buffers = s.buffers.size(),
         textures = s.textures.size(), samplers = s.samplers.size(), pipelines = s.pipelines.size(),
         data = s.data.size();
  uint32_t passAccesses = s.inRenderPass ? std::get<cmd::BeginRenderPass>(s.commands[s.renderPassCommand]).accessCount : 0;
  void restore() {
    s.commands.resize(std::min(commands, s.commands.size()), cmd::EndPass{});
    s.draws.resize(std::min(draws, s.draws.size()));
    s.renderPasses.resize(std::min(renderPasses, s.renderPasses.size()));
    s.accesses.resize(accesses);
    s.bound.resize(bound);
    s.buffers.resize(buffers);
    s.textures.resize(textures);
    s.samplers.resize(samplers);
    s.pipelines.resize(pipelines);
    s.data.resize(data);
    if (s.inRenderPass) std::get<cmd::BeginRenderPass>(s.commands[s.renderPassCommand]).accessCount = passAccesses;
    s.bindingsDirty = s.geometryDirty = s.indexDirty = true;
    s.drawReady = false;
  }
};

// Runs one recording call's body: validated and recorded, or on any error nothing recorded.
template <class Body>
void record(Device::Impl& dev, CommandStream* stream, Body&& body) {
  if (!stream) throw Error("a command list was used after it was submitted");
  Checkpoint checkpoint{*stream};
  Recorder rec{dev, *stream};
  try {
    body(rec);
  } catch (...) {
    checkpoint.restore();
    throw;
  }
}

void CommandList::beginRenderPass(const RenderPassDesc& desc) {
  record(*device_->impl_, stream_.get(), [&](Recorder& rec) {
    rec.outsideRenderPass("beginRenderPass");
    if (stream_->inPass) rec.fail("beginRenderPass inside timed pass " + quoted(stream_->currentPass) + "; end it first");
    stream_->currentPass = desc.name.empty() ? "render pass" : desc.name;
    const auto& caps = device_->caps();
    if (desc.colors.empty() && !desc.depth.texture) rec.fail("render pass has no attachments");
    if (desc.colors.size() > caps.limits.maxColorTargets)
      rec.fail(std::to_string(desc.colors.size()) + " colour attachments; the device allows " +
               std::to_string(caps.limits.maxColorTargets));
    cmd::BeginRenderPass begin;
    begin.desc = uint32_t(stream_->renderPasses.size());
    begin.firstAccess = uint32_t(stream_->accesses.size());
    uint32_t w = 0, h = 0;
    std::vector<Format> formats;
    auto attach = [&](Texture t, uint32_t mip, uint32_t layer, bool depth, size_t index) {
      auto& tex = rec.texture(t);
      const TextureDesc& d = tex.value.desc;
      const std::string what = (depth ? std::string("depth attachment") : "colour attachment " + std::to_string(index)) +
                               " (texture " + quoted(tex.name) + ")";
      if (!(d.usage & kTextureRenderTarget)) rec.fail(what + " was not created with kTextureRenderTarget");
      if (isDepthFormat(d.format) != depth)
        rec.fail(what + " has format " + formatInfo(d.format).name + (depth ? ", not a depth format" : ", a depth format"));
      if (mip >= d.mips) rec.fail(what + ": mip " + std::to_string(mip) + " of " + std::to_string(d.mips));
      if (layer >= layerCountOf(d) && !(d.type == TextureType::Tex3D && layer < mipExtent(d.depth, mip)))
        rec.fail(what + ": layer " + std::to_string(layer) + " of " + std::to_string(layerCountOf(d)));
      const uint32_t mw = mipExtent(d.width, mip), mh = mipExtent(d.height, mip);
      if (w == 0) {
        w = mw;
        h = mh;
      } else if (mw != w || mh != h) {
        rec.fail(what + " is " + std::to_string(mw) + "x" + std::to_string(mh) + " but another attachment is " +
                 std::to_string(w) + "x" + std::to_string(h));
      }
      return rec.ref(t);
    };
    stream_->inRenderPass = true;  // from here accesses are hoisted into `begin`
    stream_->bindingsDirty = stream_->geometryDirty = stream_->indexDirty = true;  // re-record per pass
    stream_->drawReady = false;
    stream_->renderPassCommand = stream_->commands.size();
    stream_->commands.push_back(begin);
    stream_->renderPasses.push_back(desc);  // dropped with the command if an attachment fails (Checkpoint)
    try {
      for (size_t i = 0; i < desc.colors.size(); ++i) {
        const auto& c = desc.colors[i];
        ResourceRef r = attach(c.texture, c.mip, c.layer, false, i);
        formats.push_back(device_->desc(c.texture).format);
        const uint32_t acc = kAccessColorWrite | (c.load == LoadOp::Load ? uint32_t(kAccessColorRead) : 0u);
        rec.access(r, kStageColorOutput, acc, {c.mip, 1, c.layer, 1}, Layout::ColorAttachment, c.load != LoadOp::Load);
      }
      Format depthFormat = Format::Undefined;
      if (desc.depth.texture) {
        const auto& dd = desc.depth;
        ResourceRef r = attach(dd.texture, dd.mip, dd.layer, true, 0);
        depthFormat = device_->desc(dd.texture).format;
        rec.access(r, kStageDepthTests, kAccessDepthWrite | kAccessDepthRead, {dd.mip, 1, dd.layer, 1},
                   Layout::DepthAttachment, dd.load != LoadOp::Load);
      }
      auto& b = std::get<cmd::BeginRenderPass>(stream_->commands[stream_->renderPassCommand]);
      b.width = w;
      b.height = h;
      b.timestamp = uint32_t(stream_->passNames.size());
      stream_->passNames.push_back(stream_->currentPass);
      stream_->passColorFormats = std::move(formats);
      stream_->passDepthFormat = depthFormat;
    } catch (...) {
      // Nothing half-recorded: drop the pass and its accesses.
      stream_->accesses.resize(std::get<cmd::BeginRenderPass>(stream_->commands[stream_->renderPassCommand]).firstAccess);
      stream_->commands.pop_back();
      stream_->inRenderPass = false;
      stream_->currentPass.clear();
      throw;
    }
  });
}

void CommandList::endRenderPass() {
  record(*device_->impl_, stream_.get(), [&](Recorder& rec) {
    if (!stream_->inRenderPass) rec.fail("endRenderPass without beginRenderPass");
    auto& b = std::get<cmd::BeginRenderPass>(stream_->commands[stream_->renderPassCommand]);
    stream_->commands.push_back(cmd::EndRenderPass{b.timestamp});
    stream_->inRenderPass = false;
    stream_->drawReady = false;
    stream_->currentPass.clear();
  });
}

void CommandList::beginPass(std::string_view name) {
  record(*device_->impl_, stream_.get(), [&](Recorder& rec) {
    rec.outsideRenderPass("beginPass");
    if (stream_->inPass) rec.fail("beginPass(" + quoted(std::string(name)) + ") inside another timed pass");
    stream_->inPass = true;
    stream_->currentPass = std::string(name);
    stream_->commands.push_back(cmd::BeginPass{uint32_t(stream_->passNames.size())});
    stream_->passNames.emplace_back(name);
  });
}

void CommandList::endPass() {
  record(*device_->impl_, stream_.get(), [&](Recorder& rec) {
    if (!stream_->inPass) rec.fail("endPass without beginPass");
    stream_->inPass = false;
    stream_->currentPass.clear();
    stream_->commands.push_back(cmd::EndPass{uint32_t(stream_->passNames.size() - 1)});
  });
}

void CommandList::setPipeline(Pipeline pipeline) {
  record(*device_->impl_, stream_.get(), [&](Recorder& rec) {
    const Slot<PipelineRec>* slot = nullptr;
    try {
      slot = &device_->impl_->pipelines.get(pipeline);
    } catch (const Error& e) {
      rec.fail(e.what());
    }
    if (stream_->pipeline == pipeline) return;
    stream_->pipelineSlot = slot;
    stream_->pipeline = pipeline;
    stream_->bindingsDirty = stream_->geometryDirty = stream_->indexDirty = true;
    stream_->drawReady = false;
    stream_->pipelines.push_back(pipeline);
    stream_->commands.push_back(cmd::SetPipeline{pipeline});
  });
}

void CommandList::setViewport(const Viewport& v) {
  record(*device_->impl_, stream_.get(), [&](Recorder& rec) {
    if (!stream_->inRenderPass) rec.fail("setViewport outside a render pass");
    if (!(v.width > 0 && v.height > 0)) rec.fail("viewport of " + std::to_string(v.width) + "x" + std::to_string(v.height));
    if (!(v.minDepth >= 0 && v.minDepth <= 1 && v.maxDepth >= 0 && v.maxDepth <= 1))
      rec.fail("viewport depth range must lie in [0, 1]");
    stream_->commands.push_back(cmd::SetViewport{v});
  });
}

void CommandList::setScissor(const Rect& r) {
  record(*device_->impl_, stream_.get(), [&](Recorder& rec) {
    if (!stream_->inRenderPass) rec.fail("setScissor outside a render pass");
    if (r.x < 0 || r.y < 0) rec.fail("scissor offset must not be negative");
    stream_->commands.push_back(cmd::SetScissor{r});
  });
}

void CommandList::setVertexBuffer(uint32_t slot, Buffer buffer, uint64_t offset) {
  record(*device_->impl_, stream_.get(), [&](Recorder& rec) {
    auto& b = rec.buffer(buffer);
    rec.needUsage(b, kBufferVertex, "a vertex buffer");
    rec.checkRange(b, offset, 0, "vertex buffer binding");
    if (slot >= device_->caps().limits.maxVertexBuffers) rec.fail("vertex buffer slot " + std::to_string(slot));
    if (stream_->vertexBuffers.size() <= slot) stream_->vertexBuffers.resize(slot + 1);
    stream_->vertexBuffers[slot] = buffer;
    stream_->geometryDirty = true;
    stream_->drawReady = false;
    stream_->commands.push_back(cmd::SetVertexBuffer{slot, buffer, offset});
  });
}

void CommandList::setIndexBuffer(Buffer buffer, IndexType type, uint64_t offset) {
  record(*device_->impl_, stream_.get(), [&](Recorder& rec) {
    auto& b = rec.buffer(buffer);
    rec.needUsage(b, kBufferIndex, "an index buffer");
    rec.checkRange(b, offset, 0, "index buffer binding");
    if (offset % (type == IndexType::Uint16 ? 2 : 4)) rec.fail("index buffer offset is not aligned to the index size");
    stream_->indexBuffer = buffer;
    stream_->indexType = type;
    stream_->indexOffset = offset;
    stream_->indexDirty = true;
    stream_->commands.push_back(cmd::SetIndexBuffer{buffer, type, offset});
  });
}

void CommandList::bindBuffer(uint32_t set, uint32_t binding, Buffer buffer, uint64_t offset, uint64_t size) {
  record(*device_->impl_, stream_.get(), [&](Recorder& rec) {
    auto& b = rec.buffer(buffer);
    if (size == kWholeSize) size = offset <= b.value.desc.size ? b.value.desc.size - offset : 0;
    rec.checkRange(b, offset, size, "buffer binding");
    Bound e;
    e.set = set;
    e.binding = binding;
    e.buffer = buffer;
    e.offset = offset;
    e.size = size;
    rec.setBound(e);
  });
}

void CommandList::bindBuffer(std::string_view name, Buffer buffer, uint64_t offset, uint64_t size) {
  record(*device_->impl_, stream_.get(), [&](Recorder& rec) {
    const BindingInfo& info = rec.byName(name);
    bindBuffer(info.set, info.binding, buffer, offset, size);
  });
}

void CommandList::bindTexture(uint32_t set, uint32_t binding, Texture texture, Sampler sampler, const TextureRange& range) {
  record(*device_->impl_, stream_.get(), [&](Recorder& rec) {
    auto& t = rec.texture(texture);
    try {
      device_->impl_->samplers.get(sampler);
    } catch (const Error& e) {
      rec.fail(e.what());
    }
    const TextureDesc& d = t.value.desc;
    TextureRange r = range;
    const uint32_t layers = layerCountOf(d);
    if (r.baseMip >= d.mips || (r.mipCount != ~0u && (r.mipCount == 0 || r.baseMip + r.mipCount > d.mips)))
      rec.fail("mip range of texture " + quoted(t.name) + " is outside its " + std::to_string(d.mips) + " mips");
    if (r.baseLayer >= layers || (r.layerCount != ~0u && (r.layerCount == 0 || r.baseLayer + r.layerCount > layers)))
      rec.fail("layer range of texture " + quoted(t.name) + " is outside its " + std::to_string(layers) + " layers");
    if (r.mipCount == ~0u) r.mipCount = d.mips - r.baseMip;
    if (r.layerCount == ~0u) r.layerCount = layers - r.baseLayer;
    if ((d.type == TextureType::Cube || d.type == TextureType::Tex3D) && (r.baseLayer != 0 || r.layerCount != layers))
      rec.fail("a cube or 3D texture is sampled whole (all layers): texture " + quoted(t.name));
    if ((r.baseLayer != 0 || r.layerCount != layers) && !device_->caps().textureLayerRanges)
      rec.fail("sampling layers " + std::to_string(r.baseLayer) + "+" + std::to_string(r.layerCount) + " of texture " +
               quoted(t.name) + " needs texture views, which this device lacks");
    Bound e;
    e.set = set;
    e.binding = binding;
    e.type = BindingType::SampledTexture;
    e.texture = texture;
    e.sampler = sampler;
    e.range = r;
    rec.setBound(e);
  });
}

void CommandList::bindTexture(std::string_view name, Texture texture, Sampler sampler, const TextureRange& range) {
  record(*device_->impl_, stream_.get(), [&](Recorder& rec) {
    const BindingInfo& info = rec.byName(name);
    bindTexture(info.set, info.binding, texture, sampler, range);
  });
}

void CommandList::bindStorageTexture(uint32_t set, uint32_t binding, Texture texture, uint32_t mip) {
  record(*device_->impl_, stream_.get(), [&](Recorder& rec) {
    auto& t = rec.texture(texture);
    const TextureDesc& d = t.value.desc;
    if (mip >= d.mips) rec.fail("mip " + std::to_string(mip) + " of texture " + quoted(t.name) + " (it has " +
                                std::to_string(d.mips) + ")");
    if (!(device_->caps().format(d.format) & kFormatStorage))
      rec.fail("texture " + quoted(t.name) + " (" + formatInfo(d.format).name + ") cannot be a storage image on this device");
    Bound e;
    e.set = set;
    e.binding = binding;
    e.type = BindingType::StorageTexture;
    e.texture = texture;
    e.range = {mip, 1, 0, layerCountOf(d)};
    rec.setBound(e);
  });
}

void CommandList::bindStorageTexture(std::string_view name, Texture texture, uint32_t mip) {
  record(*device_->impl_, stream_.get(), [&](Recorder& rec) {
    const BindingInfo& info = rec.byName(name);
    bindStorageTexture(info.set, info.binding, texture, mip);
  });
}

void CommandList::setUniforms(uint32_t set, uint32_t binding, std::span<const std::byte> data) {
  record(*device_->impl_, stream_.get(), [&](Recorder& rec) {
    if (data.empty()) rec.fail("setUniforms with no data");
    const auto& lim = device_->caps().limits;
    if (data.size() > lim.maxUniformBufferRange)
      rec.fail("setUniforms of " + std::to_string(data.size()) + " bytes exceeds the uniform range limit");
    Bound e;
    e.set = set;
    e.binding = binding;
    e.uniformData = true;
    e.offset = rec.appendData(data, std::max(16u, lim.uniformBufferAlignment));
    e.size = data.size();
    rec.setBound(e);
  });
}

void CommandList::setUniforms(std::string_view name, std::span<const std::byte> data) {
  record(*device_->impl_, stream_.get(), [&](Recorder& rec) {
    const BindingInfo& info = rec.byName(name);
    if (info.type != BindingType::UniformBuffer)
      rec.fail("setUniforms(" + quoted(std::string(name)) + "): it is a " + toString(info.type) + ", not a uniform buffer");
    setUniforms(info.set, info.binding, data);
  });
}

void CommandList::pushConstants(std::span<const std::byte> data, uint32_t offset) {
  record(*device_->impl_, stream_.get(), [&](Recorder& rec) {
    const PipelineRec* p = rec.currentPipeline();
    if (!p) rec.fail("pushConstants with no pipeline set");
    const uint32_t size = p->pushConstantSize;
    if (offset % 4 || data.size() % 4) rec.fail("push constant offset and size must be multiples of 4");
    if (offset + data.size() > size)
      rec.fail("push constants of " + std::to_string(data.size()) + " bytes at offset " + std::to_string(offset) +
               " exceed the pipeline's " + std::to_string(size) + "-byte block");
    const uint32_t at = rec.appendData(data, 4);
    stream_->commands.push_back(cmd::PushConstants{offset, at, uint32_t(data.size())});
  });
}

void CommandList::draw(uint32_t vertexCount, uint32_t instanceCount, uint32_t firstVertex, uint32_t firstInstance) {
  const cmd::Draw d{vertexCount, instanceCount, firstVertex, firstInstance};
  // The state the last draw validated, unchanged since (CommandStream::drawReady): every check of
  // drawState would pass again and record nothing, so only the pipeline's life is looked at again
  // (a pipeline destroyed since takes the full path and its error).
  CommandStream* s = stream_.get();
  if (s && s->drawReady && s->pipelineSlot->alive && s->pipelineSlot->generation == s->pipeline.generation) {
    Recorder{*device_->impl_, *s}.appendDraw(d);
    return;
  }
  record(*device_->impl_, s, [&](Recorder& rec) {
    rec.drawState(false);
    rec.appendDraw(d);
  });
}

void CommandList::drawIndexed(uint32_t indexCount, uint32_t instanceCount, uint32_t firstIndex, int32_t vertexOffset,
                              uint32_t firstInstance) {
  record(*device_->impl_, stream_.get(), [&](Recorder& rec) {
    rec.drawState(true);
    auto& ib = rec.buffer(stream_->indexBuffer);
    const uint64_t bytes = uint64_t(firstIndex + uint64_t(indexCount)) * (stream_->indexType == IndexType::Uint16 ? 2 : 4);
    rec.checkRange(ib, stream_->indexOffset, bytes, "indexed draw");
    stream_->commands.push_back(cmd::DrawIndexed{indexCount, instanceCount, firstIndex, vertexOffset, firstInstance});
  });
}

void CommandList::drawIndirect(Buffer args, uint64_t offset, uint32_t drawCount, uint32_t stride) {
  record(*device_->impl_, stream_.get(), [&](Recorder& rec) {
    rec.indirectDraw(args, offset, drawCount, stride, false);
  });
}

void CommandList::drawIndexedIndirect(Buffer args, uint64_t offset, uint32_t drawCount, uint32_t stride) {
  record(*device_->impl_, stream_.get(), [&](Recorder& rec) {
    rec.indirectDraw(args, offset, drawCount, stride, true);
  });
}

void CommandList::dispatch(uint32_t x, uint32_t y, uint32_t z) {
  record(*device_->impl_, stream_.get(), [&](Recorder& rec) {
    rec.outsideRenderPass("dispatch");
    const Slot<PipelineRec>& p = rec.pipelineSlot(true);
    const auto& lim = device_->caps().limits;
    const uint32_t n[3] = {x, y, z};
    for (int i = 0; i < 3; ++i)
      if (n[i] > lim.maxWorkgroupCount[i])
        rec.fail("dispatch of " + std::to_string(n[i]) + " workgroups in dimension " + std::to_string(i) +
                 " exceeds the device's " + std::to_string(lim.maxWorkgroupCount[i]));
    const size_t at = rec.beginCommandAccesses();
    rec.bindingsForDispatch(p.value, p.name);
    rec.endCommandAccesses(at);
    stream_->commands.push_back(cmd::Dispatch{x, y, z});
  });
}

void CommandList::dispatchIndirect(Buffer args, uint64_t offset) {
  record(*device_->impl_, stream_.get(), [&](Recorder& rec) {
    rec.outsideRenderPass("dispatchIndirect");
    const Slot<PipelineRec>& p = rec.pipelineSlot(true);
    auto& b = rec.buffer(args);
    rec.needUsage(b, kBufferIndirect, "indirect arguments");
    if (offset % 4) rec.fail("indirect dispatch offset must be a multiple of 4");
    rec.checkRange(b, offset, sizeof(DispatchIndirectArgs), "indirect dispatch");
    const size_t at = rec.beginCommandAccesses();
    rec.bindingsForDispatch(p.value, p.name);
    rec.access(rec.ref(args), kStageDrawIndirect, kAccessIndirectRead);
    rec.endCommandAccesses(at);
    stream_->commands.push_back(cmd::DispatchIndirect{args, offset});
  });
}

void CommandList::copyBuffer(Buffer src, uint64_t srcOffset, Buffer dst, uint64_t dstOffset, uint64_t size) {
  record(*device_->impl_, stream_.get(), [&](Recorder& rec) {
    rec.outsideRenderPass("copyBuffer");
    auto& s = rec.buffer(src);
    auto& d = rec.buffer(dst);
    rec.checkRange(s, srcOffset, size, "copy source range");
    rec.checkRange(d, dstOffset, size, "copy destination range");
    if (size == 0) rec.fail("copyBuffer of 0 bytes");
    if (src == dst && srcOffset < dstOffset + size && dstOffset < srcOffset + size)
      rec.fail("copyBuffer within buffer " + quoted(s.name) + " with overlapping ranges");
    const size_t at = rec.beginCommandAccesses();
    rec.access(rec.ref(src), kStageTransfer, kAccessTransferRead);
    rec.access(rec.ref(dst), kStageTransfer, kAccessTransferWrite);
    rec.endCommandAccesses(at);
    stream_->commands.push_back(cmd::CopyBuffer{src, srcOffset, dst, dstOffset, size});
  });
}

void CommandList::updateBuffer(Buffer dst, uint64_t offset, std::span<const std::byte> data) {
  record(*device_->impl_, stream_.get(), [&](Recorder& rec) {
    rec.outsideRenderPass("updateBuffer");
    auto& d = rec.buffer(dst);
    rec.checkRange(d, offset, data.size(), "updateBuffer range");
    if (data.empty()) rec.fail("updateBuffer with no data");
    const uint32_t dataOffset = rec.appendData(data, 16);
    const size_t at = rec.beginCommandAccesses();
    rec.access(rec.ref(dst), kStageTransfer, kAccessTransferWrite);
    rec.endCommandAccesses(at);
    stream_->commands.push_back(cmd::CopyBuffer{Buffer{}, dataOffset, dst, offset, data.size()});
  });
}

void CommandList::fillBuffer(Buffer dst, uint64_t offset, uint64_t size, uint32_t value) {
  record(*device_->impl_, stream_.get(), [&](Recorder& rec) {
    rec.outsideRenderPass("fillBuffer");
    auto& d = rec.buffer(dst);
    if (size == kWholeSize) size = offset <= d.value.desc.size ? (d.value.desc.size - offset) / 4 * 4 : 0;
    rec.checkRange(d, offset, size, "fillBuffer range");
    if (offset % 4 || size % 4 || size == 0) rec.fail("fillBuffer offset and size must be non-zero multiples of 4");
    const size_t at = rec.beginCommandAccesses();
    rec.access(rec.ref(dst), kStageTransfer, kAccessTransferWrite);
    rec.endCommandAccesses(at);
    stream_->commands.push_back(cmd::FillBuffer{dst, offset, size, value});
  });
}

namespace {

// Resolves and checks a buffer<->texture region; returns the texture mip's size.
void checkTextureRegion(Recorder& rec, Slot<TextureRec>& t, BufferTextureCopy& r) {
  const TextureDesc& d = t.value.desc;
  if (r.mip >= d.mips) rec.fail("copy: mip " + std::to_string(r.mip) + " of texture " + quoted(t.name) + " (it has " +
                                std::to_string(d.mips) + ")");
  const uint32_t mw = mipExtent(d.width, r.mip), mh = mipExtent(d.height, r.mip);
  const uint32_t layers = d.type == TextureType::Tex3D ? mipExtent(d.depth, r.mip) : layerCountOf(d);
  if (r.width == 0) r.width = mw - std::min(mw, r.x);
  if (r.height == 0) r.height = mh - std::min(mh, r.y);
  if (r.x + uint64_t(r.width) > mw || r.y + uint64_t(r.height) > mh || r.width == 0 || r.height == 0)
    rec.fail("copy region " + std::to_string(r.x) + "," + std::to_string(r.y) + " " + std::to_string(r.width) + "x" +
             std::to_string(r.height) + " is outside mip " + std::to_string(r.mip) + " of texture " + quoted(t.name) +
             " (" + std::to_string(mw) + "x" + std::to_string(mh) + ")");
  if (r.layerCount == 0 || r.layer + uint64_t(r.layerCount) > layers)
    rec.fail("copy layers " + std::to_string(r.layer) + "+" + std::to_string(r.layerCount) + " are outside texture " +
             quoted(t.name) + " (" + std::to_string(layers) + " layers)");
}

// Both directions of a buffer<->texture copy: the region inside the texture, the bytes inside
// the buffer, the offset aligned to the texel size and to 4 (what every API requires).
void recordBufferTextureCopy(Recorder& rec, Buffer buffer, Texture texture, const BufferTextureCopy& region,
                             bool toTexture) {
  rec.outsideRenderPass(toTexture ? "copyBufferToTexture" : "copyTextureToBuffer");
  auto& b = rec.buffer(buffer);
  auto& t = rec.texture(texture);
  BufferTextureCopy r = region;
  checkTextureRegion(rec, t, r);
  const uint32_t texel = formatInfo(t.value.desc.format).bytesPerTexel;
  rec.checkRange(b, r.bufferOffset, uint64_t(r.width) * r.height * r.layerCount * texel,
                 toTexture ? "copy source range" : "copy destination range");
  if (r.bufferOffset % texel || r.bufferOffset % 4)
    rec.fail("copy buffer offset " + std::to_string(r.bufferOffset) + " must be a multiple of the texel size (" +
             std::to_string(texel) + ") and of 4");
  const size_t at = rec.beginCommandAccesses();
  rec.access(rec.ref(buffer), kStageTransfer, toTexture ? kAccessTransferRead : kAccessTransferWrite);
  rec.access(rec.ref(texture), kStageTransfer, toTexture ? kAccessTransferWrite : kAccessTransferRead,
             {r.mip, 1, r.layer, r.layerCount}, toTexture ? Layout::TransferDst : Layout::TransferSrc);
  rec.endCommandAccesses(at);
  if (toTexture) rec.s.commands.push_back(cmd::CopyBufferToTexture{buffer, texture, r});
  else rec.s.commands.push_back(cmd::CopyTextureToBuffer{texture, buffer, r});
}

}  // namespace

void CommandList::copyBufferToTexture(Buffer src, Texture dst, const BufferTextureCopy& region) {
  record(*device_->impl_, stream_.get(), [&](Recorder& rec) {
    recordBufferTextureCopy(rec, src, dst, region, true);
  });
}

void CommandList::copyTextureToBuffer(Texture src, Buffer dst, const BufferTextureCopy& region) {
  record(*device_->impl_, stream_.get(), [&](Recorder& rec) {
    recordBufferTextureCopy(rec, dst, src, region, false);
  });
}

void CommandList::copyTexture(Texture src, Texture dst, const TextureCopy& region) {
  record(*device_->impl_, stream_.get(), [&](Recorder& rec) {
    rec.outsideRenderPass("copyTexture");
    auto& s = rec.texture(src);
    auto& d = rec.texture(dst);
    if (s.value.desc.format != d.value.desc.format)
      rec.fail("copyTexture from " + quoted(s.name) + " (" + formatInfo(s.value.desc.format).name + ") to " + quoted(d.name) +
               " (" + formatInfo(d.value.desc.format).name + "): formats differ");
    TextureCopy r = region;
    BufferTextureCopy sr{0, r.srcMip, r.srcLayer, r.layerCount, r.srcX, r.srcY, r.width, r.height};
    checkTextureRegion(rec, s, sr);
    BufferTextureCopy dr{0, r.dstMip, r.dstLayer, r.layerCount, r.dstX, r.dstY, sr.width, sr.height};
    checkTextureRegion(rec, d, dr);
    r.width = sr.width;
    r.height = sr.height;
    if (src == dst) rec.fail("copyTexture with the same source and destination texture " + quoted(s.name));
    const size_t at = rec.beginCommandAccesses();
    rec.access(rec.ref(src), kStageTransfer, kAccessTransferRead, {r.srcMip, 1, r.srcLayer, r.layerCount},
               Layout::TransferSrc);
    rec.access(rec.ref(dst), kStageTransfer, kAccessTransferWrite, {r.dstMip, 1, r.dstLayer, r.layerCount},
               Layout::TransferDst);
    rec.endCommandAccesses(at);
    stream_->commands.push_back(cmd::CopyTexture{src, dst, r});
  });
}

}  // namespace squall::rhi
