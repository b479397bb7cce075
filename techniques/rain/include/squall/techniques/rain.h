// The rain module (techniques/rain/): GPU rain simulated in compute and drawn over the radiance.
//
// The simulation: drops in a 3x3 grid of clusters around the camera (shaders/rain/rain_common.glsl
// says how clusters map to cells), spawned and updated in compute, killed by the top-down rain
// map (no rain under roofs), collided against the depth buffer in screen space, where a hit
// drop dies and spawns bounce drops that are simulated in their own pass.
//
// The buffers persist across frames (the simulation's state); each frame's graph imports them.
// Nothing here is created when the scene has no rain: the module, and so its RainSimulation,
// is made only for rain > 0 on a device with compute and storage buffers.
#pragma once

#include <squall/rhi/device.h>
#include <squall/rhi/owned.h>
#include <squall/techniques/frame_graph.h>
#include <squall/techniques/technique.h>

#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <vector>

namespace squall::techniques::rain {

// std430 image of `Drop` in rain_common.glsl.
struct Drop {
  glm::vec4 positionSize;  // xyz world (m), w diameter (m)
  glm::vec4 velocityLife;  // xyz m/s; w rain: 1 alive / 0 dead; bounce: life left (s)
};
static_assert(sizeof(Drop) == 32);

// std140 image of RainUniforms in rain_common.glsl.
struct RainUniforms {
  glm::mat4 viewProj;
  glm::mat4 rainMapViewProj;
  glm::vec4 cameraPosition;  // w clusterSize
  glm::vec4 wind;            // w dt
  glm::vec4 dropSize;        // x min (m), y max (m), z Marshall-Palmer slope (1/m), w frame index
  glm::vec4 volume;          // x spawn height, y kill depth, z dropsPerCluster, w bounceCapacity
  glm::vec4 depthParams;     // x near, y far, zw depth size
  glm::vec4 bounceParams;    // x per hit, y life (s), z speed (m/s), w collision thickness (m)
  glm::mat4 invViewProj;
};
static_assert(sizeof(RainUniforms) == 3 * 64 + 6 * 16);

struct RainSettings {
  uint32_t drops = 0;           // total; rounded down to a multiple of 9 (one share per cluster)
  uint32_t bounceCapacity = 0;  // bounce drops alive at once (a ring: the oldest are reused)
  float clusterSize = 16;       // metres, each cluster's cell side
  float spawnHeight = 25;       // metres above the camera where drops start
  float killDepth = 5;          // metres below the camera where they end
  float dropMinMm = 0.5f, dropMaxMm = 5.0f;
  float intensity = 1;  // [0, 1]: 50 mm/h at 1 (for the Marshall-Palmer size slope)
  glm::vec2 wind{0};    // m/s in xz
  uint32_t bouncesPerHit = 2;
  float bounceLife = 0.35f, bounceSpeed = 1.5f;
  // A drop up to this far behind the depth buffer's surface (or its own step |v| dt, if larger)
  // has hit it; farther behind, it is hidden by the surface and goes on.
  float collisionThickness = 0.25f;
  float maxDt = 1.0f / 15;  // a longer frame is simulated as this long (a hitch is slow motion)
  // The random streams (sizes, places, spawns) are keyed by the frame index: seed s in [0, 255]
  // starts the simulation at frame index s * 2^16, so simulations of different seeds draw
  // different (independent) drops for 2^16 frames (18 min at 60 Hz). 0 is the renderer's.
  uint32_t seed = 0;
};

// What one frame's graph uses of the simulation.
struct RainGraph {
  GraphBuffer drops, bounces, counters;
};

// Counters (a small storage buffer): what tests and `squall bench` read.
struct RainCounters {
  uint32_t bounceHead = 0;    // total bounce drops written (the ring slot is head % capacity)
  uint32_t hits = 0;          // rain drops that hit the depth buffer this frame
  uint32_t rainMapKills = 0;  // rain drops that hit the rain map's surface this frame
  uint32_t respawned = 0;     // rain drops respawned this frame
};

class RainSimulation {
 public:
  // Creates the buffers (initial drops spread uniformly through the volume of all nine
  // clusters around `camera`) and the pipelines. Throws squall::Error naming rain.max_drops
  // if the buffer would exceed the device's limits, and naming the capability if the device
  // lacks compute or storage buffers.
  RainSimulation(rhi::Device& device, const RainSettings& settings, const glm::vec3& camera);
  RainSimulation(const RainSimulation&) = delete;
  RainSimulation& operator=(const RainSimulation&) = delete;

  // This frame's camera, depth buffer and rain map, and the time step (clamped to maxDt: a
  // longer frame is simulated as maxDt, a hitch is slow motion). viewProj is a perspective
  // projection (depth [0, 1], not reversed) from nearPlane to farPlane. Throws squall::Error for
  // a negative or NaN dt or a bad depth range. Call it before import/addSimulation/addCollision.
  void beginFrame(const glm::mat4& viewProj, const glm::vec3& camera, float nearPlane, float farPlane,
                  glm::uvec2 depthSize, const glm::mat4& rainMapViewProj, float dt);

  RainGraph import(FrameGraph& graph) const;
  // rain_update then rain_spawn (the update reads the rain map: a D32F texture of the view
  // rainMapViewProj, depth 0 at the top, 1 = open sky; an empty handle: open sky everywhere).
  // They reset the frame's counters. With no drops, no pass is added.
  void addSimulation(FrameGraph& graph, const RainGraph& rain, GraphTexture rainMap);
  // rain_collide (reads the camera's depth buffer, D32F of viewProj; an empty handle: no
  // collision) and rain_bounce (none when bounceCapacity is 0).
  // Every rain pass declares a side effect: the buffers are state that persists across frames.
  void addCollision(FrameGraph& graph, const RainGraph& rain, GraphTexture depth);

  const RainSettings& settings() const { return settings_; }
  const RainUniforms& uniforms() const { return uniforms_; }
  uint32_t dropCount() const { return dropsPerCluster_ * 9; }
  uint32_t dropsPerCluster() const { return dropsPerCluster_; }
  rhi::Buffer dropBuffer() const { return drops_; }
  rhi::Buffer bounceBuffer() const { return bounces_; }
  rhi::Buffer counterBuffer() const { return counters_; }
  uint64_t bytes() const;
  // Host reads (wait for the device): for tests and reports.
  std::vector<Drop> readDrops();
  std::vector<Drop> readBounces();
  RainCounters readCounters();

 private:
  rhi::Device& device_;
  RainSettings settings_;
  uint32_t dropsPerCluster_ = 0;
  RainUniforms uniforms_{};
  uint32_t frame_ = 0;
  rhi::Owned<rhi::Buffer> drops_, bounces_, counters_;
  std::vector<rhi::Owned<rhi::Shader>> shaders_;
  rhi::Owned<rhi::Pipeline> spawn_, update_, collide_, bounce_;
  rhi::Owned<rhi::Sampler> point_;
  rhi::Owned<rhi::Texture> openSky_;  // 1x1 D32F at 1: the rain map when none is given
};

// The module in the frame (Renderer::technique<rain::Rain>("rain")): the simulation, the rain
// map (the scene's depth from above over the clusters, 128 x 128), and the drops drawn by
// geometry shader or by indexed manual instancing (tier key rain.draw).
// Reads "scene.depth" and "radiance"; publishes the radiance with the drops drawn over it.
class Rain : public Technique {
 public:
  const RainSimulation& simulation() const { return simulation_; }
  uint32_t clustersDrawn() const { return clustersDrawn_; }  // of the 3x3, in the view last frame

 protected:
  explicit Rain(rhi::Device& device, const RainSettings& settings, const glm::vec3& camera)
      : simulation_(device, settings, camera) {}
  RainSimulation simulation_;
  uint32_t clustersDrawn_ = 0;
};

}  // namespace squall::techniques::rain
