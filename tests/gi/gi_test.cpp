// The GI module against the maths of each case (never against another backend's output, except
// in the agreement test):
//   - the bases: Far Cry 3's four vectors are a regular tetrahedron with three pointing up; a
//     constant environment of radiance L through each basis gives pi L times the sum of the
//     weights, which is 1 for the ambient cube at every normal and, for FC3, 1 at its own vectors
//     and straight up but 2 sqrt(2) / 3 = 0.943 for a horizontal normal (the talk's "basis not
//     normalized": a 5.7% loss on walls);
//   - placement: walkable cells (slope, headroom, water, reachability by steps) on a scene whose
//     counts follow from its geometry; no walkable surface, no probe;
//   - the probe file: a round trip is exact; truncation, another version, a NaN, a corrupt byte,
//     another scene are errors naming the file; shards merge into the bytes of one bake and a
//     missing, duplicate or mismatched shard is refused;
//   - the bake of a probe above a vast lit floor of albedo rho, at every hour: the downward
//     direction sees E = rho sin(elevation) (the floor fills the lower hemisphere), each upper
//     FC3 vector rho sin(elevation) / 3 (the ground's view factor of a plane tilted 70.53 degrees
//     is (1 - cos 70.53) / 2 = 1 / 3), the ambient cube's sides rho sin(elevation) / 2; hours
//     with the sun down hold 0; a probe inside a closed box is found and left out;
//   - the runtime: the radiance a probe file the test writes adds to a floor is albedo / pi x
//     E(n) x the sun's illuminance, through the bilinear weights (renormalized around missing
//     probes), the hour blend (on a key; 23:59 between 21:00 and 0:00), the height fade, and 0
//     far from every probe;
//   - the bake and the GI frame agree with vulkan's on the other backends.
#include <gtest/gtest.h>
#include <squall/backends.h>
#include <squall/conformance.h>
#include <squall/techniques/frame.h>
#include <squall/techniques/gi.h>
#include <squall/techniques/sky.h>
#include <squall/test/device.h>
#include <squall/truth.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <fstream>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>
#include <limits>

namespace squall::techniques::gi {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
namespace fs = std::filesystem;

// A file of the running test's own (CTest runs the tests of one executable in parallel processes).
fs::path scratch(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string test = std::string(info->test_suite_name()) + "." + info->name();
  for (char& c : test)
    if (c == '/') c = '_';
  const fs::path dir = fs::temp_directory_path() / "squall_gi_tests" / test;
  fs::create_directories(dir);
  return dir / name;
}

// A quad (two counter-clockwise triangles seen from its front) with corners a, b, c, d in order.
Mesh quad(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d, uint32_t material) {
  const glm::vec3 n = glm::normalize(glm::cross(b - a, d - a));
  Mesh m;
  m.name = "quad";
  m.vertices = {{a, n, {0, 0}}, {b, n, {1, 0}}, {c, n, {1, 1}}, {d, n, {0, 1}}};
  m.indices = {0, 1, 2, 0, 2, 3};
  m.material = material;
  return m;
}
// The floor y = h over [x0, x1] x [z0, z1], facing up.
Mesh floorMesh(float x0, float x1, float z0, float z1, float h, uint32_t material) {
  return quad({x0, h, z1}, {x1, h, z1}, {x1, h, z0}, {x0, h, z0}, material);
}
// A closed box, faces out.
std::vector<Mesh> box(glm::vec3 lo, glm::vec3 hi, uint32_t material) {
  const float x0 = lo.x, y0 = lo.y, z0 = lo.z, x1 = hi.x, y1 = hi.y, z1 = hi.z;
  return {quad({x0, y1, z1}, {x1, y1, z1}, {x1, y1, z0}, {x0, y1, z0}, material),   // top
          quad({x0, y0, z0}, {x1, y0, z0}, {x1, y0, z1}, {x0, y0, z1}, material),   // bottom
          quad({x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1}, material),   // +z
          quad({x1, y0, z0}, {x0, y0, z0}, {x0, y1, z0}, {x1, y1, z0}, material),   // -z
          quad({x1, y0, z1}, {x1, y0, z0}, {x1, y1, z0}, {x1, y1, z1}, material),   // +x
          quad({x0, y0, z0}, {x0, y0, z1}, {x0, y1, z1}, {x0, y1, z0}, material)};  // -x
}

Scene sceneOf(std::vector<Mesh> meshes, std::vector<Material> materials) {
  Scene s;
  s.name = "gi test";
  s.materials = std::move(materials);
  s.meshes = std::move(meshes);
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (uint32_t i = 0; i < s.meshes.size(); ++i) {
    s.instances.push_back({.mesh = i});
    Mesh& m = s.meshes[i];
    m.boundsMin = glm::vec3(1e30f), m.boundsMax = glm::vec3(-1e30f);
    for (const Vertex& v : m.vertices) {
      m.boundsMin = glm::min(m.boundsMin, v.position), m.boundsMax = glm::max(m.boundsMax, v.position);
    }
    lo = glm::min(lo, m.boundsMin), hi = glm::max(hi, m.boundsMax);
  }
  s.boundsMin = lo, s.boundsMax = hi;
  s.timeOfDay = 12;
  return s;
}

Material grey(float albedo) {
  Material m;
  m.name = "grey";
  m.baseColor = glm::vec4(albedo, albedo, albedo, 1);
  return m;
}

// One sector over [x0, x0 + 32] x [z0, z0 + 32] with probes at the given cells (i, j) and height.
ProbeLayout layoutWith(glm::vec2 corner, std::vector<glm::ivec2> cells, float y) {
  ProbeLayout l;
  l.origin = glm::vec3(corner.x, 0, corner.y);
  l.sectorsX = l.sectorsZ = 1;
  l.probeY.assign(kSectorProbes * kSectorProbes, kNaN);
  for (glm::ivec2 c : cells) l.probeY[c.y * kSectorProbes + c.x] = y;
  l.bruteForce = l.walkable = l.placed = cells.size();
  return l;
}

// ---------------------------------------------------------------------------------------------
// Host

TEST(GiHost, FarCry3BasisIsATetrahedronWithThreeVectorsUp) {
  const auto b = basisDirections(Basis::FarCry3);
  ASSERT_EQ(b.size(), 4u);
  glm::vec3 sum(0);
  int up = 0;
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(glm::length(b[i]), 1, 1e-6);
    sum += b[i];
    up += b[i].y > 0;
    for (size_t j = i + 1; j < 4; ++j) EXPECT_NEAR(glm::dot(b[i], b[j]), -1.0 / 3.0, 1e-6) << i << " " << j;
  }
  EXPECT_NEAR(glm::length(sum), 0, 1e-6);
  EXPECT_EQ(up, 3);
}

// A constant environment of radiance L gives every stored direction E_i = pi L; the rebuilt
// irradiance is pi L sum_i w_i(n): the energy the basis keeps is sum_i w_i(n).
TEST(GiHost, ConstantEnvironmentEnergyThroughEachBasis) {
  auto energy = [](Basis b, glm::vec3 n) {
    float s = 0;
    for (float w : basisWeights(b, glm::normalize(n))) s += w;
    return s;
  };
  for (glm::vec3 n : {glm::vec3(1, 0, 0), glm::vec3(0.3f, -0.8f, 0.5f), glm::vec3(0, 1, 0), glm::vec3(-1, 2, 3)})
    EXPECT_NEAR(energy(Basis::AmbientCube, n), 1, 1e-6);
  const auto b = basisDirections(Basis::FarCry3);
  for (const glm::vec3& v : b) EXPECT_NEAR(energy(Basis::FarCry3, v), 1, 1e-6);
  EXPECT_NEAR(energy(Basis::FarCry3, {0, 1, 0}), 1, 1e-6);
  EXPECT_NEAR(energy(Basis::FarCry3, {1, 0, 0}), 2 * std::sqrt(2.0) / 3, 1e-6);   // toward b1: w1 alone
  EXPECT_NEAR(energy(Basis::FarCry3, {-1, 0, 0}), 2 * std::sqrt(2.0) / 3, 1e-6);  // between b2 and b3
  // Over the sphere (a Fibonacci lattice of 20000 normals): the range, printed for the README.
  float lo = 10, hi = 0;
  double mean = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const float z = 1 - 2 * (i + 0.5f) / n, r = std::sqrt(1 - z * z), phi = 2.39996323f * i;
    const float e = energy(Basis::FarCry3, {r * std::cos(phi), z, r * std::sin(phi)});
    lo = std::min(lo, e), hi = std::max(hi, e), mean += e / n;
  }
  std::printf("fc3 basis, constant environment: energy kept %.4f..%.4f of pi L (mean %.4f)\n", lo, hi, mean);
  EXPECT_LT(lo, 0.95f);
  EXPECT_GT(hi, 1.0f);
}

// A 64 x 64 m field at y = 0 with: a water pool, a 60-degree ramp, a slab 1 m above the ground
// (no headroom under it; walkable on top but 1 m up: not reachable in 0.6 m steps), and the
// camera on the field.
// Directions spread evenly over the sphere (the Fibonacci lattice, Gonzalez 2010): a quadrature
// of weight 4 pi / count per direction.
std::vector<glm::vec3> fibonacciSphere(uint32_t count) {
  std::vector<glm::vec3> w(count);
  const double golden = 3.14159265358979 * (3 - std::sqrt(5.0));
  for (uint32_t i = 0; i < count; ++i) {
    const double z = 1 - (2 * i + 1.0) / count, r = std::sqrt(1 - z * z), phi = golden * i;
    w[i] = glm::vec3(float(r * std::cos(phi)), float(r * std::sin(phi)), float(z));
  }
  return w;
}

// SH L2 (shL2Basis, shL2Irradiance) rebuilds the irradiance of a radiance linear in the direction,
// L(w) = a + b . w, exactly: E(n) = pi a + (2 pi / 3) b . n (the clamped cosine's integral against
// 1 and against w). Projected by quadrature over 20,000 directions.
TEST(GiHost, ShL2RebuildsTheIrradianceOfALinearRadianceExactly) {
  const std::vector<glm::vec3> dirs = fibonacciSphere(20000);
  const float a = 0.7f;
  const glm::vec3 b(0.2f, -0.3f, 0.25f);
  std::array<float, 9> c{};
  for (const glm::vec3& w : dirs) {
    const auto y = shL2Basis(w);
    for (int k = 0; k < 9; ++k) c[k] += (a + glm::dot(b, w)) * y[k] * float(4 * 3.14159265358979 / dirs.size());
  }
  for (const glm::vec3& n : fibonacciSphere(50)) {
    const float want = 3.14159265f * a + 2 * 3.14159265f / 3 * glm::dot(b, n);
    EXPECT_NEAR(shL2Irradiance(c, n), want, 1e-3f * want) << "normal " << n.x << " " << n.y << " " << n.z;
  }
}

TEST(GiHost, PlacementFollowsSlopeHeadroomWaterAndReach) {
  Material water = grey(0.1f);
  water.water = true;
  std::vector<Mesh> meshes = {floorMesh(0, 64, 0, 64, 0, 0)};
  meshes.push_back(floorMesh(4, 12, 4, 12, 0.05f, 1));  // water 5 cm deep over 4 x 4 cells
  // Slab: 8 x 8 m (16 cells) at 1 m, its underside and top.
  meshes.push_back(floorMesh(40, 48, 40, 48, 1.0f, 0));
  meshes.push_back(quad({40, 0.99f, 40}, {48, 0.99f, 40}, {48, 0.99f, 48}, {40, 0.99f, 48}, 0));
  // A 60-degree ramp over x in [20, 24], z in [20, 28].
  const float h = 4 * std::tan(glm::radians(60.0f));
  meshes.push_back(quad({20, 0.0f, 28}, {24, h, 28}, {24, h, 20}, {20, 0.0f, 20}, 0));
  Scene s = sceneOf(meshes, {grey(0.5f), water});
  s.camera.position = {30, 1.7f, 30};
  const ProbeLayout l = placeProbes(s, {});
  EXPECT_EQ(l.sectorsX, 2u);
  EXPECT_EQ(l.sectorsZ, 2u);
  EXPECT_EQ(l.bruteForce, 32u * 32u);
  // Water: the pool's 16 cells have the water 5 cm above the ground: the water is not walkable
  // and the ground has no headroom. Slab: the ground under it has 0.99 m of headroom, the top is
  // walkable (the cell's candidate) but 1 m up: not reachable. Ramp: too steep (60 > 40
  // degrees); the ground under it has headroom (x - 20) tan 60: 1.73 m at the cells of x = 21
  // (not enough), 5.2 m at x = 23.
  EXPECT_EQ(l.walkable, 1024u - 16 - 4);
  EXPECT_EQ(l.placed, l.walkable - 16) << "the slab's top is walkable, not reachable";
  auto at = [&](float x, float z) { return l.probeY[size_t((z - l.origin.z) / kCellSize) * l.cellsX() + size_t((x - l.origin.x) / kCellSize)]; };
  EXPECT_FLOAT_EQ(at(31, 31), 1.5f);
  EXPECT_TRUE(std::isnan(at(7, 7))) << "water";
  EXPECT_TRUE(std::isnan(at(43, 43))) << "under and on the slab";
  EXPECT_TRUE(std::isnan(at(21, 25))) << "the steep ramp's foot";
  EXPECT_FLOAT_EQ(at(23, 25), 1.5f) << "under the ramp, 5.2 m of headroom";
  EXPECT_FLOAT_EQ(at(63, 63), 1.5f);
}

// gi.layers = 3 (6 m apart) over a 64 x 64 m field: building A, [20, 28]^2 and 14 m tall;
// building B, [40, 48] x [8, 16] and 8 m tall; an arcade roof at 4 m over [16, 20] x [20, 28],
// against A's west wall. A cell's layer k (at 1.5 + 6k) is placed where its line is open up to
// 0.5 m above it and a surface within 6 m (3 cells) rises above 1.5 + 6 (k - 1/2): beside A
// layers 1 and 2 (A's roof 14 > 10.5), beside B layer 1 alone (8 > 4.5, not > 10.5), under the
// arcade none (its roof blocks the line), in the open none.
TEST(GiHost, LayersStandWhereBuildingsRiseAndTheLineIsOpen) {
  std::vector<Mesh> meshes = {floorMesh(0, 64, 0, 64, 0, 0)};
  for (Mesh& m : box({20, 0, 20}, {28, 14, 28}, 0)) meshes.push_back(std::move(m));
  for (Mesh& m : box({40, 0, 8}, {48, 8, 16}, 0)) meshes.push_back(std::move(m));
  meshes.push_back(floorMesh(16, 20, 20, 28, 4.0f, 0));
  meshes.push_back(quad({16, 3.99f, 20}, {20, 3.99f, 20}, {20, 3.99f, 28}, {16, 3.99f, 28}, 0));
  Scene s = sceneOf(meshes, {grey(0.5f)});
  s.camera.position = {34, 1.7f, 40};
  const ProbeLayout one = placeProbes(s, {});
  const ProbeLayout l = placeProbes(s, {.layers = 3, .layerSpacing = 6});
  ASSERT_EQ(l.layers, 3u);
  ASSERT_EQ(l.probeY.size(), 3 * l.cells());
  EXPECT_EQ(l.placed, one.placed) << "layer 0 is the one layer's placement";
  for (size_t c = 0; c < l.cells(); ++c) ASSERT_EQ(std::isnan(l.probeY[c]), std::isnan(one.probeY[c])) << c;
  const auto at = [&](float x, float z, uint32_t layer) {
    return l.probeY[layer * l.cells() + size_t((z - l.origin.z) / kCellSize) * l.cellsX() + size_t((x - l.origin.x) / kCellSize)];
  };
  const auto layersAt = [&](float x, float z) {
    uint32_t n = 0;
    while (n < 3 && !std::isnan(at(x, z, n))) ++n;
    return n;
  };
  EXPECT_EQ(layersAt(29, 25), 3u) << "beside A";
  EXPECT_FLOAT_EQ(at(29, 25, 1), 7.5f);
  EXPECT_FLOAT_EQ(at(29, 25, 2), 13.5f);
  EXPECT_EQ(layersAt(33, 25), 3u) << "3 cells east of A";
  EXPECT_EQ(layersAt(35, 25), 1u) << "4 cells east of A: beyond 6 m";
  EXPECT_EQ(layersAt(49, 13), 2u) << "beside B (8 m): layer 1 alone";
  EXPECT_FLOAT_EQ(at(49, 13, 1), 7.5f);
  EXPECT_EQ(layersAt(19, 25), 1u) << "under the arcade";
  EXPECT_EQ(layersAt(15, 25), 3u) << "west of the arcade, 3 cells from A";
  EXPECT_EQ(layersAt(5, 55), 1u) << "in the open";
  // Inside A (walkable ground with A's roof 14 m up: placement sees no walls, the bake finds the
  // probes inside geometry and leaves them out): layers 0 and 1, layer 2 at 13.5 m within 0.5 m
  // of the roof.
  EXPECT_EQ(layersAt(25, 25), 2u) << "inside A";
  uint64_t above = 0;
  for (size_t c = l.cells(); c < l.probeY.size(); ++c) above += !std::isnan(l.probeY[c]);
  EXPECT_EQ(l.above, above);
  EXPECT_THROW(placeProbes(s, {.layers = 0}), Error);
  EXPECT_THROW(placeProbes(s, {.layers = kMaxLayers + 1}), Error);
}

TEST(GiHost, NoWalkableSurfaceNoProbes) {
  // Only a wall and a steep roof.
  const Scene s = sceneOf({quad({0, 0, 0}, {10, 0, 0}, {10, 5, 0}, {0, 5, 0}, 0),
                           quad({0, 0, 2}, {10, 0, 2}, {10, 8, 8}, {0, 8, 8}, 0)},
                          {grey(0.5f)});
  const ProbeLayout l = placeProbes(s, {});
  EXPECT_EQ(l.walkable, 0u);
  EXPECT_EQ(l.placed, 0u);
}

// With layers = 2, a second layer over two of the cells, 6 m above their layer-0 probes.
ProbeFile sampleFile(Basis basis, Storage storage, bool sky = false, uint32_t layers = 1) {
  ProbeFile f;
  f.sceneHash = 0x1234;
  f.latitude = 25, f.dayOfYear = 172;
  f.basis = basis, f.storage = storage, f.sky = sky;
  f.layout = layoutWith({-16, -16}, {{1, 2}, {5, 5}, {15, 15}}, 1.5f);
  f.layout.sectorsX = 2;  // two sectors side by side
  f.layout.probeY.resize(2 * kSectorProbes * kSectorProbes, kNaN);
  // layoutWith laid the cells out for one sector: re-place them on the wider grid.
  std::fill(f.layout.probeY.begin(), f.layout.probeY.end(), kNaN);
  for (uint32_t c : {2u * 32 + 1, 5u * 32 + 5, 15u * 32 + 15, 3u * 32 + 20}) f.layout.probeY[c] = 1.5f + c * 0.01f;
  if (layers > 1) {
    f.layout.layers = layers, f.layout.layerSpacing = 6;
    f.layout.probeY.resize(f.layout.probes(), kNaN);
    for (uint32_t c : {5u * 32 + 5, 3u * 32 + 20}) f.layout.probeY[f.layout.cells() + c] = f.layout.probeY[c] + 6;
    f.layout.above = 2;
  }
  f.sectorPresent = {1, 1};
  f.backFaces.assign(f.layout.probeY.size(), 0.0f);
  f.irradiance.assign(f.layout.probeY.size() * f.slots() * f.directions() * 3, 0.0f);
  for (size_t c = 0; c < f.layout.probeY.size(); ++c)
    if (!std::isnan(f.layout.probeY[c]))
      for (uint32_t h = 0; h < f.slots(); ++h)
        for (uint32_t d = 0; d < f.directions(); ++d)
          for (uint32_t k = 0; k < 3; ++k)
            f.irradiance[f.index(uint32_t(c), h, d) + k] = quantize(storage, 0.01f * float((c + h * 7 + d * 3 + k) % 97));
  return f;
}

TEST(GiHost, ProbeFileRoundTripsExactly) {
  for (Basis b : {Basis::FarCry3, Basis::AmbientCube})
    for (Storage st : {Storage::Rgba8, Storage::Rgba16F}) {
      const ProbeFile f = sampleFile(b, st);
      const fs::path p = scratch("roundtrip.sqgi");
      writeProbeFile(p, f);
      const ProbeFile g = readProbeFile(p);
      EXPECT_EQ(g.irradiance, f.irradiance) << toString(b) << " " << toString(st);
      for (size_t c = 0; c < f.layout.probeY.size(); ++c)
        ASSERT_EQ(std::isnan(g.layout.probeY[c]), std::isnan(f.layout.probeY[c]));
      EXPECT_EQ(encodeProbeFile(g), encodeProbeFile(f));
    }
  // With the sky's two slots (half floats only).
  const ProbeFile f = sampleFile(Basis::ShL2, Storage::Rgba16F, true);
  const fs::path p = scratch("roundtrip-sky.sqgi");
  writeProbeFile(p, f);
  const ProbeFile g = readProbeFile(p);
  EXPECT_TRUE(g.sky);
  EXPECT_EQ(g.irradiance, f.irradiance);
  EXPECT_EQ(encodeProbeFile(g), encodeProbeFile(f));
  // With a second layer (gi.layers): heights, values and counts of both layers.
  const ProbeFile lf = sampleFile(Basis::FarCry3, Storage::Rgba16F, false, 2);
  const fs::path lp = scratch("roundtrip-layers.sqgi");
  writeProbeFile(lp, lf);
  const ProbeFile lg = readProbeFile(lp);
  EXPECT_EQ(lg.layout.layers, 2u);
  EXPECT_EQ(lg.layout.layerSpacing, 6.0f);
  EXPECT_EQ(lg.layout.above, 2u);
  EXPECT_EQ(lg.irradiance, lf.irradiance);
  EXPECT_FLOAT_EQ(lg.layout.probeY[lg.layout.cells() + 5 * 32 + 5], lf.layout.probeY[5 * 32 + 5] + 6);
  EXPECT_EQ(encodeProbeFile(lg), encodeProbeFile(lf));
}

void expectError(const fs::path& p, const std::string& what) {
  try {
    readProbeFile(p);
    ADD_FAILURE() << "no error for " << what;
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(p.string()), std::string::npos) << m;
    EXPECT_NE(m.find(what), std::string::npos) << m;
  }
}

TEST(GiHost, BadProbeFilesAreErrorsNamingTheFile) {
  const ProbeFile f = sampleFile(Basis::FarCry3, Storage::Rgba8);
  const std::vector<uint8_t> good = encodeProbeFile(f);
  auto writeBytes = [](const fs::path& p, const std::vector<uint8_t>& b) {
    std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
  };
  const fs::path p = scratch("bad.sqgi");
  writeBytes(p, std::vector<uint8_t>(good.begin(), good.begin() + good.size() / 2));
  expectError(p, "truncated");
  std::vector<uint8_t> v = good;
  v[4] = 99;  // version
  writeBytes(p, v);
  expectError(p, "version 99");
  v = good;
  v[v.size() - 20] ^= 1;  // a data byte
  writeBytes(p, v);
  expectError(p, "checksum");
  ProbeFile nan = f;
  nan.irradiance[nan.index(2 * 32 + 1, 3, 1)] = kNaN;
  nan.storage = Storage::Rgba16F;
  writeProbeFile(p, nan);
  expectError(p, "non-finite");
  writeBytes(p, {'n', 'o', 'p', 'e', 0, 0, 0, 0});
  expectError(p, "not a squall probe file");
  // The flags word follows magic, version, scene hash, latitude, day, basis and storage (byte 32).
  v = good;
  v[32] = 4;
  writeBytes(p, v);
  expectError(p, "unknown flags 4");
  v[32] = 1;  // the sky's light, in 8-bit storage
  writeBytes(p, v);
  expectError(p, "sky's light in 8-bit storage");
  // The layer count follows the shard, shard count, origin and sector counts (byte 60).
  v = good;
  v[60] = 9;
  writeBytes(p, v);
  expectError(p, "9 layers");
  expectError(scratch("missing.sqgi"), "cannot open");
}

TEST(GiHost, ShardsMergeIntoTheBytesOfOneBakeAndMismatchesAreRefused) {
  const ProbeFile whole = sampleFile(Basis::FarCry3, Storage::Rgba8);
  std::vector<fs::path> paths;
  for (uint32_t i = 0; i < 2; ++i) {
    ProbeFile s = whole;
    s.shard = i, s.shards = 2;
    s.sectorPresent = {uint8_t(i == 0), uint8_t(i == 1)};
    paths.push_back(scratch("shard" + std::to_string(i) + ".sqgi"));
    writeProbeFile(paths.back(), s);
  }
  EXPECT_EQ(encodeProbeFile(mergeProbeFiles(paths)), encodeProbeFile(whole));
  auto refused = [](const std::vector<fs::path>& ps, const std::string& what) {
    try {
      mergeProbeFiles(ps);
      ADD_FAILURE() << "merged: " << what;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  refused({paths[0]}, "shard 1 of 2 is missing");
  refused({paths[0], paths[0]}, "given twice");
  ProbeFile other = whole;
  other.sceneHash = 99, other.shard = 1, other.shards = 2;
  const fs::path o = scratch("other.sqgi");
  writeProbeFile(o, other);
  refused({paths[0], o}, "another scene");
  // Shards of a layered bake merge layer by layer; a shard with other layers is refused.
  const ProbeFile layered = sampleFile(Basis::FarCry3, Storage::Rgba16F, false, 2);
  std::vector<ProbeFile> parts;
  for (uint32_t i = 0; i < 2; ++i) {
    parts.push_back(layered);
    parts.back().shard = i, parts.back().shards = 2;
    parts.back().sectorPresent = {uint8_t(i == 0), uint8_t(i == 1)};
  }
  const std::vector<fs::path> names = {"layered0.sqgi", "layered1.sqgi"};
  EXPECT_EQ(encodeProbeFile(mergeProbeFiles(parts, names)), encodeProbeFile(layered));
  ProbeFile flat = sampleFile(Basis::FarCry3, Storage::Rgba16F);
  flat.shard = 1, flat.shards = 2, flat.sectorPresent = {0, 1};
  try {
    mergeProbeFiles({parts[0], flat}, names);
    ADD_FAILURE() << "merged shards of one and two layers";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("layers"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------------------------
// Backends

class GiTest : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override { device_ = test::validatedDevice(GetParam()); }
  bool canBake() const { return device_->caps().compute && device_->caps().storageBuffers; }
  test::TestDevice device_;
};

// A probe 0.5 m above the middle of a 400 m floor of albedo 0.5 (nothing else): the floor fills
// the lower hemisphere but for the band beyond the 30 m far plane (depression under 1 degree: a
// few 1e-4 of the downward irradiance, under 1% of a side direction's).
TEST_P(GiTest, BakeOfALitFloorMatchesTheClosedForm) {
  if (!canBake()) GTEST_SKIP() << GetParam() << " has no compute (the bake's convolution)";
  const float rho = 0.5f;
  const Scene s = sceneOf({floorMesh(-200, 200, -200, 200, 0, 0)}, {grey(rho)});
  for (Basis basis : {Basis::FarCry3, Basis::AmbientCube}) {
    const ProbeLayout layout = layoutWith({-16, -16}, {{8, 8}}, 0.5f);
    const ProbeFile f = bakeProbes(*device_, s, layout, {.basis = basis, .storage = Storage::Rgba16F});
    const uint32_t cell = 8 * kSectorProbes + 8;
    EXPECT_EQ(f.layout.inside, 0u);
    EXPECT_NEAR(f.backFaces[cell], 0, 1e-6);
    const auto dirs = basisDirections(basis);
    for (uint32_t h = 0; h < kHours; ++h) {
      const SunSky sun = sunSky(h * kHourStep, s.latitudeDegrees, s.dayOfYear);
      const float e = sun.sunDirection.y > 0 ? rho * sun.sunDirection.y : 0.0f;
      for (uint32_t d = 0; d < dirs.size(); ++d) {
        // The ground's view factor from a plane whose normal is at angle beta from straight up.
        const float beta = std::acos(std::clamp(dirs[d].y, -1.0f, 1.0f));  // from straight up
        const float ground = (1 - std::cos(beta)) / 2;
        const float want = e * ground;
        for (uint32_t k = 0; k < 3; ++k) {
          const float got = f.irradiance[f.index(cell, h, d) + k];
          EXPECT_NEAR(got, want, 0.012f * want + 2e-4f) << toString(basis) << " hour " << h * 3 << " direction " << d;
        }
      }
    }
  }
  // SH L2: the floor's radiance L = rho sin(elevation) / pi over the lower hemisphere projects to
  // c_0 = Y_00 2 pi L and, on Y_1,-1 = 0.488603 y, c_1 = -0.488603 pi L (the integral of y over
  // y < 0); every other coefficient integrates to 0 (odd in x or z, or 3 z^2 - 1 and x^2 - y^2
  // whose hemisphere integrals cancel).
  const ProbeFile f = bakeProbes(*device_, s, layoutWith({-16, -16}, {{8, 8}}, 0.5f), {.basis = Basis::ShL2, .storage = Storage::Rgba16F});
  const uint32_t cell = 8 * kSectorProbes + 8;
  for (uint32_t h = 0; h < kHours; ++h) {
    const SunSky sun = sunSky(h * kHourStep, s.latitudeDegrees, s.dayOfYear);
    const float L = sun.sunDirection.y > 0 ? rho * sun.sunDirection.y / 3.14159265f : 0.0f;
    const float want[9] = {0.282095f * 2 * 3.14159265f * L, -0.488603f * 3.14159265f * L, 0, 0, 0, 0, 0, 0, 0};
    for (uint32_t d = 0; d < 9; ++d)
      for (uint32_t k = 0; k < 3; ++k)
        EXPECT_NEAR(f.irradiance[f.index(cell, h, d) + k], want[d], 0.012f * want[0] + 2e-4f) << "sh_l2 hour " << h * 3 << " coefficient " << d;
  }
}

// The sky's slots (gi.sky = probes) of a probe 0.5 m above the same floor, with the far plane at
// 200 m (the band of the floor beyond it, under 0.15 degrees of depression, is then under 0.2% of
// any direction's), per unit radiance of the sky's horizon and zenith colours (g = (1 - sqrt y,
// sqrt y) above the horizon): straight up the open sky, int g(y) y dw = 2 pi (1/2 - 2/5, 2/5) =
// (pi / 5, 4 pi / 5); straight down the floor, lit by that same sky (what the probe receives
// straight up), of radiance rho / pi x (pi / 5, 4 pi / 5) over the whole lower hemisphere (x pi);
// a side, half of each: int_0^1 2 sqrt(1 - y^2) g(y) dy = (pi / 2 - B, B) with B = B(3/4, 3/2)
// (int_0^1 2 sqrt(y) sqrt(1 - y^2) dy, y^2 = t), plus rho / pi x (pi / 5, 4 pi / 5) x pi / 2.
// The 8 hours are the same bits as a bake without the sky.
TEST_P(GiTest, SkyBakeOfAnOpenFloorMatchesTheClosedForm) {
  if (!canBake()) GTEST_SKIP() << GetParam() << " has no compute (the bake's convolution)";
  const double pi = 3.14159265358979, rho = 0.5, beta = std::tgamma(0.75) * std::tgamma(1.5) / std::tgamma(2.25);
  const Scene s = sceneOf({floorMesh(-400, 400, -400, 400, 0, 0)}, {grey(float(rho))});
  const ProbeLayout layout = layoutWith({-16, -16}, {{8, 8}}, 0.5f);
  const BakeSettings settings{.farPlane = 200, .basis = Basis::AmbientCube, .storage = Storage::Rgba16F, .sky = true};
  const ProbeFile f = bakeProbes(*device_, s, layout, settings);
  ASSERT_TRUE(f.sky);
  ASSERT_EQ(f.slots(), kHours + 2);
  const uint32_t cell = 8 * kSectorProbes + 8;
  const auto dirs = basisDirections(Basis::AmbientCube);
  const double floorH = rho / 5, floorZ = 4 * rho / 5;  // the floor's radiance per unit sky colour
  for (uint32_t d = 0; d < dirs.size(); ++d) {
    const glm::dvec2 want = dirs[d].y > 0.5f    ? glm::dvec2(pi / 5, 4 * pi / 5)
                            : dirs[d].y < -0.5f ? glm::dvec2(floorH * pi, floorZ * pi)
                                                : glm::dvec2(pi / 2 - beta + floorH * pi / 2, beta + floorZ * pi / 2);
    for (uint32_t k = 0; k < 3; ++k) {
      EXPECT_NEAR(f.irradiance[f.index(cell, kSkyHorizonSlot, d) + k], want.x, 0.012 * want.x + 2e-3) << "horizon, direction " << d;
      EXPECT_NEAR(f.irradiance[f.index(cell, kSkyZenithSlot, d) + k], want.y, 0.012 * want.y + 2e-3) << "zenith, direction " << d;
    }
  }
  BakeSettings noSky = settings;
  noSky.sky = false;
  const ProbeFile g = bakeProbes(*device_, s, layout, noSky);
  for (uint32_t h = 0; h < kHours; ++h)
    for (uint32_t d = 0; d < dirs.size(); ++d)
      for (uint32_t k = 0; k < 3; ++k)
        ASSERT_EQ(f.irradiance[f.index(cell, h, d) + k], g.irradiance[g.index(cell, h, d) + k]) << "hour " << h * 3;
  // 8-bit storage cannot hold it (the sky's irradiance reaches 4 pi / 5 per unit radiance).
  BakeSettings bytes8 = settings;
  bytes8.storage = Storage::Rgba8;
  EXPECT_THROW(bakeProbes(*device_, s, layout, bytes8), Error);
}

TEST_P(GiTest, ProbeInsideAClosedBoxIsLeftOut) {
  if (!canBake()) GTEST_SKIP() << GetParam() << " has no compute (the bake's convolution)";
  std::vector<Mesh> meshes = box({-3, 0.02f, -3}, {3, 4, 3}, 0);  // its floor above the ground: no z-fight
  meshes.push_back(floorMesh(-16, 16, -16, 16, 0, 0));
  const Scene s = sceneOf(meshes, {grey(0.5f)});
  // Cell (8, 8) is inside the box (its centre at (1, 1)); cell (1, 1) outside, at (-13, -13).
  const ProbeLayout layout = layoutWith({-16, -16}, {{8, 8}, {1, 1}}, 1.5f);
  const ProbeFile f = bakeProbes(*device_, s, layout, {});
  EXPECT_EQ(f.layout.inside, 1u);
  EXPECT_TRUE(std::isnan(f.layout.probeY[8 * kSectorProbes + 8]));
  EXPECT_GT(f.backFaces[8 * kSectorProbes + 8], 0.99f);
  EXPECT_FALSE(std::isnan(f.layout.probeY[1 * kSectorProbes + 1]));
  EXPECT_LT(f.backFaces[1 * kSectorProbes + 1], 0.01f);
}


// The runtime against probe values the test writes, on a floor of albedo 0.5 seen from 20 m
// straight above (90-degree field of view, 80 x 80 pixels: half a metre per pixel), with a
// platform whose top is 3 m above the probe layer. The probes cover the one sector [0, 32]^2
// but for a 5 x 5 hole; the bounce each stored direction holds is `value(hour)`. With GI the
// radiance of a pixel grows by albedo / pi x E(n) x the sun's illuminance: E(up) = the mean of
// FC3's three upper vectors (each weighted 1/3), or the ambient cube's +y.
class GiRuntime : public GiTest {
 protected:
  static constexpr float kAlbedo = 0.5f;
  static constexpr uint32_t kSize = 80;
  Scene scene(float hour, float latitude) const {
    std::vector<Mesh> meshes = {floorMesh(-16, 48, -16, 48, 0, 0)};
    for (Mesh& m : box({20, 0, 20}, {24, 4.5f, 24}, 0)) meshes.push_back(std::move(m));
    Scene s = sceneOf(meshes, {grey(kAlbedo)});
    s.timeOfDay = hour, s.latitudeDegrees = latitude;
    s.camera = {.position = {16, 20, 16}, .target = {16, 0, 16}, .fovYDegrees = 90, .nearPlane = 1, .farPlane = 100};
    return s;
  }
  static bool inHole(uint32_t i, uint32_t j) { return i >= 4 && i <= 8 && j >= 4 && j <= 8; }
  // SH L2's coefficients in the test's files: value(h) times these, so that the floor (normal up)
  // gets value(h) x shUp(), the sum of the weights gi.h's basisWeights gives them.
  static constexpr float kSh[9] = {2.0f, 1.0f, 0.3f, 0.2f, 0.1f, 0.1f, 0.4f, 0.1f, 0.2f};
  static float shUp() {
    const std::vector<float> w = basisWeights(Basis::ShL2, {0, 1, 0});
    float e = 0;
    for (int k = 0; k < 9; ++k) e += w[k] * kSh[k];
    return e;
  }
  // With sky: the sky's slots hold kSkyUp (horizon, zenith) in the upward directions, 0.3 in the rest.
  static constexpr glm::vec2 kSkyUp{0.6f, 2.0f};
  // With layers (gi.layers = 3, 6 m apart: probes at 1.5, 7.5 and 13.5 m), layer l's values are
  // kLayerScale[l] times layer 0's, and the layers above leave out a 5 x 5 hole of their own,
  // cells i 10-14, j 2-6 (x in [20, 30], z in [4, 14]).
  static constexpr float kLayerScale[3] = {1.0f, 2.5f, 5.5f};
  static bool inUpperHole(uint32_t i, uint32_t j) { return i >= 10 && i <= 14 && j >= 2 && j <= 6; }
  fs::path writeProbes(const Scene& s, Basis basis, const std::function<float(uint32_t)>& value, bool sky = false,
                       uint32_t layers = 1) const {
    ProbeFile f;
    f.sceneHash = geometryHash(s);
    f.latitude = s.latitudeDegrees, f.dayOfYear = s.dayOfYear;
    f.basis = basis, f.storage = Storage::Rgba16F, f.sky = sky;
    std::vector<glm::ivec2> cells;
    for (uint32_t j = 0; j < kSectorProbes; ++j)
      for (uint32_t i = 0; i < kSectorProbes; ++i)
        if (!inHole(i, j)) cells.push_back(glm::ivec2(i, j));
    f.layout = layoutWith({0, 0}, cells, 1.5f);
    if (layers > 1) {
      f.layout.layers = layers, f.layout.layerSpacing = 6;
      f.layout.probeY.resize(f.layout.probes(), kNaN);
      for (uint32_t l = 1; l < layers; ++l)
        for (glm::ivec2 c : cells)
          if (!inUpperHole(c.x, c.y)) f.layout.probeY[l * f.layout.cells() + c.y * kSectorProbes + c.x] = 1.5f + 6.0f * l;
    }
    f.sectorPresent = {1};
    f.backFaces.assign(f.layout.probeY.size(), 0.0f);
    f.irradiance.assign(f.layout.probeY.size() * f.slots() * f.directions() * 3, 0.0f);
    const auto dirs = basisDirections(basis);
    for (uint32_t c = 0; c < f.layout.probeY.size(); ++c)
      if (!std::isnan(f.layout.probeY[c]))
        for (uint32_t h = 0; h < f.slots(); ++h)
          for (uint32_t d = 0; d < f.directions(); ++d)
            for (uint32_t k = 0; k < 3; ++k) {  // upward directions hold value(h); the rest 0.9
              const float scale = kLayerScale[c / f.layout.cells()];
              const float up = (h >= kHours ? kSkyUp[h - kHours] : value(h)) * scale, rest = (h >= kHours ? 0.3f : 0.9f) * scale;
              f.irradiance[f.index(c, h, d) + k] =
                  quantize(f.storage, basis == Basis::ShL2 ? kSh[d] * up : dirs[d].y > 0 ? up : rest);
            }
    const fs::path p = scratch("runtime-" + GetParam() + ".sqgi");
    writeProbeFile(p, f);
    return p;
  }
  // The linear radiance of the frame, with the scene's probe file or without.
  conformance::Image render(Scene s, const fs::path& probes, Basis basis, std::vector<std::string> sets = {}) const {
    s.probeFile = probes;
    sets.insert(sets.end(), {"shadow.size=512", "lighting.resolution=full", "gi.resolution=full", "gi.storage=rgba16f",
                             std::string("gi.basis=") + toString(basis)});
    Renderer r(*device_, s, resolveTier(frameSchema(), "current-gen", sets, device_->caps()), {kSize, kSize},
               {.keepRadiance = true});
    r.render();
    return conformance::decodeImage(r.readRadiance());
  }
  // The pixel that sees world point (x, y, z) from the camera above (16, 20, 16): with the
  // 90-degree square view, ground point x maps to column (x - 16) / (20 - y) * 40 + 40; north
  // (-z) is up in the image.
  static glm::uvec2 pixelOf(float x, float y, float z) {
    const float d = 20 - y;
    return glm::uvec2(uint32_t((x - 16) / d * 40 + 40), uint32_t((z - 16) / d * 40 + 40));
  }
  // The radiance added at a world point, per channel, against what the maths expects.
  void expectAdded(const conformance::Image& with, const conformance::Image& without, glm::vec3 p, float e,
                   const SunSky& sun, const char* what) const {
    const glm::uvec2 px = pixelOf(p.x, p.y, p.z);
    for (uint32_t c = 0; c < 3; ++c) {
      const double added = with.at(px.x, px.y, c) - without.at(px.x, px.y, c);
      const double want = kAlbedo / 3.14159265358979 * e * sun.sunIlluminance[c];
      EXPECT_NEAR(added, want, 0.01 * want + 2e-3) << what << " at (" << p.x << ", " << p.z << "), channel " << c;
    }
  }
};

TEST_P(GiRuntime, AddsTheProbesBounceThroughWeightsHolesEdgesAndFade) {
  for (Basis basis : {Basis::FarCry3, Basis::AmbientCube, Basis::ShL2}) {
    SCOPED_TRACE(toString(basis));
    const Scene s = scene(12, 25);  // on a key: hour 4 (12:00) alone
    const auto value = [](uint32_t h) { return 0.25f + 0.125f * h; };
    const fs::path probes = writeProbes(s, basis, value);
    const conformance::Image with = render(s, probes, basis), without = render(s, {}, basis);
    const SunSky sun = sunSky(12, 25, s.dayOfYear);
    const float e = value(4) * (basis == Basis::ShL2 ? shUp() : 1.0f);  // FC3: 3 x 1/3 x value; cube: 1 x value
    expectAdded(with, without, {5, 0, 25}, e, sun, "among probes");
    expectAdded(with, without, {13, 0, 13}, 0, sun, "inside the hole");
    expectAdded(with, without, {8.5f, 0, 13}, e, sun, "at the hole's edge (weights renormalized)");
    expectAdded(with, without, {32.5f, 0, 10}, e, sun, "at the grid's edge");
    expectAdded(with, without, {34, 0, 10}, 0, sun, "beyond every probe");
    expectAdded(with, without, {22, 4.5f, 22}, e * (1 - 3.0f / 6.0f), sun, "3 m above the probes (fade over 6 m)");
    for (double v : with.values) ASSERT_TRUE(std::isfinite(v));
  }
}

// gi.layers = 3: platforms at heights between and above the layers (1.5, 7.5, 13.5 m) get the
// blend of the two layers around them by height, t = (y - 1.5) / 6 clamped to [0, 2]: at 4.5 m
// t = 1/2, half of layer 0's and half of layer 1's; at 7.5 m layer 1's; at 10.5 m half of 1's and
// 2's; at 16.5 m layer 2's faded 3 m above it (by half). In the layers' own hole (no probe above
// layer 0) a platform at 4.5 m gets layer 0's, faded by half (3 m above it). The floor: layer 0's.
TEST_P(GiRuntime, BlendsTheLayersAroundAPixelsHeight) {
  std::vector<Mesh> meshes = {floorMesh(-16, 48, -16, 48, 0, 0)};
  const struct {
    glm::vec3 lo, hi;
  } platforms[] = {{{17, 0, 17}, {19.5f, 16.5f, 19.5f}},  // centre (18.25, 18.25), 3.5 m below the camera
                   {{21, 0, 14}, {24, 10.5f, 18}},         // centre (22.5, 16)
                   {{8, 0, 22}, {11, 7.5f, 26}},           // centre (9.5, 24)
                   {{14, 0, 26}, {18, 4.5f, 30}},          // centre (16, 28)
                   {{23, 0, 6}, {27, 4.5f, 10}}};          // centre (25, 8): in the layers' hole
  // (Each test point is seen past the others from the camera above (16, 20, 16).)
  for (const auto& p : platforms)
    for (Mesh& m : box(p.lo, p.hi, 0)) meshes.push_back(std::move(m));
  Scene s = sceneOf(meshes, {grey(kAlbedo)});
  s.timeOfDay = 12, s.latitudeDegrees = 25;
  s.camera = {.position = {16, 20, 16}, .target = {16, 0, 16}, .fovYDegrees = 90, .nearPlane = 1, .farPlane = 100};
  const SunSky sun = sunSky(12, 25, s.dayOfYear);
  for (Basis basis : {Basis::FarCry3, Basis::AmbientCube, Basis::ShL2}) {
    SCOPED_TRACE(toString(basis));
    const auto value = [](uint32_t h) { return 0.25f + 0.125f * h; };
    const fs::path probes = writeProbes(s, basis, value, false, 3);
    const std::vector<std::string> sets = {"gi.layers=3", "ao.method=off", "world_ao.method=off"};
    const conformance::Image with = render(s, probes, basis, sets), without = render(s, {}, basis, sets);
    const float e = value(4) * (basis == Basis::ShL2 ? shUp() : 1.0f);
    expectAdded(with, without, {5, 0, 10}, e, sun, "the floor: layer 0");
    expectAdded(with, without, {16, 4.5f, 28}, e * (kLayerScale[0] + kLayerScale[1]) / 2, sun, "4.5 m: layers 0 and 1");
    expectAdded(with, without, {9.5f, 7.5f, 24}, e * kLayerScale[1], sun, "7.5 m: layer 1");
    expectAdded(with, without, {22.5f, 10.5f, 16}, e * (kLayerScale[1] + kLayerScale[2]) / 2, sun, "10.5 m: layers 1 and 2");
    expectAdded(with, without, {18.25f, 16.5f, 18.25f}, e * kLayerScale[2] * 0.5f, sun, "16.5 m: layer 2, faded by half");
    expectAdded(with, without, {25, 4.5f, 8}, e * 0.5f, sun, "4.5 m in the layers' hole: layer 0, faded by half");
    for (double v : with.values) ASSERT_TRUE(std::isfinite(v));
  }
}

// At latitude 80 on day 172 the sun never sets: 23:59 blends 21:00 (hour 7) into 0:00 (hour
// 0) with weight (23.983 / 3 - 7) = 0.9944 on 0:00.
TEST_P(GiRuntime, BlendsTheHoursAroundMidnight) {
  const Scene s = scene(23.0f + 59.0f / 60, 80);
  const auto value = [](uint32_t h) { return h == 7 ? 0.75f : h == 0 ? 0.25f : 2.0f; };
  const fs::path probes = writeProbes(s, Basis::FarCry3, value);
  const conformance::Image with = render(s, probes, Basis::FarCry3), without = render(s, {}, Basis::FarCry3);
  const SunSky sun = sunSky(s.timeOfDay, 80, s.dayOfYear);
  ASSERT_GT(sun.sunDirection.y, 0);
  const float f = s.timeOfDay / 3 - 7;
  expectAdded(with, without, {5, 0, 25}, 0.75f * (1 - f) + 0.25f * f, sun, "23:59");
}

// gi.sky = probes: the probes' sky (slots 8 and 9 times the frame's sky colours, sky.h
// skyGradient) replaces the lighting's analytic dome, pi skyAmbient on the floor, by the fade's
// share: among probes E = E_sun + H x 0.6 + Z x 2.0 in place of it (the ambient cube's +y), 3 m
// above them half of each, beyond them the dome alone. The ambient occlusion modules are off, so
// nothing else scales the ambient. At night the module is still made (the sky's light remains).
TEST_P(GiRuntime, TheProbesSkyReplacesTheAnalyticDome) {
  const std::vector<std::string> sets = {"gi.sky=probes", "ao.method=off", "world_ao.method=off"};
  const Scene s = scene(12, 25);
  const auto value = [](uint32_t h) { return 0.25f + 0.125f * h; };
  const fs::path probes = writeProbes(s, Basis::AmbientCube, value, true);
  const conformance::Image with = render(s, probes, Basis::AmbientCube, sets), without = render(s, {}, Basis::AmbientCube, sets);
  const SunSky sun = sunSky(12, 25, s.dayOfYear);
  const glm::dvec3 probeLight = double(value(4)) * glm::dvec3(sun.sunIlluminance) + double(kSkyUp.x) * glm::dvec3(sun.skyHorizon) +
                                double(kSkyUp.y) * glm::dvec3(sun.skyZenith);
  const glm::dvec3 dome = 3.14159265358979 * glm::dvec3(sun.skyAmbient);  // the lighting's, straight up
  const auto expect = [&](glm::vec3 p, double fade, const char* what) {
    const glm::uvec2 px = pixelOf(p.x, p.y, p.z);
    for (uint32_t c = 0; c < 3; ++c) {
      const double added = with.at(px.x, px.y, c) - without.at(px.x, px.y, c);
      const double want = kAlbedo / 3.14159265358979 * fade * (probeLight[c] - dome[c]);
      EXPECT_NEAR(added, want, 0.01 * std::abs(want) + 2e-3) << what << ", channel " << c;
    }
  };
  expect({5, 0, 25}, 1, "among probes");
  expect({22, 4.5f, 22}, 0.5, "3 m above the probes (fade over 6 m)");
  expect({34, 0, 10}, 0, "beyond every probe");
  const Scene night = scene(1, 25);
  ASSERT_LT(sunSky(1, 25, night.dayOfYear).sunDirection.y, 0);
  Scene n = night;
  n.probeFile = writeProbes(night, Basis::AmbientCube, value, true);
  Renderer r(*device_, n, resolveTier(frameSchema(), "current-gen", {"gi.sky=probes", "gi.storage=rgba16f", "gi.basis=ambient_cube", "gi.resolution=full"}, device_->caps()),
             {kSize, kSize}, {.keepRadiance = true});
  EXPECT_NE(r.technique<Technique>("gi"), nullptr) << "the probes' sky light is there at night too";
  r.render();
  for (double v : conformance::decodeImage(r.readRadiance()).values) ASSERT_TRUE(std::isfinite(v));
}

INSTANTIATE_TEST_SUITE_P(Backends, GiRuntime, ::testing::ValuesIn(builtinBackends()),
                         [](const auto& info) { return info.param + "_"; });


// A street 8 m wide between two 10 m walls (red to the west, white to the east) under a sun from
// the east at 9:00, with a probe row along it: what the agreement and error tests bake.
Scene street() {
  Material red = grey(0.6f), white = grey(0.8f);
  red.baseColor = glm::vec4(0.7f, 0.15f, 0.1f, 1);
  std::vector<Mesh> meshes = {floorMesh(-16, 48, -16, 48, 0, 0)};
  for (Mesh& m : box({4, 0, -16}, {8, 10, 48}, 1)) meshes.push_back(std::move(m));
  for (Mesh& m : box({16, 0, -16}, {20, 10, 48}, 2)) meshes.push_back(std::move(m));
  Scene s = sceneOf(meshes, {grey(0.4f), red, white});
  s.timeOfDay = 9;
  s.camera = {.position = {12, 1.7f, 30}, .target = {12, 2.5f, 0}, .fovYDegrees = 70, .nearPlane = 0.1f, .farPlane = 200};
  return s;
}

ProbeLayout streetProbes() {
  std::vector<glm::ivec2> cells;
  for (int j = 0; j < 16; ++j)
    for (int i = 4; i < 8; ++i) cells.push_back({i, j});  // x in [8, 16]: the street
  return layoutWith({0, 0}, cells, 1.5f);
}

// gi.layers: a probe of layer 1 bakes exactly what a probe of one layer at the same place bakes
// (each layer is its own batch of 16 x 16 slots: its cube maps, its sector's shadow box), and
// layer 0 what the one-layer bake of the same cells does. In the street between 10 m walls the
// probes at 1.5 and 7.5 m see different light (the test is not trivially met).
TEST_P(GiTest, EachLayerBakesWhatOneLayerAtItsHeightBakes) {
  if (!canBake()) GTEST_SKIP() << GetParam() << " has no compute (the bake's convolution)";
  const Scene s = street();
  const std::vector<glm::ivec2> cells = {{5, 3}, {6, 9}, {5, 12}}, upper = {{5, 3}, {6, 9}};
  ProbeLayout layered = layoutWith({0, 0}, cells, 1.5f);
  layered.layers = 2, layered.layerSpacing = 6;
  layered.probeY.resize(layered.probes(), kNaN);
  for (glm::ivec2 c : upper) layered.probeY[layered.cells() + c.y * kSectorProbes + c.x] = 7.5f;
  const BakeSettings settings{.storage = Storage::Rgba16F};
  const ProbeFile both = bakeProbes(*device_, s, layered, settings);
  const ProbeFile low = bakeProbes(*device_, s, layoutWith({0, 0}, cells, 1.5f), settings);
  const ProbeFile high = bakeProbes(*device_, s, layoutWith({0, 0}, upper, 7.5f), settings);
  ASSERT_EQ(both.irradiance.size(), 2 * low.irradiance.size());
  const size_t perProbe = size_t(both.slots()) * both.directions() * 3, cellsN = layered.cells();
  for (glm::ivec2 c : cells) {
    const size_t cell = c.y * kSectorProbes + c.x;
    EXPECT_TRUE(std::equal(low.irradiance.begin() + cell * perProbe, low.irradiance.begin() + (cell + 1) * perProbe,
                           both.irradiance.begin() + cell * perProbe))
        << "layer 0, cell (" << c.x << ", " << c.y << ")";
  }
  for (glm::ivec2 c : upper) {
    const size_t cell = c.y * kSectorProbes + c.x;
    EXPECT_TRUE(std::equal(high.irradiance.begin() + cell * perProbe, high.irradiance.begin() + (cell + 1) * perProbe,
                           both.irradiance.begin() + (cellsN + cell) * perProbe))
        << "layer 1, cell (" << c.x << ", " << c.y << ")";
    EXPECT_FALSE(std::equal(low.irradiance.begin() + cell * perProbe, low.irradiance.begin() + (cell + 1) * perProbe,
                            high.irradiance.begin() + cell * perProbe))
        << "1.5 and 7.5 m see the same light";
  }
  EXPECT_TRUE(std::isnan(both.layout.probeY[cellsN + 12 * kSectorProbes + 5])) << "no layer-1 probe placed there";
}

// The bake and the GI frame of the street agree with vulkan's (another rasterizer and shader
// compiler, the same maths): probe values within 2% + 2/255, and 99.5% of the frame's channels
// within 3% + 0.002.
TEST_P(GiTest, StreetBakeAndFrameAgreeWithVulkan) {
  if (GetParam() == "vulkan") GTEST_SKIP() << "the reference";
  const Scene base = street();
  test::TestDevice vulkan = test::validatedDevice("vulkan");
  const ProbeFile reference = bakeProbes(*vulkan, base, streetProbes(), {});
  if (canBake()) {
    const ProbeFile got = bakeProbes(*device_, base, streetProbes(), {});
    size_t beyond = 0;
    for (size_t k = 0; k < got.irradiance.size(); ++k)
      beyond += std::abs(got.irradiance[k] - reference.irradiance[k]) > 0.02f * reference.irradiance[k] + 2.0f / 255;
    EXPECT_EQ(beyond, 0u) << "probe values beyond 2% + 2/255 of vulkan's";
  }
  const fs::path file = scratch("street-" + GetParam() + ".sqgi");
  writeProbeFile(file, reference);
  Scene s = base;
  s.probeFile = file;
  auto render = [&](rhi::Device& dev) {
    Renderer r(dev, s, resolveTier(frameSchema(), "current-gen", {"shadow.size=1024"}, dev.caps()), {160, 90},
               {.keepRadiance = true});
    EXPECT_EQ(r.plannedPasses()[3], "gi");
    r.render();
    return conformance::decodeImage(r.readRadiance());
  };
  const conformance::Image want = render(*vulkan), got = render(*device_);
  size_t beyond = 0;
  for (size_t k = 0; k < got.values.size(); ++k) {
    if (k % 4 == 3) continue;
    beyond += std::abs(got.values[k] - want.values[k]) > 0.03 * std::abs(want.values[k]) + 0.002;
  }
  const double fraction = double(beyond) / (got.values.size() / 4 * 3);
  std::printf("%s: %.3f%% of the channels beyond 3%% + 0.002 of vulkan's\n", GetParam().c_str(), 100 * fraction);
  EXPECT_LT(fraction, 0.005);
}

// The sun below the horizon: no bounce to add, no GI pass, no NaN; a probe file of another
// scene is an error naming it, and so is one baked for another tier's basis.
TEST_P(GiTest, NightWrongSceneAndWrongBasis) {
  Scene s = street();
  const fs::path file = scratch("street-night-" + GetParam() + ".sqgi");
  ProbeFile f;
  f.sceneHash = geometryHash(s);
  f.latitude = s.latitudeDegrees, f.dayOfYear = s.dayOfYear;
  f.layout = streetProbes();
  f.sectorPresent = {1};
  f.backFaces.assign(f.layout.probeY.size(), 0);
  f.irradiance.assign(f.layout.probeY.size() * kHours * 4 * 3, 0.5f);
  writeProbeFile(file, f);
  s.probeFile = file;
  s.timeOfDay = 1;
  const ResolvedTier tier = resolveTier(frameSchema(), "current-gen", {"shadow.size=512"}, device_->caps());
  {
    Renderer r(*device_, s, tier, {64, 36}, {.keepRadiance = true});
    EXPECT_EQ(r.technique<Technique>("gi"), nullptr);
    r.render();
    for (double v : conformance::decodeImage(r.readRadiance()).values) ASSERT_TRUE(std::isfinite(v));
  }
  s.timeOfDay = 10;
  Scene other = s;
  other.meshes[0].vertices[0].position.y += 0.5f;
  try {
    Renderer r(*device_, other, tier, {64, 36});
    ADD_FAILURE() << "rendered with another scene's probes";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(file.string() + ": baked for another scene"), std::string::npos) << e.what();
  }
  try {
    Renderer r(*device_, s, resolveTier(frameSchema(), "next-gen", {}, device_->caps()), {64, 36});
    ADD_FAILURE() << "rendered an fc3 file with the ambient cube";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("the tier asks for sh_l2"), std::string::npos) << e.what();
  }
  try {  // a one-layer file where the tier asks for layers in height
    Renderer r(*device_, s, resolveTier(frameSchema(), "current-gen", {"gi.layers=3"}, device_->caps()), {64, 36});
    ADD_FAILURE() << "rendered a one-layer file with gi.layers = 3";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("gi.layers = 1; the tier asks for"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
  }
}


// The bake against an independent reference: the same street traced with Embree (squall::truth,
// the same triangles, albedos, sun and one bounce, 4096 cosine-weighted rays per direction). The
// bake's own errors: the cube faces' texels (48 x 48 here: at the default 16 x 16 the mean error
// is 5%, the face's discretization of shadow edges; `squall report`'s gi.face_size sweep), half-
// float storage, the sector's shadow map (4096 here). Each direction within 4 standard errors of
// the reference plus 5%, the mean error within 3.5% (the reference's own noise is 2%). On vulkan
// (the other backends agree with vulkan's bake: the agreement test).
TEST_P(GiTest, StreetBakeMatchesTheEmbreeReference) {
  if (GetParam() != "vulkan") GTEST_SKIP() << "on vulkan; the others agree with it";
  const Scene s = street();
  const ProbeLayout layout = streetProbes();
  const ProbeFile f = bakeProbes(*device_, s, layout, {.faceSize = 48, .shadowSize = 4096, .storage = Storage::Rgba16F});
  const truth::SceneTracer tracer(s);
  const auto dirs = basisDirections(f.basis);
  const std::vector<glm::vec3> directions(dirs.begin(), dirs.end());
  double sumRel = 0, worst = 0, noise = 0;
  size_t count = 0;
  for (uint32_t h : {3u, 4u, 5u}) {  // 9:00, 12:00, 15:00
    const SunSky sun = sunSky(h * kHourStep, s.latitudeDegrees, s.dayOfYear);
    for (uint32_t cell = 0; cell < layout.probeY.size(); cell += 13) {
      if (std::isnan(layout.probeY[cell])) continue;
      const glm::vec3 p((cell % kSectorProbes + 0.5f) * kCellSize, layout.probeY[cell], (cell / kSectorProbes + 0.5f) * kCellSize);
      const truth::BounceEstimate ref = truth::sunBounce(tracer, p, directions, sun.sunDirection, 30, 16384, cell);
      for (uint32_t d = 0; d < directions.size(); ++d) {
        // Per direction, the luminance-like sum of the channels against the reference's.
        double got = 0, want = 0, se = 0;
        for (uint32_t k = 0; k < 3; ++k) got += f.irradiance[f.index(cell, h, d) + k], want += ref.irradiance[d][k], se += ref.standardError[d][k];
        const double rel = std::abs(got - want) / std::max(want, 0.01);
        EXPECT_LE(std::abs(got - want), 4 * se + 0.05 * want + 1e-3)
            << "hour " << h * 3 << " cell " << cell << " direction " << d << ": bake " << got << ", Embree " << want << " +- " << se;
        sumRel += rel, worst = std::max(worst, rel), noise += se / std::max(want, 0.01), ++count;
      }
    }
  }
  std::printf("street bake against Embree: mean relative error %.4f, worst %.4f (the reference's own noise %.4f)\n",
              sumRel / count, worst, noise / count);
  EXPECT_LT(sumRel / count, 0.035);
}

// The sun's second bounce (gi.bounces = 2) against Embree's two-bounce reference (truth::sunBounce
// with bounces = 2: the first surfaces lit by the sun and by the sun's bounce traced at them,
// where the bake takes the latter from the probe's own first bounce; 4096 rays per direction),
// on the street at 9:00, 12:00 and 15:00, FC3 at 32 x 32 faces.
// The one-bounce bake against the same reference shows what the second bounce adds.
TEST_P(GiTest, StreetSecondBounceMatchesTheEmbreeReference) {
  if (GetParam() != "vulkan") GTEST_SKIP() << "on vulkan; the others agree with it";
  const Scene s = street();
  const ProbeLayout layout = streetProbes();
  BakeSettings settings{.faceSize = 32, .shadowSize = 4096, .storage = Storage::Rgba16F, .bounces = 2};
  const ProbeFile two = bakeProbes(*device_, s, layout, settings);
  settings.bounces = 1;
  const ProbeFile one = bakeProbes(*device_, s, layout, settings);
  EXPECT_EQ(two.bounces, 2u);
  const truth::SceneTracer tracer(s);
  const auto dirs = basisDirections(two.basis);
  const std::vector<glm::vec3> directions(dirs.begin(), dirs.end());
  double errTwo = 0, errOne = 0, mean = 0, noise = 0;
  for (uint32_t h : {3u, 4u, 5u}) {
    const SunSky sun = sunSky(h * kHourStep, s.latitudeDegrees, s.dayOfYear);
    for (uint32_t cell = 0; cell < layout.probeY.size(); cell += 13) {
      if (std::isnan(layout.probeY[cell])) continue;
      const glm::vec3 p((cell % kSectorProbes + 0.5f) * kCellSize, layout.probeY[cell], (cell / kSectorProbes + 0.5f) * kCellSize);
      const truth::BounceEstimate ref = truth::sunBounce(tracer, p, directions, sun.sunDirection, 30, 4096, cell, 2);
      for (uint32_t d = 0; d < directions.size(); ++d) {
        double got2 = 0, got1 = 0, want = 0, se = 0;
        for (uint32_t k = 0; k < 3; ++k) {
          got2 += two.irradiance[two.index(cell, h, d) + k], got1 += one.irradiance[one.index(cell, h, d) + k];
          want += ref.irradiance[d][k], se += ref.standardError[d][k];
        }
        errTwo += std::abs(got2 - want), errOne += std::abs(got1 - want), mean += want, noise += se;
      }
    }
  }
  errTwo /= mean, errOne /= mean, noise /= mean;
  std::printf("street sun bounce against Embree's two bounces (mean |E - E_embree| / mean E_embree): the two-bounce bake "
              "%.4f, the one-bounce bake %.4f; the reference's own noise %.4f\n",
              errTwo, errOne, noise);
  // Measured 0.109 against 0.259 (48 x 48 faces, 8192 rays: the same): the second bounce taken from the
  // probe's own first is the model's error, its first bounce alone is 2-5% (StreetBakeMatchesTheEmbreeReference).
  EXPECT_LT(errTwo, 0.15);
  EXPECT_LT(errTwo, errOne / 2);
}

// 8-bit storage against half floats on the street's bake, hour by hour, from the dimmest hour with
// the sun up to noon: the probes hold irradiance per unit sun (normalized), so the 8-bit step is
// the same 1/255 of a unit sun at every hour and the quantization error of the de-normalized light
// scales with the sun: every stored value within half a step (plus half floats' own rounding).
// Printed per hour for the README; two bounces in 8 bits are refused (they can exceed 1).
TEST_P(GiTest, EightBitQuantizationAtDimAndBrightSuns) {
  if (GetParam() != "vulkan") GTEST_SKIP() << "on vulkan; the others agree with it";
  const Scene s = street();
  const ProbeFile f8 = bakeProbes(*device_, s, streetProbes(), {.storage = Storage::Rgba8});
  const ProbeFile f16 = bakeProbes(*device_, s, streetProbes(), {.storage = Storage::Rgba16F});
  for (uint32_t h = 0; h < kHours; ++h) {
    const SunSky sun = sunSky(h * kHourStep, s.latitudeDegrees, s.dayOfYear);
    if (sun.sunDirection.y <= 0) continue;
    double worstSteps = 0, sumAbs = 0, sum = 0;
    for (uint32_t cell = 0; cell < f8.layout.probeY.size(); ++cell) {
      if (std::isnan(f8.layout.probeY[cell])) continue;
      for (uint32_t d = 0; d < f8.directions(); ++d)
        for (uint32_t k = 0; k < 3; ++k) {
          const double a = f8.irradiance[f8.index(cell, h, d) + k], b = f16.irradiance[f16.index(cell, h, d) + k];
          worstSteps = std::max(worstSteps, std::abs(a - b) * 255);
          sumAbs += std::abs(a - b) * sun.sunIlluminance[k], sum += b * sun.sunIlluminance[k];
          ASSERT_LE(std::abs(a - b), 0.5 / 255 + 1e-3 * b + 1e-6) << "hour " << h * 3 << " cell " << cell;
        }
    }
    std::printf("8-bit against half floats at %02u:00 (sun luminance %.3f): worst %.3f steps, mean error %.2f%% of the "
                "de-normalized light\n",
                h * 3, sun.sunLuminance, worstSteps, 100 * sumAbs / std::max(sum, 1e-12));
  }
  EXPECT_THROW(bakeProbes(*device_, s, streetProbes(), {.storage = Storage::Rgba8, .bounces = 2}), Error);
}

// next-gen's sky light against an independent reference: the street's probes baked with the sky
// (SH L2, half floats, 16 x 16 faces as next-gen ships) against Embree's (truth::skyLight: the
// same sky, triangles and albedos, the surfaces' own sky traced where the bake takes it
// unoccluded; 4096 rays per normal), for the six axis normals of every 13th probe, in noon's sky
// colours (the channels' sum). Beside it the lighting's analytic dome (what current-gen lights
// with: pi skyAmbient (v + 0.2 (1 - v) rho), v = (1 + n.y) / 2, rho the street's 0.4) against the
// same reference: the error gi.sky = probes removes.
TEST_P(GiTest, StreetSkyMatchesTheEmbreeReference) {
  if (GetParam() != "vulkan") GTEST_SKIP() << "on vulkan; the others agree with it";
  const Scene s = street();
  const ProbeLayout layout = streetProbes();
  const ProbeFile f = bakeProbes(*device_, s, layout, {.basis = Basis::ShL2, .storage = Storage::Rgba16F, .sky = true});
  const truth::SceneTracer tracer(s);
  const SunSky noon = sunSky(12, s.latitudeDegrees, s.dayOfYear);
  const std::vector<glm::vec3> normals = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  double errProbes = 0, errDome = 0, mean = 0, noise = 0, worst = 0;
  size_t count = 0;
  for (uint32_t cell = 0; cell < layout.probeY.size(); cell += 13) {
    if (std::isnan(layout.probeY[cell])) continue;
    const glm::vec3 p((cell % kSectorProbes + 0.5f) * kCellSize, layout.probeY[cell], (cell / kSectorProbes + 0.5f) * kCellSize);
    const truth::SkyLightEstimate ref = truth::skyLight(tracer, p, normals, 30, 4096, cell);
    for (size_t n = 0; n < normals.size(); ++n) {
      const std::vector<float> w = basisWeights(Basis::ShL2, normals[n]);
      double got = 0, want = 0, se = 0;
      for (uint32_t c = 0; c < 3; ++c) {
        double eh = 0, ez = 0;
        for (uint32_t k = 0; k < 9; ++k)
          eh += w[k] * f.irradiance[f.index(cell, kSkyHorizonSlot, k) + c], ez += w[k] * f.irradiance[f.index(cell, kSkyZenithSlot, k) + c];
        got += noon.skyHorizon[c] * std::max(eh, 0.0) + noon.skyZenith[c] * std::max(ez, 0.0);
        want += noon.skyHorizon[c] * ref.horizon[n][c] + noon.skyZenith[c] * ref.zenith[n][c];
        se += noon.skyHorizon[c] * ref.horizonError[n][c] + noon.skyZenith[c] * ref.zenithError[n][c];
      }
      const double v = 0.5 * (1 + normals[n].y);
      const double dome = 3.14159265358979 * (noon.skyAmbient.x + noon.skyAmbient.y + noon.skyAmbient.z) * (v + 0.2 * (1 - v) * 0.4);
      errProbes += std::abs(got - want), errDome += std::abs(dome - want), mean += want, noise += se, ++count;
      worst = std::max(worst, std::abs(got - want) / want);
    }
  }
  errProbes /= mean, errDome /= mean, noise /= mean;
  std::printf("street sky light against Embree (mean |E - E_embree| / mean E_embree): probes %.4f (worst normal %.4f), "
              "the analytic dome %.4f; the reference's own noise %.4f\n",
              errProbes, worst, errDome, noise);
  // Measured: 0.085 (the walls' and ground's sky taken as the probe's, 16 x 16 faces, SH L2's
  // rebuild); with the surfaces lit by the unoccluded sky instead it was 1.05, and the dome 1.56.
  EXPECT_LT(errProbes, 0.12);
  EXPECT_LT(errProbes, errDome / 4);
}

// The talk's better-basis question (slide 32), measured on the street's radiance (Embree, the
// bake's model, 9:00, 12:00, 15:00, every 13th probe): the irradiance each basis rebuilds for 64
// normals against the cosine integral of the same 4,096 radiance samples (so that what is
// measured is the basis alone, not the samples' noise), in units of the mean irradiance. The bound
// asserted is Ramamoorthi and Hanrahan's for SH L2 (average error under 3% for any lighting); the
// others are printed for the README.
TEST(GiHost, BasisRepresentationErrorOnTheStreet) {
  const Scene s = street();
  const ProbeLayout layout = streetProbes();
  const truth::SceneTracer tracer(s);
  const std::vector<glm::vec3> samples = fibonacciSphere(4096), normals = fibonacciSphere(64);
  const float dw = float(4 * 3.14159265358979 / samples.size());
  struct Sums {
    double all = 0, horizontal = 0;
    size_t n = 0, nh = 0;
  };
  Sums fc3, cube, sh;
  double meanE = 0;
  size_t count = 0;
  for (uint32_t h : {3u, 4u, 5u}) {
    const SunSky sun = sunSky(h * kHourStep, s.latitudeDegrees, s.dayOfYear);
    for (uint32_t cell = 0; cell < layout.probeY.size(); cell += 13) {
      if (std::isnan(layout.probeY[cell])) continue;
      const glm::vec3 p((cell % kSectorProbes + 0.5f) * kCellSize, layout.probeY[cell], (cell / kSectorProbes + 0.5f) * kCellSize);
      std::vector<float> L(samples.size());  // the channels' sum
      truth::parallelFor(samples.size(), [&](size_t i) {
        const glm::vec3 r = truth::sunBounceRadiance(tracer, p, samples[i], sun.sunDirection, 30);
        L[i] = r.x + r.y + r.z;
      });
      auto irradiance = [&](glm::vec3 n) {
        double e = 0;
        for (size_t i = 0; i < samples.size(); ++i) e += L[i] * std::max(glm::dot(samples[i], n), 0.0f) * dw;
        return e;
      };
      std::array<float, 9> c{};
      for (size_t i = 0; i < samples.size(); ++i) {
        const auto y = shL2Basis(samples[i]);
        for (int k = 0; k < 9; ++k) c[k] += L[i] * y[k] * dw;
      }
      std::vector<double> stored[2];
      for (int b = 0; b < 2; ++b)
        for (const glm::vec3& d : basisDirections(b ? Basis::AmbientCube : Basis::FarCry3)) stored[b].push_back(irradiance(d));
      for (const glm::vec3& n : normals) {
        const double want = irradiance(n);
        double got[3] = {0, 0, shL2Irradiance(c, n)};
        for (int b = 0; b < 2; ++b) {
          const std::vector<float> w = basisWeights(b ? Basis::AmbientCube : Basis::FarCry3, n);
          for (size_t k = 0; k < w.size(); ++k) got[b] += w[k] * stored[b][k];
        }
        Sums* sums[3] = {&fc3, &cube, &sh};
        const bool side = std::abs(n.y) < 0.5f;
        for (int b = 0; b < 3; ++b) {
          sums[b]->all += std::abs(got[b] - want), ++sums[b]->n;
          if (side) sums[b]->horizontal += std::abs(got[b] - want), ++sums[b]->nh;
        }
        meanE += want, ++count;
      }
    }
  }
  meanE /= double(count);
  auto rel = [&](double sum, size_t n) { return sum / double(n) / meanE; };
  std::printf("basis representation error on the street (mean |E_basis - E| / mean E; normals within 30 degrees of "
              "horizontal): fc3 %.4f (%.4f), ambient cube %.4f (%.4f), SH L2 %.4f (%.4f)\n",
              rel(fc3.all, fc3.n), rel(fc3.horizontal, fc3.nh), rel(cube.all, cube.n), rel(cube.horizontal, cube.nh),
              rel(sh.all, sh.n), rel(sh.horizontal, sh.nh));
  EXPECT_LT(rel(sh.all, sh.n), 0.03);
  EXPECT_GT(meanE, 0.0);
}

INSTANTIATE_TEST_SUITE_P(Backends, GiTest, ::testing::ValuesIn(builtinBackends()),
                         [](const auto& info) { return info.param + "_"; });

}  // namespace
}  // namespace squall::techniques::gi
