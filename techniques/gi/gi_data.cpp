// The GI module's host side: the stored bases, probe placement on the 2 m grid, and the probe
// file (its format is at writeProbeFile).
#include <squall/rhi/types.h>
#include <squall/techniques/gi.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <deque>
#include <fstream>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>
#include <limits>
#include <map>
#include <set>

namespace squall::techniques::gi {

// ---------------------------------------------------------------------------------------------
// Bases

namespace {

// Far Cry 3's basis (Stefanov, "Deferred Radiance Transfer Volumes", GDC 2012; reused by AC4,
// slide 16 "4 basis vectors (FC3 basis)"): one vector straight down and three pointing up,
// 120 degrees apart in azimuth — the vertices of a regular tetrahedron, so the three upper
// vectors rise asin(1/3) = 19.47 degrees above the horizon (y = 1/3, horizontal 2 sqrt(2) / 3).
// The primary slides were not at hand when this was written: the tetrahedral form is the one
// the GPU Pro 6 chapter's description fits (three up, one down, symmetric); see docs of the GI
// section in README.md.
const glm::vec3 kFarCry3[4] = {
    {0.0f, -1.0f, 0.0f},
    {0.94280904f, 0.33333333f, 0.0f},
    {-0.47140452f, 0.33333333f, 0.81649658f},
    {-0.47140452f, 0.33333333f, -0.81649658f},
};
// Valve's ambient cube (Mitchell, McTaggart, Green, "Shading in Valve's Source Engine", SIGGRAPH
// 2006 course, slide "Ambient Cube Basis"): the six axis directions.
const glm::vec3 kAmbientCube[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};

}  // namespace

std::span<const glm::vec3> basisDirections(Basis basis) {
  if (basis == Basis::AmbientCube) return kAmbientCube;
  if (basis == Basis::ShL2) return {};
  return kFarCry3;
}

uint32_t basisSize(Basis basis) { return basis == Basis::ShL2 ? 9 : uint32_t(basisDirections(basis).size()); }

std::vector<float> basisWeights(Basis basis, glm::vec3 n) {
  if (basis == Basis::ShL2) {
    constexpr float kPi = 3.14159265358979f;
    constexpr float a[9] = {kPi, 2 * kPi / 3, 2 * kPi / 3, 2 * kPi / 3, kPi / 4, kPi / 4, kPi / 4, kPi / 4, kPi / 4};
    const std::array<float, 9> y = shL2Basis(n);
    std::vector<float> w(9);
    for (int k = 0; k < 9; ++k) w[k] = a[k] * y[k];
    return w;
  }
  const auto dirs = basisDirections(basis);
  std::vector<float> w(dirs.size());
  for (size_t i = 0; i < dirs.size(); ++i) {
    const float c = glm::dot(n, dirs[i]);
    // Ambient cube: n^2 on the face n points to (the squares sum to 1); FC3: the clamped cosine.
    w[i] = basis == Basis::AmbientCube ? (c > 0 ? c * c : 0.0f) : std::max(c, 0.0f);
  }
  return w;
}

std::array<float, 9> shL2Basis(glm::vec3 w) {
  return {0.282095f,          0.488603f * w.y,         0.488603f * w.z,
          0.488603f * w.x,    1.092548f * w.x * w.y,   1.092548f * w.y * w.z,
          0.315392f * (3 * w.z * w.z - 1), 1.092548f * w.x * w.z, 0.546274f * (w.x * w.x - w.y * w.y)};
}

float shL2Irradiance(const std::array<float, 9>& c, glm::vec3 n) {
  const std::vector<float> w = basisWeights(Basis::ShL2, n);
  float e = 0;
  for (int k = 0; k < 9; ++k) e += w[k] * c[k];
  return e;
}

const char* toString(Basis basis) {
  return basis == Basis::AmbientCube ? "ambient_cube" : basis == Basis::ShL2 ? "sh_l2" : "fc3";
}
Basis basisNamed(const std::string& name) {
  for (Basis b : {Basis::FarCry3, Basis::AmbientCube, Basis::ShL2})
    if (name == toString(b)) return b;
  throw Error("unknown GI basis \"" + name + "\" (fc3, ambient_cube, sh_l2)");
}

const char* toString(Storage storage) { return storage == Storage::Rgba16F ? "rgba16f" : "rgba8"; }

// ---------------------------------------------------------------------------------------------
// Placement

namespace {

struct Surface {
  float y;
  bool up;         // walkable: faces up within the slope limit and is not water
  bool anyFacing;  // every surface counts for headroom
};

}  // namespace

ProbeLayout placeProbes(const Scene& scene, const PlacementSettings& s) {
  if (s.layers < 1 || s.layers > kMaxLayers)
    throw Error("probe placement: " + std::to_string(s.layers) + " layers (gi.layers is 1 to " + std::to_string(kMaxLayers) + ")");
  if (s.layers > 1 && !(s.layerSpacing >= 1 && s.layerSpacing <= 100))
    throw Error("probe placement: layer spacing " + std::to_string(s.layerSpacing) + " m is outside [1, 100]");
  ProbeLayout layout;
  layout.layers = s.layers;
  layout.layerSpacing = s.layers > 1 ? s.layerSpacing : 0.0f;
  if (scene.instances.empty()) return layout;
  const glm::vec3 lo = scene.boundsMin, hi = scene.boundsMax;
  const uint32_t sectorsX = std::max<uint32_t>(1, uint32_t(std::ceil((hi.x - lo.x) / kSectorSize)));
  const uint32_t sectorsZ = std::max<uint32_t>(1, uint32_t(std::ceil((hi.z - lo.z) / kSectorSize)));
  layout.origin = glm::vec3(lo.x, 0, lo.z);
  layout.sectorsX = sectorsX, layout.sectorsZ = sectorsZ;
  const uint32_t cx = layout.cellsX(), cz = layout.cellsZ();
  layout.bruteForce = uint64_t(std::ceil((hi.x - lo.x) / kCellSize)) * uint64_t(std::ceil((hi.z - lo.z) / kCellSize));
  layout.probeY.assign(layout.probes(), std::numeric_limits<float>::quiet_NaN());

  // Every surface a vertical line through each cell centre meets: each world triangle tested
  // against the centres inside its xz bounds (barycentric coordinates in the xz plane).
  std::vector<std::vector<Surface>> cells(size_t(cx) * cz);
  const float cosSlope = std::cos(glm::radians(s.maxSlopeDegrees));
  for (const Instance& inst : scene.instances) {
    const Mesh& mesh = scene.meshes.at(inst.mesh);
    const bool water = scene.materials.at(mesh.material).water;
    std::vector<glm::vec3> world(mesh.vertices.size());
    for (size_t v = 0; v < world.size(); ++v) world[v] = glm::vec3(inst.transform * glm::vec4(mesh.vertices[v].position, 1));
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
      const glm::vec3 a = world.at(mesh.indices[t]), b = world.at(mesh.indices[t + 1]), c = world.at(mesh.indices[t + 2]);
      const glm::vec3 n = glm::cross(b - a, c - a);  // counter-clockwise front
      const float len = glm::length(n);
      if (!(len > 0)) continue;
      const float ny = n.y / len;
      const float area = (b.x - a.x) * (c.z - a.z) - (c.x - a.x) * (b.z - a.z);  // twice the xz area, signed
      if (std::abs(area) < 1e-12f) continue;  // vertical: a line never crosses it
      const int i0 = std::max(0, int(std::floor((std::min({a.x, b.x, c.x}) - lo.x) / kCellSize - 0.5f)));
      const int i1 = std::min(int(cx) - 1, int(std::ceil((std::max({a.x, b.x, c.x}) - lo.x) / kCellSize - 0.5f)));
      const int j0 = std::max(0, int(std::floor((std::min({a.z, b.z, c.z}) - lo.z) / kCellSize - 0.5f)));
      const int j1 = std::min(int(cz) - 1, int(std::ceil((std::max({a.z, b.z, c.z}) - lo.z) / kCellSize - 0.5f)));
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i) {
          const float px = lo.x + (i + 0.5f) * kCellSize, pz = lo.z + (j + 0.5f) * kCellSize;
          const float wb = ((px - a.x) * (c.z - a.z) - (c.x - a.x) * (pz - a.z)) / area;
          const float wc = ((b.x - a.x) * (pz - a.z) - (px - a.x) * (b.z - a.z)) / area;
          const float wa = 1 - wb - wc;
          if (wa < 0 || wb < 0 || wc < 0) continue;
          const float y = wa * a.y + wb * b.y + wc * c.y;
          cells[size_t(j) * cx + i].push_back({y, !water && ny >= cosSlope, true});
        }
    }
  }

  // Candidates: the lowest walkable surface with headroom up to the next surface above.
  std::vector<float> ground(cells.size(), std::numeric_limits<float>::quiet_NaN());
  for (size_t k = 0; k < cells.size(); ++k) {
    auto& list = cells[k];
    std::sort(list.begin(), list.end(), [](const Surface& x, const Surface& y) { return x.y < y.y; });
    for (size_t m = 0; m < list.size(); ++m) {
      if (!list[m].up) continue;
      float above = std::numeric_limits<float>::infinity();
      for (size_t q = m + 1; q < list.size(); ++q)
        if (list[q].y > list[m].y + 0.01f) {
          above = list[q].y;
          break;
        }
      if (above - list[m].y >= s.headroom) {
        ground[k] = list[m].y;
        break;
      }
    }
  }
  layout.walkable = uint64_t(std::count_if(ground.begin(), ground.end(), [](float g) { return !std::isnan(g); }));
  if (layout.walkable == 0) return layout;

  // Reachable from the street the camera stands in: the walkable cell nearest the camera, then
  // 4-connected steps no higher than maxStep.
  const glm::vec3 cam = scene.camera.position;
  size_t seed = 0;
  float best = std::numeric_limits<float>::infinity();
  for (size_t k = 0; k < ground.size(); ++k) {
    if (std::isnan(ground[k])) continue;
    const float px = lo.x + (k % cx + 0.5f) * kCellSize, pz = lo.z + (k / cx + 0.5f) * kCellSize;
    const float d = glm::length(glm::vec3(px, ground[k], pz) - cam);
    if (d < best) best = d, seed = k;
  }
  std::vector<uint8_t> seen(ground.size(), 0);
  std::deque<size_t> queue{seed};
  seen[seed] = 1;
  while (!queue.empty()) {
    const size_t k = queue.front();
    queue.pop_front();
    layout.probeY[k] = ground[k] + s.height;
    ++layout.placed;
    const int i = int(k % cx), j = int(k / cx);
    const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
    for (int d = 0; d < 4; ++d) {
      const int ni = i + di[d], nj = j + dj[d];
      if (ni < 0 || nj < 0 || ni >= int(cx) || nj >= int(cz)) continue;
      const size_t nk = size_t(nj) * cx + ni;
      if (seen[nk] || std::isnan(ground[nk]) || std::abs(ground[nk] - ground[k]) > s.maxStep) continue;
      seen[nk] = 1;
      queue.push_back(nk);
    }
  }
  if (s.layers == 1) return layout;
  // Layers above (placeProbes in gi.h): the highest surface of each cell, its maximum over the
  // cells within layerSpacing (7 x 7 at 2 m for 6 m), then per layer-0 probe the free line up.
  const int reach = std::max(1, int(std::round(s.layerSpacing / kCellSize)));  // cells within layerSpacing
  std::vector<float> top(cells.size(), -std::numeric_limits<float>::infinity());
  for (size_t k = 0; k < cells.size(); ++k)
    if (!cells[k].empty()) top[k] = cells[k].back().y;  // sorted above
  for (size_t k = 0; k < cells.size(); ++k) {
    if (std::isnan(layout.probeY[k])) continue;
    const int i = int(k % cx), j = int(k / cx);
    float around = -std::numeric_limits<float>::infinity();
    for (int nj = std::max(0, j - reach); nj <= std::min(int(cz) - 1, j + reach); ++nj)
      for (int ni = std::max(0, i - reach); ni <= std::min(int(cx) - 1, i + reach); ++ni)
        around = std::max(around, top[size_t(nj) * cx + ni]);
    const float y0 = layout.probeY[k], g = ground[k];
    for (uint32_t layer = 1; layer < s.layers; ++layer) {
      const float y = y0 + float(layer) * s.layerSpacing;
      const bool blocked = std::any_of(cells[k].begin(), cells[k].end(),
                                       [&](const Surface& q) { return q.y > g + 0.01f && q.y <= y + 0.5f; });
      if (blocked || !(around > y0 + (float(layer) - 0.5f) * s.layerSpacing)) break;
      layout.probeY[layer * layout.cells() + k] = y;
      ++layout.above;
    }
  }
  return layout;
}

// ---------------------------------------------------------------------------------------------
// The probe file.
//
// Little-endian. Header: "SQGI" (4 bytes), version u32, scene hash u64, latitude f32, day i32,
// basis u32, storage u32, flags u32 (bit 0: the sky slots; bit 1: two bounces), shard u32, shards u32, origin x f32, origin z f32, sectorsX u32,
// sectorsZ u32, layers u32, layer spacing f32, bruteForce u64, walkable u64, placed u64, above u64, inside u64. Then per
// sector present in this file (a byte per sector first: 1 present, 0 not), layer by layer, its 16 x 16 probes row by row:
// probe y f32 (NaN: none), back-face fraction f32, then 8 hours (and the 2 sky slots) x (3 x ceil(directions / 4)) texels: for each of
// B, G, R, the directions' values 4 per texel (BBBB GGGG RRRR for fc3), as u8 (rgba8: value x
// 255) or as IEEE half (rgba16f). Last, FNV-1a of everything before it (u64).

namespace {

constexpr char kMagic[4] = {'S', 'Q', 'G', 'I'};

}  // namespace

uint16_t halfFloat(float f) {
  // IEEE 754 binary16, round to nearest even (values here are finite and >= 0).
  const uint32_t x = std::bit_cast<uint32_t>(f);
  const uint32_t sign = (x >> 16) & 0x8000u;
  const int32_t exp = int32_t((x >> 23) & 0xff) - 127 + 15;
  uint32_t mant = x & 0x7fffffu;
  if (exp >= 31) return uint16_t(sign | 0x7c00u);  // overflow: inf (readProbeFile refuses it)
  if (exp <= 0) {
    if (exp < -10) return uint16_t(sign);
    mant |= 0x800000u;
    const uint32_t shift = uint32_t(14 - exp);
    uint32_t h = mant >> shift;
    const uint32_t rem = mant & ((1u << shift) - 1), half = 1u << (shift - 1);
    if (rem > half || (rem == half && (h & 1))) ++h;
    return uint16_t(sign | h);
  }
  uint32_t h = (uint32_t(exp) << 10) | (mant >> 13);
  const uint32_t rem = mant & 0x1fffu;
  if (rem > 0x1000u || (rem == 0x1000u && (h & 1))) ++h;
  return uint16_t(sign | h);
}

namespace {

float fromHalf(uint16_t h) {
  const uint32_t sign = uint32_t(h & 0x8000u) << 16, exp = (h >> 10) & 0x1f, mant = h & 0x3ffu;
  if (exp == 0) return std::bit_cast<float>(sign) + (sign ? -1.0f : 1.0f) * std::ldexp(float(mant), -24);
  if (exp == 31) return std::bit_cast<float>(sign | 0x7f800000u | (mant << 13));
  return std::bit_cast<float>(sign | ((exp + 112) << 23) | (mant << 13));
}

struct Writer {
  std::vector<uint8_t> out;
  template <class T>
  void put(T v) {
    const auto* p = reinterpret_cast<const uint8_t*>(&v);
    out.insert(out.end(), p, p + sizeof v);
  }
};

struct Reader {
  const std::vector<uint8_t>& in;
  const std::filesystem::path& path;
  size_t at = 0;
  template <class T>
  T get(const char* what) {
    if (at + sizeof(T) > in.size())
      throw Error(path.string() + ": truncated at byte " + std::to_string(at) + " (reading " + what + "; the file has " +
                  std::to_string(in.size()) + " bytes)");
    T v;
    std::memcpy(&v, in.data() + at, sizeof v);
    at += sizeof v;
    return v;
  }
};

uint64_t fnv(const uint8_t* p, size_t n) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 0x100000001b3ull;
  return h;
}

uint32_t texelsPerColour(uint32_t directions) { return (directions + 3) / 4; }

}  // namespace

float quantize(Storage storage, float v) {
  if (storage == Storage::Rgba16F) return fromHalf(halfFloat(v));
  return std::round(std::clamp(v, 0.0f, 1.0f) * 255.0f) / 255.0f;
}

std::vector<uint8_t> encodeProbeFile(const ProbeFile& f) {
  const ProbeLayout& l = f.layout;
  const uint32_t dirs = f.directions();
  Writer w;
  for (char c : kMagic) w.put(c);
  w.put(ProbeFile::kVersion);
  w.put(f.sceneHash);
  w.put(f.latitude);
  w.put(f.dayOfYear);
  w.put(uint32_t(f.basis));
  w.put(uint32_t(f.storage));
  w.put(uint32_t((f.sky ? 1 : 0) | (f.bounces == 2 ? 2 : 0)));
  w.put(f.shard);
  w.put(f.shards);
  w.put(l.origin.x);
  w.put(l.origin.z);
  w.put(l.sectorsX);
  w.put(l.sectorsZ);
  w.put(l.layers);
  w.put(l.layerSpacing);
  w.put(l.bruteForce);
  w.put(l.walkable);
  w.put(l.placed);
  w.put(l.above);
  w.put(l.inside);
  for (uint8_t p : f.sectorPresent) w.put(p);
  for (uint32_t s = 0; s < l.sectorsX * l.sectorsZ; ++s) {
    if (!f.sectorPresent[s]) continue;
    for (uint32_t layer = 0; layer < l.layers; ++layer)
      for (uint32_t k = 0; k < kSectorProbes * kSectorProbes; ++k) {
        const size_t cell = l.probeAt(s, layer, k);
        w.put(l.probeY[cell]);
        w.put(f.backFaces[cell]);
        for (uint32_t h = 0; h < f.slots(); ++h)
          for (uint32_t c = 0; c < 3; ++c) {
            const uint32_t channel = 2 - c;  // B, G, R
            for (uint32_t d = 0; d < texelsPerColour(dirs) * 4; ++d) {
              const float v = d < dirs ? f.irradiance[f.index(cell, h, d) + channel] : 0.0f;
              if (f.storage == Storage::Rgba8)
                w.put(uint8_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)));
              else
                w.put(halfFloat(v));
            }
          }
      }
  }
  w.put(fnv(w.out.data(), w.out.size()));
  return std::move(w.out);
}

void writeProbeFile(const std::filesystem::path& path, const ProbeFile& file) {
  const std::vector<uint8_t> bytes = encodeProbeFile(file);
  std::filesystem::path tmp = path;
  tmp += ".part";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(path.string() + ": cannot open for writing (" + std::strerror(errno) + ")");
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    out.close();
    if (!out) {
      std::filesystem::remove(tmp);
      throw Error(path.string() + ": write failed (" + std::strerror(errno) + ")");
    }
  }
  std::filesystem::rename(tmp, path);
}

ProbeFile readProbeFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string() + ": cannot open probe file (" + std::strerror(errno) + ")");
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return decodeProbeFile(bytes, path);
}

ProbeFile decodeProbeFile(const std::vector<uint8_t>& bytes, const std::filesystem::path& path) {
  Reader r{bytes, path};
  const std::string name = path.string();
  for (char c : kMagic)
    if (r.get<char>("the magic") != c) throw Error(name + ": not a squall probe file (no SQGI magic)");
  if (const uint32_t v = r.get<uint32_t>("the version"); v != ProbeFile::kVersion)
    throw Error(name + ": probe file version " + std::to_string(v) + ", this squall reads version " +
                std::to_string(ProbeFile::kVersion) + " (bake it again)");
  ProbeFile f;
  f.sceneHash = r.get<uint64_t>("the scene hash");
  f.latitude = r.get<float>("the latitude");
  f.dayOfYear = r.get<int32_t>("the day");
  const uint32_t basis = r.get<uint32_t>("the basis"), storage = r.get<uint32_t>("the storage");
  if (basis > 2) throw Error(name + ": unknown basis " + std::to_string(basis));
  if (storage > 1) throw Error(name + ": unknown storage " + std::to_string(storage));
  f.basis = Basis(basis), f.storage = Storage(storage);
  if (f.basis == Basis::ShL2 && f.storage == Storage::Rgba8)
    throw Error(name + ": SH L2 coefficients in 8-bit storage (they need half floats)");
  const uint32_t flags = r.get<uint32_t>("the flags");
  if (flags > 3) throw Error(name + ": unknown flags " + std::to_string(flags));
  f.sky = flags & 1;
  f.bounces = flags & 2 ? 2 : 1;
  if (f.sky && f.storage == Storage::Rgba8) throw Error(name + ": the sky's light in 8-bit storage (it needs half floats)");
  f.shard = r.get<uint32_t>("the shard");
  f.shards = r.get<uint32_t>("the shard count");
  if (f.shards == 0 || f.shard >= f.shards)
    throw Error(name + ": shard " + std::to_string(f.shard) + " of " + std::to_string(f.shards) + " is not a shard");
  ProbeLayout& l = f.layout;
  l.origin.x = r.get<float>("the origin");
  l.origin.z = r.get<float>("the origin");
  l.sectorsX = r.get<uint32_t>("the sector count");
  l.sectorsZ = r.get<uint32_t>("the sector count");
  if (!std::isfinite(l.origin.x) || !std::isfinite(l.origin.z) || l.sectorsX > 4096 || l.sectorsZ > 4096)
    throw Error(name + ": grid origin or size out of range");
  l.layers = r.get<uint32_t>("the layer count");
  l.layerSpacing = r.get<float>("the layer spacing");
  if (l.layers < 1 || l.layers > kMaxLayers || (l.layers > 1 && !(l.layerSpacing >= 1 && l.layerSpacing <= 100)))
    throw Error(name + ": " + std::to_string(l.layers) + " layers " + std::to_string(l.layerSpacing) +
                " m apart (1 to " + std::to_string(kMaxLayers) + " layers, 1 to 100 m)");
  l.bruteForce = r.get<uint64_t>("the counts");
  l.walkable = r.get<uint64_t>("the counts");
  l.placed = r.get<uint64_t>("the counts");
  l.above = r.get<uint64_t>("the counts");
  l.inside = r.get<uint64_t>("the counts");
  const uint32_t sectors = l.sectorsX * l.sectorsZ, dirs = f.directions();
  f.sectorPresent.resize(sectors);
  for (auto& p : f.sectorPresent) {
    p = r.get<uint8_t>("the sector table");
    if (p > 1) throw Error(name + ": corrupt sector table");
  }
  l.probeY.assign(l.probes(), std::numeric_limits<float>::quiet_NaN());
  f.backFaces.assign(l.probes(), 0.0f);
  f.irradiance.assign(l.probes() * f.slots() * dirs * 3, 0.0f);
  for (uint32_t s = 0; s < sectors; ++s) {
    if (!f.sectorPresent[s]) continue;
    for (uint32_t layer = 0; layer < l.layers; ++layer)
      for (uint32_t k = 0; k < kSectorProbes * kSectorProbes; ++k) {
        const size_t cell = l.probeAt(s, layer, k);
        const float y = r.get<float>("a probe's height");
        if (std::isinf(y)) throw Error(name + ": probe " + std::to_string(cell) + " has an infinite height");
        l.probeY[cell] = y;
        f.backFaces[cell] = r.get<float>("a probe's back faces");
        for (uint32_t h = 0; h < f.slots(); ++h)
          for (uint32_t c = 0; c < 3; ++c)
            for (uint32_t d = 0; d < texelsPerColour(dirs) * 4; ++d) {
              const float v = f.storage == Storage::Rgba8 ? r.get<uint8_t>("irradiance") / 255.0f
                                                          : fromHalf(r.get<uint16_t>("irradiance"));
              // Irradiance is never negative; SH L2 coefficients may be (but for the first).
              if (!std::isfinite(v) || (v < 0 && (f.basis != Basis::ShL2 || d == 0)))
                throw Error(name + ": probe " + std::to_string(cell) + (h < kHours ? " hour " : " sky slot ") + std::to_string(h) +
                            " holds a non-finite or negative irradiance");
              if (d < dirs) f.irradiance[f.index(cell, h, d) + 2 - c] = v;
            }
      }
  }
  const size_t body = r.at;
  const uint64_t sum = r.get<uint64_t>("the checksum");
  if (sum != fnv(bytes.data(), body)) throw Error(name + ": checksum mismatch (the file is corrupt)");
  if (r.at != bytes.size())
    throw Error(name + ": " + std::to_string(bytes.size() - r.at) + " bytes after the end of the probe data");
  return f;
}

ProbeFile mergeProbeFiles(const std::vector<std::filesystem::path>& paths) {
  std::vector<ProbeFile> shards;
  for (const auto& p : paths) shards.push_back(readProbeFile(p));
  return mergeProbeFiles(shards, paths);
}

ProbeFile mergeProbeFiles(const std::vector<ProbeFile>& shards, const std::vector<std::filesystem::path>& paths) {
  if (shards.empty()) throw Error("probe merge: no shard files given");
  const ProbeFile& a = shards[0];
  std::set<uint32_t> seen;
  for (size_t i = 0; i < shards.size(); ++i) {
    const ProbeFile& b = shards[i];
    const std::string name = paths[i].string();
    if (b.sceneHash != a.sceneHash || b.latitude != a.latitude || b.dayOfYear != a.dayOfYear)
      throw Error(name + ": a shard of another scene than " + paths[0].string());
    if (b.basis != a.basis || b.storage != a.storage || b.sky != a.sky || b.bounces != a.bounces || b.shards != a.shards ||
        b.layout.sectorsX != a.layout.sectorsX || b.layout.sectorsZ != a.layout.sectorsZ || b.layout.origin != a.layout.origin ||
        b.layout.placed != a.layout.placed || b.layout.layers != a.layout.layers ||
        b.layout.layerSpacing != a.layout.layerSpacing || b.layout.above != a.layout.above)
      throw Error(name + ": baked with other settings than " + paths[0].string() +
                  " (basis, storage, sky, bounces, grid, layers or shard count)");
    if (!seen.insert(b.shard).second)
      throw Error(name + ": shard " + std::to_string(b.shard) + " of " + std::to_string(b.shards) + " given twice");
  }
  for (uint32_t s = 0; s < a.shards; ++s)
    if (!seen.count(s))
      throw Error("probe merge: shard " + std::to_string(s) + " of " + std::to_string(a.shards) + " is missing");
  ProbeFile m = a;
  m.shard = 0, m.shards = 1;
  m.layout.inside = 0;
  for (const ProbeFile& b : shards) m.layout.inside += b.layout.inside;
  const size_t perCell = size_t(m.slots()) * m.directions() * 3;
  for (const ProbeFile& b : shards)
    for (uint32_t s = 0; s < b.sectorPresent.size(); ++s) {
      if (!b.sectorPresent[s]) continue;
      m.sectorPresent[s] = 1;
      for (uint32_t layer = 0; layer < m.layout.layers; ++layer)
        for (uint32_t k = 0; k < kSectorProbes * kSectorProbes; ++k) {
          const size_t cell = m.layout.probeAt(s, layer, k);
          m.layout.probeY[cell] = b.layout.probeY[cell];
          m.backFaces[cell] = b.backFaces[cell];
          std::copy_n(b.irradiance.begin() + cell * perCell, perCell, m.irradiance.begin() + cell * perCell);
        }
    }
  return m;
}

}  // namespace squall::techniques::gi
