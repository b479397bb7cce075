// What the frame's passes share: the device, the uploaded scene, the pipelines, this frame's
// uniforms and the settings read from the tier. Private to techniques/src.
#pragma once

#include <squall/rhi/device.h>
#include <squall/techniques/frame.h>
#include <squall/techniques/frame_graph.h>

#include "rain/rain_simulation.h"

#include <array>
#include <glm/mat4x4.hpp>
#include <glm/vec4.hpp>
#include <vector>

namespace squall::techniques::passes {

// std140 image of FrameUniforms in shaders/frame_common.glsl: only mat4 and vec4 members, so
// the C++ layout is the GLSL layout.
struct FrameUniforms {
  glm::mat4 viewProj;
  glm::mat4 invViewProj;
  std::array<glm::mat4, 4> cascadeViewProj;
  glm::vec4 cameraPosition, cameraForward, sunDirection, sunIlluminance;
  glm::vec4 skyAmbient, skyZenith, skyHorizon;
  glm::vec4 cascadeFar, cascadeTexel, shadowParams, depthParams, outputSize, toneParams;
};
static_assert(sizeof(FrameUniforms) == 6 * 64 + 13 * 16);

struct DrawConstants {
  glm::mat4 model;
  glm::vec4 baseColor;
  glm::vec4 material;  // roughness, metallic, water, unused
};

// The scene on the device: one vertex and index buffer per mesh, textures with mips.
struct GpuMesh {
  rhi::Buffer vertices, indices;
  uint32_t indexCount = 0;
};
struct GpuDraw {  // one instance
  uint32_t mesh = 0, material = 0;
  glm::mat4 transform;
  glm::vec3 worldMin, worldMax;
};
struct GpuMaterial {
  DrawConstants constants;
  rhi::Texture baseColor, metallicRoughness;  // the white texture when the material has none
};

struct Settings {
  uint32_t shadowSize = 0, cascades = 0, pcfTaps = 0;
  float shadowDistance = 0;
  bool pcf = false;
  bool halfLighting = false;
  bool reinhard = false;
  float exposureBias = 1;
};

// Rain drawing (the simulation is rain::RainSimulation).
struct RainDrawConstants {
  glm::vec4 streak;  // exposure time (s), pixel angle, opacity, bounce (0/1)
};

struct FrameContext {
  rhi::Device& device;
  RenderSize size;
  Settings settings;
  std::vector<GpuMesh> meshes;
  std::vector<GpuMaterial> materials;
  std::vector<GpuDraw> draws;
  std::vector<rhi::Texture> textures;
  rhi::Texture white, noShadow;  // 1x1 stand-ins (sampled where a pass is not scheduled)
  rhi::Sampler materialSampler, pointClamp, shadowCompare;
  rhi::Pipeline gbuffer, shadow, depthDownsample, lighting, upsample, tonemap;
  rhi::Pipeline rainGeometry, rainInstanced;  // made only for a rainy scene, by the tier's rain.draw
  rhi::Buffer rainQuadIndices;                // the instanced path's index buffer (6 per drop)
  glm::mat4 rainMapViewProj{1};
  float pixelAngle = 0;                       // 2 tan(fovY / 2) / height
  uint32_t rainClustersDrawn = 0;             // by the last frame's rain_draw
  FrameUniforms uniforms;
  bool sunUp = false;
};

// The passes, each adding itself to the graph and returning what it produces.
struct GBuffer {
  GraphTexture albedo, normal, depth;
};
GraphTexture addShadowPass(FrameGraph& graph, FrameContext& ctx);
GBuffer addGBufferPass(FrameGraph& graph, FrameContext& ctx);
GraphTexture addDepthDownsamplePass(FrameGraph& graph, FrameContext& ctx, GraphTexture depth);
GraphTexture addLightingPass(FrameGraph& graph, FrameContext& ctx, const GBuffer& g, GraphTexture shadowMap, bool half);
GraphTexture addUpsamplePass(FrameGraph& graph, FrameContext& ctx, const std::string& name, GraphTexture halfColor,
                             GraphTexture halfDepth, GraphTexture fullDepth);
void addTonemapPass(FrameGraph& graph, FrameContext& ctx, GraphTexture radiance, GraphTexture output);
// The rain map: the scene's depth seen from above over the rain clusters (128 x 128, D32F).
GraphTexture addRainMapPass(FrameGraph& graph, FrameContext& ctx);
// Rain and bounce drops over the radiance, depth-tested against the G-buffer's depth; only the
// clusters inside the view frustum are drawn.
void addRainDrawPass(FrameGraph& graph, FrameContext& ctx, const rain::RainSimulation& sim, const rain::RainGraph& rg,
                     GraphTexture radiance, GraphTexture depth);

// Fills the cascades of ctx.uniforms for this camera and sun.
void fitCascades(FrameContext& ctx, const glm::mat4& view, float fovY, float aspect, float nearPlane,
                 const glm::vec3& boundsMin, const glm::vec3& boundsMax);

bool inFrustum(const glm::mat4& viewProj, const glm::vec3& mn, const glm::vec3& mx);

inline void drawMesh(rhi::CommandList& cmd, const GpuMesh& m) {
  cmd.setVertexBuffer(0, m.vertices);
  cmd.setIndexBuffer(m.indices, rhi::IndexType::Uint32);
  cmd.drawIndexed(m.indexCount);
}

}  // namespace squall::techniques::passes
