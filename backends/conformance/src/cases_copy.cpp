// Copies (buffer, texture, between them; mips and layers; bit preservation) and timestamps.
// Copies are exact: bytes in, the same bytes out.
#include <cstring>

#include "helpers.h"

namespace squall::conformance {

namespace {

std::vector<uint32_t> patternWords(size_t n, uint32_t seed) {
  std::vector<uint32_t> w(n);
  for (size_t i = 0; i < n; ++i) w[i] = (uint32_t(i) * 0x01000193u) ^ seed;
  return w;
}

// fillBuffer, a 100-byte copyBuffer between 4-aligned offsets, a 3-byte copy at odd offsets,
// updateBuffer, then a copy into a Readback buffer read through map(). The host applies the same
// operations to its own bytes.
Result copyBufferCase(Context& ctx) {
  const size_t size = 256;
  const auto src = patternWords(size / 4, 0xA5A5A5A5u);
  const std::array<uint32_t, 2> update{0x11223344u, 0x55667788u};
  rhi::Buffer a = ctx.buffer({.size = size, .name = "copy-src"}, rhi::bytesOf(src));
  rhi::Buffer b = ctx.buffer({.size = size, .name = "copy-dst"});
  rhi::Buffer rb = ctx.buffer({.size = size, .memory = rhi::Memory::Readback, .name = "copy-readback"});
  rhi::CommandList cmd = ctx.device().commands("copy_buffer");
  cmd.fillBuffer(b, 0, size, 0xDEADBEEFu);
  cmd.copyBuffer(a, 16, b, 64, 100);
  cmd.copyBuffer(a, 1, b, 5, 3);
  cmd.updateBuffer(b, 200, rhi::bytesOf(update));
  cmd.copyBuffer(b, 0, rb, 0, size);
  ctx.submitAndWait(std::move(cmd));

  std::vector<std::byte> expected(size);
  const std::vector<uint32_t> fill(size / 4, 0xDEADBEEFu);
  std::memcpy(expected.data(), fill.data(), size);
  std::memcpy(expected.data() + 64, reinterpret_cast<const std::byte*>(src.data()) + 16, 100);
  std::memcpy(expected.data() + 5, reinterpret_cast<const std::byte*>(src.data()) + 1, 3);
  std::memcpy(expected.data() + 200, update.data(), 8);
  const std::span<std::byte> mapped = ctx.device().map(rb);
  ctx.expectBytes(mapped, expected, "readback buffer (map)");
  ctx.expectBytes(ctx.device().readBuffer(b), expected, "destination (readBuffer)");
  ctx.expectBytes(ctx.device().readBuffer(b, 64, 100), std::span(expected).subspan(64, 100),
                  "readBuffer of a range");
  return ctx.result();
}

// RGBA8 8x8 source. copyTexture of a 4x3 region (2, 1) -> (1, 4); copyTextureToBuffer of a 5x4
// region at (3, 2) to buffer offset 16 and back with copyBufferToTexture to (0, 0) of a third
// texture; copyTexture of the 2x2 corner into mip 1, layer 1 of an array.
Result copyTextureCase(Context& ctx) {
  const uint32_t n = 8;
  auto texel = [](uint32_t x, uint32_t y) {
    return std::array<double, 4>{x * 30 / 255.0, y * 30 / 255.0, (x ^ y) * 20 / 255.0, 1};
  };
  const auto srcImage = makeImage(Format::RGBA8Unorm, n, n, texel);
  const auto zero = makeImage(Format::RGBA8Unorm, n, n, [](uint32_t, uint32_t) { return std::array<double, 4>{}; });
  auto make = [&](const char* name) {
    rhi::Texture t = ctx.texture({.format = Format::RGBA8Unorm, .width = n, .height = n, .name = name});
    ctx.device().writeTexture(t, zero.bytes);
    return t;
  };
  rhi::Texture a = ctx.texture({.format = Format::RGBA8Unorm, .width = n, .height = n, .name = "copy-a"});
  ctx.device().writeTexture(a, srcImage.bytes);
  rhi::Texture b = make("copy-b");
  rhi::Texture c = make("copy-c");
  rhi::Texture arr = ctx.texture({.type = rhi::TextureType::Tex2DArray, .format = Format::RGBA8Unorm, .width = 4,
                                  .height = 4, .layers = 2, .mips = 2, .name = "copy-array"});
  ctx.device().writeTexture(arr, std::vector<std::byte>(2 * 2 * 4, std::byte{0}), {.mip = 1, .layer = 1});
  rhi::Buffer buf = ctx.buffer({.size = 16 + 5 * 4 * 4, .name = "copy-staging"});
  rhi::CommandList cmd = ctx.device().commands("copy_texture");
  cmd.copyTexture(a, b, {.srcX = 2, .srcY = 1, .dstX = 1, .dstY = 4, .width = 4, .height = 3});
  cmd.copyTextureToBuffer(a, buf, {.bufferOffset = 16, .x = 3, .y = 2, .width = 5, .height = 4});
  cmd.copyBufferToTexture(buf, c, {.bufferOffset = 16, .width = 5, .height = 4});
  cmd.copyTexture(a, arr, {.dstMip = 1, .dstLayer = 1, .width = 2, .height = 2});
  ctx.submitAndWait(std::move(cmd));

  using V = std::array<double, 4>;
  ctx.compareExact(ctx.device().readTexture(b), makeImage(Format::RGBA8Unorm, n, n, [&](uint32_t x, uint32_t y) {
                     return x >= 1 && x < 5 && y >= 4 && y < 7 ? texel(x + 1, y - 3) : V{};
                   }),
                   "copyTexture region");
  std::vector<std::byte> packed;
  for (uint32_t y = 2; y < 6; ++y) {
    const std::byte* row = srcImage.texel(3, y);
    packed.insert(packed.end(), row, row + 5 * 4);
  }
  ctx.expectBytes(ctx.device().readBuffer(buf, 16), packed, "copyTextureToBuffer: tightly packed rows");
  ctx.compareExact(ctx.device().readTexture(c), makeImage(Format::RGBA8Unorm, n, n, [&](uint32_t x, uint32_t y) {
                     return x < 5 && y < 4 ? texel(x + 3, y + 2) : V{};
                   }),
                   "copyBufferToTexture region");
  ctx.compareExact(ctx.device().readTexture(arr, 1, 1), makeImage(Format::RGBA8Unorm, 2, 2, texel),
                   "copyTexture into mip 1, layer 1");
  return ctx.result();
}

// Copies move bits, not values: RGBA16F texels holding a NaN with a payload, -0, the smallest
// subnormal, +-infinity, the largest half, another NaN and a normal number survive copyTexture and
// copyTextureToBuffer unchanged (a copy that converts through float would canonicalise NaNs or
// flush the subnormal).
Result copyPreservesBits(Context& ctx) {
  const std::array<uint16_t, 8> halves{0x7E01, 0x8000, 0x0001, 0x7C00, 0xFC00, 0x7BFF, 0xFFFF, 0x3555};
  rhi::Texture a = ctx.texture({.format = Format::RGBA16F, .width = 2, .height = 1, .name = "bits-a"});
  rhi::Texture b = ctx.texture({.format = Format::RGBA16F, .width = 2, .height = 1, .name = "bits-b"});
  ctx.device().writeTexture(a, rhi::bytesOf(halves));
  rhi::Buffer buf = ctx.buffer({.size = sizeof(halves), .name = "bits-buffer"});
  rhi::CommandList cmd = ctx.device().commands("copy_preserves_bits");
  cmd.copyTexture(a, b);
  cmd.copyTextureToBuffer(b, buf);
  ctx.submitAndWait(std::move(cmd));
  ctx.expectBytes(ctx.device().readTexture(b).bytes, rhi::bytesOf(halves), "copyTexture");
  ctx.expectBytes(ctx.device().readBuffer(buf), rhi::bytesOf(halves), "copyTextureToBuffer");
  return ctx.result();
}

// Three timed passes in one submission (a render pass, a copy pass, a render pass): the device's
// timings name them in order and each begin <= end <= the next begin.
Result timestampsMonotonic(Context& ctx) {
  ctx.require(ctx.caps().timestamps, "timestamps");
  rhi::Texture t = renderTarget(ctx, Format::RGBA8Unorm, 64, 64, "timed-target");
  rhi::Buffer buf = ctx.buffer({.size = 1 << 16, .name = "timed-buffer"});
  rhi::CommandList cmd = ctx.device().commands("timestamps", {.timestamps = true});
  cmd.beginRenderPass({.name = "first", .colors = {{.texture = t, .clear = {1, 0, 0, 1}}}});
  cmd.endRenderPass();
  cmd.beginPass("second");
  cmd.fillBuffer(buf, 0, 1 << 16, 7);
  cmd.endPass();
  cmd.beginRenderPass({.name = "third", .colors = {{.texture = t, .load = rhi::LoadOp::Load}}});
  cmd.endRenderPass();
  const rhi::SubmitId id = ctx.submitAndWait(std::move(cmd));
  const std::vector<rhi::PassTiming> timings = ctx.device().timings(id);
  const std::vector<std::string> names{"first", "second", "third"};
  std::string got;
  for (const auto& p : timings) got += (got.empty() ? "" : ", ") + p.name;
  if (!ctx.check(timings.size() == names.size(), "expected timings of first, second, third; got: " + got))
    return ctx.result();
  for (size_t i = 0; i < timings.size(); ++i) {
    const auto& p = timings[i];
    ctx.check(p.name == names[i], "timing " + std::to_string(i) + " is '" + p.name + "', expected '" + names[i] + "'");
    ctx.check(p.beginNs <= p.endNs, "pass '" + p.name + "' ends (" + std::to_string(p.endNs) + " ns) before it begins (" +
                                        std::to_string(p.beginNs) + " ns)");
    if (i + 1 < timings.size())
      ctx.check(p.endNs <= timings[i + 1].beginNs, "pass '" + timings[i + 1].name + "' begins (" +
                                                       std::to_string(timings[i + 1].beginNs) + " ns) before '" +
                                                       p.name + "' ends (" + std::to_string(p.endNs) + " ns)");
  }
  ctx.note("pass times (ns): " + std::to_string(timings[0].endNs - timings[0].beginNs) + ", " +
           std::to_string(timings[1].endNs - timings[1].beginNs) + ", " +
           std::to_string(timings[2].endNs - timings[2].beginNs));
  return ctx.result();
}

}  // namespace

void registerCopyCases(std::vector<Case>& out) {
  out.push_back({"copy_buffer", "fillBuffer, copyBuffer, updateBuffer, a Readback buffer's map()", copyBufferCase});
  out.push_back({"copy_texture", "copyTexture and buffer<->texture copies of regions, mips and layers", copyTextureCase});
  out.push_back({"copy_preserves_bits", "copies keep NaN payloads, -0 and subnormals of RGBA16F", copyPreservesBits});
  out.push_back({"timestamps_monotonic", "per-pass timestamps in order: begin <= end <= next begin", timestampsMonotonic});
}

}  // namespace squall::conformance
