// The rhi's automatic hazard tracking. Why automatic rather than explicit barriers: techniques
// are written once for three backends whose synchronisation models differ (Vulkan barriers, GL
// memory barriers, CPU joins); a technique that declares nothing cannot get them wrong, and the
// Vulkan synchronization validation layer checks the result in every test.
//
// Tracking is per buffer and per texture subresource (mip, layer), with each subresource's
// layout; barriers name exactly the resources that need one (docs/hazards.md).
#include "device_impl.h"

#include <algorithm>

namespace squall::rhi {

using namespace backend;

void trackAccess(ResourceState& s, uint32_t stages, uint32_t access, Dependency& b) {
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

namespace {

// A layout transition is a write of the subresource, ordered after every earlier access and
// before this one. After it, for a read, the transition counts as the last write, seen by the
// stages and accesses of this use: a later reader in another stage chains a barrier to it.
void transition(ResourceState& s, uint32_t stages, uint32_t access, Dependency& b) {
  b.srcStages |= s.writeStages | s.readStages;
  b.srcAccess |= s.writeAccess;
  b.dstStages |= stages;
  b.dstAccess |= access;
  if (access & kWriteAccesses) {
    s.writeStages = stages;
    s.writeAccess = access & kWriteAccesses;
    s.readStages = 0;
    s.visibleStages = 0;
    s.visibleAccess = 0;
  } else {
    s.writeStages = stages;
    s.writeAccess = 0;  // a transition's own writes are made available by the barrier itself
    s.readStages = stages;
    s.visibleStages = stages;
    s.visibleAccess = access;
  }
}

bool sameDependency(const Dependency& a, const Dependency& b) {
  return a.srcStages == b.srcStages && a.srcAccess == b.srcAccess && a.dstStages == b.dstStages &&
         a.dstAccess == b.dstAccess;
}

}  // namespace

void BarrierBuilder::addBuffer(ResourceState& state, BufferObject* object, uint32_t stages, uint32_t access) {
  for (BufferUse& u : bufferUses_) {
    if (u.state == &state) {
      u.stages |= stages;
      u.access |= access;
      return;
    }
  }
  bufferUses_.push_back({&state, object, stages, access});
}

void BarrierBuilder::addTexture(TextureTrack& track, TextureObject* object, const TextureRange& range, uint32_t stages,
                                uint32_t access, Layout layout, bool overwrites) {
  auto it = std::find_if(textureUses_.begin(), textureUses_.end(), [&](const TextureUse& u) { return u.track == &track; });
  if (it == textureUses_.end()) {
    textureUses_.push_back({&track, object, subUses_.size(), false});
    subUses_.resize(subUses_.size() + track.sub.size());
    it = textureUses_.end() - 1;
  }
  const uint32_t mip0 = std::min(range.baseMip, track.mips);
  const uint32_t mip1 = uint32_t(std::min<uint64_t>(uint64_t(range.baseMip) + range.mipCount, track.mips));
  // One layer: a 3D texture (its "layers" are slices) or a plain 2D texture.
  const uint32_t layer0 = track.layers == 1 ? 0 : std::min(range.baseLayer, track.layers);
  const uint32_t layer1 =
      track.layers == 1 ? 1 : uint32_t(std::min<uint64_t>(uint64_t(range.baseLayer) + range.layerCount, track.layers));
  for (uint32_t m = mip0; m < mip1; ++m) {
    for (uint32_t l = layer0; l < layer1; ++l) {
      SubUse& u = subUses_[it->first + size_t(m) * track.layers + l];
      if (u.used && u.layout != layout) it->conflict = true;
      u.used = true;
      u.stages |= stages;
      u.access |= access;
      u.layout = layout;
      u.overwrites = u.overwrites && overwrites;
    }
  }
}

Barrier BarrierBuilder::build() {
  buffers_.clear();
  textures_.clear();
  for (const BufferUse& u : bufferUses_) {
    Dependency d;
    trackAccess(*u.state, u.stages, u.access, d);
    if (!rhi::empty(d)) buffers_.push_back({u.object, d});
  }
  for (const TextureUse& t : textureUses_) {
    TextureTrack& track = *t.track;
    for (uint32_t m = 0; m < track.mips; ++m) {
      for (uint32_t l = 0; l < track.layers; ++l) {
        const SubUse& u = subUses_[t.first + size_t(m) * track.layers + l];
        if (!u.used) continue;
        SubresourceState& st = track.at(m, l);
        const Layout want = t.conflict ? Layout::General : u.layout;
        const Layout old = st.layout;
        Dependency d;
        if (old != want) transition(st.hazards, u.stages, u.access, d);
        else trackAccess(st.hazards, u.stages, u.access, d);
        st.layout = want;
        if (old == want && rhi::empty(d)) continue;
        const Layout from = old != want && u.overwrites ? Layout::Undefined : old;
        // Extend the previous entry by the next layer of the same mip.
        if (!textures_.empty()) {
          TextureBarrier& p = textures_.back();
          const bool same = p.texture == t.object && sameDependency(p.dependency, d) && p.oldLayout == from &&
                            p.newLayout == want;
          if (same && p.mipCount == 1 && p.baseMip == m && p.baseLayer + p.layerCount == l) {
            ++p.layerCount;
            continue;
          }
        }
        textures_.push_back({t.object, d, m, 1, l, 1, from, want});
      }
      // Fold this mip's entries into the previous mip's when both cover all layers alike.
      if (textures_.size() >= 2) {
        TextureBarrier& cur = textures_.back();
        TextureBarrier& prev = textures_[textures_.size() - 2];
        if (cur.texture == t.object && prev.texture == t.object && cur.mipCount == 1 && cur.baseMip == m &&
            cur.baseLayer == prev.baseLayer && cur.layerCount == prev.layerCount && prev.baseMip + prev.mipCount == m &&
            sameDependency(cur.dependency, prev.dependency) && cur.oldLayout == prev.oldLayout &&
            cur.newLayout == prev.newLayout) {
          ++prev.mipCount;
          textures_.pop_back();
        }
      }
    }
  }
  bufferUses_.clear();
  textureUses_.clear();
  subUses_.clear();
  return {buffers_, textures_};
}

}  // namespace squall::rhi
