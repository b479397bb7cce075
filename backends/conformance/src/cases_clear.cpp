// Clear + readback of each attachment format: LoadOp::Clear in an empty render pass, then
// Device::readTexture. The clear values are chosen so that their encoding is exact, and the
// expected texels are written out by hand from the format definitions.
#include <bit>
#include <cmath>
#include <cstring>

#include "helpers.h"

namespace squall::conformance {

namespace {

constexpr uint32_t kW = 8, kH = 4;  // not square: a row/column swap shows

// Vulkan's float -> unorm/snorm conversion must return the exact integer when value * scale is
// one (and may otherwise return either neighbour). The GPU forms the product in fp32, so a clear
// value is exact only if float(value) * scale is an integer in fp32 arithmetic: checked here so
// that a bad choice of clear value is a visible case bug, not a flaky result.
void checkExactProduct(Context& ctx, float value, float scale) {
  const float product = value * scale;
  if (product != std::nearbyint(product))
    ctx.fail("case bug: clear value " + std::to_string(value) + " * " + std::to_string(scale) +
             " is not an integer in fp32");
}

rhi::ImageData clearAndRead(Context& ctx, Format format, std::array<float, 4> clear) {
  const bool depth = rhi::isDepthFormat(format);
  ctx.requireFormat(format, depth ? rhi::kFormatDepthTarget : rhi::kFormatRenderTarget,
                    depth ? "a depth attachment" : "a colour attachment");
  rhi::Texture t = renderTarget(ctx, format, kW, kH, ctx.caseName());
  rhi::CommandList cmd = ctx.device().commands(ctx.caseName());
  rhi::RenderPassDesc pass{.name = ctx.caseName()};
  if (depth)
    pass.depth = {.texture = t, .clear = clear[0]};
  else
    pass.colors = {{.texture = t, .clear = clear}};
  cmd.beginRenderPass(pass);
  cmd.endRenderPass();
  ctx.submitAndWait(std::move(cmd));
  return ctx.device().readTexture(t);
}

// An image every texel of which holds the same bytes.
template <class T, size_t N>
rhi::ImageData solid(Format format, const std::array<T, N>& texel) {
  rhi::ImageData img{.format = format, .width = kW, .height = kH, .bytes = {}};
  static_assert(sizeof(texel) > 0);
  const auto bytes = std::as_bytes(std::span(texel));
  for (uint32_t i = 0; i < kW * kH; ++i) img.bytes.insert(img.bytes.end(), bytes.begin(), bytes.end());
  return img;
}

// Exact: codes 51, 102, 204, 255 are k/255 and fp32 products are integers.
Result clearRgba8(Context& ctx) {
  const std::array<float, 4> clear{unorm8(51), unorm8(102), unorm8(204), 1.0f};
  for (float v : clear) checkExactProduct(ctx, v, 255.0f);
  const auto got = clearAndRead(ctx, Format::RGBA8Unorm, clear);
  ctx.compareExact(got, solid(Format::RGBA8Unorm, std::array<uint8_t, 4>{51, 102, 204, 255}), "clear");
  return ctx.result();
}

// +-1 level of the exact encoded value (Unit::Native is the 8-bit code, compared with the
// unrounded sRGB encoding of the linear clear value): Vulkan leaves the precision of the
// linear -> sRGB encode to the implementation (hardware uses tables or approximations of the
// transfer function; D3D allows 0.6 levels), so either code next to the exact value passes.
// Alpha is linear: 0.6 * 255 = 153, and must land within the same bound.
Result clearRgba8Srgb(Context& ctx) {
  const std::array<float, 4> clear{0.2f, 0.5f, 0.8f, 0.6f};
  const auto got = clearAndRead(ctx, Format::RGBA8Srgb, clear);
  ctx.compareImage(got, Image(kW, kH, 4, {clear[0], clear[1], clear[2], clear[3]}), {.threshold = 1.0},
                   "clear");
  return ctx.result();
}

// Exact: -64/127 and 127/127 give the fp32 integers -64 and 127.
Result clearRg8Snorm(Context& ctx) {
  const std::array<float, 4> clear{-64.0f / 127.0f, 1.0f, 0, 0};
  checkExactProduct(ctx, clear[0], 127.0f);
  const auto got = clearAndRead(ctx, Format::RG8Snorm, clear);
  ctx.compareExact(got, solid(Format::RG8Snorm, std::array<int8_t, 2>{-64, 127}), "clear");
  return ctx.result();
}

// Exact: -1.0 must become -127, not -128 (both decode to -1, but Vulkan's conversion of the
// integer -127.0 returns that integer).
Result clearR8Snorm(Context& ctx) {
  const auto got = clearAndRead(ctx, Format::R8Snorm, {-1.0f, 0, 0, 0});
  ctx.compareExact(got, solid(Format::R8Snorm, std::array<int8_t, 1>{-127}), "clear");
  return ctx.result();
}

// Exact: every value is a binary16 number. 0.5 = 0x3800, -2 = 0xC000, 65504 (the largest
// half) = 0x7BFF, 0.333251953125 (= 1365/4096, the half nearest 1/3) = 0x3555.
Result clearRgba16f(Context& ctx) {
  const auto got = clearAndRead(ctx, Format::RGBA16F, {0.5f, -2.0f, 65504.0f, 0.333251953125f});
  ctx.compareExact(got, solid(Format::RGBA16F, std::array<uint16_t, 4>{0x3800, 0xC000, 0x7BFF, 0x3555}),
                   "clear");
  return ctx.result();
}

// Exact: each value is representable. R = 1 + 2^-6 uses the last of 6 mantissa bits:
// exponent 15, mantissa 1 -> 0x3C1. G = 2: exponent 16 -> 0x400. B = 0.28125 = 2^-2 * 1.125:
// exponent 13, mantissa 4 of 5 bits -> 0x1A4. Packed R | G << 11 | B << 22.
Result clearR11g11b10f(Context& ctx) {
  const auto got = clearAndRead(ctx, Format::R11G11B10F, {1.015625f, 2.0f, 0.28125f, 0});
  const uint32_t expected = 0x3C1u | (0x400u << 11) | (0x1A4u << 22);
  ctx.check(packR11G11B10(1.015625, 2.0, 0.28125) == expected, "case bug: host R11G11B10F encoder");
  ctx.compareExact(got, solid(Format::R11G11B10F, std::array<uint32_t, 1>{expected}), "clear");
  return ctx.result();
}

// Exact: a float32 clear into a float32 target is a copy of its bits.
Result clearR32f(Context& ctx) {
  const float v = -3.14159274f;
  const auto got = clearAndRead(ctx, Format::R32F, {v, 0, 0, 0});
  ctx.compareExact(got, solid(Format::R32F, std::array<uint32_t, 1>{std::bit_cast<uint32_t>(v)}), "clear");
  return ctx.result();
}

// Exact, as above; a tiny normal and a value with all mantissa bits in use.
Result clearRg32f(Context& ctx) {
  const float r = 1e-30f, g = -12345.678f;
  const auto got = clearAndRead(ctx, Format::RG32F, {r, g, 0, 0});
  ctx.compareExact(
      got, solid(Format::RG32F, std::array<uint32_t, 2>{std::bit_cast<uint32_t>(r), std::bit_cast<uint32_t>(g)}),
      "clear");
  return ctx.result();
}

// Exact: 0.375 is a float32 and D32F stores float32.
Result clearD32f(Context& ctx) {
  const auto got = clearAndRead(ctx, Format::D32F, {0.375f, 0, 0, 0});
  ctx.compareExact(got, solid(Format::D32F, std::array<float, 1>{0.375f}), "clear");
  return ctx.result();
}

}  // namespace

void registerClearCases(std::vector<Case>& out) {
  out.push_back({"clear_rgba8", "clear RGBA8Unorm to exact 8-bit codes and read back", clearRgba8});
  out.push_back({"clear_rgba8_srgb", "clear RGBA8Srgb: the sRGB encoding of linear values", clearRgba8Srgb});
  out.push_back({"clear_rg8_snorm", "clear RG8Snorm to -64/127 and 1", clearRg8Snorm});
  out.push_back({"clear_r8_snorm", "clear R8Snorm to -1 (code -127)", clearR8Snorm});
  out.push_back({"clear_rgba16f", "clear RGBA16F to exact halves", clearRgba16f});
  out.push_back({"clear_r11g11b10f", "clear R11G11B10F to exact 11/10-bit floats", clearR11g11b10f});
  out.push_back({"clear_r32f", "clear R32F: the clear's bits", clearR32f});
  out.push_back({"clear_rg32f", "clear RG32F: the clear's bits", clearRg32f});
  out.push_back({"clear_d32f", "clear a D32F depth attachment and read it back", clearD32f});
}

}  // namespace squall::conformance
