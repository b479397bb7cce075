// The built-in scene: a Caribbean harbour town, generated in code.
//
// Layout (x east, z south, y up, metres): land for z in [-260, 0] and x in [-184, 184], rising
// gently inland from a stone quay at z = 0; the sea (y = 0) around it. A grid of streets: the
// main street |x| < 8 runs north-south down to a promenade along the quay (z in [-16, 0]); side
// streets every 48 m. Blocks of row houses (1-4 storeys, plaster, shutters, tiled gable roofs or
// flat roofs with parapets, balconies); the houses on the promenade and on the main street have
// arcades over the pavement. Palms on the promenade, in courtyards and on the hill; a pier at
// the end of the main street with a ship and two boats moored beside it, crates on the quay.
//
// Deterministic to the bit on every machine: our own PRNG (splitmix64) and sine, IEEE
// +-*/ and sqrt only, and no fused multiply-add (the pragma below: contraction would round
// differently where the target has FMA).
#if defined(__clang__)
#pragma clang fp contract(off)
#elif defined(__GNUC__)
#pragma GCC optimize("fp-contract=off")
#endif

#include "scene_internal.h"

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace squall::techniques {
namespace {

constexpr double kPi = 3.14159265358979323846;

// sin by range reduction and a Taylor series: the same bits everywhere, unlike libm's.
float dsin(double x) {
  const double twoPi = 2 * kPi;
  x -= twoPi * std::floor(x / twoPi + 0.5);
  const double x2 = x * x;
  double term = x, sum = x;
  for (int n = 1; n <= 9; ++n) {
    term *= -x2 / double((2 * n) * (2 * n + 1));
    sum += term;
  }
  return float(sum);
}
float dcos(double x) { return dsin(x + 0.5 * kPi); }

struct Rng {
  uint64_t state;
  uint64_t next() {
    uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  float uniform() { return float(next() >> 40) * (1.0f / 16777216.0f); }  // [0, 1)
  float range(float lo, float hi) { return lo + (hi - lo) * uniform(); }
  int pick(int n) { return int(next() % uint64_t(n)); }  // [0, n)
  bool chance(float p) { return uniform() < p; }
};

// ---------------------------------------------------------------------------------------------
// Materials

enum Mat : uint32_t {
  kTerrain, kStreet, kStone, kWater, kRoofTiles, kRoofFlat, kWindow, kShutterGreen, kShutterBlue,
  kWood, kHull, kRailing, kPalmTrunk, kPalmFrond,
  kPlaster0,  // the plaster colours follow
};

std::vector<Material> townMaterials() {
  auto m = [](const char* name, glm::vec3 albedo, float roughness) {
    Material mat;
    mat.name = name;
    mat.baseColor = glm::vec4(albedo, 1);
    mat.roughness = roughness;
    return mat;
  };
  std::vector<Material> mats = {
      m("terrain", {0.28f, 0.25f, 0.16f}, 0.95f),  // dry sandy soil and grass
      m("street", {0.13f, 0.12f, 0.11f}, 0.85f),   // worn dark cobbles
      m("stone", {0.45f, 0.42f, 0.36f}, 0.80f),    // coral limestone: quay, cornices, plinths
      m("water", {0.04f, 0.07f, 0.08f}, 0.05f),
      m("roof_tiles", {0.45f, 0.18f, 0.10f}, 0.70f),
      m("roof_flat", {0.55f, 0.52f, 0.47f}, 0.90f),
      m("window", {0.04f, 0.045f, 0.05f}, 0.30f),  // dark interior behind glass
      m("shutters_green", {0.10f, 0.35f, 0.18f}, 0.60f),
      m("shutters_blue", {0.10f, 0.22f, 0.45f}, 0.60f),
      m("wood", {0.22f, 0.15f, 0.09f}, 0.80f),     // pier, doors, crates, deck, masts
      m("hull", {0.10f, 0.08f, 0.06f}, 0.70f),     // tarred ship's hull
      m("railing", {0.05f, 0.05f, 0.05f}, 0.50f),  // black-painted iron
      m("palm_trunk", {0.30f, 0.24f, 0.17f}, 0.90f),
      m("palm_frond", {0.10f, 0.28f, 0.06f}, 0.60f),
      m("plaster_pink", {0.75f, 0.45f, 0.45f}, 0.90f),
      m("plaster_yellow", {0.80f, 0.65f, 0.30f}, 0.90f),
      m("plaster_turquoise", {0.30f, 0.62f, 0.58f}, 0.90f),
      m("plaster_peach", {0.85f, 0.55f, 0.38f}, 0.90f),
      m("plaster_white", {0.82f, 0.80f, 0.74f}, 0.90f),
      m("plaster_blue", {0.40f, 0.58f, 0.75f}, 0.90f),
      m("plaster_mint", {0.50f, 0.75f, 0.55f}, 0.90f),
      m("plaster_ochre", {0.65f, 0.42f, 0.20f}, 0.90f),
  };
  mats[kWater].water = true;
  return mats;
}
constexpr int kPlasterCount = 8;

// ---------------------------------------------------------------------------------------------
// Geometry

struct Builder {
  std::vector<Vertex> vertices;
  std::vector<uint32_t> indices;

  uint32_t vertex(glm::vec3 p, glm::vec3 n, glm::vec2 uv) {
    vertices.push_back({p, n, uv});
    return uint32_t(vertices.size() - 1);
  }

  // A triangle of existing vertices, wound counter-clockwise as seen from `outward`.
  void triangle(uint32_t a, uint32_t b, uint32_t c, glm::vec3 outward) {
    const glm::vec3 n = glm::cross(vertices[b].position - vertices[a].position,
                                   vertices[c].position - vertices[a].position);
    if (glm::dot(n, outward) < 0) std::swap(b, c);
    indices.insert(indices.end(), {a, b, c});
  }

  // A planar convex polygon with a flat normal, wound to face `outward`. Texture coordinates
  // are the position projected along the normal's main axis (1 per metre).
  void polygon(const glm::vec3* p, int count, glm::vec3 outward) {
    glm::vec3 n(0);  // Newell's normal
    for (int i = 0; i < count; ++i) {
      const glm::vec3 a = p[i], b = p[(i + 1) % count];
      n += glm::vec3((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y));
    }
    const float len = glm::length(n);
    if (!(len > 1e-8f)) return;  // degenerate: nothing to draw
    n /= len;
    const bool flip = glm::dot(n, outward) < 0;
    if (flip) n = -n;
    const glm::vec3 a = glm::abs(n);
    const uint32_t base = uint32_t(vertices.size());
    for (int i = 0; i < count; ++i) {
      const glm::vec3 q = p[flip ? count - 1 - i : i];
      const glm::vec2 uv = a.y >= a.x && a.y >= a.z ? glm::vec2(q.x, q.z)
                           : a.x >= a.z            ? glm::vec2(q.z, -q.y)
                                                   : glm::vec2(q.x, -q.y);
      vertex(q, n, uv);
    }
    for (int i = 1; i + 1 < count; ++i) indices.insert(indices.end(), {base, base + uint32_t(i), base + uint32_t(i + 1)});
  }
  void quad(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d, glm::vec3 outward) {
    const glm::vec3 p[4] = {a, b, c, d};
    polygon(p, 4, outward);
  }
  void tri(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 outward) {
    const glm::vec3 p[3] = {a, b, c};
    polygon(p, 3, outward);
  }

  // Faces of an axis-aligned box, by outward direction.
  enum Face : unsigned { kPX = 1, kNX = 2, kPY = 4, kNY = 8, kPZ = 16, kNZ = 32, kAll = 63 };
  void box(glm::vec3 lo, glm::vec3 hi, unsigned faces = kAll) {
    const glm::vec3 l = glm::min(lo, hi), h = glm::max(lo, hi);
    if (faces & kPX) quad({h.x, l.y, l.z}, {h.x, h.y, l.z}, {h.x, h.y, h.z}, {h.x, l.y, h.z}, {1, 0, 0});
    if (faces & kNX) quad({l.x, l.y, l.z}, {l.x, h.y, l.z}, {l.x, h.y, h.z}, {l.x, l.y, h.z}, {-1, 0, 0});
    if (faces & kPY) quad({l.x, h.y, l.z}, {h.x, h.y, l.z}, {h.x, h.y, h.z}, {l.x, h.y, h.z}, {0, 1, 0});
    if (faces & kNY) quad({l.x, l.y, l.z}, {h.x, l.y, l.z}, {h.x, l.y, h.z}, {l.x, l.y, h.z}, {0, -1, 0});
    if (faces & kPZ) quad({l.x, l.y, h.z}, {h.x, l.y, h.z}, {h.x, h.y, h.z}, {l.x, h.y, h.z}, {0, 0, 1});
    if (faces & kNZ) quad({l.x, l.y, l.z}, {h.x, l.y, l.z}, {h.x, h.y, l.z}, {l.x, h.y, l.z}, {0, 0, -1});
  }
};

unsigned faceToward(glm::vec3 d) {
  if (d.x > 0.5f) return Builder::kPX;
  if (d.x < -0.5f) return Builder::kNX;
  if (d.y > 0.5f) return Builder::kPY;
  if (d.y < -0.5f) return Builder::kNY;
  if (d.z > 0.5f) return Builder::kPZ;
  return Builder::kNZ;
}

// ---------------------------------------------------------------------------------------------
// Terrain

constexpr float kLandX = 184, kLandNorth = -260;
constexpr float kCell = 2;

float terrainHeight(float x, float z) {
  const float inland = std::max(0.0f, -z);
  const float ripple = 0.6f * dsin(x * 0.021) * std::min(1.0f, inland / 40.0f);
  return 1.6f + 0.05f * inland + 0.00008f * inland * inland + ripple;
}

glm::vec3 terrainNormal(float x, float z) {
  const float e = 0.5f;
  const float dx = terrainHeight(x + e, z) - terrainHeight(x - e, z);
  const float dz = terrainHeight(x, z + e) - terrainHeight(x, z - e);
  return glm::normalize(glm::vec3(-dx, 2 * e, -dz));
}

struct Rect {
  float x0, z0, x1, z1;
  bool contains(float x, float z) const { return x > x0 && x < x1 && z > z0 && z < z1; }
};

// Street rectangles; every edge is a multiple of kCell, so each terrain cell is street or not.
std::vector<Rect> streets() {
  std::vector<Rect> s;
  s.push_back({-152, -16, 152, 0});  // promenade along the quay
  for (float cx : {0.0f, -52.0f, 52.0f, -100.0f, 100.0f, -148.0f, 148.0f}) {
    const float half = cx == 0 ? 8.0f : 4.0f;
    s.push_back({cx - half, -236, cx + half, -16});
  }
  for (float cz : {-56.0f, -100.0f, -144.0f, -188.0f, -232.0f}) s.push_back({-152, cz - 4, 152, cz + 4});
  return s;
}

void buildTerrain(Builder& ground, Builder& street, Builder& stone) {
  const std::vector<Rect> rects = streets();
  const int nx = int(2 * kLandX / kCell), nz = int(-kLandNorth / kCell);
  // Vertices are shared within each mesh: one index per grid point and mesh.
  std::vector<int64_t> groundIdx(size_t(nx + 1) * size_t(nz + 1), -1), streetIdx(groundIdx);
  auto gridVertex = [&](Builder& b, std::vector<int64_t>& idx, int i, int j) {
    int64_t& slot = idx[size_t(j) * size_t(nx + 1) + size_t(i)];
    if (slot < 0) {
      const float x = -kLandX + kCell * float(i), z = kLandNorth + kCell * float(j);
      slot = b.vertex({x, terrainHeight(x, z), z}, terrainNormal(x, z), {x * 0.5f, z * 0.5f});
    }
    return uint32_t(slot);
  };
  for (int j = 0; j < nz; ++j) {
    for (int i = 0; i < nx; ++i) {
      const float cx = -kLandX + kCell * (float(i) + 0.5f), cz = kLandNorth + kCell * (float(j) + 0.5f);
      const bool isStreet = std::any_of(rects.begin(), rects.end(), [&](const Rect& r) { return r.contains(cx, cz); });
      Builder& b = isStreet ? street : ground;
      auto& idx = isStreet ? streetIdx : groundIdx;
      const uint32_t a = gridVertex(b, idx, i, j), c = gridVertex(b, idx, i + 1, j);
      const uint32_t d = gridVertex(b, idx, i + 1, j + 1), e = gridVertex(b, idx, i, j + 1);
      b.triangle(a, c, d, {0, 1, 0});
      b.triangle(a, d, e, {0, 1, 0});
    }
  }
  // The quay wall along the sea, and skirts down to the sea bed on the other three sides.
  const float bed = -3;
  for (int i = 0; i < nx; ++i) {
    const float x0 = -kLandX + kCell * float(i), x1 = x0 + kCell;
    stone.quad({x0, bed, 0}, {x1, bed, 0}, {x1, terrainHeight(x1, 0), 0}, {x0, terrainHeight(x0, 0), 0}, {0, 0, 1});
    stone.quad({x0, bed, kLandNorth}, {x1, bed, kLandNorth}, {x1, terrainHeight(x1, kLandNorth), kLandNorth},
               {x0, terrainHeight(x0, kLandNorth), kLandNorth}, {0, 0, -1});
  }
  for (int j = 0; j < nz; ++j) {
    const float z0 = kLandNorth + kCell * float(j), z1 = z0 + kCell;
    for (float x : {-kLandX, kLandX}) {
      stone.quad({x, bed, z0}, {x, bed, z1}, {x, terrainHeight(x, z1), z1}, {x, terrainHeight(x, z0), z0},
                 {x > 0 ? 1.0f : -1.0f, 0, 0});
    }
  }
  // Bollards along the quay edge.
  for (float x = -170; x <= 170; x += 12) {
    if (std::abs(x) < 10) continue;
    const float y = terrainHeight(x, -0.6f);
    stone.box({x - 0.2f, y - 0.2f, -0.8f}, {x + 0.2f, y + 0.6f, -0.4f});
  }
}

void buildWater(Builder& water) {
  // 20 m tiles over [-400, 400] x [-300, 300], leaving out those under the land.
  const float tile = 20;
  for (float z = -300; z < 300; z += tile) {
    for (float x = -400; x < 400; x += tile) {
      if (x >= -180 && x + tile <= 180 && z >= kLandNorth && z + tile <= 0) continue;
      water.quad({x, 0, z}, {x + tile, 0, z}, {x + tile, 0, z + tile}, {x, 0, z + tile}, {0, 1, 0});
    }
  }
  for (auto& v : water.vertices) v.uv = glm::vec2(v.position.x, v.position.z) / tile;
}

// ---------------------------------------------------------------------------------------------
// Buildings

// A row's local frame: a along the street, w into the block from the facade line, y up.
struct Frame {
  glm::vec3 origin, u, in;
  glm::vec3 at(float a, float y, float w) const { return origin + u * a + in * w + glm::vec3(0, y, 0); }
  glm::vec3 dir(float a, float y, float w) const { return u * a + in * w + glm::vec3(0, y, 0); }
};

// A facade plane: t along it, d out of the wall, y up.
struct Facade {
  glm::vec3 origin, t, out;
  float length;
  glm::vec3 at(float tt, float y, float d) const { return origin + t * tt + out * d + glm::vec3(0, y, 0); }
};

struct Town {
  std::vector<Builder> meshes = std::vector<Builder>(kPlaster0 + kPlasterCount);
  Builder& operator[](uint32_t m) { return meshes[m]; }
  std::vector<glm::mat4> palms;  // palm instance transforms
};

void boxLocal(Builder& b, const Frame& f, glm::vec3 lo, glm::vec3 hi, unsigned localFaces) {
  // localFaces uses the world Face bits in the frame's terms: PX = +a, NX = -a, PZ = +w, NZ = -w.
  unsigned faces = 0;
  if (localFaces & Builder::kPX) faces |= faceToward(f.u);
  if (localFaces & Builder::kNX) faces |= faceToward(-f.u);
  if (localFaces & Builder::kPZ) faces |= faceToward(f.in);
  if (localFaces & Builder::kNZ) faces |= faceToward(-f.in);
  faces |= localFaces & (Builder::kPY | Builder::kNY);
  b.box(f.at(lo.x, lo.y, lo.z), f.at(hi.x, hi.y, hi.z), faces);
}

void window(Town& town, const Facade& fc, float tc, float y0, float width, float height, uint32_t shutter, bool door) {
  const float d = 0.02f, hw = 0.5f * width;
  town[door ? kWood : kWindow].quad(fc.at(tc - hw, y0, d), fc.at(tc + hw, y0, d), fc.at(tc + hw, y0 + height, d),
                                    fc.at(tc - hw, y0 + height, d), fc.out);
  if (door || shutter == 0) return;
  const unsigned faces = Builder::kAll & ~faceToward(-fc.out);
  for (float side : {-1.0f, 1.0f}) {
    const float t0 = tc + side * hw, t1 = tc + side * (hw + 0.5f * width);
    town[shutter].box(fc.at(t0, y0, 0), fc.at(t1, y0 + height, 0.06f), faces);
  }
}

struct BuildingSpec {
  Frame f;
  float a0 = 0, width = 10, depth = 12;
  int storeys = 2;
  uint32_t plaster = kPlaster0, shutter = kShutterGreen;
  bool arcade = false, pitched = true, balcony = false;
  bool windowsLeft = false, windowsRight = false;
};

void building(Town& town, const BuildingSpec& s) {
  // Shift the frame so that the lot starts at a = 0.
  Frame f = s.f;
  f.origin = s.f.at(s.a0, 0, 0);
  const float W = s.width, D = s.depth, A = s.arcade ? 3.0f : 0.0f;
  float minH = 1e9f, maxH = -1e9f;
  for (float a : {0.0f, W})
    for (float w : {-A, 0.0f, D}) {
      const glm::vec3 p = f.at(a, 0, w);
      const float h = terrainHeight(p.x, p.z);
      minH = std::min(minH, h);
      maxH = std::max(maxH, h);
    }
  const float yg = maxH + 0.15f, yb = minH - 0.6f;
  const float groundStorey = 3.4f, storey = 3.2f;
  const float top = yg + groundStorey + storey * float(s.storeys - 1);
  const float y1 = yg + groundStorey;  // top of the ground storey
  Builder& wall = town[s.plaster];
  using B = Builder;
  const unsigned sides = B::kPX | B::kNX | B::kPZ | B::kNZ;

  if (s.arcade) {
    boxLocal(wall, f, {0, yb, 0}, {W, y1, D}, sides);
    boxLocal(wall, f, {0, y1, -A}, {W, top, D}, sides | B::kNY);  // its underside is the arcade's ceiling
    const int columns = std::max(2, int(W / 3.2f) + 1);
    for (int i = 0; i < columns; ++i) {
      const float a = 0.25f + float(i) * (W - 0.5f) / float(columns - 1);
      boxLocal(wall, f, {a - 0.22f, minH - 0.3f, -A}, {a + 0.22f, y1, -A + 0.44f}, sides);
    }
  } else {
    boxLocal(wall, f, {0, yb, 0}, {W, top, D}, sides);
  }
  // Plinth and cornices in stone.
  boxLocal(town[kStone], f, {-0.04f, yb + 0.2f, -0.04f}, {W + 0.04f, yg + 0.5f, D + 0.04f}, sides);
  for (int k = 1; k < s.storeys; ++k) {
    const float y = y1 + storey * float(k - 1);
    boxLocal(town[kStone], f, {-0.08f, y - 0.1f, -A - 0.08f}, {W + 0.08f, y + 0.1f, D + 0.08f}, B::kAll);
  }

  // Roof over the whole footprint, the arcade included.
  if (s.pitched) {
    const float o = 0.45f, verge = 0.25f, slope = 0.5f, thick = 0.12f;
    const float wc = 0.5f * (D - A), half = 0.5f * (D + A);
    const float ridge = top + half * slope;
    Builder& tiles = town[kRoofTiles];
    for (float side : {-1.0f, 1.0f}) {
      const float we = wc + side * (half + o);  // eave line
      const float ye = top - o * slope;
      const glm::vec3 p0 = f.at(-verge, ye, we), p1 = f.at(W + verge, ye, we);
      const glm::vec3 p2 = f.at(W + verge, ridge, wc), p3 = f.at(-verge, ridge, wc);
      const glm::vec3 up = f.dir(0, 1, side * slope);
      tiles.quad(p0, p1, p2, p3, up);
      const glm::vec3 dn(0, -thick, 0);
      tiles.quad(p0 + dn, p1 + dn, p2 + dn, p3 + dn, -up);
      tiles.quad(p0, p1, p1 + dn, p0 + dn, f.dir(0, 0, side));        // fascia
      tiles.quad(p0, p3, p3 + dn, p0 + dn, f.dir(-1, 0, 0));          // verges
      tiles.quad(p1, p2, p2 + dn, p1 + dn, f.dir(1, 0, 0));
    }
    for (float a : {0.0f, W}) {
      wall.tri(f.at(a, top, -A), f.at(a, top, D), f.at(a, ridge, wc), f.dir(a == 0 ? -1.0f : 1.0f, 0, 0));
    }
  } else {
    const float t = 0.25f, h = 0.9f;
    town[kRoofFlat].quad(f.at(0, top, -A), f.at(W, top, -A), f.at(W, top, D), f.at(0, top, D), {0, 1, 0});
    const unsigned noBottom = B::kAll & ~B::kNY;
    boxLocal(wall, f, {0, top, -A}, {W, top + h, -A + t}, noBottom);
    boxLocal(wall, f, {0, top, D - t}, {W, top + h, D}, noBottom);
    boxLocal(wall, f, {0, top, -A + t}, {t, top + h, D - t}, noBottom);
    boxLocal(wall, f, {W - t, top, -A + t}, {W, top + h, D - t}, noBottom);
  }

  // Windows, shutters and doors, storey by storey.
  for (int k = 0; k < s.storeys; ++k) {
    const float floorY = k == 0 ? yg : y1 + storey * float(k - 1);
    const float sill = floorY + (k == 0 ? 0.8f : 0.9f), height = k == 0 ? 1.6f : 1.5f;
    const float front = (s.arcade && k >= 1) ? -A : 0.0f;
    std::vector<Facade> facades;
    facades.push_back({f.at(0, 0, front), f.u, -f.in, W});               // front
    facades.push_back({f.at(W, 0, D), -f.u, f.in, W});                   // back (courtyard)
    if (s.windowsLeft) facades.push_back({f.at(0, 0, D), -f.in, -f.u, D - front});
    if (s.windowsRight) facades.push_back({f.at(W, 0, front), f.in, f.u, D - front});
    for (size_t fi = 0; fi < facades.size(); ++fi) {
      const Facade& fc = facades[fi];
      const int n = std::max(1, int((fc.length - 0.8f) / (fi == 0 ? 2.9f : 3.4f)));
      const float pitch = fc.length / float(n);
      for (int i = 0; i < n; ++i) {
        const float tc = (float(i) + 0.5f) * pitch;
        const bool door = k == 0 && fi == 0 && i == n / 2;
        if (door) window(town, fc, tc, yg, 1.2f, 2.5f, 0, true);
        else window(town, fc, tc, sill, 1.1f, height, fi == 1 ? 0 : s.shutter, false);
      }
    }
    if (s.balcony && k >= 1) {
      Builder& rail = town[kRailing];
      boxLocal(town[kStone], f, {0.3f, floorY - 0.15f, -1.0f}, {W - 0.3f, floorY, 0}, B::kAll & ~B::kPZ);
      boxLocal(rail, f, {0.3f, floorY, -1.0f}, {W - 0.3f, floorY + 1.0f, -0.95f}, B::kAll & ~B::kNY);
      boxLocal(rail, f, {0.3f, floorY, -0.95f}, {0.35f, floorY + 1.0f, 0}, B::kAll & ~(B::kNY | B::kPZ));
      boxLocal(rail, f, {W - 0.35f, floorY, -0.95f}, {W - 0.3f, floorY + 1.0f, 0}, B::kAll & ~(B::kNY | B::kPZ));
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Palms: one trunk and one crown mesh in object space, placed by instances.

constexpr float kPalmHeight = 8;

void buildPalm(Builder& trunk, Builder& fronds) {
  const int rings = 8, sides = 8;
  auto centre = [](float t) { return glm::vec3(1.2f * t * t, kPalmHeight * t, 0); };
  for (int i = 0; i <= rings; ++i) {
    const float t = float(i) / float(rings), r = 0.22f - 0.07f * t;
    for (int j = 0; j < sides; ++j) {
      const double ang = 2 * kPi * double(j) / double(sides);
      const glm::vec3 radial(dcos(ang), 0, dsin(ang));
      trunk.vertex(centre(t) + r * radial, radial, {float(j) / float(sides), t * 4});
    }
  }
  for (int i = 0; i < rings; ++i) {
    for (int j = 0; j < sides; ++j) {
      const uint32_t a = uint32_t(i * sides + j), b = uint32_t(i * sides + (j + 1) % sides);
      const uint32_t c = b + uint32_t(sides), d = a + uint32_t(sides);
      const glm::vec3 out = trunk.vertices[a].normal + trunk.vertices[b].normal;
      trunk.triangle(a, b, c, out);
      trunk.triangle(a, c, d, out);
    }
  }
  const glm::vec3 crown = centre(1);
  const int count = 9, segments = 4;
  const float length = 3.2f;
  for (int k = 0; k < count; ++k) {
    const double ang = 2 * kPi * (double(k) + 0.3) / double(count);
    const glm::vec3 along(dcos(ang), 0, dsin(ang)), side(-along.z, 0, along.x);
    std::array<glm::vec3, segments + 1> spine, left, right;
    for (int s = 0; s <= segments; ++s) {
      const float t = float(s) / float(segments);
      const float width = 0.04f + 0.5f * dsin(kPi * t);
      spine[size_t(s)] = crown + along * (length * t) + glm::vec3(0, 0.9f * t - 2.2f * t * t, 0);
      const glm::vec3 fold(0, -0.3f * width, 0);  // the leaf folds down along its midrib
      left[size_t(s)] = spine[size_t(s)] + side * width + fold;
      right[size_t(s)] = spine[size_t(s)] - side * width + fold;
    }
    for (int s = 0; s < segments; ++s) {
      const size_t i = size_t(s), n = size_t(s + 1);
      for (const auto* edge : {&left, &right}) {
        // Both faces: a frond is seen from above and from below.
        fronds.quad(spine[i], spine[n], (*edge)[n], (*edge)[i], {0, 1, 0});
        fronds.quad(spine[i], spine[n], (*edge)[n], (*edge)[i], {0, -1, 0});
      }
    }
  }
}

void palm(Town& town, Rng& rng, float x, float z) {
  const float scale = rng.range(0.8f, 1.25f), turn = rng.range(0, 6.2831853f);
  glm::mat4 m = glm::translate(glm::mat4(1), glm::vec3(x, terrainHeight(x, z) - 0.1f, z));
  // Rotation about y from our own sine so that the matrix has the same bits everywhere.
  const float c = dcos(turn), s = dsin(turn);
  glm::mat4 r(1);
  r[0] = glm::vec4(c, 0, -s, 0);
  r[2] = glm::vec4(s, 0, c, 0);
  town.palms.push_back(m * r * glm::mat4(glm::mat3(scale)));
}

// ---------------------------------------------------------------------------------------------
// The harbour: pier, ships, crates.

// A hull along +z from z0 to z0 + length centred on x = xc, open at the deck.
void hull(Town& town, float xc, float z0, float length, float beam, float freeboard, float draught) {
  const int sections = 12, profile = 4;
  auto halfBeam = [&](float t) {
    const float u = (t - 0.45f) / 0.55f;
    return 0.5f * beam * std::sqrt(std::max(0.02f, 1 - u * u));
  };
  auto point = [&](int i, int k, float side) {
    const float t = float(i) / float(sections);
    const double th = 0.5 * kPi * double(k) / double(profile);
    return glm::vec3(xc + side * halfBeam(t) * dcos(th), freeboard - (freeboard + draught) * dsin(th), z0 + length * t);
  };
  Builder& h = town[kHull];
  for (float side : {-1.0f, 1.0f}) {
    for (int i = 0; i < sections; ++i) {
      for (int k = 0; k < profile; ++k) {
        const double th = 0.5 * kPi * (double(k) + 0.5) / double(profile);
        const glm::vec3 out(side * dcos(th), -dsin(th), 0);
        h.quad(point(i, k, side), point(i + 1, k, side), point(i + 1, k + 1, side), point(i, k + 1, side), out);
      }
    }
  }
  // Transom (stern) and stem (bow): the end sections closed, and the deck.
  for (int end : {0, sections}) {
    std::vector<glm::vec3> poly;
    for (int k = 0; k <= profile; ++k) poly.push_back(point(end, k, 1));
    for (int k = profile - 1; k >= 0; --k) poly.push_back(point(end, k, -1));
    h.polygon(poly.data(), int(poly.size()), {0, 0, end == 0 ? -1.0f : 1.0f});
  }
  for (int i = 0; i < sections; ++i) {
    const glm::vec3 d(0, -0.3f, 0);
    town[kWood].quad(point(i, 0, -1) + d, point(i, 0, 1) + d, point(i + 1, 0, 1) + d, point(i + 1, 0, -1) + d, {0, 1, 0});
  }
}

void harbour(Town& town, Rng& rng) {
  Builder& wood = town[kWood];
  // Pier at the end of the main street.
  const float deck = 1.5f;
  wood.box({-4, deck - 0.35f, 0}, {4, deck, 70});
  for (float z = 2; z <= 70; z += 5)
    for (float x : {-3.6f, 3.6f}) wood.box({x - 0.18f, -3, z - 0.18f}, {x + 0.18f, deck - 0.35f, z + 0.18f}, Builder::kAll & ~(Builder::kNY | Builder::kPY));
  // A ship moored east of the pier, bow to the sea, and two boats.
  hull(town, 12, 12, 38, 8, 2.2f, 3);
  for (float z : {24.0f, 38.0f}) {
    wood.box({11.75f, 1.9f, z - 0.25f}, {12.25f, 24, z + 0.25f}, Builder::kAll & ~Builder::kNY);  // masts
    wood.box({6, 14, z - 0.15f}, {18, 14.3f, z + 0.15f});                                         // yards
    wood.box({7, 20, z - 0.12f}, {17, 20.25f, z + 0.12f});
  }
  hull(town, -18, 8, 9, 2.6f, 0.6f, 0.6f);
  hull(town, 30, 30, 7, 2.2f, 0.5f, 0.5f);
  // Crates on the quay and the pier.
  for (int i = 0; i < 24; ++i) {
    const bool onPier = i < 8;
    const float x = onPier ? rng.range(-3, 3) : rng.range(-60, 60);
    const float z = onPier ? rng.range(5, 65) : rng.range(-11, -2);
    if (!onPier && std::abs(x) < 9) continue;
    const float size = rng.range(0.7f, 1.2f);
    const float y = onPier ? deck : terrainHeight(x, z) - 0.05f;
    const int stack = 1 + rng.pick(2);
    for (int k = 0; k < stack; ++k)
      wood.box({x - 0.5f * size, y + float(k) * size, z - 0.5f * size}, {x + 0.5f * size, y + float(k + 1) * size, z + 0.5f * size},
               Builder::kAll & ~Builder::kNY);
  }
}

// ---------------------------------------------------------------------------------------------
// Blocks of houses

void row(Town& town, Rng& rng, const Frame& f, float length, float depth, bool arcade, bool endWindows) {
  float a = 0;
  while (length - a > 4) {
    float w = rng.range(7, 12);
    if (length - a - w < 6) w = length - a;
    BuildingSpec s;
    s.f = f;
    s.a0 = a;
    s.width = w;
    s.depth = depth;
    const int storeys[] = {1, 2, 2, 3, 3, 4};
    s.storeys = arcade ? 2 + rng.pick(3) : storeys[rng.pick(6)];
    s.plaster = kPlaster0 + uint32_t(rng.pick(kPlasterCount));
    s.shutter = rng.chance(0.5f) ? kShutterGreen : kShutterBlue;
    s.arcade = arcade;
    s.pitched = rng.chance(0.6f);
    s.balcony = !arcade && s.storeys >= 2 && rng.chance(0.35f);
    s.windowsLeft = endWindows && a == 0;
    s.windowsRight = endWindows && a + w >= length;
    building(town, s);
    a += w;
  }
}

void blocks(Town& town, Rng& rng) {
  const float xEdges[][2] = {{-144, -104}, {-96, -56}, {-48, -8}, {8, 48}, {56, 96}, {104, 144}};
  const float zEdges[][2] = {{-228, -192}, {-184, -148}, {-140, -104}, {-96, -60}, {-52, -16}};
  for (const auto& xe : xEdges) {
    for (const auto& ze : zEdges) {
      const float x0 = xe[0], x1 = xe[1], z0 = ze[0], z1 = ze[1];
      const float ds = rng.range(10, 13), dn = rng.range(10, 13);
      const bool promenade = z1 == -16;
      // South row faces +z (downhill, toward the harbour), north row faces -z.
      row(town, rng, {{x0, 0, z1}, {1, 0, 0}, {0, 0, -1}}, x1 - x0, ds, promenade, true);
      row(town, rng, {{x1, 0, z0}, {-1, 0, 0}, {0, 0, 1}}, x1 - x0, dn, false, true);
      // Blocks on the main street also face it, with an arcade, between the two rows.
      const float inner = (z1 - ds) - (z0 + dn);
      if (x1 == -8) row(town, rng, {{x1, 0, z1 - ds}, {0, 0, -1}, {-1, 0, 0}}, inner, 12, true, false);
      if (x0 == 8) row(town, rng, {{x0, 0, z0 + dn}, {0, 0, 1}, {1, 0, 0}}, inner, 12, true, false);
      // A palm in some courtyards.
      if (rng.chance(0.6f)) palm(town, rng, 0.5f * (x0 + x1) + rng.range(-4, 4), 0.5f * (z0 + z1) + rng.range(-2, 2));
    }
  }
  // Palms along the promenade and on the hill above the town.
  for (float x = -164; x <= 164; x += 24) {
    if (std::abs(x) < 12) continue;
    palm(town, rng, x, -6);
  }
  for (int i = 0; i < 10; ++i) palm(town, rng, rng.range(-170, 170), rng.range(-256, -240));
  for (int i = 0; i < 6; ++i) palm(town, rng, (rng.chance(0.5f) ? -1.0f : 1.0f) * rng.range(156, 178), rng.range(-220, -20));
}

}  // namespace

Scene defaultScene() {
  Scene scene;
  scene.name = "harbour town";
  scene.source = "default";
  scene.materials = townMaterials();

  Town town;
  Rng rng{0x5ca11c0ffee5eedull};
  buildTerrain(town[kTerrain], town[kStreet], town[kStone]);
  buildWater(town[kWater]);
  harbour(town, rng);
  blocks(town, rng);

  for (uint32_t m = 0; m < town.meshes.size(); ++m) {
    if (m == kPalmTrunk || m == kPalmFrond || town[m].indices.empty()) continue;
    scene.instances.push_back({uint32_t(scene.meshes.size()), glm::mat4(1)});
    scene.meshes.push_back({"town_" + scene.materials[m].name, std::move(town[m].vertices), std::move(town[m].indices), m});
  }
  Builder trunk, fronds;
  buildPalm(trunk, fronds);
  const uint32_t trunkMesh = uint32_t(scene.meshes.size());
  scene.meshes.push_back({"palm_trunk", std::move(trunk.vertices), std::move(trunk.indices), kPalmTrunk});
  scene.meshes.push_back({"palm_fronds", std::move(fronds.vertices), std::move(fronds.indices), kPalmFrond});
  for (const glm::mat4& t : town.palms) {
    scene.instances.push_back({trunkMesh, t});
    scene.instances.push_back({trunkMesh + 1, t});
  }
  detail::computeBounds(scene);

  // In the main street at eye height, looking south down it to the pier and the ship.
  const float cz = -124, cx = 2;
  scene.camera.position = {cx, terrainHeight(cx, cz) + 1.7f, cz};
  scene.camera.target = {0, scene.camera.position.y - 8, 0};
  scene.camera.fovYDegrees = 60;
  scene.camera.nearPlane = 0.1f;
  scene.camera.farPlane = 1000;
  scene.timeOfDay = 10;
  scene.latitudeDegrees = 25;
  scene.dayOfYear = 172;
  return scene;
}

}  // namespace squall::techniques
