// The rhi's automatic hazard tracking. Why automatic rather than explicit barriers: techniques
// are written once for three backends whose synchronisation models differ (Vulkan barriers, GL
// memory barriers, CPU joins); a technique that declares nothing cannot get them wrong, and the
// Vulkan synchronization validation layer checks the result in every test.
//
// Tracking is per resource (not per subresource) and conservative. Barriers are global memory
// barriers, which is what Vulkan implementations do with per-resource barriers anyway; images
// stay in VK_IMAGE_LAYOUT_GENERAL, so no layout transitions are tracked (docs/hazards.md).
#include "device_impl.h"

namespace squall::rhi {

void trackAccess(ResourceState& s, uint32_t stages, uint32_t access, backend::Barrier& b) {
  using namespace backend;
  const bool writes = (access & kWriteAccesses) != 0;
  if (writes) {
    // Write after write (make the old write available) and write after read (execution only).
    if (s.writeStages || s.readStages) {
      b.srcStages |= s.writeStages | s.readStages;
      b.srcAccess |= s.writeAccess;
      b.dstStages |= stages;
      b.dstAccess |= access;
    }
    s.writeStages = stages;
    s.writeAccess = access & kWriteAccesses;
    s.readStages = 0;
    s.visibleStages = 0;  // nothing has seen this write yet, not even a later use of the same stage
    s.visibleAccess = 0;
    return;
  }
  // Read after write, unless an earlier barrier already made the write visible to these
  // stages and accesses. Each barrier covers the product of its stage and access masks, so
  // the new barrier covers the union of what was visible and what is needed now.
  if (s.writeStages && ((stages & ~s.visibleStages) || (access & ~s.visibleAccess))) {
    s.visibleStages |= stages;
    s.visibleAccess |= access;
    b.srcStages |= s.writeStages;
    b.srcAccess |= s.writeAccess;
    b.dstStages |= s.visibleStages;
    b.dstAccess |= s.visibleAccess;
  }
  s.readStages |= stages;
}

}  // namespace squall::rhi
