// The rain simulation's host side: settings checked against physics and the device, the
// initial drops, and the four compute passes (shaders/rain/rain_{spawn,update,collide,bounce}.comp).
//
// Order in a frame: rain_update (every live drop falls one step, is wrapped into its cluster's
// cell and dies under the rain map or below the kill depth), rain_spawn (the dead drops start
// again at the top, spread over the step's fall), then, after the G-buffer, rain_collide (drops
// on the depth buffer's surfaces die and spawn bounces) and rain_bounce. After rain_spawn every
// drop is alive; a drop that a collision kills is dead (w = 0, not drawn) until the next frame's
// rain_spawn.
#include <squall/techniques/rain.h>

#include <squall/shaders.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <glm/matrix.hpp>
#include <sstream>

SQUALL_DECLARE_SHADER_LIBRARY(squall_pass_shaders)

namespace squall::techniques::rain {
namespace {

constexpr uint32_t kGroup = 64;  // local_size_x of every rain_*.comp

// C++ images of rain_common.glsl's helpers (the initial drops are made on the host).
float terminalVelocity(float d) {
  const float mm = d * 1000.0f;
  const float atlas = 9.65f - 10.3f * std::exp(-0.6f * std::max(mm, 0.6f));
  if (mm >= 0.6f) return atlas;
  const float t = std::clamp((mm - 0.1f) / 0.5f, 0.0f, 1.0f);
  return 0.27f + (atlas - 0.27f) * t;
}

uint32_t pcgHash(uint32_t v) {
  const uint32_t state = v * 747796405u + 2891336453u;
  const uint32_t word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
  return (word >> 22u) ^ word;
}
float random01(uint32_t index, uint32_t seed) {
  return float(pcgHash(index ^ pcgHash(seed)) >> 8) * (1.0f / 16777216.0f);
}

glm::vec2 clusterCellOrigin(uint32_t k, glm::vec2 camera, float size) {
  const glm::ivec2 camCell(int(std::floor(camera.x / size)), int(std::floor(camera.y / size)));
  const glm::ivec2 slot(int(k % 3), int(k / 3)), first = camCell - 1;
  const glm::ivec2 cell = first + ((slot - first) % 3 + 3) % 3;
  return glm::vec2(cell) * size;
}

// Marshall & Palmer (1948): N(D) = N0 exp(-lambda D), lambda = 4.1 R^-0.21 per mm for a rain
// rate R in mm/h. Returned per metre. (R is held above 0.1 mm/h: intensity 0 makes no drops.)
float marshallPalmerSlope(float intensity) {
  const float rate = std::max(50.0f * intensity, 0.1f);
  return 4.1f * std::pow(rate, -0.21f) * 1000.0f;
}

float sampleMarshallPalmer(float u, float dmin, float dmax, float lambda) {
  const float span = dmax - dmin;
  if (lambda * span < 1e-4f) return dmin + u * span;
  return std::clamp(dmin - std::log1p(-u * -std::expm1(-lambda * span)) / lambda, dmin, dmax);
}

std::string number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

void checkRange(const char* key, float value, float lo, float hi, const char* unit) {
  if (!(value >= lo && value <= hi))
    throw Error(std::string(key) + " = " + number(value) + " is outside [" + number(lo) + ", " + number(hi) + "] " +
                unit);
}

void checkSettings(const rhi::Device& device, const RainSettings& s) {
  const rhi::Capabilities& caps = device.caps();
  const std::string backend = device.info().backend;
  if (!caps.compute) throw Error("rain simulation: the " + backend + " device lacks compute shaders (caps.compute)");
  if (!caps.storageBuffers)
    throw Error("rain simulation: the " + backend + " device lacks storage buffers (caps.storageBuffers)");
  if (!(caps.format(rhi::Format::D32F) & rhi::kFormatSampled))
    throw Error("rain simulation: the " + backend + " device cannot sample D32F (the rain map and depth buffer)");
  // Physical drops: below 0.1 mm it is drizzle that does not streak, above about 6 mm a drop
  // breaks up as it falls (Villermaux & Bossa 2009).
  checkRange("rain.drop_min_mm", s.dropMinMm, 0.1f, 6.0f, "mm");
  checkRange("rain.drop_max_mm", s.dropMaxMm, 0.1f, 6.0f, "mm");
  if (s.dropMinMm > s.dropMaxMm)
    throw Error("rain.drop_min_mm = " + number(s.dropMinMm) + " is above rain.drop_max_mm = " + number(s.dropMaxMm));
  if (!(s.intensity >= 0 && std::isfinite(s.intensity)))
    throw Error("rain.intensity = " + number(s.intensity) + " is negative or not a number");
  if (!(s.clusterSize > 0 && std::isfinite(s.clusterSize)))
    throw Error("rain.cluster_size = " + number(s.clusterSize) + " m is not a positive length");
  if (!(s.spawnHeight > 0 && std::isfinite(s.spawnHeight)))
    throw Error("rain.spawn_height = " + number(s.spawnHeight) + " m is not a positive height");
  if (!(s.killDepth >= 0 && std::isfinite(s.killDepth)))
    throw Error("rain.kill_depth = " + number(s.killDepth) + " m is negative or not a number");
  if (!(std::isfinite(s.wind.x) && std::isfinite(s.wind.y)))
    throw Error("rain.wind = (" + number(s.wind.x) + ", " + number(s.wind.y) + ") m/s is not a velocity");
  if (!(s.maxDt > 0 && std::isfinite(s.maxDt)))
    throw Error("rain.max_dt = " + number(s.maxDt) + " s is not a positive duration");
  if (!(s.bounceLife >= 0 && std::isfinite(s.bounceLife) && s.bounceSpeed >= 0 && std::isfinite(s.bounceSpeed)))
    throw Error("rain.bounce_life / rain.bounce_speed (" + number(s.bounceLife) + " s, " + number(s.bounceSpeed) +
                " m/s) must be non-negative");
  if (!(s.collisionThickness >= 0 && std::isfinite(s.collisionThickness)))
    throw Error("rain.collision_thickness = " + number(s.collisionThickness) + " m is negative or not a number");
  if (s.bouncesPerHit > 16) throw Error("rain.bounces_per_hit = " + std::to_string(s.bouncesPerHit) + " is above 16");
  if (s.seed > 255) throw Error("rain.seed = " + std::to_string(s.seed) + " is above 255");

  // One storage buffer holds every drop: it must fit the device's largest buffer and storage
  // range, one dispatch must cover it, and a cluster's share must be exact in a float uniform.
  const rhi::Limits& l = caps.limits;
  uint64_t maxBytes = l.maxStorageBufferRange;
  std::string limitName = "maxStorageBufferRange";
  if (l.maxBufferSize && l.maxBufferSize < maxBytes) {
    maxBytes = l.maxBufferSize;
    limitName = "maxBufferSize";
  }
  const uint64_t maxByBytes = maxBytes / sizeof(Drop);
  const uint64_t maxByDispatch = uint64_t(l.maxWorkgroupCount[0]) * kGroup;
  const uint64_t maxByFloat = 9ull << 24;
  auto checkCount = [&](const char* key, uint64_t count) {
    if (count > maxByBytes)
      throw Error(std::string(key) + " = " + std::to_string(count) + ": " + std::to_string(count * sizeof(Drop)) +
                  " bytes of drops, beyond the device's " + limitName + " of " + std::to_string(maxBytes) +
                  " bytes (at most " + std::to_string(maxByBytes) + " drops)");
    if (count > maxByDispatch)
      throw Error(std::string(key) + " = " + std::to_string(count) + ": beyond one dispatch of the device's " +
                  std::to_string(l.maxWorkgroupCount[0]) + " workgroups of " + std::to_string(kGroup) + " (at most " +
                  std::to_string(maxByDispatch) + " drops)");
    if (count > maxByFloat)
      throw Error(std::string(key) + " = " + std::to_string(count) + ": beyond " + std::to_string(maxByFloat) +
                  " drops (a cluster's share must be exact in a float)");
  };
  checkCount("rain.max_drops", s.drops / 9 * 9ull);
  checkCount("rain.bounce_capacity", s.bounceCapacity);
}

}  // namespace

RainSimulation::RainSimulation(rhi::Device& device, const RainSettings& settings, const glm::vec3& camera)
    : device_(device), settings_(settings) {
  checkSettings(device, settings);
  dropsPerCluster_ = settings.drops / 9;
  frame_ = settings.seed << 16;
  const RainSettings& s = settings_;
  const float dmin = s.dropMinMm * 1e-3f, dmax = s.dropMaxMm * 1e-3f, lambda = marshallPalmerSlope(s.intensity);
  uniforms_.cameraPosition = glm::vec4(camera, s.clusterSize);
  uniforms_.wind = glm::vec4(s.wind.x, 0, s.wind.y, 0);
  uniforms_.dropSize = glm::vec4(dmin, dmax, lambda, 0);
  uniforms_.volume = glm::vec4(s.spawnHeight, s.killDepth, float(dropsPerCluster_), float(s.bounceCapacity));
  uniforms_.depthParams = glm::vec4(0.1f, 1000.0f, 1, 1);
  uniforms_.bounceParams = glm::vec4(float(s.bouncesPerHit), s.bounceLife, s.bounceSpeed, s.collisionThickness);
  uniforms_.viewProj = glm::mat4(1);
  uniforms_.invViewProj = glm::mat4(1);
  uniforms_.rainMapViewProj = glm::mat4(1);

  // The initial drops: uniform through each cluster's cell and the column's height, sizes as in
  // the air (N(D)), each at its terminal velocity with the wind: the state the simulation keeps.
  // Their streams are those of the frame index before the first frame (rainSeed's purposes 0-3).
  // (Buffers are never empty: with no drops they hold one dead drop, so that a frame can still
  // import them, and no pass is recorded.)
  const uint32_t count = dropCount();
  std::vector<Drop> drops(std::max(count, 1u), Drop{glm::vec4(camera, dmin), glm::vec4(0)});
  const float bottom = camera.y - s.killDepth, height = s.spawnHeight + s.killDepth;
  const uint32_t seed = frame_ * 256;
  for (uint32_t i = 0; i < count; ++i) {
    const glm::vec2 origin = clusterCellOrigin(i / dropsPerCluster_, glm::vec2(camera.x, camera.z), s.clusterSize);
    const float d = sampleMarshallPalmer(random01(i, seed + 3), dmin, dmax, lambda);
    // Inside [origin, origin + size) after rounding too: rain_update leaves such a drop in place.
    auto inCell = [&](float o, float u) {
      return std::min(o + s.clusterSize * u, std::nextafter(o + s.clusterSize, o));
    };
    drops[i].positionSize = glm::vec4(inCell(origin.x, random01(i, seed)), bottom + height * random01(i, seed + 2),
                                      inCell(origin.y, random01(i, seed + 1)), d);
    drops[i].velocityLife = glm::vec4(s.wind.x, -terminalVelocity(d), s.wind.y, 1);
  }
  const uint32_t usage = rhi::kBufferStorage | rhi::kBufferVertex;
  drops_ = {device, device.createBuffer({.size = drops.size() * sizeof(Drop), .usage = usage, .name = "rain.drops"},
                                       rhi::bytesOf(drops))};
  const std::vector<Drop> bounces(std::max(s.bounceCapacity, 1u), Drop{glm::vec4(camera, dmin), glm::vec4(0)});
  bounces_ = {device, device.createBuffer(
                          {.size = bounces.size() * sizeof(Drop), .usage = usage, .name = "rain.bounces"},
                          rhi::bytesOf(bounces))};
  const RainCounters zero{};
  counters_ = {device, device.createBuffer(
                           {.size = sizeof(RainCounters), .usage = rhi::kBufferStorage, .name = "rain.counters"},
                           rhi::bytesOf(zero))};
  if (count == 0) return;

  auto pipeline = [&](const char* file, const char* name) {
    shaders_.push_back(loadShader(device, shaders::squall_pass_shaders(), file));
    return rhi::Owned<rhi::Pipeline>{
        device, device.createPipeline(rhi::ComputePipelineDesc{.compute = shaders_.back(), .name = name})};
  };
  spawn_ = pipeline("rain/rain_spawn.comp", "rain_spawn");
  update_ = pipeline("rain/rain_update.comp", "rain_update");
  collide_ = pipeline("rain/rain_collide.comp", "rain_collide");
  bounce_ = pipeline("rain/rain_bounce.comp", "rain_bounce");
  point_ = {device, device.createSampler({.addressU = rhi::AddressMode::ClampToEdge,
                                          .addressV = rhi::AddressMode::ClampToEdge,
                                          .name = "rain point"})};
  openSky_ = {device, device.createTexture({.format = rhi::Format::D32F,
                                            .usage = rhi::kTextureSampled | rhi::kTextureRenderTarget,
                                            .name = "rain.open_sky"})};
  const float one = 1.0f;
  device.writeTexture(openSky_, rhi::bytesOf(one));
}

void RainSimulation::beginFrame(const glm::mat4& viewProj, const glm::vec3& camera, float nearPlane, float farPlane,
                                glm::uvec2 depthSize, const glm::mat4& rainMapViewProj, float dt) {
  if (!(dt >= 0 && std::isfinite(dt))) throw Error("rain: time step " + number(dt) + " s is not a duration");
  if (!(nearPlane > 0 && farPlane > nearPlane))
    throw Error("rain: near " + number(nearPlane) + " and far " + number(farPlane) +
                " are not a perspective depth range");
  if (!std::isfinite(camera.x + camera.y + camera.z)) throw Error("rain: the camera position is not finite");
  ++frame_;
  uniforms_.viewProj = viewProj;
  uniforms_.invViewProj = glm::inverse(viewProj);
  uniforms_.rainMapViewProj = rainMapViewProj;
  uniforms_.cameraPosition = glm::vec4(camera, settings_.clusterSize);
  uniforms_.wind.w = std::min(dt, settings_.maxDt);
  uniforms_.dropSize.w = float(frame_ % (1u << 24));  // exact in a float; the seeds repeat after 77 h at 60 Hz
  uniforms_.depthParams = glm::vec4(nearPlane, farPlane, float(depthSize.x), float(depthSize.y));
}

RainGraph RainSimulation::import(FrameGraph& graph) const {
  return {graph.importBuffer("rain.drops", drops_, device_.desc(drops_)),
          graph.importBuffer("rain.bounces", bounces_, device_.desc(bounces_)),
          graph.importBuffer("rain.counters", counters_, device_.desc(counters_))};
}

// The passes have a side effect: the buffers are the simulation's state across frames, so a
// frame in which nothing draws the rain still advances it.
void RainSimulation::addSimulation(FrameGraph& graph, const RainGraph& rain, GraphTexture rainMap) {
  if (dropCount() == 0) return;
  const RainUniforms u = uniforms_;
  const uint32_t groups = (dropCount() + kGroup - 1) / kGroup;
  graph.addPass("rain_update", [&](PassBuilder& b) {
    b.modify(rain.drops);
    b.modify(rain.counters);
    if (rainMap) b.read(rainMap);
    b.sideEffect();
    return [this, u, rain, rainMap, groups](PassContext& p) {
      p.cmd.beginPass("rain_update");
      // This frame's counts start at zero; bounceHead runs on (it places bounces in the ring).
      p.cmd.fillBuffer(p.buffer(rain.counters), offsetof(RainCounters, hits), 3 * sizeof(uint32_t), 0);
      p.cmd.setPipeline(update_);
      p.cmd.setUniforms("RainUniforms", u);
      p.cmd.bindBuffer("DropBuffer", p.buffer(rain.drops));
      p.cmd.bindBuffer("RainCounters", p.buffer(rain.counters));
      p.cmd.bindTexture("rainMap", rainMap ? p.texture(rainMap) : openSky_.get(), point_);
      p.cmd.dispatch(groups);
      p.cmd.endPass();
    };
  });
  graph.addPass("rain_spawn", [&](PassBuilder& b) {
    b.modify(rain.drops);
    b.modify(rain.counters);
    b.sideEffect();
    return [this, u, rain, groups](PassContext& p) {
      p.cmd.beginPass("rain_spawn");
      p.cmd.setPipeline(spawn_);
      p.cmd.setUniforms("RainUniforms", u);
      p.cmd.bindBuffer("DropBuffer", p.buffer(rain.drops));
      p.cmd.bindBuffer("RainCounters", p.buffer(rain.counters));
      p.cmd.dispatch(groups);
      p.cmd.endPass();
    };
  });
}

void RainSimulation::addCollision(FrameGraph& graph, const RainGraph& rain, GraphTexture depth) {
  if (dropCount() == 0) return;
  const RainUniforms u = uniforms_;
  if (depth) {
    const uint32_t groups = (dropCount() + kGroup - 1) / kGroup;
    graph.addPass("rain_collide", [&](PassBuilder& b) {
      b.modify(rain.drops);
      b.modify(rain.bounces);
      b.modify(rain.counters);
      b.read(depth);
      b.sideEffect();
      return [this, u, rain, depth, groups](PassContext& p) {
        p.cmd.beginPass("rain_collide");
        p.cmd.setPipeline(collide_);
        p.cmd.setUniforms("RainUniforms", u);
        p.cmd.bindBuffer("DropBuffer", p.buffer(rain.drops));
        p.cmd.bindBuffer("BounceBuffer", p.buffer(rain.bounces));
        p.cmd.bindBuffer("RainCounters", p.buffer(rain.counters));
        p.cmd.bindTexture("depthBuffer", p.texture(depth), point_);
        p.cmd.dispatch(groups);
        p.cmd.endPass();
      };
    });
  }
  if (settings_.bounceCapacity == 0) return;
  const uint32_t groups = (settings_.bounceCapacity + kGroup - 1) / kGroup;
  graph.addPass("rain_bounce", [&](PassBuilder& b) {
    b.modify(rain.bounces);
    b.sideEffect();
    return [this, u, rain, groups](PassContext& p) {
      p.cmd.beginPass("rain_bounce");
      p.cmd.setPipeline(bounce_);
      p.cmd.setUniforms("RainUniforms", u);
      p.cmd.bindBuffer("BounceBuffer", p.buffer(rain.bounces));
      p.cmd.dispatch(groups);
      p.cmd.endPass();
    };
  });
}

uint64_t RainSimulation::bytes() const {
  return device_.desc(drops_).size + device_.desc(bounces_).size + device_.desc(counters_).size;
}

std::vector<Drop> RainSimulation::readDrops() {
  if (dropCount() == 0) return {};
  const auto bytes = device_.readBuffer(drops_, 0, uint64_t(dropCount()) * sizeof(Drop));
  std::vector<Drop> out(dropCount());
  if (!out.empty()) std::memcpy(out.data(), bytes.data(), out.size() * sizeof(Drop));
  return out;
}

std::vector<Drop> RainSimulation::readBounces() {
  if (settings_.bounceCapacity == 0) return {};
  const auto bytes = device_.readBuffer(bounces_, 0, uint64_t(settings_.bounceCapacity) * sizeof(Drop));
  std::vector<Drop> out(settings_.bounceCapacity);
  if (!out.empty()) std::memcpy(out.data(), bytes.data(), out.size() * sizeof(Drop));
  return out;
}

RainCounters RainSimulation::readCounters() {
  const auto bytes = device_.readBuffer(counters_);
  RainCounters c;
  std::memcpy(&c, bytes.data(), sizeof(c));
  return c;
}

}  // namespace squall::techniques::rain
