// The gi module: the runtime of the deferred normalized irradiance probes (gi.h). Reads the
// scene's probe file once (refusing one of another scene, sun path, basis or storage than the
// tier's, or a corrupt one), keeps the 5 x 5 sectors around the camera resident (re-uploaded
// when the camera enters another sector), and each frame adds two passes in the Screen phase:
// "gi_denormalize" (shaders/gi/gi_denormalize.glsl: per resident probe, the hours blended and
// the sun's colour applied, into a few small textures) and "gi" (gi_apply.glsl: per pixel, those
// filtered bilinearly and the basis evaluated), producing "indirect_diffuse".
//
// Reads "gbuffer.normal", "scene.depth"; produces "indirect_diffuse". Not made when the tier
// says gi.method = off, when the scene has no probe file, or when the sun is down and the probes
// hold the sun's bounce alone (there is none; probes with the sky's light, gi.sky = probes,
// still give that).
#include <squall/techniques/gi.h>
#include <squall/techniques/technique.h>

#include <cmath>
#include <cstring>

SQUALL_DECLARE_SHADER_LIBRARY(squall_pass_shaders)

namespace squall::techniques::gi {
namespace {

constexpr uint32_t kWindowSectors = 5;  // the talk: 25 sectors resident around the camera
constexpr uint32_t kWindowProbes = kWindowSectors * kSectorProbes;
constexpr float kNoProbe = -1e30f;

struct GiUniforms {
  glm::vec4 window, hours, params;
  glm::vec4 basis[6];
  glm::vec4 layers;  // gi_uniforms.glsl
};

class Gi final : public Technique {
 public:
  Gi(FrameContext& ctx, ProbeFile file, bool half, float fadeHeight)
      : ctx_(ctx), file_(std::move(file)), half_(half), fadeHeight_(fadeHeight) {
    rhi::Device& device = ctx.device;
    const bool cube = file_.basis == Basis::AmbientCube, sh = file_.basis == Basis::ShL2;
    const std::string apply = std::string("gi/gi_apply_") + (sh ? "sh" : cube ? "cube" : "fc3") +
                              (file_.layout.layers > 1 ? "_layers" : "") + ".frag";
    shader_ = loadShader(device, shaders::squall_pass_shaders(), apply);
    pipeline_ = createScreenPipeline(ctx, shader_, rhi::Format::RGBA16F, "gi");
    denormalizeShader_ = loadShader(device, shaders::squall_pass_shaders(),
                                    sh     ? "gi/gi_denormalize_sh.frag"
                                    : cube ? "gi/gi_denormalize_cube.frag"
                                           : "gi/gi_denormalize_fc3.frag");
    texelsPerColour_ = (file_.directions() + 3) / 4;
    // Layers in height (gi.layers) stack in the window's textures: layer k's 80 rows after layer
    // k - 1's (gi_apply.glsl keeps its filtering within a layer's rows).
    const uint32_t rows = kWindowProbes * file_.layout.layers;
    // The de-normalized window (gi_denormalize.glsl): fc3's R, G, B and presence in 4 textures,
    // the cube's 18 values and presence in 5, SH L2's 27 coefficients and presence in 8.
    const uint32_t targets = sh ? 8 : cube ? 5 : 4;
    rhi::GraphicsPipelineDesc mrt{.vertex = ctx.fullscreen, .fragment = denormalizeShader_, .name = "gi_denormalize"};
    for (uint32_t t = 0; t < targets; ++t) {
      mrt.colorTargets.push_back({.format = rhi::Format::RGBA16F});
      window_.push_back({device, device.createTexture({.format = rhi::Format::RGBA16F,
                                                       .width = kWindowProbes,
                                                       .height = rows,
                                                       .usage = rhi::kTextureSampled | rhi::kTextureRenderTarget,
                                                       .name = "gi.window"})});
    }
    denormalize_ = {device, device.createPipeline(mrt)};
    linearClamp_ = {device, device.createSampler({.minFilter = rhi::Filter::Linear,
                                                  .magFilter = rhi::Filter::Linear,
                                                  .addressU = rhi::AddressMode::ClampToEdge,
                                                  .addressV = rhi::AddressMode::ClampToEdge,
                                                  .name = "gi linear clamp"})};
    const rhi::Format format = file_.storage == Storage::Rgba8 ? rhi::Format::RGBA8Unorm : rhi::Format::RGBA16F;
    data_ = {device, device.createTexture({.type = rhi::TextureType::Tex2DArray,
                                           .format = format,
                                           .width = kWindowProbes * 3 * texelsPerColour_,
                                           .height = rows,
                                           .layers = file_.slots(),
                                           .name = "gi.probes"})};
    heights_ = {device, device.createTexture({.format = rhi::Format::R32F,
                                              .width = kWindowProbes,
                                              .height = rows,
                                              .name = "gi.probe_heights"})};
    const auto dirs = basisDirections(file_.basis);
    for (size_t k = 0; k < dirs.size(); ++k) uniforms_.basis[k] = glm::vec4(dirs[k], 0);
    uniforms_.layers = glm::vec4(float(file_.layout.layers), file_.layout.layerSpacing, float(kWindowProbes), 0);
  }

  void beginFrame() override {
    const ProbeLayout& l = file_.layout;
    const glm::vec3 cam = ctx_.view.camera.position;
    const int sx = int(std::floor((cam.x - l.origin.x) / kSectorSize)), sz = int(std::floor((cam.z - l.origin.z) / kSectorSize));
    const int cornerX = sx - int(kWindowSectors / 2), cornerZ = sz - int(kWindowSectors / 2);
    if (!uploaded_ || cornerX != cornerX_ || cornerZ != cornerZ_) upload(cornerX, cornerZ);
    // The two stored hours around the time of day, wrapping at midnight (21:00 blends to 0:00).
    const float t = ctx_.hour / kHourStep;
    const float base = std::floor(t);
    const uint32_t h0 = uint32_t(base) % kHours, h1 = (h0 + 1) % kHours;
    uniforms_.window = glm::vec4(l.origin.x + cornerX * kSectorSize, 1.0f / kCellSize, l.origin.z + cornerZ * kSectorSize,
                                 float(kWindowProbes));
    uniforms_.hours = glm::vec4(float(h0), float(h1), t - base, fadeHeight_);
    uniforms_.params = glm::vec4(half_ ? 2.0f : 1.0f, file_.sky ? 1.0f : 0.0f, float(texelsPerColour_),
                                 float(file_.directions()));
  }

  void addPasses(Phase phase, FrameGraph& graph, FrameResources& resources) override {
    if (phase != Phase::Screen) return;
    const GraphTexture normal = resources.get(product::kGBufferNormal, "gi");
    const GraphTexture depth = resources.get(product::kSceneDepth, "gi");
    // The de-normalized window, kept by the module, imported so that the graph orders its
    // writer before its reader (and keeps the writer while the reader is scheduled).
    std::vector<GraphTexture> window;
    for (const auto& t : window_) window.push_back(graph.importTexture("gi.window", t, ctx_.device.desc(t)));
    graph.addPass("gi_denormalize", [&](PassBuilder& b) {
      for (GraphTexture t : window) b.write(t);
      return [this](PassContext& p) {
        rhi::RenderPassDesc rp{.name = "gi_denormalize"};
        for (const auto& t : window_) rp.colors.push_back({.texture = t, .load = rhi::LoadOp::DontCare});
        p.cmd.beginRenderPass(rp);
        p.cmd.setPipeline(denormalize_);
        p.cmd.setUniforms("FrameUniforms", ctx_.uniforms);
        p.cmd.setUniforms("GiUniforms", uniforms_);
        p.cmd.bindTexture("probeData", data_, ctx_.pointClamp);
        p.cmd.bindTexture("probeHeight", heights_, ctx_.pointClamp);
        p.cmd.draw(3);
        p.cmd.endRenderPass();
      };
    });
    // The result is the module's own (kept after the frame: keptProduct, what `squall report`
    // compares with the ray-traced bounce), made again when the frame's size changes.
    const uint32_t width = half_ ? (ctx_.size.width + 1) / 2 : ctx_.size.width;
    const uint32_t height = half_ ? (ctx_.size.height + 1) / 2 : ctx_.size.height;
    if (!result_ || ctx_.device.desc(result_).width != width || ctx_.device.desc(result_).height != height)
      result_ = {ctx_.device, ctx_.device.createTexture({.format = rhi::Format::RGBA16F,
                                                         .width = width,
                                                         .height = height,
                                                         .usage = rhi::kTextureSampled | rhi::kTextureRenderTarget,
                                                         .name = "indirect_diffuse"})};
    const GraphTexture out = graph.importTexture("indirect_diffuse", result_, ctx_.device.desc(result_));
    graph.addPass("gi", [&](PassBuilder& b) {
      b.read(normal);
      b.read(depth);
      for (GraphTexture t : window) b.read(t);
      b.write(out);
      return [this, normal, depth, out](PassContext& p) {
        p.cmd.beginRenderPass({.name = "gi", .colors = {{.texture = p.texture(out), .load = rhi::LoadOp::DontCare}}});
        p.cmd.setPipeline(pipeline_);
        p.cmd.setUniforms("FrameUniforms", ctx_.uniforms);
        p.cmd.setUniforms("GiUniforms", uniforms_);
        p.cmd.bindTexture("gbufferNormal", p.texture(normal), ctx_.pointClamp);
        p.cmd.bindTexture("gbufferDepth", p.texture(depth), ctx_.pointClamp);
        for (size_t t = 0; t < window_.size(); ++t)
          p.cmd.bindTexture("giValues" + std::to_string(t), window_[t], linearClamp_);
        p.cmd.draw(3);
        p.cmd.endRenderPass();
      };
    });
    resources.put(product::kIndirectDiffuse, out);
  }

  std::vector<PlannedPass> passes() const override { return {{Phase::Screen, "gi_denormalize"}, {Phase::Screen, "gi"}}; }
  // The resident window's probe data (8 hours, and the sky's 2 slots with gi.sky = probes) and
  // heights, its de-normalized textures, and the result (indirect_diffuse, RGBA16F).
  uint64_t bytes() const override {
    const uint64_t texel = file_.storage == Storage::Rgba8 ? 4 : 8;
    const uint64_t result = result_ ? uint64_t(ctx_.device.desc(result_).width) * ctx_.device.desc(result_).height * 8 : 0;
    return uint64_t(kWindowProbes) * kWindowProbes * file_.layout.layers *
               (file_.slots() * 3 * texelsPerColour_ * texel + 4 + window_.size() * 8) +
           result;
  }
  rhi::Texture keptProduct(std::string_view name) const override {
    return name == product::kIndirectDiffuse ? result_.get() : rhi::Texture{};
  }
  std::vector<std::pair<std::string, uint64_t>> counters() const override {
    return {{"probes", file_.layout.placed + file_.layout.above - file_.layout.inside}, {"resident_probes", resident_}};
  }

 private:
  // The window of sectors [cornerX, cornerX + 5) x [cornerZ, cornerZ + 5) into the textures;
  // sectors outside the grid hold no probes.
  void upload(int cornerX, int cornerZ) {
    const ProbeLayout& l = file_.layout;
    const uint32_t T = texelsPerColour_, dirs = file_.directions(), width = kWindowProbes * 3 * T;
    const bool bytes8 = file_.storage == Storage::Rgba8;
    const uint32_t slots = file_.slots(), rows = kWindowProbes * l.layers;
    std::vector<uint8_t> data(size_t(width) * rows * slots * (bytes8 ? 4 : 8), 0);
    std::vector<float> heights(size_t(kWindowProbes) * rows, kNoProbe);
    resident_ = 0;
    for (uint32_t j = 0; j < rows; ++j)  // row j: layer j / 80, its row j % 80
      for (uint32_t i = 0; i < kWindowProbes; ++i) {
        const int gx = cornerX * int(kSectorProbes) + int(i), gz = cornerZ * int(kSectorProbes) + int(j % kWindowProbes);
        if (gx < 0 || gz < 0 || gx >= int(l.cellsX()) || gz >= int(l.cellsZ())) continue;
        const size_t cell = (j / kWindowProbes) * l.cells() + size_t(gz) * l.cellsX() + uint32_t(gx);
        const float y = l.probeY[cell];
        if (std::isnan(y)) continue;
        heights[size_t(j) * kWindowProbes + i] = y;
        ++resident_;
        for (uint32_t h = 0; h < slots; ++h)
          for (uint32_t c = 0; c < 3; ++c)  // B, G, R
            for (uint32_t d = 0; d < dirs; ++d) {
              const float v = file_.irradiance[file_.index(cell, h, d) + (2 - c)];
              const size_t texel = (size_t(h) * rows + j) * width + (i * 3 + c) * T + d / 4;
              if (bytes8) {
                data[texel * 4 + d % 4] = uint8_t(std::lround(v * 255.0f));
              } else {
                const uint16_t hb = halfFloat(v);
                std::memcpy(&data[texel * 8 + (d % 4) * 2], &hb, 2);
              }
            }
      }
    ctx_.device.writeTexture(data_, std::as_bytes(std::span(data)), {.layerCount = slots});
    ctx_.device.writeTexture(heights_, std::as_bytes(std::span(heights)));
    cornerX_ = cornerX, cornerZ_ = cornerZ, uploaded_ = true;
  }

  FrameContext& ctx_;
  const ProbeFile file_;
  const bool half_;
  const float fadeHeight_;
  uint32_t texelsPerColour_ = 1;
  rhi::Owned<rhi::Shader> shader_, denormalizeShader_;
  rhi::Owned<rhi::Pipeline> pipeline_, denormalize_;
  std::vector<rhi::Owned<rhi::Texture>> window_;  // gi_denormalize's targets (gi_denormalize.glsl)
  rhi::Owned<rhi::Sampler> linearClamp_;
  rhi::Owned<rhi::Texture> data_, heights_, result_;
  GiUniforms uniforms_{};
  bool uploaded_ = false;
  int cornerX_ = 0, cornerZ_ = 0;
  uint64_t resident_ = 0;
};

}  // namespace

BakeSettings bakeSettings(const ResolvedTier& tier) {
  BakeSettings settings;
  settings.faceSize = uint32_t(tier.getInt("gi", "face_size"));
  settings.basis = basisNamed(tier.getEnum("gi", "basis"));
  settings.storage = tier.getEnum("gi", "storage") == "rgba16f" ? Storage::Rgba16F : Storage::Rgba8;
  settings.sky = tier.getEnum("gi", "sky") == "probes";
  settings.bounces = uint32_t(tier.getInt("gi", "bounces"));
  return settings;
}

PlacementSettings placementSettings(const ResolvedTier& tier) {
  PlacementSettings settings;
  settings.layers = uint32_t(tier.getInt("gi", "layers"));
  settings.layerSpacing = float(tier.getFloat("gi", "fade_height"));
  return settings;
}

namespace {

void declareKeys(TierSchema& s) {
  s.addEnum("gi", "method", {{.name = "probes"}, {.name = "off"}},
            "probes: the baked sun bounce of the scene's probe file (squall bake), added to the sky ambient; off: none");
  s.addEnum("gi", "resolution", {{.name = "half"}, {.name = "full"}},
            "resolution of the GI pass; half reads G-buffer texel 2p, as half-resolution lighting does");
  s.addFloat("gi", "fade_height", 0.5, 100, "metres above the probe layer over which the bounce fades out");
  s.addEnum("gi", "basis", {{.name = "fc3"}, {.name = "ambient_cube"}, {.name = "sh_l2"}},
            "what the probes store (squall bake bakes the tier's): Far Cry 3's four vectors, the six of the ambient "
            "cube, or SH L2's nine coefficients (needs gi.storage = rgba16f and 8 colour targets)");
  s.addEnum("gi", "storage", {{.name = "rgba8"}, {.name = "rgba16f"}},
            "probe texels (squall bake): 8-bit normalized irradiance, or half floats");
  s.addInt("gi", "face_size", 4, 128, "cube-map face resolution of the bake (squall bake), texels");
  s.addEnum("gi", "sky", {{.name = "analytic"}, {.name = "probes"}},
            "the sky's diffuse light: analytic, the lighting's unoccluded dome (the probes hold the sun's bounce "
            "alone, as shipped), or probes: baked into them too (squall bake; needs gi.storage = rgba16f), the sky "
            "seen from each probe and its first bounce, so streets and walls get the sky they see");
  s.addInt("gi", "bounces", 1, 2,
           "bounces of the sun's light in the probes (squall bake): 1 as shipped, 2 adds what the probe sees lit by its "
           "own first bounce");
  s.addInt("gi", "layers", 1, int64_t(kMaxLayers),
           "probe layers in height (squall bake): 1 as shipped (2.5D, faded out over gi.fade_height above it); more "
           "stack layers gi.fade_height apart where buildings rise beside open air (multi-storey space), blended by "
           "height, so that upper storeys get the bounce of what they see");
}

// The bake's trade-offs against the Embree reference of the sun's bounce (SweepCompare::
// ProbeIrradiance): the cube faces' resolution (at half floats, so that 8-bit storage does not
// hide it), and 8-bit against half-float storage at the shipped face size.
// The whole technique per pixel (placement, bake, storage, basis, layers, the bilinear blend and
// the height fade) against the sun's bounce traced at each pixel's own surface.
Sweep perPixel(std::string name, std::string description, std::vector<SweepPoint> points, SweepPoint truth) {
  return {.name = std::move(name),
          .description = std::move(description),
          .baseTier = "current-gen",
          .points = std::move(points),
          .truth = std::move(truth),
          .truthNote = "Embree (platforms/truth, bounceReference): the sun's single bounce traced at each pixel's own "
                       "surface about its normal, the whole scene unclipped, 256 cosine-weighted rays per pixel, "
                       "de-normalized by the frame's sun; the truth row is the costliest configuration, measured "
                       "against it like the points",
          .compare = SweepCompare::Reference,
          .passes = {"gi_denormalize", "gi"},
          .backends = {"vulkan", "opengl"},  // the bake needs compute; on cpu it takes minutes per point
          .product = std::string(product::kIndirectDiffuse),
          .reference = "ray-traced sun bounce",
          .relativeError = true,
          .bakeProbes = true};
}

std::vector<Sweep> sweeps() {
  const std::string truth =
      "Embree (platforms/truth): the same triangles, albedos, sun and one bounce, 4096 cosine-weighted rays per "
      "direction at every 4th probe of the camera's sector, at 9:00, 12:00 and 15:00; its own noise is in the "
      "report (reference_noise)";
  return {{.name = "gi.face_size",
           .description = "the bake's cube-map face resolution: error of the stored irradiance, bake time per probe",
           .baseTier = "current-gen",
           .points = {{.label = "8", .sets = {"gi.face_size=8", "gi.storage=rgba16f"}},
                      {.label = "16", .sets = {"gi.face_size=16", "gi.storage=rgba16f"}},
                      {.label = "32", .sets = {"gi.face_size=32", "gi.storage=rgba16f"}}},
           .truth = {.label = "embree"},
           .truthNote = truth,
           .compare = SweepCompare::ProbeIrradiance},
          {.name = "gi.storage",
           .description = "8-bit normalized irradiance (as shipped) against half floats, at 16x16 faces",
           .baseTier = "current-gen",
           .points = {{.label = "rgba8", .sets = {"gi.storage=rgba8"}}, {.label = "rgba16f", .sets = {"gi.storage=rgba16f"}}},
           .truth = {.label = "embree"},
           .truthNote = truth,
           .compare = SweepCompare::ProbeIrradiance},
          {.name = "gi.bounces",
           .description = "the sun's light bounced once (as shipped) or twice (next-gen: what the probe sees lit by "
                          "its own first bounce), against a two-bounce reference, at half floats",
           .baseTier = "current-gen",
           .points = {{.label = "1 (as shipped)", .sets = {"gi.storage=rgba16f"}},
                      {.label = "2 (next-gen)", .sets = {"gi.storage=rgba16f", "gi.bounces=2"}}},
           .truth = {.label = "embree, two bounces", .sets = {"gi.bounces=2"}},
           .truthNote = "Embree (platforms/truth, sunBounce with bounces = 2): the same triangles, albedos and sun, "
                        "the first surfaces lit by the sun and by its bounce traced at them, 4096 cosine-weighted paths "
                        "per direction at every 4th probe of the camera's sector, at 9:00, 12:00 and 15:00",
           .compare = SweepCompare::ProbeIrradiance},
          {.name = "gi.sky",
           .description = "the sky's diffuse light at the probes under noon's sky: the lighting's analytic dome (as "
                          "shipped) against the sky baked into the probes (next-gen), on the six axis normals",
           .baseTier = "current-gen",
           .points = {{.label = "analytic dome (as shipped)", .sets = {"gi.storage=rgba16f"}},
                      {.label = "probes, ambient cube", .sets = {"gi.basis=ambient_cube", "gi.storage=rgba16f", "gi.sky=probes"}},
                      {.label = "probes, SH L2 (next-gen)", .sets = {"gi.basis=sh_l2", "gi.storage=rgba16f", "gi.sky=probes"}}},
           .truth = {.label = "embree", .sets = {"gi.storage=rgba16f", "gi.sky=probes"}},
           .truthNote = "Embree (platforms/truth, skyLight): the same triangles, albedos and sky, the sky seen from "
                        "the probe and its first bounce off the surfaces it sees, each lit by its own traced sky, "
                        "4096 cosine-weighted rays per normal at every 4th probe of the camera's sector",
           .compare = SweepCompare::ProbeIrradiance},
          perPixel("gi.basis",
                   "per pixel, the indirect diffuse of the view against the bounce traced at each pixel: Far Cry 3's four "
                   "vectors, the ambient cube and SH L2 (probes baked by the report)",
                   {{.label = "fc3, rgba8, half (as shipped)", .sets = {}},
                    {.label = "fc3, rgba16f, full", .sets = {"gi.storage=rgba16f", "gi.resolution=full"}},
                    {.label = "ambient_cube, rgba16f, full", .sets = {"gi.basis=ambient_cube", "gi.storage=rgba16f", "gi.resolution=full"}},
                    {.label = "sh_l2, rgba16f, full (next-gen)", .sets = {"gi.basis=sh_l2", "gi.storage=rgba16f", "gi.resolution=full"}}},
                   {.label = "sh_l2, rgba16f, full, 32x32 faces",
                    .sets = {"gi.basis=sh_l2", "gi.storage=rgba16f", "gi.resolution=full", "gi.face_size=32"}}),
          // Layers in height (next-gen), where the per-pixel error of one layer is largest: walls
          // above the fade get no bounce from it.
          perPixel("gi.layers",
                   "per pixel, the indirect diffuse of the view against the bounce traced at each pixel: one layer of "
                   "probes (as shipped) against layers 6 m apart where buildings rise, at SH L2, half floats, full "
                   "resolution (probes baked by the report)",
                   {{.label = "1 layer (as shipped)", .sets = {"gi.basis=sh_l2", "gi.storage=rgba16f", "gi.resolution=full"}},
                    {.label = "3 layers (next-gen)",
                     .sets = {"gi.basis=sh_l2", "gi.storage=rgba16f", "gi.resolution=full", "gi.layers=3"}}},
                   {.label = "4 layers (the costliest, as truth row)",
                    .sets = {"gi.basis=sh_l2", "gi.storage=rgba16f", "gi.resolution=full", "gi.layers=4"}})};
}

std::unique_ptr<Technique> create(FrameContext& ctx, const Scene& scene, std::vector<std::string>& notes) {
  const ResolvedTier& t = ctx.tier;
  if (t.getEnum("gi", "method") == "off" || scene.probeFile.empty()) return nullptr;
  ProbeFile file = readProbeFile(scene.probeFile);
  const std::string name = scene.probeFile.string();
  if (file.sceneHash != geometryHash(scene))
    throw Error(name + ": baked for another scene's geometry than '" + scene.name + "' (bake it again)");
  if (file.latitude != scene.latitudeDegrees || file.dayOfYear != scene.dayOfYear)
    throw Error(name + ": baked for latitude " + std::to_string(file.latitude) + " day " + std::to_string(file.dayOfYear) +
                ", the scene is at latitude " + std::to_string(scene.latitudeDegrees) + " day " +
                std::to_string(scene.dayOfYear));
  if (file.shards != 1) throw Error(name + ": shard " + std::to_string(file.shard) + " of " + std::to_string(file.shards) +
                                    " (merge the shards first: squall bake --merge)");
  const char* fileSky = file.sky ? "probes" : "analytic";
  if (t.getEnum("gi", "basis") != toString(file.basis) || t.getEnum("gi", "storage") != toString(file.storage) ||
      t.getEnum("gi", "sky") != fileSky || t.getInt("gi", "bounces") != int64_t(file.bounces) ||
      t.getInt("gi", "layers") != int64_t(file.layout.layers))
    throw Error(name + ": baked with basis " + toString(file.basis) + ", storage " + toString(file.storage) + ", sky " +
                fileSky + ", gi.bounces = " + std::to_string(file.bounces) + " and gi.layers = " +
                std::to_string(file.layout.layers) + "; the tier asks for " + t.getEnum("gi", "basis") + ", " +
                t.getEnum("gi", "storage") + ", " + t.getEnum("gi", "sky") + ", " + std::to_string(t.getInt("gi", "bounces")) +
                " and " + std::to_string(t.getInt("gi", "layers")) + " (bake it with this tier)");
  if (file.basis == Basis::ShL2 && ctx.device.caps().limits.maxColorTargets < 8)
    throw Error(name + ": SH L2 probes need 8 colour targets; the device has " +
                std::to_string(ctx.device.caps().limits.maxColorTargets) + " (bake with gi.basis = ambient_cube)");
  if (!ctx.sunUp && !file.sky) {
    notes.push_back("gi: the sun is down, so there is no sun bounce to add");
    return nullptr;
  }
  return std::make_unique<Gi>(ctx, std::move(file), t.getEnum("gi", "resolution") == "half",
                              float(t.getFloat("gi", "fade_height")));
}

}  // namespace

TechniqueEntry entry() { return {.name = "gi", .declareKeys = declareKeys, .create = create, .sweeps = sweeps}; }

}  // namespace squall::techniques::gi
