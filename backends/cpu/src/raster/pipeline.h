// What a draw needs from its graphics pipeline, resolved once when the pipeline is created
// (raster/pipeline.cpp) and read by every stage of every draw: where each translated shader
// keeps its inputs and outputs, how vertex attributes are fetched, and what the per-sample
// operations do to each colour target and the depth target. A draw only binds buffers and
// textures to it.
#pragma once

#include <squall/cpu/shader.h>
#include <squall/rhi/types.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace squall::backends::cpu {

struct CpuShader;

namespace raster {

// The most locations a vertex carries between stages (higher ones are not passed on).
constexpr uint32_t kMaxVaryings = 16;
// The point sizes rasterized (Limits::pointSizeRange): gl_PointSize is clamped to them.
constexpr float kMinPointSize = 1, kMaxPointSize = 256;

// Where a translated shader keeps one location of its inputs or outputs: a byte offset into
// its invocation struct, the same for every invocation.
struct Slot {
  uint32_t location;
  uint32_t bytes;
  ptrdiff_t offset;
  bool flat;  // not interpolated: flat-qualified, or not a float
};

// One vertex attribute: where it is read (relative to its vertex buffer binding) and where
// the vertex shader takes it.
struct Attribute {
  uint32_t location;
  rhi::VertexFormat format;
  uint32_t buffer;  // vertex buffer slot
  uint32_t offset;  // within an element of the buffer
  uint64_t stride;
  bool perInstance;
  uint32_t bytes;     // what the format reads
  ptrdiff_t dst;      // the vertex shader's input, or -1: the shader does not read it
  uint32_t dstBytes;  // the shader input's size (its components)
};

// A colour target's per-sample operations (Vulkan spec, "The Framebuffer": blending and the
// colour write mask), for the fragment output of the same location.
struct TargetOp {
  uint32_t location;  // colour target and fragment output
  rhi::Format format;
  squall::cpu::TexelLoader load;
  bool integer, clampUnorm, clampSnorm;
  rhi::BlendState blend;
  ptrdiff_t source;  // the fragment shader's output in its invocation struct
  uint32_t bytes;
  bool readsDestination;  // blending or a partial write mask
};

struct DepthOp {
  rhi::Format format = rhi::Format::Undefined;  // Undefined: no depth target
  squall::cpu::TexelLoader load = nullptr;
  // The minimum resolvable difference r that the constant depth bias is counted in (Vulkan
  // spec, "Depth Bias"): one unit of D16Unorm, 1 / 65535; for D32F 2^-23, the float mantissa's
  // unit at the depths just below 1.
  double resolution = 0;
};

struct ResolvedPipeline {
  // The stages' interfaces (the rhi has checked that each stage's outputs match the next one's
  // inputs).
  std::vector<Slot> vsOut, gsIn, gsOut, fsIn;
  // Locations a vertex carries: what the last geometry stage writes and the next stage reads.
  uint32_t varyings = 0;
  std::vector<Attribute> attributes;
  // Only targets the fragment shader writes (none without a fragment shader).
  std::vector<TargetOp> targets;
  DepthOp depth;
  // Points (a point list, or a geometry shader's points): the vertex's vec4 that carries
  // gl_PointSize (in x), 1 + the varyings the stages pass (varyings counts it); -1: none.
  int32_t pointSizeSlot = -1;
};

ResolvedPipeline resolvePipeline(const rhi::GraphicsPipelineDesc& desc, const CpuShader& vs, const CpuShader* gs,
                                 const CpuShader* fs);

}  // namespace raster
}  // namespace squall::backends::cpu
