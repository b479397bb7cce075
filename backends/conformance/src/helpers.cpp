#include "helpers.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace squall::conformance {

rhi::VertexLayout colorVertexLayout() {
  return {.buffers = {{.stride = sizeof(ColorVertex), .perInstance = false}},
          .attributes = {{.location = 0, .format = rhi::VertexFormat::Float4, .offset = 0, .buffer = 0},
                         {.location = 1, .format = rhi::VertexFormat::Float4, .offset = 16, .buffer = 0}}};
}

void appendTriangle(std::vector<ColorVertex>& out, std::array<std::array<double, 2>, 3> px, uint32_t width,
                    uint32_t height, std::array<float, 4> color, float z) {
  for (const auto& p : px)
    out.push_back({ndcX(p[0], width), ndcY(p[1], height), z, 1.0f, color[0], color[1], color[2], color[3]});
}

void appendRect(std::vector<ColorVertex>& out, double x0, double y0, double x1, double y1, uint32_t width,
                uint32_t height, std::array<float, 4> color, float z) {
  appendTriangle(out, {{{x0, y0}, {x1, y0}, {x0, y1}}}, width, height, color, z);
  appendTriangle(out, {{{x1, y0}, {x1, y1}, {x0, y1}}}, width, height, color, z);
}

rhi::Texture renderTarget(Context& ctx, Format format, uint32_t width, uint32_t height, std::string name,
                          uint32_t extraUsage) {
  return ctx.texture({.type = rhi::TextureType::Tex2D,
                      .format = format,
                      .width = width,
                      .height = height,
                      .usage = rhi::kTextureRenderTarget | extraUsage,
                      .name = std::move(name)});
}

rhi::Buffer vertexBuffer(Context& ctx, const std::vector<ColorVertex>& vertices, std::string name) {
  return ctx.buffer({.size = vertices.size() * sizeof(ColorVertex), .usage = rhi::kBufferVertex, .name = std::move(name)},
                    rhi::bytesOf(vertices));
}

rhi::ImageData drawColored(Context& ctx, Format format, uint32_t width, uint32_t height,
                           const std::vector<ColorVertex>& vertices, const rhi::BlendState& blend,
                           std::array<float, 4> clear) {
  const std::string name = ctx.caseName();
  rhi::Texture target = renderTarget(ctx, format, width, height, name + "-target");
  rhi::Buffer vb = vertexBuffer(ctx, vertices, name + "-vertices");
  rhi::Pipeline p = ctx.pipeline(rhi::GraphicsPipelineDesc{
      .vertex = ctx.shader("pos_color.vert"),
      .fragment = ctx.shader("color.frag"),
      .vertexLayout = colorVertexLayout(),
      .colorTargets = {{.format = format, .blend = blend}},
      .name = name});
  rhi::CommandList cmd = ctx.device().commands(name);
  cmd.beginRenderPass({.name = name, .colors = {{.texture = target, .clear = clear}}});
  cmd.setPipeline(p);
  cmd.setVertexBuffer(0, vb);
  cmd.draw(uint32_t(vertices.size()));
  cmd.endRenderPass();
  ctx.submitAndWait(std::move(cmd));
  return ctx.device().readTexture(target);
}

rhi::Pipeline fullscreenPipeline(Context& ctx, std::string_view fragment,
                                 std::vector<rhi::ColorTargetState> targets, std::string name) {
  return ctx.pipeline(rhi::GraphicsPipelineDesc{.vertex = ctx.shader("fullscreen.vert"),
                                                .fragment = ctx.shader(fragment),
                                                .colorTargets = std::move(targets),
                                                .name = std::move(name)});
}

std::array<double, 4> bilinearClamp(const Image& t, double u, double v) {
  const double x = u - 0.5, y = v - 0.5;
  const double fx = std::floor(x), fy = std::floor(y);
  const double ax = x - fx, ay = y - fy;
  auto texel = [&](double i, double j, uint32_t c) {
    const uint32_t ci = uint32_t(std::clamp(i, 0.0, double(t.width - 1)));
    const uint32_t cj = uint32_t(std::clamp(j, 0.0, double(t.height - 1)));
    return t.at(ci, cj, c);
  };
  std::array<double, 4> out{0, 0, 0, 0};
  for (uint32_t c = 0; c < t.channels; ++c)
    out[c] = (1 - ax) * (1 - ay) * texel(fx, fy, c) + ax * (1 - ay) * texel(fx + 1, fy, c) +
             (1 - ax) * ay * texel(fx, fy + 1, c) + ax * ay * texel(fx + 1, fy + 1, c);
  return out;
}

std::vector<uint32_t> readWords(Context& ctx, rhi::Buffer buffer) {
  const std::vector<std::byte> bytes = ctx.device().readBuffer(buffer);
  std::vector<uint32_t> words(bytes.size() / 4);
  std::memcpy(words.data(), bytes.data(), words.size() * 4);
  return words;
}

}  // namespace squall::conformance
