// The hazard tracker, case by case: which accesses need a barrier, and what it covers.
#include "device_impl.h"

#include <gtest/gtest.h>

namespace squall::rhi {
namespace {

using namespace backend;

Dependency after(ResourceState& s, uint32_t stages, uint32_t access) {
  Dependency b;
  trackAccess(s, stages, access, b);
  return b;
}

TEST(Hazards, FirstUseNeedsNothing) {
  ResourceState s;
  EXPECT_TRUE(empty(after(s, kStageComputeShader, kAccessShaderRead)));
  ResourceState t;
  EXPECT_TRUE(empty(after(t, kStageTransfer, kAccessTransferWrite)));
}

TEST(Hazards, ReadAfterWriteMakesTheWriteVisible) {
  ResourceState s;
  after(s, kStageComputeShader, kAccessShaderWrite);
  const Dependency b = after(s, kStageFragmentShader, kAccessShaderRead);
  EXPECT_EQ(b.srcStages, uint32_t(kStageComputeShader));
  EXPECT_EQ(b.srcAccess, uint32_t(kAccessShaderWrite));
  EXPECT_EQ(b.dstStages, uint32_t(kStageFragmentShader));
  EXPECT_EQ(b.dstAccess, uint32_t(kAccessShaderRead));
  // A second read of the same kind needs nothing more.
  EXPECT_TRUE(empty(after(s, kStageFragmentShader, kAccessShaderRead)));
}

TEST(Hazards, ANewKindOfReadGetsABarrierCoveringAllReadsSoFar) {
  ResourceState s;
  after(s, kStageTransfer, kAccessTransferWrite);
  after(s, kStageVertexShader, kAccessUniformRead);
  const Dependency b = after(s, kStageFragmentShader, kAccessShaderRead);
  // The product of the masks covers (fragment, uniform) as well: nothing is left unsynchronised.
  EXPECT_EQ(b.dstStages, uint32_t(kStageVertexShader | kStageFragmentShader));
  EXPECT_EQ(b.dstAccess, uint32_t(kAccessUniformRead | kAccessShaderRead));
  EXPECT_TRUE(empty(after(s, kStageFragmentShader, kAccessUniformRead)));
}

TEST(Hazards, DependentDispatchesAreOrdered) {
  // Two read-write dispatches on one buffer: the second waits for the first (write after write).
  ResourceState s;
  const uint32_t rw = kAccessShaderRead | kAccessShaderWrite;
  EXPECT_TRUE(empty(after(s, kStageComputeShader, rw)));
  const Dependency b = after(s, kStageComputeShader, rw);
  EXPECT_EQ(b.srcStages, uint32_t(kStageComputeShader));
  EXPECT_EQ(b.srcAccess, uint32_t(kAccessShaderWrite));
  EXPECT_EQ(b.dstAccess, rw);
  // And a read after that write is not considered visible just because the stage matches.
  const Dependency c = after(s, kStageComputeShader, kAccessShaderRead);
  EXPECT_FALSE(empty(c));
}

TEST(Hazards, WriteAfterReadWaitsForTheReaders) {
  ResourceState s;
  after(s, kStageTransfer, kAccessTransferWrite);
  after(s, kStageFragmentShader, kAccessShaderRead);
  after(s, kStageComputeShader, kAccessShaderRead);
  const Dependency b = after(s, kStageColorOutput, kAccessColorWrite);
  EXPECT_EQ(b.srcStages, uint32_t(kStageTransfer | kStageFragmentShader | kStageComputeShader));
  EXPECT_EQ(b.srcAccess, uint32_t(kAccessTransferWrite));
  EXPECT_EQ(b.dstStages, uint32_t(kStageColorOutput));
}

TEST(Hazards, HostReadAfterCopy) {
  ResourceState s;
  after(s, kStageTransfer, kAccessTransferWrite);
  const Dependency b = after(s, kStageHost, kAccessHostRead);
  EXPECT_EQ(b.srcStages, uint32_t(kStageTransfer));
  EXPECT_EQ(b.dstStages, uint32_t(kStageHost));
  EXPECT_EQ(b.dstAccess, uint32_t(kAccessHostRead));
}

// ---------------------------------------------------------------------------------------------
// Barriers per resource and layouts per subresource (BarrierBuilder): which resources a group of
// accesses (one command, or one render pass) gets barriers for, and with which transitions.

struct FakeTexture : TextureObject {};
struct FakeBuffer : BufferObject {};

constexpr TextureRange kAll{0, ~0u, 0, ~0u};
TextureRange mip(uint32_t m) { return {m, 1, 0, ~0u}; }

std::vector<TextureBarrier> texturesOf(const Barrier& b) { return {b.textures.begin(), b.textures.end()}; }

TEST(Barriers, OnlyTheTextureThatWasWrittenGetsABarrier) {
  FakeTexture a, b;
  TextureTrack ta, tb;
  ta.reset(1, 1);
  tb.reset(1, 1);
  BarrierBuilder builder;
  // Pass 1: render to a (cleared) while sampling b: both leave Undefined.
  builder.addTexture(ta, &a, {0, 1, 0, 1}, kStageColorOutput, kAccessColorWrite, Layout::ColorAttachment, true);
  builder.addTexture(tb, &b, kAll, kStageFragmentShader, kAccessShaderRead, Layout::ShaderRead);
  auto first = texturesOf(builder.build());
  ASSERT_EQ(first.size(), 2u);
  EXPECT_EQ(first[0].texture, &a);
  EXPECT_EQ(first[0].oldLayout, Layout::Undefined);
  EXPECT_EQ(first[0].newLayout, Layout::ColorAttachment);
  EXPECT_EQ(first[0].dependency.srcStages, 0u);  // nothing came before
  EXPECT_EQ(first[0].dependency.dstStages, uint32_t(kStageColorOutput));
  EXPECT_EQ(first[1].texture, &b);
  EXPECT_EQ(first[1].newLayout, Layout::ShaderRead);
  // Pass 2: sample both. Only a (written, and in another layout) needs a barrier.
  builder.addTexture(ta, &a, kAll, kStageFragmentShader, kAccessShaderRead, Layout::ShaderRead);
  builder.addTexture(tb, &b, kAll, kStageFragmentShader, kAccessShaderRead, Layout::ShaderRead);
  const Barrier second = builder.build();
  EXPECT_TRUE(second.buffers.empty());
  ASSERT_EQ(second.textures.size(), 1u);
  const TextureBarrier& t = second.textures[0];
  EXPECT_EQ(t.texture, &a);
  EXPECT_EQ(t.oldLayout, Layout::ColorAttachment);
  EXPECT_EQ(t.newLayout, Layout::ShaderRead);
  EXPECT_EQ(t.dependency.srcStages, uint32_t(kStageColorOutput));
  EXPECT_EQ(t.dependency.srcAccess, uint32_t(kAccessColorWrite));
  EXPECT_EQ(t.dependency.dstStages, uint32_t(kStageFragmentShader));
  EXPECT_EQ(t.dependency.dstAccess, uint32_t(kAccessShaderRead));
  // Pass 3: the same reads again need nothing.
  builder.addTexture(ta, &a, kAll, kStageFragmentShader, kAccessShaderRead, Layout::ShaderRead);
  EXPECT_TRUE(BarrierBuilder::empty(builder.build()));
}

TEST(Barriers, EachMipGetsTheLayoutItsUseNeeds) {
  FakeTexture a;
  TextureTrack t;
  t.reset(3, 1);
  BarrierBuilder builder;
  builder.addTexture(t, &a, kAll, kStageTransfer, kAccessTransferWrite, Layout::TransferDst);
  auto upload = texturesOf(builder.build());
  ASSERT_EQ(upload.size(), 1u);  // the three mips in one entry
  EXPECT_EQ(upload[0].baseMip, 0u);
  EXPECT_EQ(upload[0].mipCount, 3u);
  // A downsample step: mip 0 sampled, mip 1 written as a storage image; mip 2 untouched.
  builder.addTexture(t, &a, mip(0), kStageComputeShader, kAccessShaderRead, Layout::ShaderRead);
  builder.addTexture(t, &a, mip(1), kStageComputeShader, kAccessShaderWrite, Layout::General);
  auto step = texturesOf(builder.build());
  ASSERT_EQ(step.size(), 2u);
  EXPECT_EQ(step[0].baseMip, 0u);
  EXPECT_EQ(step[0].mipCount, 1u);
  EXPECT_EQ(step[0].oldLayout, Layout::TransferDst);
  EXPECT_EQ(step[0].newLayout, Layout::ShaderRead);
  EXPECT_EQ(step[0].dependency.dstAccess, uint32_t(kAccessShaderRead));
  EXPECT_EQ(step[1].baseMip, 1u);
  EXPECT_EQ(step[1].oldLayout, Layout::TransferDst);
  EXPECT_EQ(step[1].newLayout, Layout::General);
  EXPECT_EQ(step[1].dependency.srcAccess, uint32_t(kAccessTransferWrite));
  EXPECT_EQ(step[1].dependency.dstAccess, uint32_t(kAccessShaderWrite));
  EXPECT_EQ(t.at(2, 0).layout, Layout::TransferDst);
}

TEST(Barriers, LayersAndMipsWithTheSameDependencyMergeIntoOneEntry) {
  FakeTexture a;
  TextureTrack t;
  t.reset(2, 4);
  BarrierBuilder builder;
  builder.addTexture(t, &a, kAll, kStageTransfer, kAccessTransferWrite, Layout::TransferDst);
  auto all = texturesOf(builder.build());
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].mipCount, 2u);
  EXPECT_EQ(all[0].layerCount, 4u);
  // Layers 1 and 2 of mip 0 rendered (two passes' worth in one group, as a cascade would be
  // one pass each): one entry of two layers.
  builder.addTexture(t, &a, {0, 1, 1, 1}, kStageColorOutput, kAccessColorWrite, Layout::ColorAttachment);
  builder.addTexture(t, &a, {0, 1, 2, 1}, kStageColorOutput, kAccessColorWrite, Layout::ColorAttachment);
  auto two = texturesOf(builder.build());
  ASSERT_EQ(two.size(), 1u);
  EXPECT_EQ(two[0].baseLayer, 1u);
  EXPECT_EQ(two[0].layerCount, 2u);
  EXPECT_EQ(two[0].mipCount, 1u);
}

TEST(Barriers, ASubresourceUsedInTwoLayoutsAtOnceIsGeneral) {
  FakeTexture a;
  TextureTrack t;
  t.reset(1, 1);
  BarrierBuilder builder;
  // Sampled and a storage image in one dispatch, in either order of the bindings.
  builder.addTexture(t, &a, kAll, kStageComputeShader, kAccessShaderRead, Layout::General);
  builder.addTexture(t, &a, kAll, kStageComputeShader, kAccessShaderRead, Layout::ShaderRead);
  auto b = texturesOf(builder.build());
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b[0].newLayout, Layout::General);
  EXPECT_EQ(t.at(0, 0).layout, Layout::General);
  TextureTrack u;
  u.reset(1, 1);
  builder.addTexture(u, &a, kAll, kStageComputeShader, kAccessShaderRead, Layout::ShaderRead);
  builder.addTexture(u, &a, kAll, kStageComputeShader, kAccessShaderRead, Layout::General);
  auto c = texturesOf(builder.build());
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].newLayout, Layout::General);
}

TEST(Barriers, AClearedAttachmentDiscardsItsContentsALoadedOneKeepsThem) {
  FakeTexture a;
  TextureTrack t;
  t.reset(1, 1);
  BarrierBuilder builder;
  auto render = [&](bool clear) {
    builder.addTexture(t, &a, {0, 1, 0, 1}, kStageColorOutput,
                       kAccessColorWrite | (clear ? 0u : uint32_t(kAccessColorRead)), Layout::ColorAttachment, clear);
    return texturesOf(builder.build());
  };
  auto sample = [&] {
    builder.addTexture(t, &a, kAll, kStageFragmentShader, kAccessShaderRead, Layout::ShaderRead);
    return texturesOf(builder.build());
  };
  render(true);
  sample();
  auto loaded = render(false);
  ASSERT_EQ(loaded.size(), 1u);
  EXPECT_EQ(loaded[0].oldLayout, Layout::ShaderRead);  // the contents are kept
  EXPECT_EQ(loaded[0].dependency.srcStages, uint32_t(kStageFragmentShader));  // write after read
  sample();
  auto cleared = render(true);
  ASSERT_EQ(cleared.size(), 1u);
  EXPECT_EQ(cleared[0].oldLayout, Layout::Undefined);
  EXPECT_EQ(cleared[0].newLayout, Layout::ColorAttachment);
}

TEST(Barriers, AReadInANewStageAfterATransitionChainsToIt) {
  FakeTexture a;
  TextureTrack t;
  t.reset(1, 1);
  BarrierBuilder builder;
  builder.addTexture(t, &a, kAll, kStageTransfer, kAccessTransferWrite, Layout::TransferDst);
  builder.build();
  builder.addTexture(t, &a, kAll, kStageFragmentShader, kAccessShaderRead, Layout::ShaderRead);
  builder.build();
  builder.addTexture(t, &a, kAll, kStageComputeShader, kAccessShaderRead, Layout::ShaderRead);
  auto b = texturesOf(builder.build());
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b[0].oldLayout, Layout::ShaderRead);
  EXPECT_EQ(b[0].newLayout, Layout::ShaderRead);
  EXPECT_EQ(b[0].dependency.srcStages, uint32_t(kStageFragmentShader));  // after the transition
  EXPECT_EQ(b[0].dependency.dstStages, uint32_t(kStageFragmentShader | kStageComputeShader));
}

TEST(Barriers, OnlyTheBufferThatWasWrittenGetsABarrier) {
  FakeBuffer x, y;
  ResourceState sx, sy;
  BarrierBuilder builder;
  builder.addBuffer(sx, &x, kStageComputeShader, kAccessShaderWrite);
  builder.addBuffer(sy, &y, kStageComputeShader, kAccessShaderRead);
  EXPECT_TRUE(BarrierBuilder::empty(builder.build()));  // first uses
  builder.addBuffer(sx, &x, kStageVertexInput, kAccessVertexRead);
  builder.addBuffer(sy, &y, kStageVertexInput, kAccessVertexRead);
  builder.addBuffer(sx, &x, kStageVertexShader, kAccessShaderRead);  // x twice: merged
  const Barrier b = builder.build();
  ASSERT_EQ(b.buffers.size(), 1u);
  EXPECT_EQ(b.buffers[0].buffer, &x);
  EXPECT_EQ(b.buffers[0].dependency.srcAccess, uint32_t(kAccessShaderWrite));
  EXPECT_EQ(b.buffers[0].dependency.dstStages, uint32_t(kStageVertexInput | kStageVertexShader));
  EXPECT_EQ(b.buffers[0].dependency.dstAccess, uint32_t(kAccessVertexRead | kAccessShaderRead));
  EXPECT_TRUE(b.textures.empty());
}

}  // namespace
}  // namespace squall::rhi
