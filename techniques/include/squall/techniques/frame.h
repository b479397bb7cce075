// The frame: a scene lit at one hour, rendered through the pass graph at one tier.
//
//   Renderer renderer(device, scene, resolveTier(frameSchema(), "next-gen", {}, device.caps()),
//                     {.width = 1280, .height = 720});
//   renderer.render();                           // records, submits and waits for one frame
//   rhi::ImageData png = renderer.readOutput();  // RGBA8 sRGB, top row first
//
// The frame is assembled from technique modules (technique.h; the built-in ones are
// builtinTechniques(): shadow, gbuffer, lighting, rain, tonemap), each scheduling its passes
// only when the scene and tier need them. Which passes a module schedules at its settings:
// Technique::passes(); those of this renderer: Renderer::plannedPasses().
#pragma once

#include <squall/rhi/device.h>
#include <squall/techniques/frame_graph.h>
#include <squall/techniques/scene.h>
#include <squall/techniques/sky.h>
#include <squall/techniques/technique.h>
#include <squall/techniques/tiers.h>

#include <memory>
#include <string>
#include <vector>

namespace squall::techniques {

struct RenderOptions {
  bool keepRadiance = false;  // keep the linear HDR image (before exposure) for readRadiance
  // The modules of the frame, in frame order; empty: builtinTechniques(). The tier must have
  // been resolved against their keys (techniqueSchema(techniques)).
  std::vector<TechniqueEntry> techniques;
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
  // The modules made for this scene, tier and device, in frame order, by entry name.
  std::vector<std::pair<std::string, const Technique*>> techniques() const;
  // The module of that entry name and type, or null if it was not made (the scene did not need
  // it, or the device cannot run it: notes() says so).
  template <class T>
  const T* technique(std::string_view name) const {
    return dynamic_cast<const T*>(findTechnique(name));
  }
  // The passes the modules plan for a frame, in the order they are added (by phase, then by
  // module): what graph() reports as scheduled.
  std::vector<std::string> plannedPasses() const;
  // What the renderer left out on this device and why (e.g. rain without compute).
  const std::vector<std::string>& notes() const { return notes_; }
  const SunSky& sky() const;
  const ResolvedTier& tier() const { return tier_; }
  RenderSize size() const { return size_; }

  struct Impl;

 private:
  const Technique* findTechnique(std::string_view name) const;
  rhi::Device& device_;
  ResolvedTier tier_;
  RenderSize size_;
  RenderOptions options_;
  std::unique_ptr<Impl> impl_;
  std::vector<PassTime> timings_;
  std::vector<std::string> notes_;
};

}  // namespace squall::techniques
