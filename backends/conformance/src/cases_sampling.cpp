// Sampling: nearest and linear filtering, address modes, explicit LOD on a mip chain, 2D
// arrays, 3D textures, and sampling a half-resolution render target at full resolution.
//
// Nearest sampling at texel centres returns a texel exactly, so those results are compared
// exactly (an 8-bit texel written to an 8-bit target keeps its code). Linear filtering is
// compared with bilinear maths on the host at 1 8-bit level: the cases choose coordinates whose
// weights are multiples of 1/8 (exact with Vulkan's minimum of 4 sub-texel bits), but hardware
// filters in reduced precision (fixed-point weights and products, 8-bit results for 8-bit
// textures on some GPUs and on llvmpipe), which may move the result by up to a level.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "helpers.h"

namespace squall::conformance {

namespace {

using V = std::array<double, 4>;

// A texture of the given desc filled with data (every layer/slice, mip 0).
rhi::Texture uploaded(Context& ctx, const rhi::TextureDesc& desc, const std::vector<std::byte>& data) {
  rhi::Texture t = ctx.texture(desc);
  const uint32_t layers = desc.type == rhi::TextureType::Tex3D ? desc.depth : desc.layers;
  ctx.device().writeTexture(t, data, {.layerCount = layers});
  return t;
}

// A 4x4 RGBA8 pattern of distinct, unevenly spaced codes (so that filtering weights show).
V patternTexel(uint32_t i, uint32_t j) {
  return {(10 + 20.0 * i * i) / 255, 80.0 * j / 255, 60.0 * (i ^ j) / 255, (255 - 17.0 * (i + j)) / 255};
}
Image patternImage() { return makeExpected(4, 4, 4, patternTexel); }
rhi::Texture patternTexture(Context& ctx) {
  return uploaded(ctx, {.format = Format::RGBA8Unorm, .width = 4, .height = 4, .name = "pattern"},
                  makeImage(Format::RGBA8Unorm, 4, 4, patternTexel).bytes);
}

struct SamplePush {
  float scale[2];
  float bias[2];
};

// Renders sample_fullscreen.frag (uv = fragCoord * scale + bias) sampling tex into a new target.
rhi::ImageData sampleFullscreen(Context& ctx, rhi::Texture tex, const rhi::SamplerDesc& sampler, Format format,
                                uint32_t w, uint32_t h, SamplePush push) {
  rhi::Texture out = renderTarget(ctx, format, w, h, ctx.caseName() + "-out");
  rhi::Sampler s = ctx.sampler(sampler);
  rhi::Pipeline p = fullscreenPipeline(ctx, "sample_fullscreen.frag", {{.format = format}}, ctx.caseName());
  rhi::CommandList cmd = ctx.device().commands(ctx.caseName());
  cmd.beginRenderPass({.name = ctx.caseName(), .colors = {{.texture = out}}});
  cmd.setPipeline(p);
  cmd.bindTexture("tex", tex, s);
  cmd.pushConstants(push);
  cmd.draw(3);
  cmd.endRenderPass();
  ctx.submitAndWait(std::move(cmd));
  return ctx.device().readTexture(out);
}

// Rows [y0, y0 + rows) of an image.
rhi::ImageData rowsOf(const rhi::ImageData& img, uint32_t y0, uint32_t rows) {
  const size_t rowBytes = size_t(img.width) * rhi::formatInfo(img.format).bytesPerTexel;
  rhi::ImageData out{.format = img.format, .width = img.width, .height = rows, .bytes = {}};
  out.bytes.assign(img.bytes.begin() + y0 * rowBytes, img.bytes.begin() + (y0 + rows) * rowBytes);
  return out;
}

const rhi::SamplerDesc kNearestClamp{.addressU = rhi::AddressMode::ClampToEdge,
                                         .addressV = rhi::AddressMode::ClampToEdge,
                                         .addressW = rhi::AddressMode::ClampToEdge};

// 4x4 texels magnified 4x; pixel centres map inside texels (no ties): exact.
Result sampleNearest(Context& ctx) {
  ctx.requireFormat(Format::RGBA8Unorm, rhi::kFormatSampled, "a sampled texture");
  const auto got = sampleFullscreen(ctx, patternTexture(ctx), kNearestClamp, Format::RGBA8Unorm, 16, 16,
                                    {{1 / 16.0f, 1 / 16.0f}, {0, 0}});
  ctx.compareExact(got, makeImage(Format::RGBA8Unorm, 16, 16, [](uint32_t x, uint32_t y) {
                     return patternTexel(x / 4, y / 4);
                   }),
                   "nearest");
  return ctx.result();
}

// 4x4 texels magnified 4x with LINEAR, clamp to edge, into RGBA32F (no second quantisation):
// texel-space coordinates (x + 0.5) / 4 - 0.5 have fractions 1/8, 3/8, 5/8, 7/8. Tolerance:
// 1 level (see the top of this file).
Result sampleLinear(Context& ctx) {
  ctx.requireFormat(Format::RGBA8Unorm, rhi::kFormatSampled | rhi::kFormatFilter, "a filtered texture");
  ctx.requireFormat(Format::RGBA32F, rhi::kFormatRenderTarget, "a colour attachment");
  rhi::SamplerDesc linear = kNearestClamp;
  linear.minFilter = linear.magFilter = rhi::Filter::Linear;
  const auto got =
      sampleFullscreen(ctx, patternTexture(ctx), linear, Format::RGBA32F, 16, 16, {{1 / 16.0f, 1 / 16.0f}, {0, 0}});
  const Image texels = patternImage();
  ctx.compareImage(got, makeExpected(16, 16, 4, [&](uint32_t x, uint32_t y) {
                     return bilinearClamp(texels, (x + 0.5) / 4, (y + 0.5) / 4);
                   }),
                   {.threshold = 1.0, .unit = Unit::Levels8}, "linear");
  return ctx.result();
}

// uv from -1 to 2 over 24 pixels (uv = (x + 0.5) / 8 - 1): texel index floor(x / 2) - 4, from
// -4 to 7, wrapped by each address mode (Vulkan's definitions: repeat i mod 4; clamp to [0, 3];
// mirrored repeat t = i mod 8, t < 4 ? t : 7 - t). Nearest at texel interiors: exact.
Result sampleAddressModes(Context& ctx) {
  ctx.requireFormat(Format::RGBA8Unorm, rhi::kFormatSampled, "a sampled texture");
  rhi::Texture tex = patternTexture(ctx);
  struct Mode {
    rhi::AddressMode mode;
    const char* name;
    int (*wrap)(int);
  };
  const Mode modes[] = {
      {rhi::AddressMode::Repeat, "repeat", [](int i) { return ((i % 4) + 4) % 4; }},
      {rhi::AddressMode::ClampToEdge, "clamp", [](int i) { return std::clamp(i, 0, 3); }},
      {rhi::AddressMode::MirroredRepeat, "mirrored repeat", [](int i) {
         const int t = ((i % 8) + 8) % 8;
         return t < 4 ? t : 7 - t;
       }}};
  for (const Mode& m : modes) {
    const rhi::SamplerDesc s{.addressU = m.mode, .addressV = m.mode, .name = m.name};
    const auto got = sampleFullscreen(ctx, tex, s, Format::RGBA8Unorm, 24, 24, {{0.125f, 0.125f}, {-1, -1}});
    ctx.compareExact(got, makeImage(Format::RGBA8Unorm, 24, 24, [&](uint32_t x, uint32_t y) {
                       return patternTexel(uint32_t(m.wrap(int(x / 2) - 4)), uint32_t(m.wrap(int(y / 2) - 4)));
                     }),
                     m.name);
  }
  return ctx.result();
}

// A 16x16 texture with 5 mips, each a solid colour c_m uploaded with writeTexture. Row 0:
// textureLod at lod m through a nearest-mip sampler returns c_m: exact but for the float
// conversion of code / 255 (0.01 levels). Row 1: lod m + 0.25 through a linear-mip sampler is
// 0.75 c_m + 0.25 c_(m+1) (c_4 past the last mip): 1 level (mip weights are quantised too).
Result sampleLodMipChain(Context& ctx) {
  ctx.requireFormat(Format::RGBA8Unorm, rhi::kFormatSampled | rhi::kFormatFilter, "a filtered texture");
  ctx.requireFormat(Format::RGBA32F, rhi::kFormatRenderTarget, "a colour attachment");
  const uint32_t mips = 5;
  auto color = [](uint32_t m) { return V{60.0 * m / 255, (255 - 60.0 * m) / 255, (m % 2) * 200.0 / 255, 1}; };
  rhi::Texture tex =
      ctx.texture({.format = Format::RGBA8Unorm, .width = 16, .height = 16, .mips = mips, .name = "mip-chain"});
  for (uint32_t m = 0; m < mips; ++m) {
    const uint32_t size = 16 >> m;
    ctx.device().writeTexture(tex, makeImage(Format::RGBA8Unorm, size, size, [&](uint32_t, uint32_t) {
                                     return color(m);
                                   }).bytes,
                              {.mip = m});
  }
  rhi::Sampler nearestMip = ctx.sampler({.name = "nearest-mip"});
  rhi::Sampler linearMip = ctx.sampler({.minFilter = rhi::Filter::Linear,
                                        .magFilter = rhi::Filter::Linear,
                                        .mipFilter = rhi::Filter::Linear,
                                        .name = "linear-mip"});
  rhi::Texture out = renderTarget(ctx, Format::RGBA32F, mips, 2, "lod-out");
  rhi::Pipeline p = fullscreenPipeline(ctx, "sample_lod.frag", {{.format = Format::RGBA32F}}, "sample_lod");
  rhi::CommandList cmd = ctx.device().commands("sample_lod_mip_chain");
  cmd.beginRenderPass({.name = "lod", .colors = {{.texture = out}}});
  cmd.setPipeline(p);
  cmd.bindTexture("nearestMips", tex, nearestMip);
  cmd.bindTexture("linearMips", tex, linearMip);
  cmd.draw(3);
  cmd.endRenderPass();
  ctx.submitAndWait(std::move(cmd));
  const auto got = ctx.device().readTexture(out);
  ctx.compareImage(rowsOf(got, 0, 1), makeExpected(mips, 1, 4, [&](uint32_t x, uint32_t) { return color(x); }),
                   {.threshold = 0.01, .unit = Unit::Levels8}, "nearest mip at lod x");
  ctx.compareImage(rowsOf(got, 1, 1), makeExpected(mips, 1, 4, [&](uint32_t x, uint32_t) {
                     if (x + 1 >= mips) return color(mips - 1);
                     V a = color(x), b = color(x + 1), r;
                     for (int c = 0; c < 4; ++c) r[c] = 0.75 * a[c] + 0.25 * b[c];
                     return r;
                   }),
                   {.threshold = 1.0, .unit = Unit::Levels8}, "linear mips at lod x + 0.25");
  return ctx.result();
}

// A 4x4, 3-layer array: block b of the 28x4 target samples layer coordinate
// {0, 1, 2, 0.9, 2.2, 5, -1}[b] at texel centres; Vulkan selects layer clamp(RNE(l), 0, 2):
// {0, 1, 2, 1, 2, 2, 0}. Nearest: exact.
// The same 3-layer texture, sampled either whole or through the layer range [first, first+count):
// the shader's layer coordinate is then relative to the range and clamped to it.
Result sampleArrayLayers(Context& ctx, uint32_t first, uint32_t count) {
  ctx.requireFormat(Format::RGBA8Unorm, rhi::kFormatSampled, "a sampled texture");
  auto texel = [](uint32_t l, uint32_t i, uint32_t j) {
    return V{(l * 100 + i * 10) / 255.0, j * 50 / 255.0, (200 - l * 60.0) / 255, 1};
  };
  std::vector<std::byte> data;
  for (uint32_t l = 0; l < 3; ++l) {
    const auto layer = makeImage(Format::RGBA8Unorm, 4, 4, [&](uint32_t i, uint32_t j) { return texel(l, i, j); });
    data.insert(data.end(), layer.bytes.begin(), layer.bytes.end());
  }
  rhi::Texture tex = uploaded(
      ctx, {.type = rhi::TextureType::Tex2DArray, .format = Format::RGBA8Unorm, .width = 4, .height = 4, .layers = 3,
            .name = "array"},
      data);
  rhi::Texture out = renderTarget(ctx, Format::RGBA8Unorm, 28, 4, "array-out");
  rhi::Sampler s = ctx.sampler(kNearestClamp);
  rhi::Pipeline p = fullscreenPipeline(ctx, "sample_array.frag", {{.format = Format::RGBA8Unorm}}, "sample_array");
  rhi::CommandList cmd = ctx.device().commands("sample_array");
  cmd.beginRenderPass({.name = "array", .colors = {{.texture = out}}});
  cmd.setPipeline(p);
  cmd.bindTexture("layers", tex, s, {.baseLayer = first, .layerCount = count});
  cmd.draw(3);
  cmd.endRenderPass();
  ctx.submitAndWait(std::move(cmd));
  // The shader's coordinates kLayer = {0, 1, 2, 0.9, 2.2, 5, -1}, rounded to nearest, clamped
  // to [0, count - 1], offset by the range's first layer.
  const double kLayer[7] = {0, 1, 2, 0.9, 2.2, 5, -1};
  auto layerOf = [&](uint32_t block) {
    return first + uint32_t(std::clamp(std::nearbyint(kLayer[block]), 0.0, double(count - 1)));
  };
  ctx.compareExact(ctx.device().readTexture(out), makeImage(Format::RGBA8Unorm, 28, 4, [&](uint32_t x, uint32_t y) {
                     return texel(layerOf(x / 4), x % 4, y);
                   }),
                   "array layers");
  return ctx.result();
}

Result sampleArray(Context& ctx) { return sampleArrayLayers(ctx, 0, 3); }

Result sampleArrayLayerRange(Context& ctx) {
  ctx.require(ctx.caps().textureLayerRanges, "sampling a sub-range of an array's layers (texture views)");
  return sampleArrayLayers(ctx, 1, 2);
}

// A 4x4x4 volume: block k of the 16x4 target samples slice k at texel centres. Nearest: exact.
Result sample3d(Context& ctx) {
  ctx.requireFormat(Format::RGBA8Unorm, rhi::kFormatSampled, "a sampled texture");
  auto texel = [](uint32_t i, uint32_t j, uint32_t k) {
    return V{(i * 60.0 + k) / 255, j * 60.0 / 255, (k * 60.0 + i) / 255, 1};
  };
  std::vector<std::byte> data;
  for (uint32_t k = 0; k < 4; ++k) {
    const auto slice = makeImage(Format::RGBA8Unorm, 4, 4, [&](uint32_t i, uint32_t j) { return texel(i, j, k); });
    data.insert(data.end(), slice.bytes.begin(), slice.bytes.end());
  }
  rhi::Texture tex = uploaded(
      ctx, {.type = rhi::TextureType::Tex3D, .format = Format::RGBA8Unorm, .width = 4, .height = 4, .depth = 4,
            .name = "volume"},
      data);
  rhi::Texture out = renderTarget(ctx, Format::RGBA8Unorm, 16, 4, "volume-out");
  rhi::Sampler s = ctx.sampler(kNearestClamp);
  rhi::Pipeline p = fullscreenPipeline(ctx, "sample_3d.frag", {{.format = Format::RGBA8Unorm}}, "sample_3d");
  rhi::CommandList cmd = ctx.device().commands("sample_3d");
  cmd.beginRenderPass({.name = "volume", .colors = {{.texture = out}}});
  cmd.setPipeline(p);
  cmd.bindTexture("volume", tex, s);
  cmd.draw(3);
  cmd.endRenderPass();
  ctx.submitAndWait(std::move(cmd));
  ctx.compareExact(ctx.device().readTexture(out), makeImage(Format::RGBA8Unorm, 16, 4, [&](uint32_t x, uint32_t y) {
                     return texel(x % 4, y, x / 4);
                   }),
                   "slices");
  return ctx.result();
}

// An 8x8 target rendered (blend_source.frag's exact codes), then sampled at 16x16 in the same
// command list: nearest is exact (each texel covers 2x2 pixels); linear (clamp) has weights
// 1/4 and 3/4, tolerance 1 level (see the top of this file).
Result halfResolutionUpsample(Context& ctx) {
  ctx.requireFormat(Format::RGBA8Unorm, rhi::kFormatRenderTarget | rhi::kFormatSampled | rhi::kFormatFilter,
                    "a filtered render target");
  ctx.requireFormat(Format::RGBA32F, rhi::kFormatRenderTarget, "a colour attachment");
  auto source = [](uint32_t x, uint32_t y) {
    return V{17.0 * x / 255, 17.0 * y / 255, (255 - 17.0 * x) / 255, 17.0 * ((x + y) / 2) / 255};
  };
  rhi::Texture half = renderTarget(ctx, Format::RGBA8Unorm, 8, 8, "half-res", rhi::kTextureSampled);
  rhi::Texture fullLinear = renderTarget(ctx, Format::RGBA32F, 16, 16, "full-linear");
  rhi::Texture fullNearest = renderTarget(ctx, Format::RGBA8Unorm, 16, 16, "full-nearest");
  rhi::SamplerDesc linearDesc = kNearestClamp;
  linearDesc.minFilter = linearDesc.magFilter = rhi::Filter::Linear;
  rhi::Sampler linear = ctx.sampler(linearDesc);
  rhi::Sampler nearest = ctx.sampler(kNearestClamp);
  rhi::Pipeline draw = fullscreenPipeline(ctx, "blend_source.frag", {{.format = Format::RGBA8Unorm}}, "half-res");
  rhi::Pipeline upLinear = fullscreenPipeline(ctx, "sample_fullscreen.frag", {{.format = Format::RGBA32F}}, "up-linear");
  rhi::Pipeline upNearest =
      fullscreenPipeline(ctx, "sample_fullscreen.frag", {{.format = Format::RGBA8Unorm}}, "up-nearest");
  const SamplePush push{{1 / 16.0f, 1 / 16.0f}, {0, 0}};
  rhi::CommandList cmd = ctx.device().commands("half_resolution_upsample");
  cmd.beginRenderPass({.name = "half resolution", .colors = {{.texture = half}}});
  cmd.setPipeline(draw);
  cmd.draw(3);
  cmd.endRenderPass();
  cmd.beginRenderPass({.name = "upsample linear", .colors = {{.texture = fullLinear}}});
  cmd.setPipeline(upLinear);
  cmd.bindTexture("tex", half, linear);
  cmd.pushConstants(push);
  cmd.draw(3);
  cmd.endRenderPass();
  cmd.beginRenderPass({.name = "upsample nearest", .colors = {{.texture = fullNearest}}});
  cmd.setPipeline(upNearest);
  cmd.bindTexture("tex", half, nearest);
  cmd.pushConstants(push);
  cmd.draw(3);
  cmd.endRenderPass();
  ctx.submitAndWait(std::move(cmd));

  ctx.compareExact(ctx.device().readTexture(half), makeImage(Format::RGBA8Unorm, 8, 8, source), "half resolution");
  const Image halfValues = makeExpected(8, 8, 4, source);
  ctx.compareExact(ctx.device().readTexture(fullNearest), makeImage(Format::RGBA8Unorm, 16, 16, [&](uint32_t x, uint32_t y) {
                     return source(x / 2, y / 2);
                   }),
                   "nearest upsample");
  ctx.compareImage(ctx.device().readTexture(fullLinear), makeExpected(16, 16, 4, [&](uint32_t x, uint32_t y) {
                     return bilinearClamp(halfValues, (x + 0.5) / 2, (y + 0.5) / 2);
                   }),
                   {.threshold = 1.0, .unit = Unit::Levels8}, "linear upsample");
  return ctx.result();
}

}  // namespace

void registerSamplingCases(std::vector<Case>& out) {
  out.push_back({"sample_nearest", "nearest magnification of a 4x4 texture", sampleNearest});
  out.push_back({"sample_linear", "bilinear magnification of a 4x4 texture", sampleLinear});
  out.push_back({"sample_address_modes", "repeat, clamp-to-edge and mirrored repeat", sampleAddressModes});
  out.push_back({"sample_lod_mip_chain", "textureLod on a mip chain, nearest and linear mip filtering", sampleLodMipChain});
  out.push_back({"sample_array", "2D array layers, layer rounding and clamping", sampleArray});
  out.push_back({"sample_array_layer_range", "2D array sampled through a range of its layers", sampleArrayLayerRange});
  out.push_back({"sample_3d", "a 3D texture's slices", sample3d});
  out.push_back({"half_resolution_upsample", "render at half resolution, sample at full (nearest and linear)",
                 halfResolutionUpsample});
}

}  // namespace squall::conformance
