// rhi::Device: resource creation (validated against the backend's capabilities), lifetimes,
// host access, and submission (the command stream walked, barriers placed, work encoded).
#include "device_impl.h"

#include <algorithm>
#include <bit>
#include <cstring>

namespace squall::rhi {
namespace {

using namespace backend;

std::string quoted(const std::string& s) { return "'" + s + "'"; }

ScalarType scalarOfVertexFormat(VertexFormat f) {
  switch (f) {
    case VertexFormat::Uint:
    case VertexFormat::Uint2:
    case VertexFormat::Uint4: return ScalarType::Uint;
    case VertexFormat::Int:
    case VertexFormat::Int4: return ScalarType::Int;
    default: return ScalarType::Float;
  }
}

ScalarType scalarOfFormat(Format f) {
  switch (formatInfo(f).kind) {
    case FormatKind::Uint: return ScalarType::Uint;
    case FormatKind::Sint: return ScalarType::Int;
    default: return ScalarType::Float;
  }
}

const char* scalarName(ScalarType t) {
  switch (t) {
    case ScalarType::Float: return "float";
    case ScalarType::Int: return "int";
    case ScalarType::Uint: return "uint";
    default: return "other";
  }
}

// Merges one stage's bindings into a pipeline's; the same (set, binding) must mean the same thing.
void mergeBindings(std::vector<BindingInfo>& into, const ShaderReflection& r, const std::string& pipeline,
                   const std::vector<std::string>& stageNames) {
  for (const BindingInfo& b : r.bindings) {
    auto it = std::find_if(into.begin(), into.end(),
                           [&](const BindingInfo& x) { return x.set == b.set && x.binding == b.binding; });
    if (it == into.end()) {
      into.push_back(b);
      continue;
    }
    const bool same = it->type == b.type && it->textureType == b.textureType && it->depthCompare == b.depthCompare &&
                      it->sampledType == b.sampledType && it->storageFormat == b.storageFormat;
    if (!same)
      throw Error("pipeline " + quoted(pipeline) + ": set " + std::to_string(b.set) + " binding " +
                  std::to_string(b.binding) + " is " + toString(it->type) + " " + quoted(it->name) + " in " +
                  stageNames.front() + " but " + toString(b.type) + " " + quoted(b.name) + " in shader " +
                  quoted(r.name));
    it->stages |= b.stages;
    it->minSize = std::max(it->minSize, b.minSize);
    it->readOnly = it->readOnly && b.readOnly;
    it->writeOnly = it->writeOnly && b.writeOnly;
  }
  std::sort(into.begin(), into.end(), [](const BindingInfo& a, const BindingInfo& b) {
    return a.set != b.set ? a.set < b.set : a.binding < b.binding;
  });
}

// Every input of `next` must be written by `prev` at the same location with the same type.
void matchInterface(const ShaderReflection& prev, const ShaderReflection& next, const std::string& pipeline) {
  for (const auto& in : next.inputs) {
    auto out = std::find_if(prev.outputs.begin(), prev.outputs.end(),
                            [&](const InterfaceVariable& o) { return o.location == in.location; });
    const std::string who = "pipeline " + quoted(pipeline) + ": " + stageName(next.stage) + " shader " +
                            quoted(next.name) + " reads location " + std::to_string(in.location) + " (" +
                            quoted(in.name) + ")";
    if (out == prev.outputs.end())
      throw Error(who + " that " + stageName(prev.stage) + " shader " + quoted(prev.name) + " does not write");
    if (out->type != in.type || out->components != in.components || out->locations != in.locations)
      throw Error(who + " as " + scalarName(in.type) + " x" + std::to_string(in.components) + " but " +
                  stageName(prev.stage) + " shader " + quoted(prev.name) + " writes " + quoted(out->name) + " as " +
                  scalarName(out->type) + " x" + std::to_string(out->components));
    if (out->flat != in.flat && in.type == ScalarType::Float)
      throw Error(who + ": interpolation qualifiers differ (flat in one stage only)");
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
backend::Driver& driverOf(Device& device) { return *device.impl_->driver; }

Device::Device(std::unique_ptr<backend::Driver> driver) : impl_(std::make_unique<Impl>()) {
  if (!driver) throw Error("Device created without a driver");
  impl_->driver = std::move(driver);
}

Device::~Device() {
  try {
    waitIdle();
  } catch (...) {
    // A lost device cannot be waited for; the driver's destructor cleans up what it can.
  }
}

const DeviceInfo& Device::info() const { return impl_->driver->info(); }
const Capabilities& Device::caps() const { return impl_->driver->caps(); }

void Device::Impl::collect() {
  const SubmitId done = driver->completed();
  graveyard.erase(std::remove_if(graveyard.begin(), graveyard.end(), [&](const auto& g) { return g.first <= done; }),
                  graveyard.end());
}

// ---------------------------------------------------------------------------------------------
// Creation.
Buffer Device::createBuffer(const BufferDesc& desc, std::span<const std::byte> initialData) {
  const std::string what = "buffer " + quoted(desc.name);
  const auto& c = caps();
  if (desc.size == 0) throw Error(what + ": size is 0");
  if (desc.size > c.limits.maxBufferSize)
    throw Error(what + ": " + std::to_string(desc.size) + " bytes exceed the device's maximum buffer size of " +
                std::to_string(c.limits.maxBufferSize));
  if ((desc.usage & kBufferStorage) && !c.storageBuffers)
    throw Error(what + ": storage buffers are not supported by this device");
  if ((desc.usage & kBufferIndirect) && !c.drawIndirect && !c.compute)
    throw Error(what + ": indirect buffers are not supported by this device");
  if (initialData.size() > desc.size)
    throw Error(what + ": initial data of " + std::to_string(initialData.size()) + " bytes exceeds its size");
  BufferRec rec;
  rec.desc = desc;
  rec.object = impl_->driver->createBuffer(desc);
  if (desc.memory != Memory::Device) rec.mapped = impl_->driver->mappedPointer(rec.object.get());
  Buffer h = impl_->buffers.add(std::move(rec), desc.name);
  if (!initialData.empty()) writeBuffer(h, 0, initialData);
  return h;
}

Texture Device::createTexture(const TextureDesc& descIn) {
  TextureDesc desc = descIn;
  const std::string what = "texture " + quoted(desc.name);
  const auto& c = caps();
  const auto& lim = c.limits;
  if (desc.format == Format::Undefined || desc.format >= Format::Count) throw Error(what + ": no format");
  if (desc.type == TextureType::Cube) {
    if (desc.width != desc.height) throw Error(what + ": a cube texture must be square");
    desc.layers = 6;
  }
  if (desc.type != TextureType::Tex3D) desc.depth = 1;
  if (desc.type != TextureType::Tex2DArray && desc.type != TextureType::Cube) desc.layers = 1;
  if (desc.width == 0 || desc.height == 0 || desc.depth == 0 || desc.layers == 0 || desc.mips == 0)
    throw Error(what + ": width, height, depth, layers and mips must be at least 1");
  const uint32_t maxDim = desc.type == TextureType::Tex3D ? lim.maxTexture3D
                          : desc.type == TextureType::Cube ? lim.maxTextureCube
                                                           : lim.maxTexture2D;
  if (std::max({desc.width, desc.height, desc.type == TextureType::Tex3D ? desc.depth : 1u}) > maxDim)
    throw Error(what + ": " + std::to_string(desc.width) + "x" + std::to_string(desc.height) + " exceeds the device's " +
                toString(desc.type) + " limit of " + std::to_string(maxDim));
  if (desc.layers > lim.maxTextureLayers)
    throw Error(what + ": " + std::to_string(desc.layers) + " layers exceed the device's " +
                std::to_string(lim.maxTextureLayers));
  const uint32_t largest = std::max({desc.width, desc.height, desc.depth});
  const uint32_t maxMips = uint32_t(std::bit_width(largest));
  if (desc.mips > maxMips)
    throw Error(what + ": " + std::to_string(desc.mips) + " mips; a " + std::to_string(largest) + "-texel texture has " +
                std::to_string(maxMips));
  if (desc.usage == 0) throw Error(what + ": no usage (kTextureSampled, kTextureStorage, kTextureRenderTarget)");
  const uint32_t fc = c.format(desc.format);
  const char* fname = formatInfo(desc.format).name;
  auto need = [&](uint32_t usageBit, uint32_t capBit, const char* as) {
    if ((desc.usage & usageBit) && !(fc & capBit))
      throw Error(what + ": format " + std::string(fname) + " cannot be used as " + as + " on " + info().backend + " (" +
                  info().deviceName + ")");
  };
  need(kTextureSampled, kFormatSampled, "a sampled texture");
  need(kTextureStorage, kFormatStorage, "a storage image");
  need(kTextureRenderTarget, isDepthFormat(desc.format) ? kFormatDepthTarget : kFormatRenderTarget,
       isDepthFormat(desc.format) ? "a depth target" : "a render target");
  TextureRec rec;
  rec.desc = desc;
  rec.object = impl_->driver->createTexture(desc);
  rec.track.reset(std::max(1u, desc.mips), desc.type == TextureType::Cube         ? 6u
                                           : desc.type == TextureType::Tex2DArray ? std::max(1u, desc.layers)
                                                                                  : 1u);
  return impl_->textures.add(std::move(rec), desc.name);
}

Sampler Device::createSampler(const SamplerDesc& desc) {
  if (!(desc.minLod <= desc.maxLod) || desc.minLod < 0)
    throw Error("sampler " + quoted(desc.name) + ": need 0 <= minLod <= maxLod");
  SamplerRec rec;
  rec.desc = desc;
  rec.object = impl_->driver->createSampler(desc);
  return impl_->samplers.add(std::move(rec), desc.name);
}

Shader Device::createShader(std::span<const uint32_t> spirv, std::string name) {
  return createShader(ShaderDesc{spirv.data(), spirv.size(), std::move(name)});
}

Shader Device::createShader(const ShaderDesc& desc) {
  const std::span<const uint32_t> words(desc.spirv, desc.wordCount);
  validateSpirv(words, desc.name);  // before anything else reads it (SPIRV-Cross included)
  ShaderReflection r = reflectSpirv(words, desc.name);
  const auto& c = caps();
  const std::string what = stageName(r.stage) + std::string(" shader ") + quoted(desc.name);
  if (r.stage == kStageGeometry && !c.geometryShader) throw Error(what + ": geometry shaders are not supported by this device");
  if (r.stage == kStageCompute && !c.compute) throw Error(what + ": compute shaders are not supported by this device");
  if (r.pushConstantSize > c.limits.maxPushConstantSize)
    throw Error(what + ": " + std::to_string(r.pushConstantSize) + " bytes of push constants exceed the device's " +
                std::to_string(c.limits.maxPushConstantSize));
  for (const auto& b : r.bindings) {
    const bool stores = !b.readOnly && (b.type == BindingType::StorageBuffer || b.type == BindingType::StorageTexture);
    if (b.type == BindingType::StorageBuffer && !c.storageBuffers)
      throw Error(what + ": storage buffer " + quoted(b.name) + " is not supported by this device");
    if (stores && (r.stage == kStageVertex || r.stage == kStageGeometry) && !c.vertexStores)
      throw Error(what + ": writes " + quoted(b.name) + ", but this device has no stores in vertex/geometry stages");
    if (stores && r.stage == kStageFragment && !c.fragmentStores)
      throw Error(what + ": writes " + quoted(b.name) + ", but this device has no stores in fragment shaders");
  }
  if (r.stage == kStageCompute) {
    const auto& w = r.workgroupSize;
    for (int i = 0; i < 3; ++i)
      if (w[i] > c.limits.maxWorkgroupSize[i])
        throw Error(what + ": workgroup size " + std::to_string(w[i]) + " in dimension " + std::to_string(i) +
                    " exceeds the device's " + std::to_string(c.limits.maxWorkgroupSize[i]));
    if (uint64_t(w[0]) * w[1] * w[2] > c.limits.maxWorkgroupInvocations)
      throw Error(what + ": " + std::to_string(uint64_t(w[0]) * w[1] * w[2]) + " invocations per workgroup exceed " +
                  std::to_string(c.limits.maxWorkgroupInvocations));
    if (r.sharedMemoryBytes > c.limits.maxSharedMemory)
      throw Error(what + ": " + std::to_string(r.sharedMemoryBytes) + " bytes of shared memory exceed " +
                  std::to_string(c.limits.maxSharedMemory));
  }
  if (r.stage == kStageGeometry && r.geometryMaxVertices > c.limits.maxGeometryOutputVertices)
    throw Error(what + ": " + std::to_string(r.geometryMaxVertices) + " output vertices exceed " +
                std::to_string(c.limits.maxGeometryOutputVertices));
  ShaderRec rec;
  rec.object = impl_->driver->createShader(words, r);
  rec.reflection = std::move(r);
  return impl_->shaders.add(std::move(rec), desc.name);
}

Pipeline Device::createPipeline(const GraphicsPipelineDesc& desc) {
  const std::string what = "pipeline " + quoted(desc.name);
  auto stage = [&](Shader h, ShaderStage expected, const char* role) -> Slot<ShaderRec>* {
    if (!h) return nullptr;
    Slot<ShaderRec>* s;
    try {
      s = &impl_->shaders.get(h);
    } catch (const Error& e) {
      throw Error(what + ": " + role + ": " + e.what());
    }
    if (s->value.reflection.stage != expected)
      throw Error(what + ": " + role + " " + quoted(s->name) + " is a " + stageName(s->value.reflection.stage) +
                  " shader");
    return s;
  };
  if (!desc.vertex) throw Error(what + ": no vertex shader");
  auto* vs = stage(desc.vertex, kStageVertex, "vertex shader");
  auto* gs = stage(desc.geometry, kStageGeometry, "geometry shader");
  auto* fs = stage(desc.fragment, kStageFragment, "fragment shader");
  const auto& c = caps();
  // What reaches the rasterizer: the geometry shader's output, or the input topology.
  const bool rasterLinesOrPoints =
      gs ? gs->value.reflection.geometryOutput != GeometryOutput::TriangleStrip
         : desc.topology != Topology::Triangles && desc.topology != Topology::TriangleStrip;
  if (rasterLinesOrPoints && !c.linesAndPoints)
    throw Error(what + ": rasterizes lines or points, which this device does not (Capabilities::linesAndPoints)");

  // Vertex input: every shader input comes from an attribute of a matching scalar type.
  const auto& layout = desc.vertexLayout;
  if (layout.buffers.size() > c.limits.maxVertexBuffers || layout.attributes.size() > c.limits.maxVertexAttributes)
    throw Error(what + ": too many vertex buffers or attributes for this device");
  for (const auto& a : layout.attributes)
    if (a.buffer >= layout.buffers.size())
      throw Error(what + ": vertex attribute at location " + std::to_string(a.location) + " reads buffer slot " +
                  std::to_string(a.buffer) + " but the layout has " + std::to_string(layout.buffers.size()) + " buffers");
  for (const auto& in : vs->value.reflection.inputs) {
    auto a = std::find_if(layout.attributes.begin(), layout.attributes.end(),
                          [&](const VertexAttribute& x) { return x.location == in.location; });
    if (a == layout.attributes.end())
      throw Error(what + ": vertex shader " + quoted(vs->name) + " reads location " + std::to_string(in.location) + " (" +
                  quoted(in.name) + ") but the vertex layout has no attribute there");
    if (scalarOfVertexFormat(a->format) != in.type)
      throw Error(what + ": vertex attribute at location " + std::to_string(in.location) + " is " + toString(a->format) +
                  " but vertex shader " + quoted(vs->name) + " reads " + quoted(in.name) + " as " + scalarName(in.type));
  }

  // Stage interfaces.
  const ShaderReflection* last = &vs->value.reflection;
  if (gs) {
    const auto& g = gs->value.reflection;
    const bool ok = (g.geometryInput == GeometryInput::Points && desc.topology == Topology::Points) ||
                    (g.geometryInput == GeometryInput::Lines &&
                     (desc.topology == Topology::Lines || desc.topology == Topology::LineStrip)) ||
                    (g.geometryInput == GeometryInput::Triangles &&
                     (desc.topology == Topology::Triangles || desc.topology == Topology::TriangleStrip));
    if (!ok) throw Error(what + ": geometry shader " + quoted(gs->name) + "'s input primitive does not match the topology");
    matchInterface(*last, g, desc.name);
    last = &g;
  }
  if (fs) matchInterface(*last, fs->value.reflection, desc.name);

  // Colour targets: formats the device can render (and blend), matching the shader's outputs.
  if (desc.colorTargets.size() > c.limits.maxColorTargets)
    throw Error(what + ": " + std::to_string(desc.colorTargets.size()) + " colour targets exceed the device's " +
                std::to_string(c.limits.maxColorTargets));
  for (size_t i = 0; i < desc.colorTargets.size(); ++i) {
    const auto& t = desc.colorTargets[i];
    const std::string tw = what + ": colour target " + std::to_string(i) + " (" + formatInfo(t.format).name + ")";
    if (t.format == Format::Undefined || isDepthFormat(t.format)) throw Error(tw + " is not a colour format");
    if (!(c.format(t.format) & kFormatRenderTarget)) throw Error(tw + " cannot be rendered to on this device");
    if (t.blend.enabled && !(c.format(t.format) & kFormatBlend)) throw Error(tw + " cannot be blended on this device");
    if (t.blend.enabled && isIntegerFormat(t.format)) throw Error(tw + ": integer formats cannot blend");
  }
  if (fs) {
    for (const auto& out : fs->value.reflection.outputs) {
      if (out.location >= desc.colorTargets.size())
        throw Error(what + ": fragment shader " + quoted(fs->name) + " writes location " + std::to_string(out.location) +
                    " (" + quoted(out.name) + ") but the pipeline has " + std::to_string(desc.colorTargets.size()) +
                    " colour targets");
      const Format f = desc.colorTargets[out.location].format;
      if (scalarOfFormat(f) != out.type)
        throw Error(what + ": fragment output " + quoted(out.name) + " is " + scalarName(out.type) + " but target " +
                    std::to_string(out.location) + " is " + formatInfo(f).name);
    }
  }
  if (desc.depth.format != Format::Undefined) {
    if (!isDepthFormat(desc.depth.format) || !(c.format(desc.depth.format) & kFormatDepthTarget))
      throw Error(what + ": depth format " + formatInfo(desc.depth.format).name + " cannot be a depth target here");
  } else if (desc.depth.test || desc.depth.write) {
    throw Error(what + ": depth test/write enabled without a depth format");
  }

  PipelineRec rec;
  std::vector<std::string> names{quoted(vs->name)};
  mergeBindings(rec.bindings, vs->value.reflection, desc.name, names);
  uint32_t push = vs->value.reflection.pushConstantSize;
  for (auto* s : {gs, fs}) {
    if (!s) continue;
    mergeBindings(rec.bindings, s->value.reflection, desc.name, names);
    names.push_back(quoted(s->name));
    push = std::max(push, s->value.reflection.pushConstantSize);
  }
  rec.colorTargets = desc.colorTargets;
  rec.depthFormat = desc.depth.format;
  rec.vertexBuffers = layout.buffers;
  rec.pushConstantSize = push;
  rec.object = impl_->driver->createGraphicsPipeline(desc, vs->value.object.get(), gs ? gs->value.object.get() : nullptr,
                                                     fs ? fs->value.object.get() : nullptr, rec.bindings, push);
  return impl_->pipelines.add(std::move(rec), desc.name);
}

Pipeline Device::createPipeline(const ComputePipelineDesc& desc) {
  const std::string what = "pipeline " + quoted(desc.name);
  Slot<ShaderRec>* cs;
  try {
    cs = &impl_->shaders.get(desc.compute);
  } catch (const Error& e) {
    throw Error(what + ": compute shader: " + e.what());
  }
  if (cs->value.reflection.stage != kStageCompute)
    throw Error(what + ": " + quoted(cs->name) + " is a " + stageName(cs->value.reflection.stage) + " shader, not compute");
  PipelineRec rec;
  rec.compute = true;
  rec.bindings = cs->value.reflection.bindings;
  rec.pushConstantSize = cs->value.reflection.pushConstantSize;
  rec.object = impl_->driver->createComputePipeline(desc, cs->value.object.get(), rec.bindings, rec.pushConstantSize);
  return impl_->pipelines.add(std::move(rec), desc.name);
}

// ---------------------------------------------------------------------------------------------
// Destruction: the handle dies now; the object when the last submission using it completes.
void Device::destroy(Buffer h) {
  const SubmitId last = impl_->buffers.get(h).lastUse;
  impl_->bury(last, impl_->buffers.remove(h).object);
}
void Device::destroy(Texture h) {
  const SubmitId last = impl_->textures.get(h).lastUse;
  impl_->bury(last, impl_->textures.remove(h).object);
}
void Device::destroy(Sampler h) {
  const SubmitId last = impl_->samplers.get(h).lastUse;
  impl_->bury(last, impl_->samplers.remove(h).object);
}
void Device::destroy(Shader h) {
  // Pipelines keep what they need of a shader; a module is never used by submitted work.
  impl_->bury(0, impl_->shaders.remove(h).object);
}
void Device::destroy(Pipeline h) {
  const SubmitId last = impl_->pipelines.get(h).lastUse;
  impl_->bury(last, impl_->pipelines.remove(h).object);
}

const BufferDesc& Device::desc(Buffer h) const { return impl_->buffers.get(h).value.desc; }
const TextureDesc& Device::desc(Texture h) const { return impl_->textures.get(h).value.desc; }
const ShaderReflection& Device::reflection(Shader h) const { return impl_->shaders.get(h).value.reflection; }
std::span<const BindingInfo> Device::bindings(Pipeline h) const { return impl_->pipelines.get(h).value.bindings; }

// ---------------------------------------------------------------------------------------------
// Host access.
std::span<std::byte> Device::map(Buffer h) {
  auto& b = impl_->buffers.get(h);
  if (b.value.desc.memory == Memory::Device)
    throw Error("buffer " + quoted(b.name) + " is in device memory and cannot be mapped (use Memory::Upload/Readback)");
  if (b.value.desc.memory == Memory::Readback) impl_->driver->invalidateMapped(b.value.object.get(), 0, b.value.desc.size);
  return {b.value.mapped, b.value.desc.size};
}

void Device::writeBuffer(Buffer h, uint64_t offset, std::span<const std::byte> data) {
  auto& b = impl_->buffers.get(h);
  if (offset > b.value.desc.size || data.size() > b.value.desc.size - offset)
    throw Error("writeBuffer of " + std::to_string(data.size()) + " bytes at offset " + std::to_string(offset) +
                " is out of range of buffer " + quoted(b.name) + " (" + std::to_string(b.value.desc.size) + " bytes)");
  if (data.empty()) return;
  if (b.value.desc.memory == Memory::Upload) {
    wait(b.lastUse);  // the GPU may still read the old contents
    std::memcpy(b.value.mapped + offset, data.data(), data.size());
    impl_->driver->flushMapped(b.value.object.get(), offset, data.size());
    return;
  }
  CommandList cmd = commands("writeBuffer " + b.name);
  cmd.updateBuffer(h, offset, data);
  submit(std::move(cmd));
}

std::vector<std::byte> Device::readBuffer(Buffer h, uint64_t offset, uint64_t size) {
  auto& b = impl_->buffers.get(h);
  const uint64_t total = b.value.desc.size;
  if (size == kWholeSize) size = offset <= total ? total - offset : 0;
  if (offset > total || size > total - offset || size == 0)
    throw Error("readBuffer of " + std::to_string(size) + " bytes at offset " + std::to_string(offset) +
                " is out of range of buffer " + quoted(b.name) + " (" + std::to_string(total) + " bytes)");
  std::vector<std::byte> out(size);
  if (b.value.desc.memory == Memory::Readback || b.value.desc.memory == Memory::Upload) {
    wait(b.lastUse);
    auto bytes = map(h);
    std::memcpy(out.data(), bytes.data() + offset, size);
    return out;
  }
  Buffer staging = createBuffer({.size = size, .usage = 0, .memory = Memory::Readback, .name = b.name + " (readback)"});
  CommandList cmd = commands("readBuffer " + b.name);
  cmd.copyBuffer(h, offset, staging, 0, size);
  wait(submit(std::move(cmd)));
  std::memcpy(out.data(), map(staging).data(), size);
  destroy(staging);
  return out;
}

void Device::writeTexture(Texture h, std::span<const std::byte> data, const BufferTextureCopy& regionIn) {
  auto& t = impl_->textures.get(h);
  const TextureDesc d = t.value.desc;
  const uint32_t mw = mipExtent(d.width, regionIn.mip), mh = mipExtent(d.height, regionIn.mip);
  BufferTextureCopy region = regionIn;
  if (region.width == 0) region.width = mw > region.x ? mw - region.x : 0;
  if (region.height == 0) region.height = mh > region.y ? mh - region.y : 0;
  const uint64_t expected = uint64_t(region.width) * region.height * region.layerCount * formatInfo(d.format).bytesPerTexel;
  if (data.size() != expected)
    throw Error("writeTexture of texture " + quoted(t.name) + ": " + std::to_string(data.size()) + " bytes given, the region " +
                std::to_string(region.width) + "x" + std::to_string(region.height) + "x" + std::to_string(region.layerCount) +
                " of " + formatInfo(d.format).name + " needs " + std::to_string(expected));
  const std::string name = t.name;
  Buffer staging = createBuffer({.size = expected, .usage = 0, .memory = Memory::Upload, .name = name + " (upload)"});
  std::memcpy(map(staging).data(), data.data(), data.size());
  impl_->driver->flushMapped(impl_->buffers.get(staging).value.object.get(), 0, expected);
  region.bufferOffset = 0;
  try {
    CommandList cmd = commands("writeTexture " + name);
    cmd.copyBufferToTexture(staging, h, region);
    submit(std::move(cmd));
  } catch (...) {
    destroy(staging);
    throw;
  }
  destroy(staging);
}

ImageData Device::readTexture(Texture h, uint32_t mip, uint32_t layer) {
  auto& t = impl_->textures.get(h);
  const TextureDesc d = t.value.desc;
  const std::string name = t.name;
  if (mip >= d.mips) throw Error("readTexture of texture " + quoted(name) + ": mip " + std::to_string(mip) + " of " +
                                 std::to_string(d.mips));
  ImageData img;
  img.format = d.format;
  img.width = mipExtent(d.width, mip);
  img.height = mipExtent(d.height, mip);
  const uint64_t size = uint64_t(img.width) * img.height * formatInfo(d.format).bytesPerTexel;
  Buffer staging = createBuffer({.size = size, .usage = 0, .memory = Memory::Readback, .name = name + " (readback)"});
  try {
    CommandList cmd = commands("readTexture " + name);
    cmd.copyTextureToBuffer(h, staging, {.mip = mip, .layer = layer});
    wait(submit(std::move(cmd)));
  } catch (...) {
    destroy(staging);
    throw;
  }
  auto bytes = map(staging);
  img.bytes.assign(bytes.begin(), bytes.end());
  destroy(staging);
  return img;
}

// ---------------------------------------------------------------------------------------------
// Submission.
CommandList Device::commands(std::string_view name, const CommandOptions& options) {
  std::unique_ptr<CommandStream> stream;
  if (impl_->freeStreams.empty()) {
    stream = std::make_unique<CommandStream>();
  } else {
    stream = std::move(impl_->freeStreams.back());
    impl_->freeStreams.pop_back();
  }
  stream->timestamps = options.timestamps;
  return CommandList(this, std::move(stream), name.empty() ? std::string("commands") : std::string(name));
}

Device::Impl::Transient& Device::Impl::acquireTransient(uint64_t size) {
  const SubmitId done = driver->completed();
  Transient* best = nullptr;
  for (auto& t : transients)
    if (t.busyUntil <= done && t.size >= size && (!best || t.size < best->size)) best = &t;
  if (best) return *best;
  const uint64_t rounded = std::max<uint64_t>(64 * 1024, std::bit_ceil(size));
  // Drop idle buffers too small to be reused before growing the set.
  std::erase_if(transients, [&](const Transient& t) { return t.busyUntil <= done && t.size < size; });
  Transient& t = transients.emplace_back();
  t.size = rounded;
  t.buffer = driver->createBuffer(
      {.size = rounded, .usage = kBufferUniform, .memory = Memory::Upload, .name = "transient data"});
  return t;
}

namespace {

// Walks a recorded stream and encodes it, placing barriers from the hazard tracker.
struct Walker {
  Device::Impl& dev;
  CommandStream& s;
  Encoder& enc;
  BufferObject* transient;
  BarrierBuilder& barriers;
  std::vector<ResolvedBinding> scratch;

  void barrierFor(uint32_t first, uint32_t count) {
    for (uint32_t i = first; i < first + count; ++i) {
      const AccessRecord& a = s.accesses[i];
      if (a.resource.texture) {
        auto& t = dev.textures.get(Texture{a.resource.index, a.resource.generation});
        barriers.addTexture(t.value.track, t.value.object.get(), a.range, a.stages, a.access, a.layout, a.overwrites);
      } else {
        auto& b = dev.buffers.get(Buffer{a.resource.index, a.resource.generation});
        barriers.addBuffer(b.state, b.value.object.get(), a.stages, a.access);
      }
    }
    const Barrier b = barriers.build();
    if (!BarrierBuilder::empty(b)) enc.barrier(b);
  }
  BufferObject* buf(Buffer h) { return h ? dev.buffers.get(h).value.object.get() : transient; }
  TextureObject* tex(Texture h) { return dev.textures.get(h).value.object.get(); }

  // A recorded command's fields as its Encoder method takes them (backend::Arg).
  BufferObject* resolve(Buffer h) { return buf(h); }
  TextureObject* resolve(Texture h) { return tex(h); }
  PipelineObject* resolve(Pipeline h) { return dev.pipelines.get(h).value.object.get(); }
  template <class T>
  const T& resolve(const T& value) {
    return value;
  }

  // The commands handed over as recorded.
#define SQUALL_COMMAND(Name, method, ...) \
  void operator()(const cmd::Name& c) { enc.method(SQUALL_COMMAND_ARGS(__VA_ARGS__)); }
#include <squall/rhi/commands.inc>

  // The rhi's own (SQUALL_RECORDED in commands.inc).
  void operator()(const cmd::Barrier& c) { barrierFor(c.firstAccess, c.accessCount); }
  void operator()(const cmd::BeginRenderPass& c) {
    barrierFor(c.firstAccess, c.accessCount);
    const RenderPassDesc& desc = s.renderPasses[c.desc];
    ResolvedRenderPass& rp = renderPass;  // reused: its attachment vector keeps its capacity
    rp.colors.clear();
    rp.depth = {};
    rp.name = desc.name;
    rp.width = c.width;
    rp.height = c.height;
    for (const auto& a : desc.colors)
      rp.colors.push_back({tex(a.texture), dev.textures.get(a.texture).value.desc.format, a.mip, a.layer, a.load, a.store,
                           a.clear});
    if (desc.depth.texture) {
      const auto& a = desc.depth;
      rp.depth = {tex(a.texture), dev.textures.get(a.texture).value.desc.format, a.mip, a.layer, a.load, a.store,
                  {a.clear, 0, 0, 0}};
    }
    enc.beginTimedPass(s.passNames[c.timestamp], 2 * c.timestamp);
    enc.beginRenderPass(rp);
  }
  void operator()(const cmd::EndRenderPass& c) {
    enc.endRenderPass();
    enc.endTimedPass(2 * c.timestamp + 1);
  }
  void operator()(const cmd::BeginPass& c) { enc.beginTimedPass(s.passNames[c.timestamp], 2 * c.timestamp); }
  void operator()(const cmd::Draws& c) {
    for (const cmd::Draw& d : std::span(s.draws).subspan(c.first, c.count))
      enc.draw(d.vertexCount, d.instanceCount, d.firstVertex, d.firstInstance);
  }
  void operator()(const cmd::EndPass& c) { enc.endTimedPass(2 * c.timestamp + 1); }
  void operator()(const cmd::SetBindings& c) {
    scratch.clear();
    for (uint32_t i = c.first; i < c.first + c.count; ++i) {
      const Bound& b = s.bound[i];
      ResolvedBinding r;
      r.set = b.set;
      r.binding = b.binding;
      r.type = b.type;
      if (b.buffer || b.uniformData) {
        r.buffer = buf(b.buffer);
        r.offset = b.offset;
        r.size = b.size;
      } else {
        auto& t = dev.textures.get(b.texture);
        r.texture = t.value.object.get();
        r.sampler = b.sampler ? dev.samplers.get(b.sampler).value.object.get() : nullptr;
        r.range = b.range;
        // The barrier before this draw or dispatch put the whole range in one layout.
        const TextureTrack& track = t.value.track;
        r.layout = track.sub[size_t(std::min(b.range.baseMip, track.mips - 1)) * track.layers +
                             (track.layers == 1 ? 0 : std::min(b.range.baseLayer, track.layers - 1))]
                       .layout;
      }
      scratch.push_back(r);
    }
    enc.setBindings(scratch);
  }
  // Push constants are handed over after a barrier that follows them in the list, just before
  // the next command that is not a barrier (state and barriers commute in the API): the order a
  // hand-written Vulkan program uses, and on lavapipe the cheaper one (the raw side of
  // squall_bench_rhi_overhead took 4.3 ms of CPU per 10,000 dispatches with push constants after
  // each barrier, 7.6-7.9 ms with them before).
  void operator()(const cmd::PushConstants& c) { pendingPushes.push_back(&c); }
  void flushPushes() {
    for (const cmd::PushConstants* c : pendingPushes)
      enc.pushConstants(c->offset, std::span(s.data).subspan(c->dataOffset, c->size));
    pendingPushes.clear();
  }
  void walk(const Command& c) {
    if (!pendingPushes.empty() && !std::holds_alternative<cmd::PushConstants>(c) &&
        !std::holds_alternative<cmd::Barrier>(c))
      flushPushes();
    std::visit(*this, c);
  }
  std::vector<const cmd::PushConstants*> pendingPushes;
  ResolvedRenderPass renderPass;
};

}  // namespace

SubmitId Device::submit(CommandList&& list) {
  Impl& d = *impl_;
  if (list.device_ != this) throw Error("command list '" + std::string(list.name()) + "' belongs to another device");
  CommandStream& s = *list.stream_;
  auto where = [&] { return "submit of command list " + quoted(s.name); };  // built only for an error
  if (s.inRenderPass) throw Error(where() + ": render pass " + quoted(s.currentPass) + " was not ended");
  if (s.inPass) throw Error(where() + ": pass " + quoted(s.currentPass) + " was not ended");

  // Everything the list references must still be alive; check before any state changes.
  try {
    for (const auto& r : s.buffers) d.buffers.get(Buffer{r.index, r.generation});
    for (const auto& r : s.textures) d.textures.get(Texture{r.index, r.generation});
    for (auto h : s.samplers) d.samplers.get(h);
    for (auto h : s.pipelines) d.pipelines.get(h);
  } catch (const Error& e) {
    throw Error(where() + ": " + e.what() + " after the list was recorded");
  }

  Impl::Transient* transient = nullptr;
  if (!s.data.empty()) {
    transient = &d.acquireTransient(s.data.size());
    std::memcpy(d.driver->mappedPointer(transient->buffer.get()), s.data.data(), s.data.size());
    d.driver->flushMapped(transient->buffer.get(), 0, s.data.size());
  }
  for (const auto& r : s.buffers) {
    auto& b = d.buffers.get(Buffer{r.index, r.generation});
    if (b.value.desc.memory == Memory::Upload) d.driver->flushMapped(b.value.object.get(), 0, b.value.desc.size);
  }

  const bool ts = caps().timestamps && s.timestamps;
  auto enc = d.driver->begin(s.name, ts ? uint32_t(s.passNames.size() * 2) : 0);
  Walker walker{d, s, *enc, transient ? transient->buffer.get() : nullptr, d.barriers, {}, {}, {}};
  for (const Command& c : s.commands) walker.walk(c);
  walker.flushPushes();
  // Host reads of Readback buffers written here need the writes made visible to the host.
  for (const auto& r : s.buffers) {
    auto& b = d.buffers.get(Buffer{r.index, r.generation});
    if (b.value.desc.memory == Memory::Readback && b.state.writeStages)
      d.barriers.addBuffer(b.state, b.value.object.get(), kStageHost, kAccessHostRead);
  }
  const Barrier toHost = d.barriers.build();
  if (!BarrierBuilder::empty(toHost)) enc->barrier(toHost);
  const SubmitId id = d.driver->submit(std::move(enc));
  d.lastSubmitted = id;

  for (const auto& r : s.buffers) d.buffers.get(Buffer{r.index, r.generation}).lastUse = id;
  for (const auto& r : s.textures) d.textures.get(Texture{r.index, r.generation}).lastUse = id;
  for (auto h : s.samplers) d.samplers.get(h).lastUse = id;
  for (auto h : s.pipelines) d.pipelines.get(h).lastUse = id;
  if (transient) transient->busyUntil = id;
  if (ts && !s.passNames.empty()) d.passNames.keep(id, std::move(s.passNames));
  d.collect();
  s.reset();
  if (d.freeStreams.size() < 8) d.freeStreams.push_back(std::move(list.stream_));
  return id;
}

void Device::wait(SubmitId id) {
  if (id == 0) return;
  if (id > impl_->lastSubmitted) throw Error("wait for submission " + std::to_string(id) + " that was never submitted");
  impl_->driver->wait(id);
  impl_->collect();
}

void Device::waitIdle() { wait(impl_->lastSubmitted); }

std::vector<PassTiming> Device::timings(SubmitId id) {
  wait(id);
  // The rhi and the driver keep the same submissions (backend::KeptTimings): an older one throws
  // here, before the driver is asked.
  const std::vector<std::string>* names = impl_->passNames.find(id);
  if (!names) return {};
  const auto ticks = impl_->driver->timestamps(id);
  std::vector<PassTiming> out;
  for (size_t i = 0; i < names->size() && 2 * i + 1 < ticks.size(); ++i)
    out.push_back({(*names)[i], ticks[2 * i], ticks[2 * i + 1]});
  return out;
}

std::vector<std::string> Device::takeMessages() { return impl_->driver->takeMessages(); }

}  // namespace squall::rhi
