// The frame as a graph of passes.
//
// Each pass declares, when it is added, the resources it creates, reads and writes; the graph
// then schedules only the passes whose results reach an output (a pass nobody needs is culled,
// and the resources only it would have made are never allocated), and gives each transient
// resource a physical texture or buffer for the span of passes that use it. Two transient
// resources with the same description whose spans do not overlap share one physical object
// (aliasing). Physical objects live in a pool that persists across frames, so rendering frame
// after frame allocates nothing new.
//
//   FrameGraph graph;
//   GraphTexture depth;
//   graph.addPass("gbuffer", [&](PassBuilder& b) {
//     depth = b.create(depthDesc);                                 // declare now ...
//     return [depth](PassContext& ctx) { ... ctx.texture(depth) ... };  // ... record later
//   });
//   graph.addPass("lighting", [&](PassBuilder& b) { b.read(depth); b.write(output); return ...; });
//   graph.compile(pool);           // culls, allocates, aliases (pool: a ResourcePool)
//   graph.execute(commandList);
#pragma once

#include <squall/rhi/device.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace squall::techniques {

struct GraphTexture {
  uint32_t id = ~0u;
  explicit operator bool() const { return id != ~0u; }
};
struct GraphBuffer {
  uint32_t id = ~0u;
  explicit operator bool() const { return id != ~0u; }
};

class FrameGraph;

// Declarations of one pass, valid during its setup callback.
class PassBuilder {
 public:
  GraphTexture create(const rhi::TextureDesc& desc);  // written by this pass (it is its producer)
  GraphBuffer create(const rhi::BufferDesc& desc);
  void read(GraphTexture texture);
  void read(GraphBuffer buffer);
  void write(GraphTexture texture);  // an imported resource, or one another pass created
  void write(GraphBuffer buffer);
  // Read and write (a pass that updates a resource in place).
  void modify(GraphTexture texture) {
    read(texture);
    write(texture);
  }
  void modify(GraphBuffer buffer) {
    read(buffer);
    write(buffer);
  }
  // Keep this pass even if nothing reads what it writes (e.g. it reads back to the host).
  void sideEffect();

 private:
  friend class FrameGraph;
  PassBuilder(FrameGraph& graph, uint32_t pass) : graph_(graph), pass_(pass) {}
  FrameGraph& graph_;
  uint32_t pass_;
};

// What a pass's execute callback sees: its command list and the physical objects.
class PassContext {
 public:
  rhi::CommandList& cmd;
  rhi::Texture texture(GraphTexture texture) const;
  rhi::Buffer buffer(GraphBuffer buffer) const;
  const rhi::TextureDesc& desc(GraphTexture texture) const;

 private:
  friend class FrameGraph;
  PassContext(rhi::CommandList& c, const FrameGraph& g, uint32_t pass) : cmd(c), graph_(g), pass_(pass) {}
  const FrameGraph& graph_;
  uint32_t pass_;
};

// Physical textures and buffers kept across frames, handed out by description. One graph uses
// a pool at a time; what the latest compile did not use is destroyed at its end.
class ResourcePool {
 public:
  explicit ResourcePool(rhi::Device& device) : device_(device) {}
  ResourcePool(const ResourcePool&) = delete;
  ~ResourcePool();
  rhi::Device& device() { return device_; }
  uint64_t bytes() const;  // everything the pool holds
  size_t textureCount() const { return textures_.size(); }
  size_t bufferCount() const { return buffers_.size(); }

 private:
  friend class FrameGraph;
  template <class Desc, class Handle>
  struct Entry {
    Desc desc;
    Handle handle;
    uint64_t bytes = 0;
    uint32_t busyUntil = 0;  // during a compile: the pass index after its current user's last
    bool used = false;       // by the latest compile (the others are released after it)
  };
  rhi::Device& device_;
  std::vector<Entry<rhi::TextureDesc, rhi::Texture>> textures_;
  std::vector<Entry<rhi::BufferDesc, rhi::Buffer>> buffers_;
};

uint64_t textureBytes(const rhi::TextureDesc& desc);

class FrameGraph {
 public:
  using Execute = std::function<void(PassContext&)>;
  // Declares the pass's resources and returns what records it (called if it is scheduled).
  using Setup = std::function<Execute(PassBuilder&)>;

  // A resource that lives outside the graph (the output image, history kept across frames).
  GraphTexture importTexture(const std::string& name, rhi::Texture texture, const rhi::TextureDesc& desc);
  GraphBuffer importBuffer(const std::string& name, rhi::Buffer buffer, const rhi::BufferDesc& desc);
  // Passes run in the order they are added; setup runs now.
  void addPass(const std::string& name, const Setup& setup);
  // What the frame is for: passes are kept if and only if they contribute to an output (or
  // declared a side effect).
  void output(GraphTexture texture);
  void output(GraphBuffer buffer);

  // Culls, then assigns physical objects from the pool (creating what is missing). (A pass can
  // only name resources that an earlier pass created or that were imported: addPass throws
  // squall::Error naming the pass for any other handle.)
  void compile(ResourcePool& pool);
  // Records every scheduled pass, in order.
  void execute(rhi::CommandList& cmd);

  struct PassReport {
    std::string name;
    bool scheduled = false;
    std::vector<std::string> reads, writes;
    uint64_t createdBytes = 0;  // size of the resources this pass creates (before aliasing)
  };
  std::vector<PassReport> report() const;
  bool scheduled(const std::string& pass) const;
  // After compile: resources declared, resources allocated (scheduled), physical objects used.
  uint64_t declaredBytes() const;
  uint64_t allocatedBytes() const;  // sum of the physical objects this frame uses (after aliasing)
  bool allocated(GraphTexture texture) const;
  bool allocated(GraphBuffer buffer) const;
  bool aliased(GraphTexture a, GraphTexture b) const;  // share one physical texture
  rhi::Texture physical(GraphTexture texture) const;   // after compile (outputs stay valid after the frame)

 private:
  friend class PassBuilder;
  friend class PassContext;
  struct Resource {
    std::string name;
    bool isTexture = true;
    rhi::TextureDesc textureDesc;
    rhi::BufferDesc bufferDesc;
    bool imported = false;
    rhi::Texture texture;
    rhi::Buffer buffer;
    uint32_t producer = ~0u;
    bool output = false;
    int64_t physical = -1;  // pool index
    uint32_t firstUse = ~0u, lastUse = 0;
  };
  struct Pass {
    std::string name;
    Execute execute;
    std::vector<uint32_t> creates, reads, writes;
    bool sideEffect = false;
    bool scheduled = false;
  };
  uint32_t addResource(Resource r);
  const Resource& resource(uint32_t id, const char* what) const;
  void checkAccess(uint32_t pass, uint32_t id, const char* what) const;

  std::vector<Resource> resources_;
  std::vector<Pass> passes_;
  bool compiled_ = false;
  ResourcePool* pool_ = nullptr;
};

}  // namespace squall::techniques
