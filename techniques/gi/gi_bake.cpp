// The GI bake on the rhi (any backend), after the talk's tool side (slides 15-20): per sector
// of 16 x 16 probes (and per layer, with more than one), one submission that
//   1. renders the G-buffer of every probe's cube map (six 90-degree faces, far plane
//      settings.farPlane) into one atlas, once for all eight hours (the talk: "re-use G-buffer
//      between different day times");
//   2. for each hour, renders one sun shadow map covering the sector and what its probes can see
//      (the talk: "one, big in size and resolution cascade per sector", shared by its probes),
//      and lights and convolves every probe's cube map on the device (shaders/gi/gi_bake.comp)
//      into a results buffer that stays on the device until the bake ends ("keep all the data
//      on the GPU until you need to save");
//      With settings.bounces = 2 (next-gen) a second dispatch per hour adds the second bounce;
//   3. with settings.sky (next-gen), two more dispatches for the sky's light, the same at every
//      hour (per unit radiance of the sky's horizon and zenith colours).
#include <squall/shaders.h>
#include <squall/techniques/gi.h>
#include <squall/techniques/sky.h>
#include <squall/techniques/technique.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/matrix.hpp>
#include <limits>
#include <map>

SQUALL_DECLARE_SHADER_LIBRARY(squall_pass_shaders)

namespace squall::techniques::gi {
namespace {

constexpr uint32_t kSlots = kSectorProbes * kSectorProbes;
constexpr uint32_t kValues = 28;  // gi_bake.comp: 9 values (directions or SH L2 coefficients) x rgb, back faces
constexpr float kNear = 0.05f;
constexpr float kBakeChunk = 16.0f;  // metres: chunkForBake (8, 16, 32, 64 m: 102, 148, 136, 134 probes/s)

struct BakeUniforms {
  glm::mat4 sunViewProj;
  glm::vec4 sunDirection, params, depth;
  glm::vec4 basis[6];  // the stored directions; params.w the basis (gi_bake.comp's basisWeight)
};

// gi_bake.comp's texel table: per texel of the six faces, its direction and exact solid angle,
// the weight of each stored value times that solid angle (the clamped cosine toward each stored
// direction, or SH L2's Y_k(w): the projection), and the ray length per unit of view depth.
struct TexelEntry {
  glm::vec4 direction, weights0, weights1, weights2;
};

// The solid angle of the part of a cube face (at distance 1, [-1, 1]^2) below and left of (u, v):
// the integral of (1 + u^2 + v^2)^-1.5 is A(u, v) = atan(u v / sqrt(u^2 + v^2 + 1)); a texel's is
// A at its corners, summed with signs (Driscoll, "Cubemap texel solid angle", 2012).
double cornerArea(double u, double v) { return std::atan2(u * v, std::sqrt(u * u + v * v + 1)); }

// The cube's faces: +x, -x, +y, -y, +z, -z, each a 90-degree camera (the rhi's NDC: y = -1 at
// the top row, as the frame's camera).
struct Face {
  glm::vec3 dir, up;
};
constexpr Face kFaces[6] = {{{1, 0, 0}, {0, 1, 0}},  {{-1, 0, 0}, {0, 1, 0}}, {{0, 1, 0}, {0, 0, -1}},
                            {{0, -1, 0}, {0, 0, 1}}, {{0, 0, 1}, {0, 1, 0}},  {{0, 0, -1}, {0, 1, 0}}};

glm::mat4 faceProjection(float farPlane) {
  glm::mat4 proj = glm::perspectiveRH_ZO(glm::radians(90.0f), 1.0f, kNear, farPlane);
  proj[1][1] = -proj[1][1];
  return proj;
}

// The talk's "special, simpler path for scene traversal", taken to the geometry: a cube face
// 30 m deep sees a few hundred square metres of a town whose meshes (one per material, the whole
// town each) would otherwise be transformed and clipped six times per probe. So for the bake
// every instance larger than a chunk is cut into world-space meshes of chunkSize x chunkSize
// columns (a triangle goes to the column of its centroid; the chunk's bounds are its triangles'
// own), each drawn only where a probe's reach and a face's frustum meet it. The triangles, their
// vertices (transformed once on the host, normals by the inverse transpose as mesh.vert does) and
// materials are the scene's; small instances (palms) are kept as they are.
Scene chunkForBake(const Scene& scene, float chunkSize) {
  Scene out;
  out.materials = scene.materials;
  out.textures = scene.textures;
  out.boundsMin = scene.boundsMin, out.boundsMax = scene.boundsMax;
  for (const Instance& inst : scene.instances) {
    const Mesh& mesh = scene.meshes[inst.mesh];
    glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
    for (int c = 0; c < 8; ++c) {
      const glm::vec3 corner((c & 1) ? mesh.boundsMax.x : mesh.boundsMin.x, (c & 2) ? mesh.boundsMax.y : mesh.boundsMin.y,
                             (c & 4) ? mesh.boundsMax.z : mesh.boundsMin.z);
      const glm::vec3 w(inst.transform * glm::vec4(corner, 1));
      lo = glm::min(lo, w), hi = glm::max(hi, w);
    }
    if (mesh.indices.empty() || std::max(hi.x - lo.x, hi.z - lo.z) <= chunkSize) {
      out.instances.push_back({uint32_t(out.meshes.size()), inst.transform});
      out.meshes.push_back(mesh);
      continue;
    }
    const glm::mat3 normalMatrix = glm::transpose(glm::inverse(glm::mat3(inst.transform)));
    std::vector<Vertex> world(mesh.vertices.size());
    for (size_t v = 0; v < world.size(); ++v) {
      world[v] = mesh.vertices[v];
      world[v].position = glm::vec3(inst.transform * glm::vec4(mesh.vertices[v].position, 1));
      world[v].normal = normalMatrix * mesh.vertices[v].normal;
    }
    std::map<std::pair<int64_t, int64_t>, std::vector<uint32_t>> columns;  // column -> its triangles' first index
    for (uint32_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
      const glm::vec3 centroid = (world[mesh.indices[t]].position + world[mesh.indices[t + 1]].position +
                                  world[mesh.indices[t + 2]].position) / 3.0f;
      columns[{int64_t(std::floor(centroid.x / chunkSize)), int64_t(std::floor(centroid.z / chunkSize))}].push_back(t);
    }
    std::vector<uint32_t> slot(world.size(), UINT32_MAX);  // source vertex -> the chunk's, reset per chunk
    for (const auto& [column, triangles] : columns) {
      Mesh chunk;
      chunk.name = mesh.name + " (bake chunk)";
      chunk.material = mesh.material;
      chunk.boundsMin = glm::vec3(std::numeric_limits<float>::max());
      chunk.boundsMax = glm::vec3(-std::numeric_limits<float>::max());
      for (uint32_t t : triangles)
        for (uint32_t k = 0; k < 3; ++k) {
          const uint32_t v = mesh.indices[t + k];
          if (slot[v] == UINT32_MAX) {
            slot[v] = uint32_t(chunk.vertices.size());
            chunk.vertices.push_back(world[v]);
            chunk.boundsMin = glm::min(chunk.boundsMin, world[v].position);
            chunk.boundsMax = glm::max(chunk.boundsMax, world[v].position);
          }
          chunk.indices.push_back(slot[v]);
        }
      for (uint32_t t : triangles)
        for (uint32_t k = 0; k < 3; ++k) slot[mesh.indices[t + k]] = UINT32_MAX;
      out.instances.push_back({uint32_t(out.meshes.size()), glm::mat4(1)});
      out.meshes.push_back(std::move(chunk));
    }
  }
  return out;
}

}  // namespace

ProbeFile bakeProbes(rhi::Device& device, const Scene& scene, const ProbeLayout& layout, const BakeSettings& settings) {
  if (settings.shards == 0 || settings.shard >= settings.shards)
    throw Error("bake: shard " + std::to_string(settings.shard) + " of " + std::to_string(settings.shards) +
                " is not a shard (i/N with 0 <= i < N)");
  if (settings.faceSize < 4 || settings.faceSize > 128)
    throw Error("bake: cube face size " + std::to_string(settings.faceSize) + " is outside [4, 128]");
  if (!(settings.farPlane > 1 && settings.farPlane <= 200))
    throw Error("bake: far plane " + std::to_string(settings.farPlane) + " m is outside (1, 200]");
  const uint32_t R = settings.faceSize;
  const uint32_t atlasW = kSectorProbes * 6 * R, atlasH = kSectorProbes * R;
  if (atlasW > device.caps().limits.maxTexture2D || settings.shadowSize > device.caps().limits.maxTexture2D)
    throw Error("bake: cube face size " + std::to_string(R) + " or shadow size " + std::to_string(settings.shadowSize) +
                " makes a texture beyond the device's largest (" + std::to_string(device.caps().limits.maxTexture2D) + ")");
  if (settings.basis == Basis::ShL2 && settings.storage == Storage::Rgba8)
    throw Error("bake: SH L2 coefficients need half-float storage (gi.storage = rgba16f), not 8-bit");
  if (settings.bounces < 1 || settings.bounces > 2)
    throw Error("bake: " + std::to_string(settings.bounces) + " bounces (gi.bounces is 1 or 2)");
  // 8-bit normalized storage holds [0, 1]: one bounce of a unit sun stays within it (E <= albedo
  // <= 1, the talk's reason to normalize), two bounces need not (E <= albedo (1 + albedo)).
  if (settings.bounces == 2 && settings.storage == Storage::Rgba8)
    throw Error("bake: two bounces (gi.bounces = 2) can exceed 8-bit normalized storage's [0, 1]: they need half floats (gi.storage = rgba16f)");
  if (settings.sky && settings.storage == Storage::Rgba8)
    throw Error("bake: the sky's light (gi.sky = probes) is HDR and needs half-float storage (gi.storage = rgba16f), not 8-bit");
  if (!device.caps().compute || !device.caps().storageBuffers)
    throw Error("bake: the device lacks compute shaders or storage buffers (the convolution runs in compute)");

  ProbeFile out;
  out.sceneHash = geometryHash(scene);
  out.latitude = scene.latitudeDegrees;
  out.dayOfYear = scene.dayOfYear;
  out.basis = settings.basis;
  out.storage = settings.storage;
  out.sky = settings.sky;
  out.bounces = settings.bounces;
  out.shard = settings.shard, out.shards = settings.shards;
  out.layout = layout;
  const uint32_t sectors = layout.sectorsX * layout.sectorsZ, layers = layout.layers;
  const uint32_t dirs = out.directions(), slots = out.slots();
  if (layout.probeY.size() != layout.probes())
    throw Error("bake: the layout holds " + std::to_string(layout.probeY.size()) + " probe heights for " +
                std::to_string(layout.probes()) + " slots (" + std::to_string(layers) + " layers)");
  out.sectorPresent.assign(sectors, 0);
  out.backFaces.assign(layout.probes(), 0.0f);
  out.irradiance.assign(layout.probes() * slots * dirs * 3, 0.0f);

  // This shard's sectors, and how many probes they hold.
  std::vector<uint32_t> mine;
  uint64_t total = 0;
  for (uint32_t s = 0; s < sectors; ++s) {
    if (s % settings.shards != settings.shard) continue;
    mine.push_back(s);
    out.sectorPresent[s] = 1;
    for (uint32_t layer = 0; layer < layers; ++layer)
      for (uint32_t k = 0; k < kSlots; ++k) total += !std::isnan(layout.probeY[layout.probeAt(s, layer, k)]);
  }
  if (total == 0) {
    if (settings.progress) settings.progress(0, 0);
    return out;
  }

  const SceneOnDevice gpu = uploadScene(device, chunkForBake(scene, kBakeChunk));
  const auto lib = shaders::squall_pass_shaders();
  const rhi::Owned<rhi::Shader> meshVert = loadShader(device, lib, "gbuffer/mesh.vert");
  const rhi::Owned<rhi::Shader> probeFrag = loadShader(device, lib, "gi/gi_probe_gbuffer.frag");
  const rhi::Owned<rhi::Shader> depthVert = loadShader(device, lib, "common/scene_depth.vert");
  const rhi::Owned<rhi::Shader> bakeComp = loadShader(device, lib, "gi/gi_bake.comp");
  const rhi::VertexLayout vertexLayout{
      .buffers = {{.stride = sizeof(Vertex)}},
      .attributes = {{.location = 0, .format = rhi::VertexFormat::Float3, .offset = offsetof(Vertex, position)},
                     {.location = 1, .format = rhi::VertexFormat::Float3, .offset = offsetof(Vertex, normal)},
                     {.location = 2, .format = rhi::VertexFormat::Float2, .offset = offsetof(Vertex, uv)}}};
  const rhi::Owned<rhi::Pipeline> gbuffer{
      device, device.createPipeline(rhi::GraphicsPipelineDesc{
                  .vertex = meshVert,
                  .fragment = probeFrag,
                  .vertexLayout = vertexLayout,
                  .cull = rhi::CullMode::None,  // back faces seen are how a probe inside geometry is found
                  .colorTargets = {{.format = rhi::Format::RGBA16F}, {.format = rhi::Format::RGBA16F}},
                  .depth = {.format = rhi::Format::D32F, .test = true, .write = true, .compare = rhi::CompareOp::Less},
                  .name = "gi bake gbuffer"})};
  // The sun's depth as the shadow module draws it (both faces, slope-scaled bias).
  const rhi::Owned<rhi::Pipeline> depth{device, device.createPipeline(sceneDepthPipeline(depthVert, "gi bake sun depth"))};
  const rhi::Owned<rhi::Pipeline> convolve{device, device.createPipeline(rhi::ComputePipelineDesc{
                                                       .compute = bakeComp, .name = "gi bake convolve"})};
  const uint32_t rt = rhi::kTextureSampled | rhi::kTextureRenderTarget;
  auto texture = [&](rhi::Format f, uint32_t w, uint32_t h, const char* name) {
    return rhi::Owned<rhi::Texture>{device, device.createTexture({.format = f, .width = w, .height = h, .usage = rt, .name = name})};
  };
  const auto albedo = texture(rhi::Format::RGBA16F, atlasW, atlasH, "gi bake albedo");
  const auto normal = texture(rhi::Format::RGBA16F, atlasW, atlasH, "gi bake normal");
  const auto atlasDepth = texture(rhi::Format::D32F, atlasW, atlasH, "gi bake depth");
  const auto shadow = texture(rhi::Format::D32F, settings.shadowSize, settings.shadowSize, "gi bake sun shadow");
  const rhi::Owned<rhi::Sampler> point{device, device.createSampler({.addressU = rhi::AddressMode::ClampToEdge,
                                                                     .addressV = rhi::AddressMode::ClampToEdge,
                                                                     .name = "gi bake point"})};
  const rhi::Owned<rhi::Sampler> linear{device, device.createSampler({.minFilter = rhi::Filter::Linear,
                                                                      .magFilter = rhi::Filter::Linear,
                                                                      .mipFilter = rhi::Filter::Linear,
                                                                      .name = "gi bake material"})};
  const rhi::Owned<rhi::Sampler> compare{device, device.createSampler({.minFilter = rhi::Filter::Linear,
                                                                       .magFilter = rhi::Filter::Linear,
                                                                       .addressU = rhi::AddressMode::ClampToEdge,
                                                                       .addressV = rhi::AddressMode::ClampToEdge,
                                                                       .compare = true,
                                                                       .compareOp = rhi::CompareOp::LessEqual,
                                                                       .name = "gi bake shadow compare"})};
  // One batch of 16 x 16 probe slots per sector and layer, its results at batch x perBatch.
  const uint64_t perBatch = uint64_t(kSlots) * slots * kValues, batches = mine.size() * layers;
  const rhi::Owned<rhi::Buffer> results{
      device, device.createBuffer({.size = perBatch * batches * sizeof(float),
                                   .usage = rhi::kBufferStorage,
                                   .name = "gi bake results"})};
  std::vector<rhi::Owned<rhi::Buffer>> probeBuffers;  // one per sector: alive until the bake ends
  {
    rhi::CommandList clear = device.commands("gi bake clear");
    clear.fillBuffer(results, 0, perBatch * batches * sizeof(float), 0);
    device.submit(std::move(clear));
  }

  const glm::mat4 proj = faceProjection(settings.farPlane);
  BakeUniforms u{};
  u.depth = glm::vec4(kNear, settings.farPlane, 0, 0);
  const auto basis = basisDirections(settings.basis);
  for (size_t k = 0; k < basis.size(); ++k) u.basis[k] = glm::vec4(basis[k], 0);
  std::vector<TexelEntry> table(6 * R * R);
  for (uint32_t f = 0; f < 6; ++f) {
    const glm::mat4 inv = glm::inverse(proj * glm::lookAt(glm::vec3(0), kFaces[f].dir, kFaces[f].up));
    for (uint32_t ty = 0; ty < R; ++ty)
      for (uint32_t tx = 0; tx < R; ++tx) {
        // NDC of the texel's centre (row 0 at the top: NDC y = -1, as the face was rendered).
        const double x = (tx + 0.5) / R * 2 - 1, y = (ty + 0.5) / R * 2 - 1, h = 1.0 / R;
        const glm::vec4 far = inv * glm::vec4(float(x), float(y), 1, 1);
        const glm::vec3 w = glm::normalize(glm::vec3(far) / far.w);
        const double dOmega = cornerArea(x - h, y - h) - cornerArea(x - h, y + h) - cornerArea(x + h, y - h) +
                              cornerArea(x + h, y + h);
        TexelEntry& e = table[f * R * R + ty * R + tx];
        e.direction = glm::vec4(w, float(dOmega));
        float weights[9] = {};
        for (size_t k = 0; k < basis.size(); ++k) weights[k] = std::max(glm::dot(w, basis[k]), 0.0f) * float(dOmega);
        if (settings.basis == Basis::ShL2) {
          const std::array<float, 9> y = shL2Basis(w);
          for (int k = 0; k < 9; ++k) weights[k] = y[k] * float(dOmega);
        }
        e.weights0 = glm::vec4(weights[0], weights[1], weights[2], weights[3]);
        e.weights1 = glm::vec4(weights[4], weights[5], weights[6], weights[7]);
        e.weights2 = glm::vec4(weights[8], 0, 0, 1.0f / glm::dot(w, kFaces[f].dir));
      }
  }
  const rhi::Owned<rhi::Buffer> texels{device, device.createBuffer({.size = table.size() * sizeof(TexelEntry),
                                                                    .usage = rhi::kBufferStorage,
                                                                    .name = "gi bake texels"},
                                                                   std::as_bytes(std::span(table)))};
  std::array<SunSky, kHours> suns;
  for (uint32_t h = 0; h < kHours; ++h) suns[h] = sunSky(float(h) * kHourStep, scene.latitudeDegrees, scene.dayOfYear);

  const float sceneLo = scene.boundsMin.y, sceneHi = scene.boundsMax.y;
  uint64_t done = 0, drawCount = 0;
  // SQUALL_GI_BAKE_STATS=1: draws per probe and the device time of each kind of pass, on stderr.
  const bool stats = std::getenv("SQUALL_GI_BAKE_STATS") != nullptr && device.caps().timestamps;
  std::map<std::string, double> passMs;
  std::vector<rhi::SubmitId> submitted;
  rhi::SubmitId previous{};
  uint64_t previousProbes = 0;
  for (uint64_t m = 0; m < batches; ++m) {
    const uint32_t s = mine[m / layers], layer = uint32_t(m % layers);
    std::array<glm::vec4, kSlots> probes{};
    glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
    uint64_t count = 0;
    for (uint32_t k = 0; k < kSlots; ++k) {
      const size_t probe = layout.probeAt(s, layer, k);
      if (std::isnan(layout.probeY[probe])) continue;
      const glm::vec3 p = layout.position(probe);
      probes[k] = glm::vec4(p, 1);
      lo = glm::min(lo, p), hi = glm::max(hi, p);
      ++count;
    }
    if (count == 0) continue;
    probeBuffers.push_back({device, device.createBuffer({.size = sizeof probes, .usage = rhi::kBufferStorage,
                                                         .name = "gi bake probes"},
                                                        rhi::bytesOf(probes))});
    rhi::CommandList cmd = device.commands("gi bake sector " + std::to_string(s) + " layer " + std::to_string(layer),
                                           {.timestamps = stats});
    // 1. The cube maps' G-buffer.
    cmd.beginRenderPass({.name = "gi_bake_gbuffer",
                         .colors = {{.texture = albedo}, {.texture = normal}},
                         .depth = {.texture = atlasDepth, .clear = 1.0f}});
    cmd.setPipeline(gbuffer);
    FrameUniforms fu{};
    std::vector<const GpuDraw*> near;
    for (uint32_t k = 0; k < kSlots; ++k) {
      if (probes[k].w == 0) continue;
      const glm::vec3 p(probes[k]);
      // The talk's "special, simpler path for scene traversal": per probe, the draws within
      // reach of its cube (the far plane's corner, sqrt(3) far) and not smaller than a texel
      // (a bounding sphere under 1 / R of its distance covers less than one texel of a face).
      near.clear();
      for (const GpuDraw& d : gpu.draws) {
        const glm::vec3 c = 0.5f * (d.worldMin + d.worldMax);
        const float r = 0.5f * glm::length(d.worldMax - d.worldMin);
        const float dist = glm::length(c - p);
        if (dist - r > settings.farPlane * 1.7321f || (dist > r && r * float(R) < dist)) continue;
        near.push_back(&d);
      }
      drawCount += near.size();
      for (uint32_t f = 0; f < 6; ++f) {
        cmd.setViewport({.x = float(((k % kSectorProbes) * 6 + f) * R), .y = float((k / kSectorProbes) * R),
                         .width = float(R), .height = float(R)});
        fu.viewProj = proj * glm::lookAt(p, p + kFaces[f].dir, kFaces[f].up);
        cmd.setUniforms("FrameUniforms", fu);
        for (const GpuDraw* dp : near) {
          const GpuDraw& d = *dp;
          if (!inFrustum(fu.viewProj, d.worldMin, d.worldMax)) continue;
          const GpuMaterial& mat = gpu.materials[d.material];
          DrawConstants c = mat.constants;
          c.model = d.transform;
          cmd.pushConstants(c);
          cmd.bindTexture("baseColorTexture", mat.baseColor, linear);
          drawMesh(cmd, gpu.meshes[d.mesh]);
        }
      }
    }
    cmd.endRenderPass();

    // 2. Per hour: the sector's sun shadow map over everything its probes see, then the
    // lighting and convolution.
    const glm::vec3 boxLo(lo.x - settings.farPlane, sceneLo, lo.z - settings.farPlane);
    const glm::vec3 boxHi(hi.x + settings.farPlane, sceneHi, hi.z + settings.farPlane);
    const glm::vec3 centre = 0.5f * (boxLo + boxHi);
    const float radius = 0.5f * glm::length(boxHi - boxLo);
    // Hours with the sun down hold 0 (the buffer was cleared) and dispatch nothing, but for one
    // pass that counts the back faces when no hour has the sun up.
    bool counted = false;
    // gi_bake.comp over the sector's probes for one slot (push constants: gi_bake.comp's BakeConstants).
    const auto convolvePass = [&](const char* name, glm::uvec4 slot) {
      cmd.beginPass(name);
      cmd.setPipeline(convolve);
      cmd.setUniforms("BakeUniforms", u);
      cmd.bindTexture("probeAlbedo", albedo, point);
      cmd.bindTexture("probeNormal", normal, point);
      cmd.bindTexture("probeDepth", atlasDepth, point);
      cmd.bindTexture("sunShadow", shadow, compare);
      cmd.bindBuffer("Probes", probeBuffers.back());
      cmd.bindBuffer("Results", results);
      cmd.bindBuffer("Texels", texels);
      cmd.pushConstants(slot);
      cmd.dispatch(kSlots);
      cmd.endPass();
    };
    for (uint32_t h = 0; h < kHours; ++h) {
      const SunSky& sun = suns[h];
      const bool up = sun.sunDirection.y > 0;
      if (!up && (counted || h + 1 < kHours)) continue;
      u.sunDirection = glm::vec4(sun.sunDirection, up ? 1.0f : 0.0f);
      u.params = glm::vec4(float(R), float(dirs), 1.5f * 2 * radius / float(settings.shadowSize), float(settings.basis));
      const glm::vec3 l = up ? sun.sunDirection : glm::vec3(0, 1, 0);
      const glm::vec3 upv = std::abs(l.y) > 0.99f ? glm::vec3(0, 0, -1) : glm::vec3(0, 1, 0);
      const glm::mat4 view = glm::lookAt(centre + l * (2 * radius), centre, upv);
      u.sunViewProj = glm::orthoRH_ZO(-radius, radius, -radius, radius, radius, 3 * radius) * view;
      // The shader reads no shadow with the sun down, but the binding must hold a written map.
      cmd.beginRenderPass({.name = "gi_bake_sun_shadow", .depth = {.texture = shadow, .clear = 1.0f}});
      if (up) {
        cmd.setPipeline(depth);
        for (const GpuDraw& d : gpu.draws) {
          if (!inFrustum(u.sunViewProj, d.worldMin, d.worldMax)) continue;
          cmd.pushConstants(u.sunViewProj * d.transform);
          drawMesh(cmd, gpu.meshes[d.mesh]);
        }
      }
      cmd.endRenderPass();
      convolvePass("gi_bake_convolve", glm::uvec4(h, uint32_t(m * perBatch), counted ? 0 : 1, slots));
      if (up && settings.bounces == 2) convolvePass("gi_bake_bounce", glm::uvec4(h, uint32_t(m * perBatch), 2, slots));
      counted = true;
    }
    // 3. The sky's two slots (the last hour's uniforms and shadow map stay bound, unread): the sky
    // each probe sees, then its bounce off what the probe sees (lit by the probe's own sky).
    for (uint32_t pass = 0; pass < 2; ++pass)
      for (uint32_t k = kHours; k < slots; ++k)
        convolvePass("gi_bake_sky", glm::uvec4(k, uint32_t(m * perBatch), pass ? 2 : 0, slots));
    const rhi::SubmitId id = device.submit(std::move(cmd));
    if (stats) submitted.push_back(id);
    while (stats && submitted.size() > 2) {  // the device keeps the timings of recent submissions only
      for (const rhi::PassTiming& t : device.timings(submitted.front())) passMs[t.name] += (t.endNs - t.beginNs) * 1e-6;
      submitted.erase(submitted.begin());
    }
    if (previousProbes) {
      device.wait(previous);
      done += previousProbes;
      if (settings.progress) settings.progress(done, total);
    }
    previous = id, previousProbes = count;
  }
  const std::vector<std::byte> bytes = device.readBuffer(results);
  if (stats) {
    for (rhi::SubmitId id : submitted)
      for (const rhi::PassTiming& t : device.timings(id)) passMs[t.name] += (t.endNs - t.beginNs) * 1e-6;
    std::fprintf(stderr, "gi bake: %.1f draws per probe considered;", double(drawCount) / double(std::max<uint64_t>(total, 1)));
    for (const auto& [name, ms] : passMs) std::fprintf(stderr, " %s %.0f ms", name.c_str(), ms);
    std::fprintf(stderr, "\n");
  }
  done += previousProbes;
  if (settings.progress) settings.progress(done, total);

  std::vector<float> values(bytes.size() / sizeof(float));
  std::memcpy(values.data(), bytes.data(), values.size() * sizeof(float));
  for (uint64_t m = 0; m < batches; ++m) {
    for (uint32_t k = 0; k < kSlots; ++k) {
      const size_t cell = layout.probeAt(mine[m / layers], uint32_t(m % layers), k);
      if (std::isnan(layout.probeY[cell])) continue;
      const float* r = &values[m * perBatch + size_t(k) * slots * kValues];
      const float back = r[kValues - 1] / (4 * 3.14159265358979f);  // of the whole sphere's solid angle
      out.backFaces[cell] = back;
      if (back > 0.5f) {  // inside geometry: left out
        out.layout.probeY[cell] = std::numeric_limits<float>::quiet_NaN();
        ++out.layout.inside;
        continue;
      }
      for (uint32_t h = 0; h < slots; ++h)
        for (uint32_t d = 0; d < dirs; ++d)
          for (uint32_t c = 0; c < 3; ++c) {
            const float v = r[h * kValues + d * 3 + c];
            // Irradiance is not negative (rounding can make it so); SH coefficients may be.
            out.irradiance[out.index(cell, h, d) + c] =
                quantize(settings.storage, settings.basis == Basis::ShL2 && d > 0 ? v : std::max(v, 0.0f));
          }
    }
  }
  return out;
}

}  // namespace squall::techniques::gi
