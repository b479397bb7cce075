// The frame: a scene lit at one hour, rendered through the pass graph at one tier.
//
//   Renderer renderer(device, scene, resolveTier(frameSchema(), "next-gen", {}, device.caps()),
//                     {.width = 1280, .height = 720});
//   renderer.render();                           // records, submits and waits for one frame
//   rhi::ImageData png = renderer.readOutput();  // RGBA8 sRGB, top row first
//
// Passes (techniques/src/passes/), each scheduled only when the scene and tier need it:
//   shadow            the sun's cascaded shadow map (not when the sun is down)
//   gbuffer           albedo + wetness, normal + roughness + metalness, depth
//   depth_downsample  half-resolution depth (only for a half-resolution pass)
//   lighting          sun with shadow, sky ambient, sky background (full or half resolution)
//   lighting_upsample depth-aware upsample of half-resolution lighting
//   rain_map, rain_spawn, rain_update, rain_collide, rain_bounce, rain_draw
//                     GPU rain (only for a scene with rain, on a device with compute)
//   tonemap           exposure and tone mapping into the output
#pragma once

#include <squall/rhi/device.h>
#include <squall/techniques/frame_graph.h>
#include <squall/techniques/scene.h>
#include <squall/techniques/sky.h>
#include <squall/techniques/tiers.h>

#include <memory>
#include <string>
#include <vector>

namespace squall::techniques {

namespace rain {
class RainSimulation;
}

struct RenderSize {
  uint32_t width = 1280;
  uint32_t height = 720;
};

struct RenderOptions {
  bool keepRadiance = false;  // keep the linear HDR image (before exposure) for readRadiance
};

class Renderer {
 public:
  // Uploads the scene and creates the pipelines. Throws squall::Error for a size of 0 or beyond
  // the device's limits, or a scene the device cannot hold.
  Renderer(rhi::Device& device, const Scene& scene, ResolvedTier tier, RenderSize size, RenderOptions options = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Builds this frame's graph, records it, submits it and waits. dt: seconds since the last
  // frame (the rain simulation's step). With timestamps, per-pass times are read back
  // (timings()).
  void render(float dt = 1.0f / 60, bool timestamps = false);
  // The camera of the next frames (the scene's until then). Throws for a degenerate camera.
  void setCamera(const Camera& camera);

  rhi::ImageData readOutput();    // RGBA8Srgb, width x height
  rhi::ImageData readRadiance();  // RGBA16F linear radiance (needs RenderOptions::keepRadiance)

  // Of the last frame: the graph (what was scheduled, what it allocated), and per-pass device
  // time in nanoseconds summed over each graph pass's render passes (empty without timestamps).
  const FrameGraph& graph() const;
  struct PassTime {
    std::string pass;
    double ns = 0;
  };
  const std::vector<PassTime>& timings() const { return timings_; }
  uint64_t sceneBytes() const;  // vertex, index and texture memory of the uploaded scene
  // The rain simulation: null when the scene has no rain (nothing of it is allocated) or the
  // device cannot run it (notes() says so).
  const rain::RainSimulation* rain() const;
  uint32_t rainClustersDrawn() const;  // of the 3x3 clusters, those in the view last frame
  uint32_t rainDrops() const;          // 0 without rain
  uint64_t rainBytes() const;          // the rain's buffers (simulation state, quad indices)
  // What the renderer left out on this device and why (e.g. rain without compute).
  const std::vector<std::string>& notes() const { return notes_; }
  const SunSky& sky() const { return sky_; }
  const ResolvedTier& tier() const { return tier_; }
  RenderSize size() const { return size_; }

  struct Impl;

 private:
  void createRain(const Weather& weather);
  rhi::Device& device_;
  ResolvedTier tier_;
  RenderSize size_;
  RenderOptions options_;
  SunSky sky_;
  std::unique_ptr<Impl> impl_;
  std::vector<PassTime> timings_;
  std::vector<std::string> notes_;
};

}  // namespace squall::techniques
