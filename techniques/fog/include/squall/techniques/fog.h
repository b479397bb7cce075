// The fog module: volumetric fog in a camera-frustum-aligned volume of froxels filled by compute
// shaders (Wronski, "Volumetric Fog", SIGGRAPH 2014), integrated front to back energy-conserving
// (Hillaire, SIGGRAPH 2015), reprojected from frame to frame; and, on devices without compute, the
// closed form of unshadowed exponential height fog per pixel. Made only when the scene's weather
// has fog (weather.fog.density > 0): without it no pass is declared and nothing is allocated.
//
// Passes: fog_froxel and fog_integrate (Screen phase), fog_apply (Composite, before the rain:
// modules run in list order within a phase); or fog_analytic alone (Composite).
// Reads "scene.depth", "radiance" and, when the frame has one, "shadow.map"; produces "radiance".
#pragma once

#include <squall/techniques/technique.h>

#include <cstdint>
#include <glm/mat4x4.hpp>
#include <glm/vec4.hpp>

namespace squall::techniques::fog {

// The volume's shape (tier keys fog.width, fog.height, fog.slices, fog.range, fog.distribution).
// Slice boundary s = 0..slices is at view-axis depth range * (s / slices)^distribution.
struct FogGrid {
  uint32_t width = 160, height = 90, slices = 64;
  float range = 100;                // metres along the view axis
  float distribution = 2;           // 1: uniform slices; above 1: denser near the camera
  float sliceDepth(float s) const;  // view-axis depth of boundary s (continuous)
  uint64_t texels() const { return uint64_t(width) * height * slices; }
};

// std140 image of FogUniforms in shaders/fog/fog_common.glsl (only mat4 and vec4 members).
struct FogUniforms {
  glm::mat4 prevViewProj{1};
  glm::vec4 grid{0}, slicing{0}, medium{0}, phase{0}, wind{0}, prevCamera{0}, prevForward{0};
};
static_assert(sizeof(FogUniforms) == 64 + 7 * 16);

// The front-to-back integration (shaders/fog/fog_integrate.glsl) as a pass of its own: the
// module records it each frame; tests run it on a medium they wrote.
class FogIntegrator {
 public:
  FogIntegrator(rhi::Device& device, rhi::Format format);  // RGBA16F or RGBA32F volumes
  // Inside a command list, outside a render pass: medium (rgb S, a sigma_t per froxel) into
  // integral (rgb in-scattered light to each slice's far boundary, a transmittance). Only the
  // camera's position, view axis and invViewProj of `frame` are read.
  void record(rhi::CommandList& cmd, const FrameUniforms& frame, const FogUniforms& fog, rhi::Texture medium,
              rhi::Texture integral) const;

 private:
  rhi::Owned<rhi::Shader> shader_;
  rhi::Owned<rhi::Pipeline> pipeline_;
  rhi::Owned<rhi::Sampler> point_;
};

class Fog : public Technique {
 public:
  virtual bool froxels() const = 0;  // false: the analytic fallback (no volume)
  virtual const FogGrid& grid() const = 0;
  virtual rhi::Format format() const = 0;
  // After a frame (froxels only): this frame's medium, after the temporal blend (the history
  // the next frame reprojects), and its integral. The history can be overwritten by a test.
  virtual rhi::Texture medium() const = 0;
  virtual rhi::Texture integral() const = 0;
  virtual const FogUniforms& uniforms() const = 0;  // of the last frame
  // n of the last frame's history weight n / (n + 1): the frames its history averaged (all since
  // the camera and the medium last moved, else at most fog.history_frames - 1; 0: it read none,
  // after a cut or without temporal accumulation).
  virtual uint32_t historyFrames() const = 0;
};

// The fog module's entry (frame/registry.cpp).
TechniqueEntry entry();

}  // namespace squall::techniques::fog
