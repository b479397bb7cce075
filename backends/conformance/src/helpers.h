// What the cases share: coloured vertices in pixel coordinates, render targets, one-pass draws.
#pragma once

#include <squall/conformance.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <squall/conformance/texels.h>

namespace squall::conformance {

using rhi::Format;

// pos_color.vert's input: clip-space position and a colour.
struct ColorVertex {
  float x, y, z, w;
  float r, g, b, a;
};
rhi::VertexLayout colorVertexLayout();

// Framebuffer coordinates (pixels, y down, origin top-left) to NDC (y = -1 is the top edge).
inline float ndcX(double px, uint32_t width) { return float(px / width * 2.0 - 1.0); }
inline float ndcY(double py, uint32_t height) { return float(py / height * 2.0 - 1.0); }

// One triangle with vertices in framebuffer coordinates.
void appendTriangle(std::vector<ColorVertex>& out, std::array<std::array<double, 2>, 3> px, uint32_t width,
                    uint32_t height, std::array<float, 4> color, float z = 0);
// Two triangles covering pixels [x0, x1) x [y0, y1) at depth z.
void appendRect(std::vector<ColorVertex>& out, double x0, double y0, double x1, double y1, uint32_t width,
                uint32_t height, std::array<float, 4> color, float z = 0);

// common.glsl's kPalette: eight colours of exact 8-bit codes.
inline constexpr std::array<std::array<double, 4>, 8> kPalette{{{1, 0, 0, 1},
                                                                {0, 1, 0, 1},
                                                                {0, 0, 1, 1},
                                                                {1, 1, 0, 1},
                                                                {0, 1, 1, 1},
                                                                {1, 0, 1, 1},
                                                                {51 / 255.0, 102 / 255.0, 153 / 255.0, 1},
                                                                {204 / 255.0, 153 / 255.0, 102 / 255.0, 1}}};

// An 8-bit code as the float a shader or clear writes: code / 255.
constexpr float unorm8(int code) { return float(code) / 255.0f; }

rhi::Texture renderTarget(Context& ctx, Format format, uint32_t width, uint32_t height, std::string name,
                          uint32_t extraUsage = 0);
rhi::Buffer vertexBuffer(Context& ctx, const std::vector<ColorVertex>& vertices, std::string name);

// Draws vertices (pos_color.vert + color.frag, triangles, no depth) into a new width x height
// target of format cleared to clear, with blend, and reads it back.
rhi::ImageData drawColored(Context& ctx, Format format, uint32_t width, uint32_t height,
                           const std::vector<ColorVertex>& vertices, const rhi::BlendState& blend = {},
                           std::array<float, 4> clear = {0, 0, 0, 0});

// A pipeline drawing fullscreen.vert's one triangle (3 vertices, no vertex buffer) with a
// fragment shader.
rhi::Pipeline fullscreenPipeline(Context& ctx, std::string_view fragment,
                                 std::vector<rhi::ColorTargetState> targets, std::string name);

// Expected values of a whole image: fn(x, y) -> channel values.
template <class F>
Image makeExpected(uint32_t width, uint32_t height, uint32_t channels, F&& fn) {
  Image img(width, height, channels);
  for (uint32_t y = 0; y < height; ++y)
    for (uint32_t x = 0; x < width; ++x) img.set(x, y, fn(x, y));
  return img;
}

// The words of a buffer read back.
std::vector<uint32_t> readWords(Context& ctx, rhi::Buffer buffer);

// Registration, one per source file (called by cases()).
void registerClearCases(std::vector<Case>& out);
void registerRasterCases(std::vector<Case>& out);
void registerDrawCases(std::vector<Case>& out);
void registerComputeCases(std::vector<Case>& out);
void registerSamplingCases(std::vector<Case>& out);
void registerLayoutCases(std::vector<Case>& out);
void registerCopyCases(std::vector<Case>& out);
void registerErrorCases(std::vector<Case>& out);
void registerStoreCases(std::vector<Case>& out);      // cases_stores.cpp
void registerLinePointCases(std::vector<Case>& out);  // cases_lines_points.cpp

}  // namespace squall::conformance
