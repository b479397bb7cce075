// The binning stage. Takes set-up triangles in primitive order and gives them to the tiles they
// touch: triangles are queued in batches; a full batch (or the draw's end) is binned, each
// tile getting the batch's triangles that touch it, in order, and the tiles are rasterized in
// parallel. A pixel belongs to one tile, so its result does not depend on the thread count.
#include <algorithm>

#include "raster/raster.h"

namespace squall::backends::cpu::raster {

namespace {

constexpr int32_t kTile = 32;            // pixels (even: 2x2 quads never straddle tiles)
constexpr size_t kTriangleBatch = 4096;  // triangles set up before a batch is rasterized

}  // namespace

// Tiles are laid from the render area's origin rounded down to even, so quads align with them.
Binner::Binner(const Draw& d, const SampleOps& samples)
    : d_(d),
      samples_(samples),
      tilesX_((d.x1 - (d.x0 & ~1) + kTile - 1) / kTile),
      tilesY_((d.y1 - (d.y0 & ~1) + kTile - 1) / kTile),
      bins_(size_t(tilesX_) * size_t(tilesY_)) {}

void Binner::submit(std::unique_ptr<Assembly> chunk) {
  tris_.insert(tris_.end(), chunk->tris.begin(), chunk->tris.end());
  chunks_.push_back(std::move(chunk));
  if (tris_.size() >= kTriangleBatch) flush();
}

void Binner::retain(VertexArray shaded) { vertices_.push_back(std::move(shaded)); }

void Binner::flush() {
  if (!tris_.empty()) {
    for (auto& bin : bins_) bin.clear();
    const int32_t ox = d_.x0 & ~1, oy = d_.y0 & ~1;
    for (uint32_t i = 0; i < tris_.size(); ++i) {
      const SetupTriangle& tr = tris_[i];
      const int32_t tx0 = std::max(0, (std::max(tr.bx0, d_.x0) - ox) / kTile);
      const int32_t ty0 = std::max(0, (std::max(tr.by0, d_.y0) - oy) / kTile);
      const int32_t tx1 = std::min(tilesX_ - 1, (std::min(tr.bx1, d_.x1 - 1) - ox) / kTile);
      const int32_t ty1 = std::min(tilesY_ - 1, (std::min(tr.by1, d_.y1 - 1) - oy) / kTile);
      for (int32_t ty = ty0; ty <= ty1; ++ty)
        for (int32_t tx = tx0; tx <= tx1; ++tx) bins_[size_t(ty) * size_t(tilesX_) + size_t(tx)].push_back(i);
    }
    d_.pool.parallelFor(uint32_t(tilesX_ * tilesY_), [&](uint32_t first, uint32_t count) {
      TileRasterizer raster(d_, samples_);
      for (uint32_t t = first; t < first + count; ++t) {
        const int32_t tx0 = ox + int32_t(t % uint32_t(tilesX_)) * kTile;
        const int32_t ty0 = oy + int32_t(t / uint32_t(tilesX_)) * kTile;
        const int32_t cx0 = std::max(tx0, d_.x0), cy0 = std::max(ty0, d_.y0);
        const int32_t cx1 = std::min(tx0 + kTile, d_.x1), cy1 = std::min(ty0 + kTile, d_.y1);
        for (uint32_t i : bins_[t]) raster.rasterize(tris_[i], cx0, cy0, cx1, cy1);
      }
    });
    tris_.clear();
  }
  chunks_.clear();
  vertices_.clear();
}

}  // namespace squall::backends::cpu::raster
