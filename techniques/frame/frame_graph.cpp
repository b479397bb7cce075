#include <squall/rhi/types.h>
#include <squall/techniques/frame_graph.h>

#include <algorithm>

namespace squall::techniques {
namespace {

bool sameDesc(const rhi::TextureDesc& a, const rhi::TextureDesc& b) {
  return a.type == b.type && a.format == b.format && a.width == b.width && a.height == b.height && a.depth == b.depth &&
         a.layers == b.layers && a.mips == b.mips && a.usage == b.usage;
}
bool sameDesc(const rhi::BufferDesc& a, const rhi::BufferDesc& b) {
  return a.size == b.size && a.usage == b.usage && a.memory == b.memory;
}
uint64_t bytesOf(const rhi::TextureDesc& d) { return textureBytes(d); }
uint64_t bytesOf(const rhi::BufferDesc& d) { return d.size; }

// The index of a pool entry with this description that is free from pass `from` on (created if
// there is none), marked busy until `until`.
template <class Entry, class Desc, class Create>
int64_t acquire(std::vector<Entry>& list, const Desc& desc, uint32_t from, uint32_t until, Create create) {
  auto it = std::find_if(list.begin(), list.end(),
                         [&](const Entry& e) { return e.busyUntil <= from && sameDesc(e.desc, desc); });
  if (it == list.end()) it = list.insert(list.end(), Entry{.desc = desc, .handle = create(desc), .bytes = bytesOf(desc)});
  it->busyUntil = until;
  it->used = true;
  return it - list.begin();
}

// Destroys the entries the latest compile did not use; returns each old index's new one (-1:
// released).
template <class Entry>
std::vector<int64_t> releaseUnused(std::vector<Entry>& list, rhi::Device& device) {
  std::vector<int64_t> index(list.size(), -1);
  std::vector<Entry> kept;
  for (size_t i = 0; i < list.size(); ++i) {
    if (list[i].used) {
      index[i] = int64_t(kept.size());
      kept.push_back(list[i]);
    } else {
      device.destroy(list[i].handle);
    }
  }
  list = std::move(kept);
  return index;
}

}  // namespace

uint64_t textureBytes(const rhi::TextureDesc& d) {
  const uint64_t layers = d.type == rhi::TextureType::Cube ? 6 : d.layers;
  uint64_t bytes = 0;
  for (uint32_t m = 0; m < d.mips; ++m) {
    const uint64_t w = std::max(1u, d.width >> m), h = std::max(1u, d.height >> m);
    const uint64_t z = d.type == rhi::TextureType::Tex3D ? std::max(1u, d.depth >> m) : 1;
    bytes += w * h * z * layers * rhi::formatInfo(d.format).bytesPerTexel;
  }
  return bytes;
}

// ---------------------------------------------------------------------------------------------
ResourcePool::~ResourcePool() {
  for (auto& t : textures_) device_.destroy(t.handle);
  for (auto& b : buffers_) device_.destroy(b.handle);
}

uint64_t ResourcePool::bytes() const {
  uint64_t sum = 0;
  for (const auto& t : textures_) sum += t.bytes;
  for (const auto& b : buffers_) sum += b.bytes;
  return sum;
}

// ---------------------------------------------------------------------------------------------
GraphTexture PassBuilder::create(const rhi::TextureDesc& desc) {
  FrameGraph::Resource r;
  r.name = desc.name;
  r.textureDesc = desc;
  r.producer = pass_;
  const uint32_t id = graph_.addResource(std::move(r));
  graph_.passes_[pass_].creates.push_back(id);
  graph_.passes_[pass_].writes.push_back(id);
  return {id};
}

GraphBuffer PassBuilder::create(const rhi::BufferDesc& desc) {
  FrameGraph::Resource r;
  r.name = desc.name;
  r.isTexture = false;
  r.bufferDesc = desc;
  r.producer = pass_;
  const uint32_t id = graph_.addResource(std::move(r));
  graph_.passes_[pass_].creates.push_back(id);
  graph_.passes_[pass_].writes.push_back(id);
  return {id};
}

void PassBuilder::read(GraphTexture t) {
  graph_.checkAccess(pass_, t.id, "reads");
  graph_.passes_[pass_].reads.push_back(t.id);
}
void PassBuilder::read(GraphBuffer b) {
  graph_.checkAccess(pass_, b.id, "reads");
  graph_.passes_[pass_].reads.push_back(b.id);
}
void PassBuilder::write(GraphTexture t) {
  graph_.checkAccess(pass_, t.id, "writes");
  graph_.passes_[pass_].writes.push_back(t.id);
}
void PassBuilder::write(GraphBuffer b) {
  graph_.checkAccess(pass_, b.id, "writes");
  graph_.passes_[pass_].writes.push_back(b.id);
}
void PassBuilder::sideEffect() { graph_.passes_[pass_].sideEffect = true; }

// ---------------------------------------------------------------------------------------------
rhi::Texture PassContext::texture(GraphTexture t) const {
  const auto& r = graph_.resource(t.id, "texture");
  if (!r.isTexture)
    throw Error("pass \"" + graph_.passes_[pass_].name + "\": \"" + r.name + "\" is a buffer, not a texture");
  return r.texture;
}
rhi::Buffer PassContext::buffer(GraphBuffer b) const {
  const auto& r = graph_.resource(b.id, "buffer");
  if (r.isTexture)
    throw Error("pass \"" + graph_.passes_[pass_].name + "\": \"" + r.name + "\" is a texture, not a buffer");
  return r.buffer;
}
const rhi::TextureDesc& PassContext::desc(GraphTexture t) const { return graph_.resource(t.id, "texture").textureDesc; }

// ---------------------------------------------------------------------------------------------
uint32_t FrameGraph::addResource(Resource r) {
  if (compiled_) throw Error("frame graph: resource \"" + r.name + "\" declared after compile");
  resources_.push_back(std::move(r));
  return uint32_t(resources_.size() - 1);
}

const FrameGraph::Resource& FrameGraph::resource(uint32_t id, const char* what) const {
  if (id >= resources_.size())
    throw Error(std::string("frame graph: no such ") + what + " (an empty or foreign handle)");
  return resources_[id];
}

void FrameGraph::checkAccess(uint32_t pass, uint32_t id, const char* what) const {
  if (id >= resources_.size())
    throw Error("frame graph: pass \"" + passes_[pass].name + "\" " + what + " a resource that does not exist");
}

GraphTexture FrameGraph::importTexture(const std::string& name, rhi::Texture texture, const rhi::TextureDesc& desc) {
  Resource r;
  r.name = name;
  r.textureDesc = desc;
  r.imported = true;
  r.texture = texture;
  return {addResource(std::move(r))};
}

GraphBuffer FrameGraph::importBuffer(const std::string& name, rhi::Buffer buffer, const rhi::BufferDesc& desc) {
  Resource r;
  r.name = name;
  r.isTexture = false;
  r.bufferDesc = desc;
  r.imported = true;
  r.buffer = buffer;
  return {addResource(std::move(r))};
}

void FrameGraph::addPass(const std::string& name, const Setup& setup) {
  if (compiled_) throw Error("frame graph: pass \"" + name + "\" added after compile");
  for (const auto& p : passes_)
    if (p.name == name) throw Error("frame graph: two passes named \"" + name + "\"");
  passes_.push_back({.name = name});
  PassBuilder builder(*this, uint32_t(passes_.size() - 1));
  Execute execute = setup(builder);
  if (!execute) throw Error("frame graph: pass \"" + name + "\" has nothing to execute");
  passes_.back().execute = std::move(execute);
}

void FrameGraph::output(GraphTexture t) {
  resource(t.id, "texture");
  resources_[t.id].output = true;
}
void FrameGraph::output(GraphBuffer b) {
  resource(b.id, "buffer");
  resources_[b.id].output = true;
}

rhi::Texture FrameGraph::physical(GraphTexture t) const {
  const auto& r = resource(t.id, "texture");
  if (!r.imported && r.physical < 0)
    throw Error("frame graph: \"" + r.name +
                "\" has no physical texture (its passes were culled, or compile has not run)");
  return r.texture;
}

void FrameGraph::compile(ResourcePool& pool) {
  if (compiled_) throw Error("frame graph: compiled twice");
  compiled_ = true;
  pool_ = &pool;

  // Cull: walk back from the outputs. A pass is needed if it has a side effect or writes a
  // resource that is an output or is read by a needed pass after it.
  std::vector<bool> needed(resources_.size(), false);
  for (size_t r = 0; r < resources_.size(); ++r) needed[r] = resources_[r].output;
  for (size_t i = passes_.size(); i-- > 0;) {
    auto& p = passes_[i];
    p.scheduled = p.sideEffect;
    for (uint32_t w : p.writes) p.scheduled = p.scheduled || needed[w];
    if (p.scheduled)
      for (uint32_t r : p.reads) needed[r] = true;
  }

  // Lifetimes of transient resources over the scheduled passes.
  for (uint32_t i = 0; i < passes_.size(); ++i) {
    if (!passes_[i].scheduled) continue;
    auto touch = [&](uint32_t r) {
      resources_[r].firstUse = std::min(resources_[r].firstUse, i);
      resources_[r].lastUse = std::max(resources_[r].lastUse, i);
    };
    for (uint32_t r : passes_[i].writes) touch(r);
    for (uint32_t r : passes_[i].reads) touch(r);
  }

  // Assign physical objects in first-use order; outputs are never shared (they outlive the
  // graph), transients take a free pool object of the same description or a new one.
  for (auto& t : pool.textures_) t.busyUntil = 0, t.used = false;
  for (auto& b : pool.buffers_) b.busyUntil = 0, b.used = false;
  std::vector<uint32_t> order;
  for (uint32_t r = 0; r < resources_.size(); ++r)
    if (!resources_[r].imported && resources_[r].firstUse != ~0u) order.push_back(r);
  std::stable_sort(order.begin(), order.end(),
                   [&](uint32_t a, uint32_t b) { return resources_[a].firstUse < resources_[b].firstUse; });
  rhi::Device& device = pool.device();
  for (uint32_t id : order) {
    Resource& r = resources_[id];
    const uint32_t until = r.output ? ~0u : r.lastUse + 1;
    if (r.isTexture) {
      r.physical = acquire(pool.textures_, r.textureDesc, r.firstUse, until,
                           [&](const rhi::TextureDesc& d) { return device.createTexture(d); });
      r.texture = pool.textures_[r.physical].handle;
    } else {
      r.physical = acquire(pool.buffers_, r.bufferDesc, r.firstUse, until,
                           [&](const rhi::BufferDesc& d) { return device.createBuffer(d); });
      r.buffer = pool.buffers_[r.physical].handle;
    }
  }

  // Release what this frame did not use (a tier or scene change), renumbering what stays.
  const auto textureIndex = releaseUnused(pool.textures_, device);
  const auto bufferIndex = releaseUnused(pool.buffers_, device);
  for (auto& r : resources_)
    if (r.physical >= 0) r.physical = r.isTexture ? textureIndex[r.physical] : bufferIndex[r.physical];
}

void FrameGraph::execute(rhi::CommandList& cmd) {
  if (!compiled_) throw Error("frame graph: execute before compile");
  for (uint32_t i = 0; i < passes_.size(); ++i) {
    if (!passes_[i].scheduled) continue;
    PassContext ctx(cmd, *this, i);
    passes_[i].execute(ctx);
  }
}

std::vector<FrameGraph::PassReport> FrameGraph::report() const {
  std::vector<PassReport> out;
  for (const auto& p : passes_) {
    PassReport r{.name = p.name, .scheduled = p.scheduled};
    for (uint32_t id : p.reads) r.reads.push_back(resources_[id].name);
    for (uint32_t id : p.writes) r.writes.push_back(resources_[id].name);
    for (uint32_t id : p.creates) {
      const auto& res = resources_[id];
      r.createdBytes += res.isTexture ? textureBytes(res.textureDesc) : res.bufferDesc.size;
    }
    out.push_back(std::move(r));
  }
  return out;
}

bool FrameGraph::scheduled(const std::string& pass) const {
  for (const auto& p : passes_)
    if (p.name == pass) return p.scheduled;
  throw Error("frame graph: no pass named \"" + pass + "\"");
}

uint64_t FrameGraph::declaredBytes() const {
  uint64_t sum = 0;
  for (const auto& r : resources_)
    if (!r.imported) sum += r.isTexture ? textureBytes(r.textureDesc) : r.bufferDesc.size;
  return sum;
}

uint64_t FrameGraph::allocatedBytes() const { return pool_ ? pool_->bytes() : 0; }

bool FrameGraph::allocated(GraphTexture t) const { return resource(t.id, "texture").physical >= 0; }
bool FrameGraph::allocated(GraphBuffer b) const { return resource(b.id, "buffer").physical >= 0; }
bool FrameGraph::aliased(GraphTexture a, GraphTexture b) const {
  const auto &ra = resource(a.id, "texture"), &rb = resource(b.id, "texture");
  return ra.physical >= 0 && ra.physical == rb.physical;
}

}  // namespace squall::techniques
