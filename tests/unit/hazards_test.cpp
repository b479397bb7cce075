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

}  // namespace
}  // namespace squall::rhi
