// The primitive-assembly and clipping stage. Takes shaded vertices (or a geometry shader's
// triangles) and gives set-up triangles: assembled by topology, clipped in clip space against
// the near and far planes and a guard band, culled by facing, and bounded in pixels. Chunks of
// consecutive primitives are assembled in parallel and queued in primitive order.
#include <algorithm>
#include <cmath>
#include <mutex>

#include "raster/raster.h"

namespace squall::backends::cpu::raster {

namespace {

// x and y are clipped at +-16 w: the rasterizer's fixed point (rasterization.cpp) never
// overflows, and a triangle is clipped in x and y only where it reaches that far out.
constexpr float kGuardBand = 16.0f;
// The clip volume (Vulkan spec, "Primitive Clipping": 0 <= z <= w), x and y widened to the guard
// band, as planes a*x + b*y + c*z + d*w >= 0.
constexpr glm::vec4 kPlanes[6] = {{0, 0, 1, 0},           {0, 0, -1, 1},         {1, 0, 0, kGuardBand},
                                  {-1, 0, 0, kGuardBand}, {0, 1, 0, kGuardBand}, {0, -1, 0, kGuardBand}};
// Primitives assembled on the calling thread alone: fewer do not pay for waking the workers.
constexpr uint32_t kParallelPrimitives = 256;

// Clips a polygon against one plane (Sutherland-Hodgman in clip space, where every attribute
// is linear).
std::vector<Vertex> clipPlane(const std::vector<Vertex>& in, glm::vec4 plane, uint32_t varyings) {
  std::vector<Vertex> out;
  const size_t n = in.size();
  for (size_t i = 0; i < n; ++i) {
    const Vertex& a = in[i];
    const Vertex& b = in[(i + 1) % n];
    const float da = glm::dot(plane, a.w[0]), db = glm::dot(plane, b.w[0]);
    if (da >= 0) out.push_back(a);
    if ((da >= 0) != (db >= 0)) {
      // Always interpolate from the inside vertex: both triangles sharing an edge get the same point.
      const Vertex& p = da >= 0 ? a : b;
      const Vertex& q = da >= 0 ? b : a;
      const float dp = da >= 0 ? da : db, dq = da >= 0 ? db : da;
      const float t = dp / (dp - dq);
      Vertex r;
      for (uint32_t k = 0; k <= varyings; ++k) r.w[k] = glm::mix(p.w[k], q.w[k], t);
      out.push_back(r);
    }
  }
  return out;
}

}  // namespace

uint32_t primitiveCount(rhi::Topology topology, uint32_t positions) {
  switch (topology) {
    case rhi::Topology::Points:
      return positions;
    case rhi::Topology::Lines:
      return positions / 2;
    case rhi::Topology::LineStrip:
      return positions > 1 ? positions - 1 : 0;
    case rhi::Topology::Triangles:
      return positions / 3;
    case rhi::Topology::TriangleStrip:
      return positions > 2 ? positions - 2 : 0;
  }
  return 0;
}

uint32_t primitivePositions(rhi::Topology topology, uint32_t i, uint32_t pos[3]) {
  // Vulkan spec, "Triangle Strips": triangle i is (i, i + 1 + i % 2, i + 2 - i % 2), so every
  // triangle of a strip has the strip's winding.
  switch (topology) {
    case rhi::Topology::Points:
      pos[0] = i;
      return 1;
    case rhi::Topology::Lines:
      pos[0] = 2 * i, pos[1] = 2 * i + 1;
      return 2;
    case rhi::Topology::LineStrip:
      pos[0] = i, pos[1] = i + 1;
      return 2;
    case rhi::Topology::Triangles:
      pos[0] = 3 * i, pos[1] = 3 * i + 1, pos[2] = 3 * i + 2;
      return 3;
    case rhi::Topology::TriangleStrip:
      pos[0] = i, pos[1] = i + 1 + i % 2, pos[2] = i + 2 - i % 2;
      return 3;
  }
  return 0;
}

void assembleTriangle(const Draw& d, VertexRef a, VertexRef b, VertexRef c, Assembly& out) {
  const VertexRef in[3] = {a, b, c};
  uint32_t outside = 0;  // planes some vertex is outside of
  for (uint32_t k = 0; k < 6; ++k)
    for (VertexRef v : in)
      if (glm::dot(kPlanes[k], v[0]) < 0) outside |= 1u << k;
  const VertexRef* poly = in;
  size_t n = 3;
  std::vector<VertexRef> clippedPoly;
  if (outside) {
    const uint32_t varyings = d.resolved.varyings;
    std::vector<Vertex> verts(3);
    for (int i = 0; i < 3; ++i) std::copy(in[i], in[i] + 1 + varyings, verts[size_t(i)].w.begin());
    for (uint32_t k = 0; k < 6; ++k) {
      if (!(outside & (1u << k))) continue;
      verts = clipPlane(verts, kPlanes[k], varyings);
      if (verts.size() < 3) return;
    }
    for (const Vertex& v : verts) clippedPoly.push_back(out.clipped.emplace_back(v).w.data());
    poly = clippedPoly.data();
    n = clippedPoly.size();
  }
  // Facing from the whole (clipped) polygon's area in framebuffer space.
  auto toScreen = [&](const glm::vec4& v) {
    return glm::dvec2(d.vx + (double(v.x) / v.w + 1) * 0.5 * d.vw, d.vy + (double(v.y) / v.w + 1) * 0.5 * d.vh);
  };
  double area2 = 0;
  glm::dvec2 lo(1e300), hi(-1e300);
  for (size_t i = 0; i < n; ++i) {
    const glm::dvec2 p0 = toScreen(poly[i][0]), p1 = toScreen(poly[(i + 1) % n][0]);
    area2 += p0.x * p1.y - p1.x * p0.y;
    lo = glm::min(lo, p0);
    hi = glm::max(hi, p0);
  }
  // Vulkan spec, "Basic Polygon Rasterization": a = -area2 / 2 (y points down); a > 0 is
  // counter-clockwise.
  const bool ccw = area2 < 0;
  const rhi::GraphicsPipelineDesc& desc = d.pipeline.desc;
  const bool front = ccw == (desc.frontFace == rhi::FrontFace::CounterClockwise);
  if (desc.cull == rhi::CullMode::Back && !front) return;
  if (desc.cull == rhi::CullMode::Front && front) return;
  const int32_t bx0 = int32_t(std::floor(lo.x)) - 1, by0 = int32_t(std::floor(lo.y)) - 1;
  const int32_t bx1 = int32_t(std::ceil(hi.x)) + 1, by1 = int32_t(std::ceil(hi.y)) + 1;
  if (bx1 < d.x0 || by1 < d.y0 || bx0 >= d.x1 || by0 >= d.y1) return;  // outside the render area
  // A clipped polygon is a fan around its first vertex; every triangle keeps the primitive's
  // provoking vertex (a) and facing.
  for (size_t i = 1; i + 1 < n; ++i)
    out.tris.push_back({{poly[0], poly[i], poly[i + 1]}, a, front, bx0, by0, bx1, by1});
}

void assembleInChunks(const Draw& d, Binner& binner, uint32_t items, const AssembleRange& range) {
  if (items < kParallelPrimitives) {
    auto chunk = std::make_unique<Assembly>();
    range(0, items, *chunk);
    binner.submit(std::move(chunk));
    return;
  }
  std::vector<std::pair<uint32_t, std::unique_ptr<Assembly>>> chunks;
  std::mutex chunksMutex;
  d.pool.parallelFor(items, [&](uint32_t first, uint32_t count) {
    auto chunk = std::make_unique<Assembly>();
    range(first, count, *chunk);
    std::lock_guard lock(chunksMutex);
    chunks.emplace_back(first, std::move(chunk));
  });
  // The same triangle sequence however the pool split the range.
  std::sort(chunks.begin(), chunks.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  for (auto& c : chunks) binner.submit(std::move(c.second));
}

void assembleTriangles(const Draw& d, const VertexShading& vertices, const VertexArray& shaded, Binner& binner) {
  const rhi::Topology topology = d.pipeline.desc.topology;
  assembleInChunks(d, binner, d.primitives, [&](uint32_t first, uint32_t count, Assembly& out) {
    for (uint32_t i = first; i < first + count; ++i) {
      uint32_t pos[3] = {0, 0, 0};
      primitivePositions(topology, i, pos);
      assembleTriangle(d, vertices.at(shaded, pos[0]), vertices.at(shaded, pos[1]), vertices.at(shaded, pos[2]), out);
    }
  });
}

}  // namespace squall::backends::cpu::raster
