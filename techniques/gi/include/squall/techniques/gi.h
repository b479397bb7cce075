// Global illumination after "Deferred Normalized Irradiance Probes" (Wronski, AC4 talk slides
// 12-32; the GPU Pro 6 chapter of Huelin, Rouveyrol and Wronski): the sun's bounce light baked
// on the rhi at 8 hours into probes on a 2 m grid where the player can walk, stored normalized
// to a white sun of unit illuminance, and at run time blended between the two hours around the
// current time, de-normalized by the sun's colour and strength, and added to the sky ambient.
//
//   ProbeLayout layout = placeProbes(scene, {});             // where probes go (host)
//   ProbeFile file = bakeProbes(device, scene, layout, {});  // on any backend
//   writeProbeFile("town.sqgi", file);
//   ... the gi module reads it (Scene::probeFile, or `squall render --probes`).
#pragma once

#include <squall/rhi/device.h>
#include <squall/techniques/scene.h>
#include <squall/techniques/tiers.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <span>
#include <string>
#include <vector>

namespace squall::techniques::gi {

inline constexpr float kCellSize = 2.0f;          // metres between probes (the talk: 2 m x 2 m)
inline constexpr uint32_t kSectorProbes = 16;     // probes per sector side (16 x 16 per texture)
inline constexpr float kSectorSize = kCellSize * kSectorProbes;  // 32 m
inline constexpr uint32_t kHours = 8;             // 0, 3, ..., 21
inline constexpr float kHourStep = 24.0f / kHours;
// next-gen's sky light (gi.sky = probes): two more slots per probe after the 8 hours, the light of
// the sky's two colours (per unit radiance of each; skyGradient), the same at every hour.
inline constexpr uint32_t kSkyHorizonSlot = kHours, kSkyZenithSlot = kHours + 1;


// The stored basis: the directions irradiance is kept for and how a normal's irradiance is
// rebuilt from them (shaders/gi/gi_basis.glsl holds the same tables).
enum class Basis : uint32_t {
  // Far Cry 3's four vectors (see basisDirections): E(n) = sum_i max(n . b_i, 0) E_i, as shipped:
  // the weights do not sum to 1 for every n (the talk's "basis not normalized").
  FarCry3 = 0,
  // Valve's ambient cube (McTaggart 2004, Mitchell et al. 2006): +-x, +-y, +-z, weights n^2 of
  // the faces n points to; the weights sum to 1.
  AmbientCube = 1,
  // Spherical harmonics to order 2 (shL2Basis below): 9 coefficients of the radiance per colour,
  // the irradiance rebuilt as E(n) = sum_k A_k Y_k(n) c_k. Measured the best of the three on the
  // street's bounce (tests/gi: 1.2% of the mean against the cube's 22.8%): next-gen's. Needs
  // half-float storage (coefficients can be negative).
  ShL2 = 2,
};
// The stored directions of FC3 and the ambient cube (empty for SH L2, which stores coefficients).
std::span<const glm::vec3> basisDirections(Basis basis);
// Values stored per colour: 4, 6 or 9.
uint32_t basisSize(Basis basis);
// The weight of each stored value for a unit normal n, E(n) = sum_k w_k stored_k (the same rule
// as the shader): FC3's clamped cosines, the cube's n^2, SH L2's A_k Y_k(n).
std::vector<float> basisWeights(Basis basis, glm::vec3 n);
const char* toString(Basis basis);
Basis basisNamed(const std::string& name);  // toString's inverse (gi.basis); throws naming an unknown one

// Spherical harmonics to order 2 (9 coefficients per colour), the talk's other candidate for a
// better basis (slide 32), measured against the ambient cube (tests/gi, README): the real SH
// basis Y_lm (Sloan, "Stupid Spherical Harmonics Tricks", 2008, appendix A2), and the irradiance
// E(n) = sum_l A_l sum_m L_lm Y_lm(n) with the clamped cosine's A_0 = pi, A_1 = 2 pi / 3,
// A_2 = pi / 4 (Ramamoorthi and Hanrahan, "An Efficient Representation for Irradiance
// Environment Maps", SIGGRAPH 2001, equations 8-12).
std::array<float, 9> shL2Basis(glm::vec3 w);
float shL2Irradiance(const std::array<float, 9>& radianceCoefficients, glm::vec3 n);

enum class Storage : uint32_t {
  Rgba8 = 0,    // 8-bit normalized irradiance in [0, 1] (current-gen, as shipped)
  Rgba16F = 1,  // half floats (next-gen: no 8-bit quantization)
};
const char* toString(Storage storage);

// Where probes go: on the 2 m grid, at `height` above walkable ground (layer 0, the talk's one
// layer: 2.5D), and with layers > 1 (next-gen, the talk's "more than one layer in height"; slide
// 32) layer k at k x layerSpacing above layer 0's probe, where the scene has multi-storey space
// there (placeProbes).
struct PlacementSettings {
  float height = 1.5f;          // probe height above the walkable surface, metres
  float maxSlopeDegrees = 40;   // steeper surfaces are not walkable
  float headroom = 1.8f;        // free space needed above the surface
  float maxStep = 0.6f;         // largest height difference between neighbouring walkable cells
  uint32_t layers = 1;          // gi.layers: 1 to kMaxLayers
  float layerSpacing = 6.0f;    // metres between layers (gi.fade_height's default: a layer's light fades out where the next begins)
};
inline constexpr uint32_t kMaxLayers = 4;

struct ProbeLayout {
  glm::vec3 origin{0};                // world x, z of the grid's corner (y unused)
  uint32_t sectorsX = 0, sectorsZ = 0;
  uint32_t layers = 1;                // probe layers in height (PlacementSettings::layers)
  float layerSpacing = 0;             // metres between them (0 with one layer)
  // Per probe slot, layer by layer (probe = layer * cells() + cell; cells sectorsX * 16 by
  // sectorsZ * 16, row-major in z then x): the probe's world height, or NaN where there is none.
  std::vector<float> probeY;
  uint64_t bruteForce = 0;  // cells of the scene's bounds (a probe in every cell)
  uint64_t walkable = 0;    // cells with a walkable surface and headroom
  uint64_t placed = 0;      // layer 0: walkable and reachable from the camera's street
  uint64_t above = 0;       // layers 1 and up: probes placed above layer 0's
  uint64_t inside = 0;      // of all, found inside geometry by the bake and left out
  uint32_t cellsX() const { return sectorsX * kSectorProbes; }
  uint32_t cellsZ() const { return sectorsZ * kSectorProbes; }
  size_t cells() const { return size_t(cellsX()) * cellsZ(); }
  size_t probes() const { return cells() * layers; }
  // Probe slot `probe`'s world position (its y probeY[probe]).
  glm::vec3 position(size_t probe) const {
    const size_t cell = probe % cells();
    return {origin.x + (float(cell % cellsX()) + 0.5f) * kCellSize, probeY[probe],
            origin.z + (float(cell / cellsX()) + 0.5f) * kCellSize};
  }
  // The probe slot of probe k (row k / 16, column k % 16) of sector `sector`'s 16 x 16 in `layer`.
  size_t probeAt(uint32_t sector, uint32_t layer, uint32_t k) const {
    const uint32_t sx = sector % sectorsX, sz = sector / sectorsX;
    return layer * cells() + size_t(sz * kSectorProbes + k / kSectorProbes) * cellsX() + sx * kSectorProbes + k % kSectorProbes;
  }
  // The sector (index in sectorsX * sectorsZ) of probe slot `probe`.
  uint32_t sectorOf(size_t probe) const {
    const size_t cell = probe % cells();
    return uint32_t((cell / cellsX()) / kSectorProbes * sectorsX + (cell % cellsX()) / kSectorProbes);
  }
};

// Walkable cells from the scene's geometry: for each cell centre, the surfaces a vertical line
// meets; a surface is walkable when it faces up within maxSlope, is not water, and has headroom;
// the lowest such surface of a cell is its candidate (the street under an arcade rather than the
// roof above), kept when a 4-connected walk of steps under maxStep reaches it from the cell
// nearest the scene's camera: layer 0. Layer k > 0 of a cell with a layer-0 probe at y0 stands at
// y0 + k layerSpacing where (1) the cell's vertical line is free of every surface from the ground
// to 0.5 m above it (layer k - 1 placed and open air up to layer k: under an arcade or a
// balcony there is none) and (2) the space is multi-storey: some surface within layerSpacing
// (the cells around, 7 x 7) rises above y0 + (k - 1/2) layerSpacing, a building's roof or upper
// floor that walls reach up to. Open squares and low streets keep one layer.
ProbeLayout placeProbes(const Scene& scene, const PlacementSettings& settings);

struct BakeSettings {
  uint32_t faceSize = 16;       // cube-map face resolution, texels
  float farPlane = 30;          // cube-map camera far plane, metres (the talk: 10-30 m)
  uint32_t shadowSize = 2048;   // one sun shadow map per sector and hour
  Basis basis = Basis::FarCry3;
  Storage storage = Storage::Rgba8;
  // next-gen (gi.sky = probes): also bake the sky's light at each probe (slots kSkyHorizonSlot and
  // kSkyZenithSlot): the sky seen through the probe's cube map, and the sky's first bounce off
  // what it sees (each surface lit by the sky the probe itself receives on its normal). Needs
  // half floats.
  bool sky = false;
  // Bounces of the sun's light: 1 as shipped; 2 (next-gen) adds the second, what the probe sees
  // lit by the probe's own first bounce on its normal.
  uint32_t bounces = 1;
  // Sectors to bake (shard i of n: sectors whose index % n == i); n = 1 bakes all.
  uint32_t shard = 0, shards = 1;
  // Called after each sector with probes done, probes in all (a progress bar).
  std::function<void(uint64_t done, uint64_t total)> progress;
};
// What a tier asks the bake for: its gi.basis, gi.storage and gi.face_size, the rest as above.
BakeSettings bakeSettings(const ResolvedTier& tier);
// What a tier asks placement for: its gi.layers, spaced by gi.fade_height, the rest as above.
PlacementSettings placementSettings(const ResolvedTier& tier);

// What a bake produces, and the file's contents (writeProbeFile / readProbeFile).
struct ProbeFile {
  static constexpr uint32_t kVersion = 3;  // 2: the sky slots (flags after the storage); 3: layers
  uint64_t sceneHash = 0;  // geometryHash(scene)
  float latitude = 0;      // the sun's path depends on them
  int32_t dayOfYear = 0;
  Basis basis = Basis::FarCry3;
  Storage storage = Storage::Rgba8;
  bool sky = false;        // the sky slots follow the hours (BakeSettings::sky)
  uint32_t bounces = 1;    // of the sun's light (BakeSettings::bounces)
  uint32_t shard = 0, shards = 1;
  ProbeLayout layout;      // counts, grid, layers; probeY per probe slot
  // Per sector (sectorsX * sectorsZ, row-major): whether this file holds it (a shard holds some).
  std::vector<uint8_t> sectorPresent;
  // Per probe slot (layout.probeY's order), per slot of light (the 8 hours, then with `sky` the
  // horizon's and the zenith's), per stored direction: RGB irradiance, the hours' normalized
  // (W/m^2 per unit sun illuminance), the sky's per unit radiance of its colour, quantized to the
  // storage format when written. Missing probes hold 0.
  std::vector<float> irradiance;  // [probe][slot][direction][rgb]
  // Per probe slot: the fraction of the probe's cube map that showed back faces (inside geometry).
  std::vector<float> backFaces;
  uint32_t directions() const { return basisSize(basis); }  // values per colour (SH L2: coefficients)
  uint32_t slots() const { return kHours + (sky ? 2 : 0); }
  size_t index(size_t probe, uint32_t slot, uint32_t dir) const {
    return ((probe * slots() + slot) * directions() + dir) * 3;
  }
};

// Bakes every placed probe of the settings' shard on the device. A probe whose cube map is more
// than half back faces is inside geometry: it is left out (its probeY becomes NaN).
ProbeFile bakeProbes(rhi::Device& device, const Scene& scene, const ProbeLayout& layout, const BakeSettings& settings);

// The binary file (little-endian; format in gi_file.cpp). Writing goes to a temporary beside the
// file and is renamed into place: a failed write leaves no half file. Reading checks everything
// (magic, version, sizes, truncation, NaN or out-of-range values) and throws squall::Error
// naming the file and what is wrong.
void writeProbeFile(const std::filesystem::path& path, const ProbeFile& file);
std::vector<uint8_t> encodeProbeFile(const ProbeFile& file);  // the bytes writeProbeFile writes
// A value as the storage format keeps it (the bake's results are quantized so that what it
// returns is what the file holds).
float quantize(Storage storage, float value);
uint16_t halfFloat(float value);  // IEEE binary16 bits, round to nearest even
ProbeFile readProbeFile(const std::filesystem::path& path);
// The same checks on bytes in memory (a shard received over MPI); path names them in errors.
ProbeFile decodeProbeFile(const std::vector<uint8_t>& bytes, const std::filesystem::path& path);
// The shards of one bake into one file; throws naming the file for a missing, duplicate or
// mismatched (scene, version, grid, layers, basis, storage, sky, bounces, shard count) shard.
ProbeFile mergeProbeFiles(const std::vector<std::filesystem::path>& shards);
// The same for shards in memory, each named by the path beside it in errors.
ProbeFile mergeProbeFiles(const std::vector<ProbeFile>& shards, const std::vector<std::filesystem::path>& names);

}  // namespace squall::techniques::gi
