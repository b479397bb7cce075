// What the stages of the CPU rasterizer share. A draw (CpuEncoder::runDraw, raster/draw.cpp)
// runs them in order:
//
//   vertex_shading.cpp     indices -> post-transform cache -> shaded vertices (per instance)
//   geometry_shading.cpp   (with a geometry shader) input primitives -> triangles, in waves
//   assembly.cpp           primitives -> clipped, culled, set-up triangles, in chunks
//   binning.cpp            triangles -> batches -> the tiles each touches; tiles in parallel
//   rasterization.cpp      a triangle in a tile -> covered 2x2 quads -> fragment shading
//   lines_points.cpp       line and point topologies: assembly, clipping, the diamond-exit and
//                          point-square coverage rules, their fragments shaded in quads
//   per_sample.cpp         a shaded sample -> depth test and write, blending, write masks
//
// Determinism: primitives are assembled in parallel chunks but queued in primitive order, and
// a pixel belongs to one tile, whose triangles are rasterized in that order; so no result
// depends on the thread count or on which thread ran what.
#pragma once

#include <array>
#include <deque>
#include <functional>
#include <memory>
#include <vector>

#include <squall/cpu/execution.h>

#include "cpu_internal.h"
#include "raster/pipeline.h"

namespace squall::backends::cpu::raster {

// A vertex is a run of vec4s: its clip position, then its varyings by location. Vertices a
// stage shades are stored compactly, 1 + varyings vec4s each (VertexArray); code reads a vertex
// through its first vec4's address and never past the draw's varyings. A Vertex holds one of
// any draw (clipping, geometry-shader output).
using VertexRef = const glm::vec4*;

struct Vertex {
  std::array<glm::vec4, 2 + kMaxVaryings> w{};  // + 1: a point's size (ResolvedPipeline::pointSizeSlot)
};

class VertexArray {
 public:
  VertexArray() = default;
  VertexArray(size_t count, uint32_t varyings) : stride_(1 + varyings), data_(count * stride_) {}
  glm::vec4* operator[](size_t i) { return data_.data() + i * stride_; }
  const glm::vec4* operator[](size_t i) const { return data_.data() + i * stride_; }
  size_t size() const { return data_.size() / stride_; }
  void append(VertexRef v) { data_.insert(data_.end(), v, v + stride_); }

 private:
  size_t stride_ = 1;
  std::vector<glm::vec4> data_;
};

// An invocation's storage, constructed in place (aligned for any translated shader).
struct InvocationStorage {
  explicit InvocationStorage(const ShaderModule& m) : module(m), memory(m.invocationBytes + m.invocationAlign) {
    at = memory.data();
  }
  const ShaderModule& module;
  Memory memory;
  std::byte* at;
};

// One draw as every stage sees it: its pipeline (resolved at creation), its recorded state and
// call, and the render area.
struct Draw {
  Draw(const DrawState& state, const DrawCall& call, Device& device);
  const CpuPipeline& pipeline;
  const ResolvedPipeline& resolved;
  const DrawState& state;
  const DrawCall& call;
  const Bindings& bindings;
  const ShaderModule& vs;
  const ShaderModule* gs;  // null: none
  const ShaderModule* fs;  // null: none (depth only)
  Diagnostics& diagnostics;
  WorkerPool& pool;
  // The viewport: framebuffer x = vx + (x / w + 1) * vw / 2, and so on (Vulkan spec,
  // "Controlling the Viewport": x_f = (p_x / 2) x_d + o_x with o_x = x + width / 2).
  float vx, vy, vw, vh, zmin, zmax;
  // The render area, [x0, x1) x [y0, y1): framebuffer, scissor and viewport intersected.
  int32_t x0, y0, x1, y1;
  uint32_t primitives;  // input primitives of an instance (of the pipeline's topology)
  bool empty() const { return x0 >= x1 || y0 >= y1; }
};

// What a set-up primitive is: a triangle, or (lines_points.cpp) a line from v[0] to v[1] or a
// point at v[0].
enum class PrimitiveKind : uint8_t { Triangle, Line, Point };

// A triangle after clipping and culling, waiting for its batch to be rasterized. Its vertices
// live in the draw's vertex storage until the batch is flushed. Lines and points travel the
// same way (kind), so that every primitive of a draw is rasterized in primitive order.
struct SetupTriangle {
  VertexRef v[3];
  VertexRef provoking;
  bool front;
  int32_t bx0, by0, bx1, by1;  // pixel bounds (inclusive, one pixel of margin)
  PrimitiveKind kind = PrimitiveKind::Triangle;
  float pointSize = 1;  // points: gl_PointSize clamped to the device's range
};

// A chunk of consecutive primitives, assembled on one thread: its triangles, and the vertices
// they point at that no earlier stage holds (clipped polygons, geometry-shader output).
struct Assembly {
  std::vector<SetupTriangle> tris;
  std::deque<Vertex> clipped;  // stable addresses
  VertexArray generated;       // geometry-shader output, 3 vertices per triangle
};

// ---------------------------------------------------------------------------------------------
// The stages' entry points, by file.

// vertex_shading.cpp: vertex fetch and shading, the post-transform cache.
class VertexShading {
 public:
  // Binds the pipeline's attributes to the draw's vertex buffers and reads the draw's indices.
  explicit VertexShading(const Draw& d);
  // Shades the vertices one instance uses (each distinct index once where the cache holds).
  VertexArray shade(uint32_t instance) const;
  // The shaded vertex of a draw position.
  VertexRef at(const VertexArray& shaded, uint32_t position) const {
    return shaded[slot_.empty() ? position : slot_[position]];
  }

 private:
  struct BoundAttribute {
    const Attribute* attribute;
    const CpuBuffer* buffer;
    uint64_t base;  // the binding's offset plus the attribute's
  };
  void shadeVertex(InvocationStorage& inv, uint32_t vertexIndex, uint32_t instance, glm::vec4* out) const;
  const Draw& d_;
  std::vector<BoundAttribute> attributes_;
  std::vector<uint32_t> indices_;  // the vertex index of each draw position
  // The cache: the distinct vertex indices, and each position's entry (empty: no cache).
  std::vector<uint32_t> unique_, slot_;
};

class Binner;

// assembly.cpp: primitive assembly, clipping, culling, triangle setup.
uint32_t primitiveCount(rhi::Topology topology, uint32_t positions);
// The draw positions of primitive i (at most 3); returns how many.
uint32_t primitivePositions(rhi::Topology topology, uint32_t i, uint32_t pos[3]);
// Clips, culls and sets up a triangle in clip space (a provoking), adding it to the chunk.
void assembleTriangle(const Draw& d, VertexRef a, VertexRef b, VertexRef c, Assembly& out);
// Runs range(first, count, chunk) over [0, items) in chunks on the workers (inline when there
// are few), then queues the chunks to the binner in order.
using AssembleRange = std::function<void(uint32_t first, uint32_t count, Assembly& out)>;
void assembleInChunks(const Draw& d, Binner& binner, uint32_t items, const AssembleRange& range);
// The triangles of an instance drawn without a geometry shader.
void assembleTriangles(const Draw& d, const VertexShading& vertices, const VertexArray& shaded, Binner& binner);

// lines_points.cpp: the line and point primitives of an instance drawn without a geometry
// shader (clipped, set up and queued like triangles).
void assembleLinesAndPoints(const Draw& d, const VertexShading& vertices, const VertexArray& shaded, Binner& binner);
void assembleLine(const Draw& d, VertexRef a, VertexRef b, Assembly& out);
void assemblePoint(const Draw& d, VertexRef p, Assembly& out);

// geometry_shading.cpp: the geometry shader over an instance's primitives, in waves.
void shadeGeometry(const Draw& d, const VertexShading& vertices, const VertexArray& shaded, Binner& binner);

// per_sample.cpp: depth test and write, blending and write masks, for one draw's targets.
class SampleOps {
 public:
  explicit SampleOps(const Draw& d);
  // The per-sample operations of the covered sample (x, y) at depth z. fragment: the fragment
  // shader's invocation after it ran (null: no fragment shader; depth only).
  void write(int32_t x, int32_t y, float z, const std::byte* fragment) const;
  // Whether writeLanes serves this draw: at most one colour target, RGBA8 UNORM, float, written
  // whole without blending (no destination read); the depth target D32F or none.
  bool lanesWritable() const { return lanesWritable_; }
  // The colour target writeLanes writes (null: none), for its output location.
  const TargetOp* lanesTarget() const { return targets_.empty() ? nullptr : targets_[0].op; }
  // write() for the lanes i < n (n a multiple of 4) where write[i] is set: lane i at (x[i],
  // y[i]), depth z[i], colour component c in colour[c][i] (the fragment shader's output at the
  // target's location); lane-wide, four at a time. The lanes' pixels must be distinct (one
  // primitive's quads): each lane's depth test then reads what no other lane of the call writes,
  // so the order of the lanes does not matter.
  void writeLanes(int n, const int32_t* x, const int32_t* y, const float* z, const float* const (&colour)[4],
                  const int32_t* write) const;

 private:
  struct BoundTarget {
    const TargetOp* op;
    const DrawState::Target* target;
  };
  const Draw& d_;
  std::vector<BoundTarget> targets_;
  bool lanesWritable_ = false;
};

// rasterization.cpp: one thread's rasterizer: triangles in a tile, fragments shaded in quads.
class TileRasterizer {
 public:
  // On the thread that rasterizes (the fragment shader's execution scope is the thread's).
  TileRasterizer(const Draw& d, const SampleOps& samples);
  ~TileRasterizer();
  // Rasterizes a triangle inside the tile [x0, x1) x [y0, y1) (even-aligned: quads never
  // straddle tiles).
  void rasterize(const SetupTriangle& tri, int32_t x0, int32_t y0, int32_t x1, int32_t y1);
  // A line or a point in the same tile (lines_points.cpp).
  void rasterizeLineOrPoint(const SetupTriangle& prim, int32_t x0, int32_t y0, int32_t x1, int32_t y1);

 private:
  // One 2x2 quad's fragment shading once its lanes are set (covered, or helpers): with
  // derivatives the four lanes run in lockstep (helpers included: derivatives need the quad's
  // four lanes at each derivative at once), else each covered lane alone; a covered lane not
  // discarded writes its sample at the depth the shader leaves in gl_FragDepth (its interpolated
  // depth unless it writes one). Run(q, i) runs lane i. Triangles' and lines' and points' quads.
  template <class Q, void (*Run)(Q&, uint32_t)>
  void shadeQuad(Q& q, const ShaderModule& fsm) {
    auto write = [&](uint32_t i) {
      samples_.write(q.lanes[i].x, q.lanes[i].y, fsm.fragment(lanes_[i].at)->gl_FragDepth, lanes_[i].at);
    };
    if (fsm.usesDerivatives) {
      squall::cpu::runLockstep(4, [](void* c, uint32_t i) { Run(*static_cast<Q*>(c), i); }, &q, false);
      for (uint32_t i = 0; i < 4; ++i) {
        if (q.lanes[i].covered && !q.discarded[i]) write(i);
        fsm.destroy(lanes_[i].at);
      }
    } else {
      for (uint32_t i = 0; i < 4; ++i) {
        if (!q.lanes[i].covered) continue;
        Run(q, i);
        if (!q.discarded[i]) write(i);
        fsm.destroy(lanes_[i].at);
      }
    }
  }

  const Draw& d_;
  const SampleOps& samples_;
  std::vector<InvocationStorage> lanes_;  // a quad's four fragment invocations
  std::unique_ptr<squall::cpu::ExecutionScope> scope_;
  // The lane path (rasterization.cpp): a triangle's quads in batches of N / 4 through the
  // fragment shader's lane-wide entry (translate/lanes.cpp), where the module has one at the
  // configured width (SQUALL_CPU_LANES); null: each quad through shadeQuad.
  struct LaneQuads;
  std::unique_ptr<LaneQuads> laneQuads_;
};

// binning.cpp: triangles in batches, binned to tiles, the tiles rasterized in parallel.
class Binner {
 public:
  Binner(const Draw& d, const SampleOps& samples);
  // Queues a chunk's triangles (chunks in primitive order); rasterizes full batches.
  void submit(std::unique_ptr<Assembly> chunk);
  // Holds an instance's shaded vertices until the triangles that point at them are rasterized.
  void retain(VertexArray shaded);
  // Rasterizes what is queued, then releases the vertices it held.
  void flush();

 private:
  const Draw& d_;
  const SampleOps& samples_;
  int32_t tilesX_, tilesY_;
  std::vector<SetupTriangle> tris_;                // the batch
  std::vector<std::unique_ptr<Assembly>> chunks_;  // the chunks of the batch
  std::vector<VertexArray> vertices_;              // shaded vertices of the batch's instances
  std::vector<std::vector<uint32_t>> bins_;        // each tile's triangles, in order
};

}  // namespace squall::backends::cpu::raster
