// The fog module (squall/techniques/fog.h): the froxel volume and its passes, the temporal
// history, and the analytic fallback.
#include <squall/techniques/fog.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>
#include <optional>

SQUALL_DECLARE_SHADER_LIBRARY(squall_pass_shaders)

namespace squall::techniques::fog {
namespace {

const char* formatName(rhi::Format f) { return f == rhi::Format::RGBA32F ? "rgba32f" : "rgba16f"; }

// The sample's place in its cell, per frame: the bit-reversed (van der Corput) sequence of 16
// stratified points (k + 0.5) / 16, so that any 2^m consecutive frames cover the cell evenly.
float cellSample(uint32_t frame) {
  uint32_t k = frame % 16, r = 0;
  for (int b = 0; b < 4; ++b) r |= ((k >> b) & 1u) << (3 - b);
  return (float(r) + 0.5f) / 16;
}

// A camera cut: the history is not reprojected across it (and the sample sequence restarts, so
// the frame after a cut is the frame a fresh renderer makes there). Beyond 10 m or 30 degrees in
// one frame nothing of the old volume is worth keeping.
bool cameraCut(const glm::vec3& prevPosition, const glm::vec3& prevForward, const glm::vec3& position,
               const glm::vec3& forward) {
  return glm::distance(prevPosition, position) > 10.0f ||
         glm::dot(prevForward, forward) < std::cos(glm::radians(30.0f));
}

struct Settings {
  bool froxels = true;
  FogGrid grid;
  uint32_t historyFrames = 16;  // while things move; 1: no temporal accumulation (and the sample at the cell's middle)
  rhi::Format format = rhi::Format::RGBA16F;
};

class FogModule final : public Fog {
 public:
  FogModule(FrameContext& ctx, const Settings& s, const Weather& w) : ctx_(ctx), s_(s) {
    rhi::Device& device = ctx.device;
    const FogWeather& f = w.fog;
    // More fog in rain: the spray and mist of the drops (a model of squall's, not measured).
    u_.medium = glm::vec4(f.density * (1 + w.rain), f.height, f.falloff, f.albedo);
    u_.phase = glm::vec4(f.anisotropy, f.noise, 0, 1.0f / 8);  // noise cells of 8 m
    u_.wind = glm::vec4(w.wind, 0, 0);
    const FogGrid& g = s.grid;
    u_.grid = glm::vec4(g.width, g.height, g.slices, g.range);
    u_.slicing = glm::vec4(g.distribution, 1 / g.distribution, 0.5f, 0);
    auto shader = [&](const std::string& name) {
      shaders_.push_back(loadShader(device, shaders::squall_pass_shaders(), name));
      return rhi::Shader(shaders_.back());
    };
    if (!s.froxels) {
      apply_ = createScreenPipeline(ctx, shader("fog/fog_analytic.frag"), rhi::Format::RGBA16F, "fog_analytic");
      return;
    }
    const std::string suffix = std::string("_") + formatName(s.format) + ".comp";
    froxel_ = {device, device.createPipeline(rhi::ComputePipelineDesc{.compute = shader("fog/fog_froxel" + suffix),
                                                                      .name = "fog_froxel"})};
    integrator_.emplace(device, s.format);
    ctx.uniforms.fogParams = glm::vec4(g.slices, g.range, 1 / g.distribution, 0);
    apply_ = createScreenPipeline(ctx, shader("fog/fog_apply.frag"), rhi::Format::RGBA16F, "fog_apply");
    const rhi::TextureDesc volume{.type = rhi::TextureType::Tex3D,
                                  .format = s.format,
                                  .width = g.width,
                                  .height = g.height,
                                  .depth = g.slices,
                                  .usage = rhi::kTextureSampled | rhi::kTextureStorage};
    for (int i = 0; i < 2; ++i) {
      rhi::TextureDesc d = volume;
      d.name = "fog.medium." + std::to_string(i);
      medium_[i] = {device, device.createTexture(d)};
    }
    rhi::TextureDesc d = volume;
    d.name = "fog.integral";
    integral_ = {device, device.createTexture(d)};
    const bool filter = device.caps().format(s.format) & rhi::kFormatFilter;
    const rhi::Filter mode = filter ? rhi::Filter::Linear : rhi::Filter::Nearest;
    linear_ = {device, device.createSampler({.minFilter = mode,
                                             .magFilter = mode,
                                             .addressU = rhi::AddressMode::ClampToEdge,
                                             .addressV = rhi::AddressMode::ClampToEdge,
                                             .addressW = rhi::AddressMode::ClampToEdge,
                                             .name = "fog volume"})};
  }

  void beginFrame() override {
    const glm::vec3 position(ctx_.uniforms.cameraPosition), forward(ctx_.uniforms.cameraForward);
    time_ += ctx_.dt;
    u_.phase.z = float(time_);
    const bool cut =
        !havePrevious_ || cameraCut(glm::vec3(u_.prevCamera), glm::vec3(u_.prevForward), position, forward);
    if (cut) accumulated_ = 0;
    // The history's weight: n / (n + 1), the running mean of the n frames before this one. While
    // the camera and the medium stay still, n grows without bound, so the history converges to
    // the mean of the whole stratified sequence (the cell's integral). When either changes, n is
    // held to historyFrames - 1: an exponential average of that length, which follows the change
    // (an exponential average of the periodic sequence alone would not converge: its newest
    // samples weigh most, an error near the midpoint rule's, tests/fog).
    const bool animated = u_.phase.y > 0 && (u_.wind.x != 0 || u_.wind.y != 0) && ctx_.dt > 0;
    const bool cameraStill = havePrevious_ && ctx_.uniforms.viewProj == u_.prevViewProj;
    u_.wind.z = cameraStill ? 1 : 0;
    if (!cameraStill || animated) accumulated_ = std::min(accumulated_, s_.historyFrames - 1);
    const bool temporal = s_.historyFrames > 1;
    const uint32_t n = temporal ? std::min(accumulated_, 1u << 20) : 0;
    u_.slicing.w = float(n) / float(n + 1);
    u_.slicing.z = temporal ? cellSample(accumulated_) : 0.5f;
    if (cut) {
      u_.prevViewProj = ctx_.uniforms.viewProj;
      u_.prevCamera = glm::vec4(position, 1);
      u_.prevForward = glm::vec4(forward, 0);
    }
    historyFrames_ = n;
  }

  void addPasses(Phase phase, FrameGraph& graph, FrameResources& resources) override {
    if (phase == Phase::Screen && s_.froxels)
      resources.put(product::kFogIntegral, addVolume(graph, resources.find(product::kShadowMap)));
    if (phase != Phase::Composite) return;
    const GraphTexture radiance = resources.get(product::kRadiance, passName());
    const GraphTexture depth = resources.get(product::kSceneDepth, passName());
    const GraphTexture integral = s_.froxels ? resources.get(product::kFogIntegral, passName()) : GraphTexture{};
    resources.put(product::kRadiance, addApply(graph, radiance, depth, integral));
    endFrame();
  }

  std::vector<PlannedPass> passes() const override {
    if (!s_.froxels) return {{Phase::Composite, "fog_analytic"}};
    return {{Phase::Screen, "fog_froxel"}, {Phase::Screen, "fog_integrate"}, {Phase::Composite, "fog_apply"}};
  }

  uint64_t bytes() const override {
    return s_.froxels ? 3 * s_.grid.texels() * rhi::formatInfo(s_.format).bytesPerTexel : 0;
  }
  std::vector<std::pair<std::string, uint64_t>> counters() const override {
    if (!s_.froxels) return {};
    return {{"froxels", s_.grid.texels()}};
  }

  bool froxels() const override { return s_.froxels; }
  const FogGrid& grid() const override { return s_.grid; }
  rhi::Format format() const override { return s_.format; }
  rhi::Texture medium() const override { return s_.froxels ? medium_[current_].get() : rhi::Texture{}; }
  rhi::Texture integral() const override { return integral_.get(); }
  const FogUniforms& uniforms() const override { return frameU_; }
  uint32_t historyFrames() const override { return historyFrames_; }

 private:
  const char* passName() const { return s_.froxels ? "fog_apply" : "fog_analytic"; }

  GraphTexture addVolume(FrameGraph& graph, GraphTexture shadowMap) {
    const uint32_t next = 1 - current_;
    const rhi::Device& device = ctx_.device;
    const GraphTexture history = graph.importTexture("fog.history", medium_[current_], device.desc(medium_[current_]));
    const GraphTexture medium = graph.importTexture("fog.medium", medium_[next], device.desc(medium_[next]));
    const GraphTexture integral = graph.importTexture("fog.integral", integral_, device.desc(integral_));
    graph.addPass("fog_froxel", [&](PassBuilder& b) {
      if (shadowMap) b.read(shadowMap);
      b.read(history);
      b.write(medium);
      return [this, shadowMap, history, medium](PassContext& p) {
        p.cmd.beginPass("fog_froxel");
        p.cmd.setPipeline(froxel_);
        p.cmd.setUniforms("FrameUniforms", ctx_.uniforms);
        p.cmd.setUniforms("FogUniforms", u_);
        p.cmd.bindTexture("shadowMap", shadowMap ? p.texture(shadowMap) : ctx_.noShadow.get(), ctx_.shadowCompare);
        p.cmd.bindTexture("history", p.texture(history), linear_);
        p.cmd.bindStorageTexture("medium", p.texture(medium));
        const FogGrid& g = s_.grid;
        p.cmd.dispatch((g.width + 7) / 8, (g.height + 7) / 8, g.slices);
        p.cmd.endPass();
      };
    });
    graph.addPass("fog_integrate", [&](PassBuilder& b) {
      b.read(medium);
      b.write(integral);
      return [this, medium, integral](PassContext& p) {
        p.cmd.beginPass("fog_integrate");
        integrator_->record(p.cmd, ctx_.uniforms, u_, p.texture(medium), p.texture(integral));
        p.cmd.endPass();
      };
    });
    current_ = next;
    return integral;
  }

  GraphTexture addApply(FrameGraph& graph, GraphTexture radiance, GraphTexture depth, GraphTexture integral) {
    GraphTexture out;
    graph.addPass(passName(), [&](PassBuilder& b) {
      b.read(radiance);
      b.read(depth);
      if (integral) b.read(integral);
      out = b.create({.format = rhi::Format::RGBA16F,
                      .width = ctx_.size.width,
                      .height = ctx_.size.height,
                      .usage = rhi::kTextureSampled | rhi::kTextureRenderTarget,
                      .name = "radiance.fogged"});
      return [this, radiance, depth, out, integral](PassContext& p) {
        p.cmd.beginRenderPass(
            {.name = passName(), .colors = {{.texture = p.texture(out), .load = rhi::LoadOp::DontCare}}});
        p.cmd.setPipeline(apply_);
        p.cmd.setUniforms("FrameUniforms", ctx_.uniforms);
        p.cmd.bindTexture("radiance", p.texture(radiance), ctx_.pointClamp);
        p.cmd.bindTexture("sceneDepth", p.texture(depth), ctx_.pointClamp);
        if (integral)
          p.cmd.bindTexture("fogIntegral", p.texture(integral), linear_);
        else
          p.cmd.setUniforms("FogUniforms", u_);  // the analytic fog's medium
        p.cmd.draw(3);
        p.cmd.endRenderPass();
      };
    });
    return out;
  }

  // After this frame's passes are added: what the next frame reprojects from.
  void endFrame() {
    frameU_ = u_;
    u_.prevViewProj = ctx_.uniforms.viewProj;
    u_.prevCamera = ctx_.uniforms.cameraPosition;
    u_.prevForward = ctx_.uniforms.cameraForward;
    havePrevious_ = true;
    ++accumulated_;
  }

  FrameContext& ctx_;
  const Settings s_;
  FogUniforms u_, frameU_;
  double time_ = 0;
  bool havePrevious_ = false;
  uint32_t accumulated_ = 0, historyFrames_ = 0;
  uint32_t current_ = 0;  // medium_[current_] holds the latest frame's medium
  std::vector<rhi::Owned<rhi::Shader>> shaders_;
  rhi::Owned<rhi::Pipeline> froxel_, apply_;
  std::optional<FogIntegrator> integrator_;
  rhi::Owned<rhi::Texture> medium_[2], integral_;
  rhi::Owned<rhi::Sampler> linear_;
};

void declareKeys(TierSchema& s) {
  s.addEnum("fog", "method", {{.name = "froxels", .needs = {"compute"}}, {.name = "analytic"}},
            "froxels: the volume in compute (shadowed, noisy, temporal); analytic: unshadowed height fog per pixel");
  s.addInt("fog", "width", 8, 640, "froxel cells across the screen");
  s.addInt("fog", "height", 8, 360, "froxel cells down the screen");
  s.addInt("fog", "slices", 8, 256, "depth slices of the froxel volume");
  s.addFloat("fog", "range", 10, 1000, "view-axis depth (m) the volume reaches; beyond it, nothing more is fogged");
  s.addFloat("fog", "distribution", 1, 4,
             "slice boundary s at range (s / slices)^distribution: 1 uniform, above 1 denser near");
  s.addInt("fog", "history_frames", 1, 64,
           "frames the temporal history averages while the camera or the medium moves (still: all since; 1: none, no "
           "jitter)");
  s.addEnum("fog", "format", {{.name = "rgba16f"}, {.name = "rgba32f"}}, "texel format of the froxel volumes");
}

std::unique_ptr<Technique> create(FrameContext& ctx, const Scene& scene, std::vector<std::string>& notes) {
  if (!(scene.weather.fog.density > 0)) return nullptr;
  const ResolvedTier& t = ctx.tier;
  Settings s;
  s.froxels = t.getEnum("fog", "method") == "froxels";
  s.grid = {.width = uint32_t(t.getInt("fog", "width")),
            .height = uint32_t(t.getInt("fog", "height")),
            .slices = uint32_t(t.getInt("fog", "slices")),
            .range = float(t.getFloat("fog", "range")),
            .distribution = float(t.getFloat("fog", "distribution"))};
  s.historyFrames = uint32_t(t.getInt("fog", "history_frames"));
  s.format = t.getEnum("fog", "format") == "rgba32f" ? rhi::Format::RGBA32F : rhi::Format::RGBA16F;
  if (s.froxels) {
    const rhi::Capabilities& caps = ctx.device.caps();
    const uint32_t need = rhi::kFormatSampled | rhi::kFormatStorage;
    if ((caps.format(s.format) & need) != need) {
      notes.push_back(std::string("fog: the device cannot sample and store ") + formatName(s.format) +
                      " volumes: the analytic height fog instead");
      s.froxels = false;
    } else if (std::max({s.grid.width, s.grid.height, s.grid.slices}) > caps.limits.maxTexture3D) {
      throw Error("fog: a volume of " + std::to_string(s.grid.width) + "x" + std::to_string(s.grid.height) + "x" +
                  std::to_string(s.grid.slices) + " is beyond the device's largest 3D texture (" +
                  std::to_string(caps.limits.maxTexture3D) + ")");
    }
  }
  return std::make_unique<FogModule>(ctx, s, scene.weather);
}

// The froxel volume's slice count against a far costlier volume: time and error.
std::vector<Sweep> sweeps() {
  const FogWeather humid{.density = 0.04f, .height = 0, .falloff = 0.05f, .albedo = 0.9f, .anisotropy = 0.6f};
  auto point = [](const char* slices) {
    return SweepPoint{.label = slices, .sets = {std::string("fog.slices=") + slices, "fog.history_frames=1"}};
  };
  return {{.name = "fog.slices",
           .description = "froxel depth slices (160x90 cells, no temporal history), humid town at 0.04/m",
           .baseTier = "current-gen",
           .points = {point("32"), point("64"), point("128")},
           .truth = {.label = "256 rgba32f 320x180",
                     .sets = {"fog.slices=256", "fog.width=320", "fog.height=180", "fog.format=rgba32f",
                              "fog.history_frames=1"}},
           .truthNote = "a far costlier volume (2x the cells each way, 256 slices, 32-bit): its own error, from the "
                        "shadow map's sampling, is what the costlier volume does not see",
           .passes = {"fog_froxel", "fog_integrate", "fog_apply"},
           .fog = humid}};
}

}  // namespace

float FogGrid::sliceDepth(float s) const { return range * std::pow(s / float(slices), distribution); }

FogIntegrator::FogIntegrator(rhi::Device& device, rhi::Format format) {
  if (format != rhi::Format::RGBA16F && format != rhi::Format::RGBA32F)
    throw Error(std::string("FogIntegrator: volumes are rgba16f or rgba32f, not ") + rhi::formatInfo(format).name);
  shader_ = loadShader(device, shaders::squall_pass_shaders(),
                       std::string("fog/fog_integrate_") + formatName(format) + ".comp");
  pipeline_ = {device, device.createPipeline(rhi::ComputePipelineDesc{.compute = shader_, .name = "fog_integrate"})};
  point_ = {device, device.createSampler({.addressU = rhi::AddressMode::ClampToEdge,
                                          .addressV = rhi::AddressMode::ClampToEdge,
                                          .addressW = rhi::AddressMode::ClampToEdge,
                                          .name = "fog medium"})};
}

void FogIntegrator::record(rhi::CommandList& cmd, const FrameUniforms& frame, const FogUniforms& fog,
                           rhi::Texture medium, rhi::Texture integral) const {
  cmd.setPipeline(pipeline_);
  cmd.setUniforms("FrameUniforms", frame);
  cmd.setUniforms("FogUniforms", fog);
  cmd.bindTexture("medium", medium, point_);
  cmd.bindStorageTexture("integral", integral);
  cmd.dispatch((uint32_t(fog.grid.x) + 7) / 8, (uint32_t(fog.grid.y) + 7) / 8, 1);
}

TechniqueEntry entry() { return {.name = "fog", .declareKeys = declareKeys, .create = create, .sweeps = sweeps}; }

}  // namespace squall::techniques::fog
