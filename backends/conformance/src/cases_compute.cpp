// Compute: storage buffers and images, shared memory, atomics, and GPU-written indirect
// arguments for draws and dispatches. All results are integers: exact.
#include <algorithm>
#include <set>

#include "helpers.h"

namespace squall::conformance {

namespace {

using V = std::array<double, 4>;

rhi::Pipeline computePipeline(Context& ctx, std::string_view shader) {
  return ctx.pipeline(rhi::ComputePipelineDesc{.compute = ctx.shader(shader), .name = std::string(shader)});
}

// 1000 invocations of 64-wide workgroups (the last one partial): values[i] = (3 i^2 + 7, the
// id mirrored within the workgroup through shared memory). The buffer is pre-filled with
// 0xFFFFFFFF by fillBuffer in the same command list; entries past the count must keep it.
Result computeStorageBuffer(Context& ctx) {
  ctx.require(ctx.caps().compute && ctx.caps().storageBuffers, "compute with storage buffers");
  const uint32_t count = 1000, capacity = 1024;
  rhi::Buffer out = ctx.buffer({.size = capacity * 8, .usage = rhi::kBufferStorage, .name = "storage-out"});
  rhi::Pipeline p = computePipeline(ctx, "storage_buffer.comp");
  rhi::CommandList cmd = ctx.device().commands("compute_storage_buffer");
  cmd.fillBuffer(out, 0, capacity * 8, 0xFFFFFFFFu);
  cmd.beginPass("storage buffer");
  cmd.setPipeline(p);
  cmd.bindBuffer("Output", out);
  cmd.pushConstants(count);
  cmd.dispatch((count + 63) / 64);
  cmd.endPass();
  ctx.submitAndWait(std::move(cmd));
  std::vector<uint32_t> expected(capacity * 2, 0xFFFFFFFFu);
  for (uint32_t i = 0; i < count; ++i) {
    expected[2 * i] = i * i * 3u + 7u;
    expected[2 * i + 1] = (i / 64) * 64 + 63 - i % 64;
  }
  ctx.expectBytes(ctx.device().readBuffer(out), rhi::bytesOf(expected), "values");
  return ctx.result();
}

// A 37x23 R32Uint storage image (not a multiple of the 8x8 workgroup) written with
// x * 1000 + y + 1.
Result computeStorageImage(Context& ctx) {
  ctx.require(ctx.caps().compute, "compute shaders");
  ctx.requireFormat(Format::R32Uint, rhi::kFormatStorage, "a storage image");
  const uint32_t w = 37, h = 23;
  rhi::Texture img = ctx.texture(
      {.format = Format::R32Uint, .width = w, .height = h, .usage = rhi::kTextureStorage, .name = "storage-image"});
  rhi::Pipeline p = computePipeline(ctx, "storage_image.comp");
  const std::array<uint32_t, 2> size{w, h};
  rhi::CommandList cmd = ctx.device().commands("compute_storage_image");
  cmd.beginPass("storage image");
  cmd.setPipeline(p);
  cmd.bindStorageTexture("image", img);
  cmd.pushConstants(size);
  cmd.dispatch((w + 7) / 8, (h + 7) / 8);
  cmd.endPass();
  ctx.submitAndWait(std::move(cmd));
  ctx.compareExact(ctx.device().readTexture(img), makeImage(Format::R32Uint, w, h, [](uint32_t x, uint32_t y) {
                     return V{double(x * 1000 + y + 1), 0, 0, 0};
                   }),
                   "image");
  return ctx.result();
}

// An append buffer: 4096 invocations, those with i % 3 == 0 or i % 7 == 0 take a slot with
// atomicAdd on a counter and write 2i + 1 there. The count must be exact and the values exactly
// the expected set (in any order: slots are taken in an undefined order).
Result computeAtomicAppend(Context& ctx) {
  ctx.require(ctx.caps().compute && ctx.caps().storageBuffers, "compute with storage buffers");
  const uint32_t n = 4096;
  std::vector<uint32_t> expected;
  for (uint32_t i = 0; i < n; ++i)
    if (i % 3 == 0 || i % 7 == 0) expected.push_back(2 * i + 1);
  const uint64_t size = 4 + uint64_t(n) * 4;
  rhi::Buffer buf = ctx.buffer({.size = size, .usage = rhi::kBufferStorage, .name = "append"});
  rhi::Pipeline p = computePipeline(ctx, "atomic_append.comp");
  rhi::CommandList cmd = ctx.device().commands("compute_atomic_append");
  cmd.fillBuffer(buf, 0, size, 0);
  cmd.beginPass("append");
  cmd.setPipeline(p);
  cmd.bindBuffer("Append", buf);
  cmd.pushConstants(n);
  cmd.dispatch(n / 64);
  cmd.endPass();
  ctx.submitAndWait(std::move(cmd));
  const std::vector<uint32_t> words = readWords(ctx, buf);
  if (!ctx.expectEqual(words[0], expected.size(), "append count")) return ctx.result();
  std::vector<uint32_t> got(words.begin() + 1, words.begin() + 1 + expected.size());
  std::sort(got.begin(), got.end());
  const size_t duplicates = got.size() - std::set<uint32_t>(got.begin(), got.end()).size();
  ctx.expectEqual(duplicates, 0, "values appended twice");
  ctx.expectBytes(rhi::bytesOf(got), rhi::bytesOf(expected), "the sorted appended values");
  return ctx.result();
}

// A compute shader writes DrawIndirectArgs (4-vertex strips, 5 instances) and
// DrawIndexedIndirectArgs (6 indices, 3 instances) into one buffer; drawIndirect and
// drawIndexedIndirect then draw rows of 3x3 quads at 4-pixel steps, coloured by instance.
Result drawIndirectFromCompute(Context& ctx) {
  ctx.require(ctx.caps().compute && ctx.caps().storageBuffers, "compute with storage buffers");
  ctx.require(ctx.caps().drawIndirect, "indirect draws");
  const uint32_t w = 24, h = 8;
  rhi::Buffer args = ctx.buffer({.size = 48, .usage = rhi::kBufferStorage | rhi::kBufferIndirect, .name = "indirect-args"});
  const std::vector<uint32_t> indices{0, 1, 2, 2, 1, 3};
  rhi::Buffer ib = ctx.buffer({.size = 24, .usage = rhi::kBufferIndex, .name = "indirect-indices"}, rhi::bytesOf(indices));
  rhi::Texture t = renderTarget(ctx, Format::RGBA8Unorm, w, h, "draw_indirect");
  rhi::Pipeline writer = computePipeline(ctx, "write_indirect.comp");
  auto grid = [&](rhi::Topology topology, std::string name) {
    return ctx.pipeline(rhi::GraphicsPipelineDesc{.vertex = ctx.shader("grid_quads.vert"),
                                                  .fragment = ctx.shader("color.frag"),
                                                  .topology = topology,
                                                  .colorTargets = {{.format = Format::RGBA8Unorm}},
                                                  .name = std::move(name)});
  };
  rhi::Pipeline strip = grid(rhi::Topology::TriangleStrip, "grid-strip");
  rhi::Pipeline list = grid(rhi::Topology::Triangles, "grid-indexed");
  struct WriterPush {
    uint32_t instances, indexedInstances, groupsX, groupsY;
  };
  struct GridPush {
    float origin[2], step[2], size[2];
  };
  const float sx = 2.0f / w, sy = 2.0f / h;  // NDC per pixel
  const GridPush row0{{-1, -1}, {4 * sx, 0}, {3 * sx, 3 * sy}};
  const GridPush row1{{-1, -1 + 4 * sy}, {4 * sx, 0}, {3 * sx, 3 * sy}};

  rhi::CommandList cmd = ctx.device().commands("draw_indirect_from_compute");
  cmd.beginPass("write args");
  cmd.setPipeline(writer);
  cmd.bindBuffer("Args", args);
  cmd.pushConstants(WriterPush{5, 3, 1, 1});
  cmd.dispatch(1);
  cmd.endPass();
  cmd.beginRenderPass({.name = "indirect draws", .colors = {{.texture = t}}});
  cmd.setPipeline(strip);
  cmd.pushConstants(row0);
  cmd.drawIndirect(args, 0);
  cmd.setPipeline(list);
  cmd.pushConstants(row1);
  cmd.setIndexBuffer(ib, rhi::IndexType::Uint32);
  cmd.drawIndexedIndirect(args, 16);
  cmd.endRenderPass();
  ctx.submitAndWait(std::move(cmd));
  ctx.compareExact(ctx.device().readTexture(t), makeImage(Format::RGBA8Unorm, w, h, [](uint32_t x, uint32_t y) -> V {
                     const uint32_t k = x / 4, row = y / 4;
                     if (x % 4 == 3 || y % 4 == 3 || k >= (row == 0 ? 5u : 3u)) return {0, 0, 0, 0};
                     return kPalette[k];
                   }),
                   "indirect quads");
  return ctx.result();
}

// A compute shader writes DispatchIndirectArgs (3, 2, 1); dispatchIndirect then runs 3x2
// workgroups of 4 that record (group x, group y, local id, gl_NumWorkGroups.x) at their linear
// index. The rest of the pre-filled output must stay 0xFFFFFFFF.
Result dispatchIndirectFromCompute(Context& ctx) {
  ctx.require(ctx.caps().compute && ctx.caps().storageBuffers, "compute with storage buffers");
  ctx.require(ctx.caps().drawIndirect, "indirect commands");
  rhi::Buffer args = ctx.buffer({.size = 48, .usage = rhi::kBufferStorage | rhi::kBufferIndirect, .name = "dispatch-args"});
  rhi::Buffer out = ctx.buffer({.size = 64 * 4, .usage = rhi::kBufferStorage, .name = "dispatch-out"});
  rhi::Pipeline writer = computePipeline(ctx, "write_indirect.comp");
  rhi::Pipeline groups = computePipeline(ctx, "indirect_groups.comp");
  rhi::CommandList cmd = ctx.device().commands("dispatch_indirect_from_compute");
  cmd.fillBuffer(out, 0, 64 * 4, 0xFFFFFFFFu);
  cmd.beginPass("indirect dispatch");
  cmd.setPipeline(writer);
  cmd.bindBuffer("Args", args);
  cmd.pushConstants(std::array<uint32_t, 4>{0, 0, 3, 2});
  cmd.dispatch(1);
  cmd.setPipeline(groups);
  cmd.bindBuffer("Output", out);
  cmd.dispatchIndirect(args, 36);
  cmd.endPass();
  ctx.submitAndWait(std::move(cmd));
  std::vector<uint32_t> expected(64, 0xFFFFFFFFu);
  for (uint32_t gy = 0; gy < 2; ++gy)
    for (uint32_t gx = 0; gx < 3; ++gx)
      for (uint32_t l = 0; l < 4; ++l) expected[(gy * 3 + gx) * 4 + l] = gx | gy << 8 | l << 16 | 3u << 24;
  ctx.expectBytes(ctx.device().readBuffer(out), rhi::bytesOf(expected), "workgroup records");
  return ctx.result();
}

}  // namespace

void registerComputeCases(std::vector<Case>& out) {
  out.push_back({"compute_storage_buffer", "compute writes a storage buffer; shared memory and barrier", computeStorageBuffer});
  out.push_back({"compute_storage_image", "compute writes an R32Uint storage image", computeStorageImage});
  out.push_back({"compute_atomic_append", "an append buffer through atomicAdd on a counter", computeAtomicAppend});
  out.push_back({"draw_indirect_from_compute", "drawIndirect and drawIndexedIndirect with GPU-written arguments",
                 drawIndirectFromCompute});
  out.push_back({"dispatch_indirect_from_compute", "dispatchIndirect with GPU-written arguments",
                 dispatchIndirectFromCompute});
}

}  // namespace squall::conformance
