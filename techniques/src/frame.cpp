// The Renderer: uploads the scene, creates the pipelines, and each frame builds the pass graph
// from the scene and the tier, compiles it against a pool of render targets kept across frames,
// and records it.
#include <squall/shaders.h>
#include <squall/techniques/frame.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/matrix.hpp>
#include <optional>

#include "passes/frame_context.h"

SQUALL_DECLARE_SHADER_LIBRARY(squall_pass_shaders)

namespace squall::techniques {

using namespace passes;

struct Renderer::Impl {
  FrameContext ctx;
  ResourcePool pool;
  Camera camera;
  glm::vec3 boundsMin{0}, boundsMax{0};
  std::unique_ptr<rain::RainSimulation> rain;  // only for a rainy scene on a device that can
  glm::mat4 view{1};
  float fovY = 1, aspect = 1;
  std::vector<rhi::Shader> shaders;
  rhi::Texture output;
  std::optional<FrameGraph> graph;
  GraphTexture radiance;  // of the last frame
  uint64_t sceneBytes = 0;

  Impl(rhi::Device& device, RenderSize size) : ctx{.device = device, .size = size}, pool(device) {}
  // A pass shader from squall_pass_shaders, kept to be destroyed with the renderer.
  rhi::Shader shader(const char* name) {
    shaders.push_back(ctx.device.createShader(shaders::find(shaders::squall_pass_shaders(), name).spirv(), name));
    return shaders.back();
  }
  // Destroys whatever was made, also when the Renderer's constructor stopped half way (an
  // error after the scene was uploaded leaves nothing behind on the device).
  ~Impl() {
    rhi::Device& d = ctx.device;
    graph.reset();
    rain.reset();
    auto destroy = [&](auto handle) {
      if (handle) d.destroy(handle);
    };
    for (auto& m : ctx.meshes) destroy(m.vertices), destroy(m.indices);
    for (auto t : ctx.textures) destroy(t);
    for (auto t : {ctx.white, ctx.noShadow, output}) destroy(t);
    for (auto p : {ctx.gbuffer, ctx.shadow, ctx.depthDownsample, ctx.lighting, ctx.upsample, ctx.tonemap,
                   ctx.rainGeometry, ctx.rainInstanced})
      destroy(p);
    destroy(ctx.rainQuadIndices);
    for (auto sh : shaders) destroy(sh);
    for (auto sm : {ctx.materialSampler, ctx.pointClamp, ctx.shadowCompare}) destroy(sm);
  }
};

namespace {

Settings readSettings(const ResolvedTier& tier) {
  Settings s;
  s.shadowSize = uint32_t(tier.getInt("shadow", "size"));
  s.cascades = uint32_t(tier.getInt("shadow", "cascades"));
  s.shadowDistance = float(tier.getFloat("shadow", "distance"));
  s.pcf = tier.getEnum("shadow", "filter") == "pcf";
  s.pcfTaps = uint32_t(tier.getInt("shadow", "pcf_taps"));
  s.halfLighting = tier.getEnum("lighting", "resolution") == "half";
  s.reinhard = tier.getEnum("tonemap", "operator") == "reinhard";
  s.exposureBias = std::exp2(float(tier.getFloat("output", "exposure")));  // the tier gives stops
  return s;
}

// Box-filtered mip chain of an RGBA8 image (in the encoded space: a small error for sRGB that
// the texture's own filtering makes anyway).
std::vector<std::vector<uint8_t>> mipChain(const SceneTexture& t) {
  std::vector<std::vector<uint8_t>> mips{t.rgba8};
  uint32_t w = t.width, h = t.height;
  while (w > 1 || h > 1) {
    const uint32_t nw = std::max(1u, w / 2), nh = std::max(1u, h / 2);
    const auto& src = mips.back();
    std::vector<uint8_t> dst(size_t(nw) * nh * 4);
    for (uint32_t y = 0; y < nh; ++y)
      for (uint32_t x = 0; x < nw; ++x)
        for (uint32_t c = 0; c < 4; ++c) {
          uint32_t sum = 0;
          for (uint32_t j = 0; j < 2; ++j)
            for (uint32_t i = 0; i < 2; ++i) {
              const uint32_t sx = std::min(w - 1, 2 * x + i), sy = std::min(h - 1, 2 * y + j);
              sum += src[(size_t(sy) * w + sx) * 4 + c];
            }
          dst[(size_t(y) * nw + x) * 4 + c] = uint8_t((sum + 2) / 4);
        }
    mips.push_back(std::move(dst));
    w = nw;
    h = nh;
  }
  return mips;
}

void checkSize(const rhi::Device& device, RenderSize size) {
  const uint32_t limit = device.caps().limits.maxTexture2D;
  if (size.width == 0 || size.height == 0)
    throw Error("render size " + std::to_string(size.width) + "x" + std::to_string(size.height) + " has a zero side");
  if (size.width > limit || size.height > limit)
    throw Error("render size " + std::to_string(size.width) + "x" + std::to_string(size.height) +
                " is beyond the device's largest 2D texture (" + std::to_string(limit) + ")");
}

void uploadScene(Renderer::Impl& impl, const Scene& scene) {
  FrameContext& ctx = impl.ctx;
  rhi::Device& device = ctx.device;
  for (const Mesh& m : scene.meshes) {
    if (m.indices.empty()) {
      ctx.meshes.push_back({});
      continue;
    }
    GpuMesh g;
    g.vertices = device.createBuffer({.size = m.vertices.size() * sizeof(Vertex),
                                      .usage = rhi::kBufferVertex,
                                      .name = "mesh " + m.name + " vertices"},
                                     rhi::bytesOf(m.vertices));
    g.indices = device.createBuffer({.size = m.indices.size() * sizeof(uint32_t),
                                     .usage = rhi::kBufferIndex,
                                     .name = "mesh " + m.name + " indices"},
                                    rhi::bytesOf(m.indices));
    g.indexCount = uint32_t(m.indices.size());
    impl.sceneBytes += m.vertices.size() * sizeof(Vertex) + m.indices.size() * sizeof(uint32_t);
    ctx.meshes.push_back(g);
  }
  for (const SceneTexture& t : scene.textures) {
    const auto mips = mipChain(t);
    const rhi::TextureDesc desc{.format = t.srgb ? rhi::Format::RGBA8Srgb : rhi::Format::RGBA8Unorm,
                                .width = t.width,
                                .height = t.height,
                                .mips = uint32_t(mips.size()),
                                .usage = rhi::kTextureSampled,
                                .name = "texture " + t.name};
    const rhi::Texture tex = device.createTexture(desc);
    for (uint32_t m = 0; m < mips.size(); ++m) {
      device.writeTexture(tex, std::as_bytes(std::span(mips[m])), {.mip = m});
      impl.sceneBytes += mips[m].size();
    }
    ctx.textures.push_back(tex);
  }
  const uint32_t white = 0xffffffffu;
  ctx.white = device.createTexture({.format = rhi::Format::RGBA8Unorm, .name = "white"});
  device.writeTexture(ctx.white, rhi::bytesOf(white));
  ctx.noShadow = device.createTexture({.type = rhi::TextureType::Tex2DArray,
                                       .format = rhi::Format::D32F,
                                       .usage = rhi::kTextureSampled | rhi::kTextureRenderTarget,
                                       .name = "no shadow"});
  const float one = 1.0f;
  device.writeTexture(ctx.noShadow, rhi::bytesOf(one));

  auto texture = [&](int32_t index, const std::string& material) {
    if (index < 0) return ctx.white;
    if (size_t(index) >= ctx.textures.size())
      throw Error("scene \"" + scene.name + "\": material \"" + material + "\" names texture " + std::to_string(index) +
                  " of " + std::to_string(ctx.textures.size()));
    return ctx.textures[index];
  };
  for (const Material& m : scene.materials) {
    GpuMaterial g;
    g.constants.baseColor = m.baseColor;
    g.constants.material = glm::vec4(m.roughness, m.metallic, m.water ? 1.0f : 0.0f, 0);
    g.baseColor = texture(m.baseColorTexture, m.name);
    g.metallicRoughness = texture(m.metallicRoughnessTexture, m.name);
    ctx.materials.push_back(g);
  }
  for (const Instance& inst : scene.instances) {
    if (inst.mesh >= scene.meshes.size())
      throw Error("scene \"" + scene.name + "\": an instance names mesh " + std::to_string(inst.mesh) + " of " +
                  std::to_string(scene.meshes.size()));
    const Mesh& m = scene.meshes[inst.mesh];
    if (m.indices.empty()) continue;
    if (m.material >= ctx.materials.size())
      throw Error("scene \"" + scene.name + "\": mesh \"" + m.name + "\" names material " + std::to_string(m.material) +
                  " of " + std::to_string(ctx.materials.size()));
    GpuDraw d{.mesh = inst.mesh,
              .material = m.material,
              .transform = inst.transform,
              .worldMin = glm::vec3(INFINITY),
              .worldMax = glm::vec3(-INFINITY)};
    for (int c = 0; c < 8; ++c) {
      const glm::vec3 corner((c & 1) ? m.boundsMax.x : m.boundsMin.x, (c & 2) ? m.boundsMax.y : m.boundsMin.y,
                             (c & 4) ? m.boundsMax.z : m.boundsMin.z);
      const glm::vec3 w = glm::vec3(inst.transform * glm::vec4(corner, 1));
      d.worldMin = glm::min(d.worldMin, w);
      d.worldMax = glm::max(d.worldMax, w);
    }
    ctx.draws.push_back(d);
  }
}

void createPipelines(Renderer::Impl& impl) {
  FrameContext& ctx = impl.ctx;
  rhi::Device& device = ctx.device;
  auto shader = [&](const char* name) { return impl.shader(name); };
  const rhi::VertexLayout meshLayout{
      .buffers = {{.stride = sizeof(Vertex)}},
      .attributes = {{.location = 0, .format = rhi::VertexFormat::Float3, .offset = offsetof(Vertex, position)},
                     {.location = 1, .format = rhi::VertexFormat::Float3, .offset = offsetof(Vertex, normal)},
                     {.location = 2, .format = rhi::VertexFormat::Float2, .offset = offsetof(Vertex, uv)}}};
  const rhi::Shader fullscreen = shader("fullscreen.vert");
  ctx.gbuffer = device.createPipeline(rhi::GraphicsPipelineDesc{
      .vertex = shader("mesh.vert"),
      .fragment = shader("gbuffer.frag"),
      .vertexLayout = meshLayout,
      .cull = rhi::CullMode::Back,
      .colorTargets = {{.format = rhi::Format::RGBA8Srgb}, {.format = rhi::Format::RGBA16F}},
      .depth = {.format = rhi::Format::D32F, .test = true, .write = true, .compare = rhi::CompareOp::Less},
      .name = "gbuffer"});
  // Shadows: both faces (thin geometry such as fronds and awnings casts from either side), a
  // slope-scaled bias; the lighting pass adds a normal offset.
  ctx.shadow = device.createPipeline(
      rhi::GraphicsPipelineDesc{.vertex = shader("shadow.vert"),
                                .vertexLayout = {.buffers = {{.stride = sizeof(Vertex)}},
                                                 .attributes = {{.location = 0, .format = rhi::VertexFormat::Float3}}},
                                .depth = {.format = rhi::Format::D32F,
                                          .test = true,
                                          .write = true,
                                          .compare = rhi::CompareOp::Less,
                                          .biasSlope = 1.5f},
                                .name = "shadow"});
  auto screen = [&](const char* frag, rhi::Format format, const char* name) {
    return device.createPipeline(rhi::GraphicsPipelineDesc{
        .vertex = fullscreen, .fragment = shader(frag), .colorTargets = {{.format = format}}, .name = name});
  };
  ctx.depthDownsample = screen("depth_downsample.frag", rhi::Format::R32F, "depth_downsample");
  ctx.lighting = screen("lighting.frag", rhi::Format::RGBA16F, "lighting");
  ctx.upsample = screen("upsample.frag", rhi::Format::RGBA16F, "upsample");
  ctx.tonemap = screen("tonemap.frag", rhi::Format::RGBA8Srgb, "tonemap");

  ctx.materialSampler = device.createSampler({.minFilter = rhi::Filter::Linear,
                                              .magFilter = rhi::Filter::Linear,
                                              .mipFilter = rhi::Filter::Linear,
                                              .name = "material"});
  ctx.pointClamp = device.createSampler({.addressU = rhi::AddressMode::ClampToEdge,
                                         .addressV = rhi::AddressMode::ClampToEdge,
                                         .addressW = rhi::AddressMode::ClampToEdge,
                                         .name = "point clamp"});
  ctx.shadowCompare = device.createSampler({.minFilter = rhi::Filter::Linear,
                                            .magFilter = rhi::Filter::Linear,
                                            .addressU = rhi::AddressMode::ClampToEdge,
                                            .addressV = rhi::AddressMode::ClampToEdge,
                                            .addressW = rhi::AddressMode::ClampToEdge,
                                            .compare = true,
                                            .compareOp = rhi::CompareOp::LessEqual,
                                            .name = "shadow compare"});
}

}  // namespace

Renderer::Renderer(rhi::Device& device, const Scene& scene, ResolvedTier tier, RenderSize size, RenderOptions options)
    : device_(device),
      tier_(std::move(tier)),
      size_(size),
      options_(options),
      sky_(sunSky(scene.timeOfDay, scene.latitudeDegrees, scene.dayOfYear)) {
  checkSize(device, size);
  impl_ = std::make_unique<Impl>(device, size);
  FrameContext& ctx = impl_->ctx;
  ctx.settings = readSettings(tier_);
  if (ctx.settings.shadowSize > device.caps().limits.maxTexture2D)
    throw Error("shadow.size " + std::to_string(ctx.settings.shadowSize) +
                " is beyond the device's largest 2D texture (" + std::to_string(device.caps().limits.maxTexture2D) +
                ")");
  uploadScene(*impl_, scene);
  createPipelines(*impl_);
  impl_->output = device.createTexture({.format = rhi::Format::RGBA8Srgb,
                                        .width = size.width,
                                        .height = size.height,
                                        .usage = rhi::kTextureSampled | rhi::kTextureRenderTarget,
                                        .name = "output"});

  FrameUniforms& u = ctx.uniforms;
  u.sunDirection = glm::vec4(sky_.sunDirection, 0);
  u.sunIlluminance = glm::vec4(sky_.sunIlluminance, 0);
  u.skyAmbient = glm::vec4(sky_.skyAmbient, 0);
  u.skyZenith = glm::vec4(sky_.skyZenith, 0);
  u.skyHorizon = glm::vec4(sky_.skyHorizon, 0);
  u.outputSize = glm::vec4(size.width, size.height, 1.0f / size.width, 1.0f / size.height);
  ctx.sunUp = sky_.sunLuminance > 0;
  const Settings& s = ctx.settings;
  u.shadowParams = glm::vec4(s.cascades, s.pcfTaps, s.pcf ? 1 : 0, ctx.sunUp ? 1 : 0);
  // Exposure: a grey card lying in this hour's light maps to mid-grey (times the tier's bias);
  // the floor keeps night dark rather than lifting it to day.
  const float horizontalIlluminance =
      sky_.sunLuminance * std::max(sky_.sunDirection.y, 0.0f) + 3.14159265f * sky_.skyLuminance;
  u.toneParams = glm::vec4(s.exposureBias * 3.14159265f / std::max(horizontalIlluminance, 0.15f), s.reinhard ? 1 : 0,
                           scene.weather.wetness, 0);
  impl_->boundsMin = scene.boundsMin;
  impl_->boundsMax = scene.boundsMax;
  setCamera(scene.camera);
  if (scene.weather.rain > 0) createRain(scene.weather);
}

void Renderer::createRain(const Weather& weather) {
  FrameContext& ctx = impl_->ctx;
  const rhi::Capabilities& caps = device_.caps();
  if (!caps.compute || !caps.storageBuffers) {
    notes_.push_back(std::string("rain: the device lacks ") + (caps.compute ? "storage buffers" : "compute") +
                     ", so the rain is not simulated or drawn");
    return;
  }
  const int64_t maxDrops = tier_.getInt("rain", "max_drops");
  rain::RainSettings rs;
  rs.drops = uint32_t(std::llround(double(maxDrops) * weather.rain));
  rs.bounceCapacity = std::max(rs.drops / 8, 9u);
  rs.dropMinMm = weather.dropDiameterMinMm;
  rs.dropMaxMm = weather.dropDiameterMaxMm;
  rs.intensity = weather.rain;
  rs.wind = weather.wind;
  if (rs.drops < 9) {
    notes_.push_back("rain: rain.max_drops x weather.rain = " + std::to_string(rs.drops) +
                     " drops, fewer than one per cluster: no rain is simulated");
    return;
  }
  impl_->rain = std::make_unique<rain::RainSimulation>(device_, rs, impl_->camera.position);
  auto shader = [&](const char* name) { return impl_->shader(name); };
  const rhi::ColorTargetState target{.format = rhi::Format::RGBA16F,
                                     .blend = {.enabled = true,
                                               .srcColor = rhi::BlendFactor::SrcAlpha,
                                               .dstColor = rhi::BlendFactor::OneMinusSrcAlpha,
                                               .srcAlpha = rhi::BlendFactor::Zero,
                                               .dstAlpha = rhi::BlendFactor::One}};
  const rhi::DepthState depth{.format = rhi::Format::D32F, .test = true, .write = false, .compare = rhi::CompareOp::Less};
  const std::string& draw = tier_.getEnum("rain", "draw");
  if (draw == "geometry-shader") {
    ctx.rainGeometry = device_.createPipeline(rhi::GraphicsPipelineDesc{
        .vertex = shader("rain_points.vert"),
        .geometry = shader("rain_streak.geom"),
        .fragment = shader("rain.frag"),
        .vertexLayout = {.buffers = {{.stride = sizeof(rain::Drop)}},
                         .attributes = {{.location = 0, .format = rhi::VertexFormat::Float4, .offset = 0},
                                        {.location = 1, .format = rhi::VertexFormat::Float4, .offset = 16}}},
        .topology = rhi::Topology::Points,
        .colorTargets = {target},
        .depth = depth,
        .name = "rain (geometry shader)"});
  } else {
    ctx.rainInstanced = device_.createPipeline(rhi::GraphicsPipelineDesc{.vertex = shader("rain_instanced.vert"),
                                                                         .fragment = shader("rain.frag"),
                                                                         .colorTargets = {target},
                                                                         .depth = depth,
                                                                         .name = "rain (manual instancing)"});
    const uint32_t quads = std::max(impl_->rain->dropCount(), rs.bounceCapacity);
    std::vector<uint32_t> indices(size_t(quads) * 6);
    for (uint32_t q = 0; q < quads; ++q) {
      const uint32_t v = 4 * q, corner[6] = {0, 1, 2, 2, 1, 3};
      for (int i = 0; i < 6; ++i) indices[6 * size_t(q) + i] = v + corner[i];
    }
    ctx.rainQuadIndices = device_.createBuffer(
        {.size = indices.size() * sizeof(uint32_t), .usage = rhi::kBufferIndex, .name = "rain quad indices"},
        rhi::bytesOf(indices));
  }
}

void Renderer::setCamera(const Camera& cam) {
  FrameContext& ctx = impl_->ctx;
  if (!(cam.nearPlane > 0 && cam.farPlane > cam.nearPlane))
    throw Error("camera near " + std::to_string(cam.nearPlane) + " and far " + std::to_string(cam.farPlane) +
                " do not make a depth range");
  if (!(cam.fovYDegrees > 0 && cam.fovYDegrees < 180))
    throw Error("camera field of view " + std::to_string(cam.fovYDegrees) + " is outside (0, 180) degrees");
  const glm::vec3 forward = glm::normalize(cam.target - cam.position);
  if (!std::isfinite(forward.x + forward.y + forward.z)) throw Error("the camera's position and target coincide");
  impl_->camera = cam;
  impl_->aspect = float(size_.width) / float(size_.height);
  impl_->fovY = glm::radians(cam.fovYDegrees);
  // Straight up or down, +y cannot be the up vector: take north.
  const glm::vec3 up = std::abs(forward.y) > 0.999f ? glm::vec3(0, 0, -1) : glm::vec3(0, 1, 0);
  impl_->view = glm::lookAt(cam.position, cam.target, up);
  glm::mat4 proj = glm::perspectiveRH_ZO(impl_->fovY, impl_->aspect, cam.nearPlane, cam.farPlane);
  proj[1][1] = -proj[1][1];  // NDC y = -1 is the top row (the rhi's convention)
  FrameUniforms& u = ctx.uniforms;
  u.viewProj = proj * impl_->view;
  u.invViewProj = glm::inverse(u.viewProj);
  u.cameraPosition = glm::vec4(cam.position, 1);
  u.cameraForward = glm::vec4(forward, 0);
  u.depthParams = glm::vec4(cam.nearPlane, cam.farPlane, 0, 0);
  ctx.pixelAngle = 2 * std::tan(impl_->fovY / 2) / float(size_.height);
  if (ctx.sunUp)
    fitCascades(ctx, impl_->view, impl_->fovY, impl_->aspect, cam.nearPlane, impl_->boundsMin, impl_->boundsMax);
}

Renderer::~Renderer() = default;

void Renderer::render(float dt, bool timestamps) {
  if (!(dt >= 0 && std::isfinite(dt))) throw Error("render: time step " + std::to_string(dt) + " s is not a duration");
  Impl& impl = *impl_;
  FrameContext& ctx = impl.ctx;
  impl.graph.emplace();
  FrameGraph& graph = *impl.graph;
  const GraphTexture output = graph.importTexture("output", impl.output, device_.desc(impl.output));
  graph.output(output);

  rain::RainSimulation* rainSim = impl.rain.get();
  rain::RainGraph rg;
  if (rainSim) {
    // The rain map covers the 3x3 clusters from above: from the highest geometry (a roof above
    // the spawn height still shelters what is under it) down to the kill depth.
    const rain::RainSettings& rs = rainSim->settings();
    const glm::vec3 cam = impl.camera.position;
    const glm::vec2 centre = (glm::floor(glm::vec2(cam.x, cam.z) / rs.clusterSize) + 0.5f) * rs.clusterSize;
    const float top = cam.y + rs.spawnHeight + 1, bottom = cam.y - rs.killDepth - 1;
    const float half = 1.5f * rs.clusterSize;
    const glm::mat4 view = glm::lookAt(glm::vec3(centre.x, top, centre.y), glm::vec3(centre.x, top - 1, centre.y),
                                       glm::vec3(0, 0, -1));
    const float nearPlane = std::min(0.0f, top - impl.boundsMax.y - 1);
    ctx.rainMapViewProj = glm::orthoRH_ZO(-half, half, -half, half, nearPlane, top - bottom) * view;
    rainSim->beginFrame(ctx.uniforms.viewProj, cam, impl.camera.nearPlane, impl.camera.farPlane,
                        {size_.width, size_.height}, ctx.rainMapViewProj, dt);
    rg = rainSim->import(graph);
    rainSim->addSimulation(graph, rg, addRainMapPass(graph, ctx));
  }
  const GraphTexture shadowMap = ctx.sunUp ? addShadowPass(graph, ctx) : GraphTexture{};
  const GBuffer g = addGBufferPass(graph, ctx);
  if (rainSim) rainSim->addCollision(graph, rg, g.depth);
  GraphTexture radiance;
  if (ctx.settings.halfLighting) {
    const GraphTexture halfDepth = addDepthDownsamplePass(graph, ctx, g.depth);
    const GraphTexture halfRadiance = addLightingPass(graph, ctx, g, shadowMap, true);
    radiance = addUpsamplePass(graph, ctx, "lighting_upsample", halfRadiance, halfDepth, g.depth);
  } else {
    radiance = addLightingPass(graph, ctx, g, shadowMap, false);
  }
  if (rainSim) addRainDrawPass(graph, ctx, *rainSim, rg, radiance, g.depth);
  addTonemapPass(graph, ctx, radiance, output);
  if (options_.keepRadiance) graph.output(radiance);
  impl.radiance = radiance;

  graph.compile(impl.pool);
  rhi::CommandList cmd = device_.commands("frame", {.timestamps = timestamps});
  graph.execute(cmd);
  const rhi::SubmitId id = device_.submit(std::move(cmd));
  device_.wait(id);

  timings_.clear();
  if (timestamps) {
    // Render passes are named "pass" or "pass/part": sum the parts per graph pass.
    for (const rhi::PassTiming& t : device_.timings(id)) {
      const std::string pass = t.name.substr(0, t.name.find('/'));
      auto it = std::find_if(timings_.begin(), timings_.end(), [&](const PassTime& p) { return p.pass == pass; });
      if (it == timings_.end()) it = timings_.insert(timings_.end(), {pass, 0});
      it->ns += double(t.endNs - t.beginNs);
    }
  }
}

rhi::ImageData Renderer::readOutput() { return device_.readTexture(impl_->output); }

rhi::ImageData Renderer::readRadiance() {
  if (!options_.keepRadiance) throw Error("readRadiance: the renderer was made without RenderOptions::keepRadiance");
  if (!impl_->graph) throw Error("readRadiance: no frame has been rendered");
  return device_.readTexture(impl_->graph->physical(impl_->radiance));
}

const FrameGraph& Renderer::graph() const {
  if (!impl_->graph) throw Error("Renderer::graph: no frame has been rendered");
  return *impl_->graph;
}

uint64_t Renderer::sceneBytes() const { return impl_->sceneBytes; }

const rain::RainSimulation* Renderer::rain() const { return impl_->rain.get(); }

uint32_t Renderer::rainClustersDrawn() const { return impl_->ctx.rainClustersDrawn; }

uint32_t Renderer::rainDrops() const { return impl_->rain ? impl_->rain->dropCount() : 0; }

uint64_t Renderer::rainBytes() const {
  if (!impl_->rain) return 0;
  const rhi::Buffer indices = impl_->ctx.rainQuadIndices;
  return impl_->rain->bytes() + (indices ? device_.desc(indices).size : 0);
}

}  // namespace squall::techniques
