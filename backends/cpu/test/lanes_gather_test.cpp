// The lane-wide texel gather (runtime/src/sampling.cpp, namespace gather; lanes.h's
// textureLodLanes calls it through sampleFloatLanes): every lane of a batch against the scalar
// sampleFloat of that lane, bit for bit, over formats, address modes, filters, levels and
// coordinates that reach each of its paths (texel centres and edges, negative, huge, infinite
// and NaN coordinates, -0 and denormals); the RGBA16F decode over all 65536 halves; values the
// cases' maths gives (a texel centre returns that texel, a midpoint the mean). And the per-batch
// sample writes (raster/per_sample.cpp SampleOps::writeLanes) with that lookup in a draw: frames
// at 1, 8 and 16 lanes and on 1 and 3 threads, bit for bit.
#include <gtest/gtest.h>
#include <squall/backends.h>
#include <squall/cpu/images.h>
#include <squall/cpu/lanes.h>
#include <squall/rhi/device.h>
#include <squall/shaders.h>
#include <squall/test/device.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <glm/gtc/packing.hpp>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "lanes_test_support.h"

namespace squall::cpu {
namespace {

using rhi::AddressMode;
using rhi::Filter;
using rhi::Format;

// A texture as the backend lays it out (TextureData::texel: per mip, layers x rows x texels).
struct OwnedTexture {
  TextureData t;
  std::vector<std::byte> bytes;
  OwnedTexture(Format f, uint32_t w, uint32_t h, uint32_t layers, uint32_t mips, uint32_t seed) {
    t.format = f;
    t.type = layers > 1 ? rhi::TextureType::Tex2DArray : rhi::TextureType::Tex2D;
    t.width = w;
    t.height = h;
    t.layers = layers;
    t.mips = mips;
    t.texelBytes = rhi::formatInfo(f).bytesPerTexel;
    size_t size = 0;
    for (uint32_t m = 0; m < mips; ++m) {
      t.mipOffset[m] = size;
      size += size_t(t.mipWidth(m)) * t.mipHeight(m) * layers * t.texelBytes;
    }
    bytes.resize(size);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    // Valid texels of each format (random bytes would make NaN floats, which compare unequal to
    // themselves in value: the test compares bits, but keeps the texels finite).
    for (size_t i = 0; i < size; i += t.texelBytes) {
      glm::vec4 v(unit(rng), unit(rng), unit(rng), unit(rng));
      if (f == Format::R32F || f == Format::RGBA32F || f == Format::RGBA16F) v = v * 8.0f - 3.0f;
      storeTexelFloat(f, bytes.data() + i, v);
    }
    t.bytes = bytes.data();
  }
};

TextureBinding bindingOf(const TextureData& t, const rhi::SamplerDesc& s) {
  TextureBinding b;
  b.texture = &t;
  b.sampler = s;
  b.mipCount = t.mips;
  b.layerCount = t.layers;
  b.name = "gather.test";
  return b;
}

// Coordinates that reach every path: random in and around the texture, texel centres and
// edges of the mip, and the special values.
std::vector<float> coordinates(uint32_t size, std::mt19937& rng) {
  std::vector<float> c;
  std::uniform_real_distribution<float> around(-3.0f, 4.0f);
  for (int i = 0; i < 96; ++i) c.push_back(around(rng));
  for (uint32_t i = 0; i <= size; ++i) {
    c.push_back((float(i) + 0.5f) / float(size));  // texel centres
    c.push_back(float(i) / float(size));           // texel edges
  }
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  for (float v : {0.0f,
                  -0.0f,
                  1.0f,
                  -1.0f,
                  1e-40f,
                  -1e-40f,
                  1e9f,
                  -1e9f,
                  3e9f,
                  -3e9f,
                  1e30f,
                  -1e30f,
                  inf,
                  -inf,
                  nan,
                  -nan,
                  8388608.0f,
                  -8388607.5f,
                  2147483520.0f,
                  -2147483648.0f,
                  -2.0f * float(size),
                  2.0f * float(size)})
    c.push_back(v);
  std::shuffle(c.begin(), c.end(), rng);
  return c;
}

uint32_t bitsOf(float f) { return std::bit_cast<uint32_t>(f); }

// Runs sampleFloatLanes over batches of n lanes and compares each lane with sampleFloat, bit for
// bit (NaN included: both give a NaN result as 0x7fc00000). Returns the lanes compared.
size_t compareLanes(const TextureBinding& b, const std::vector<float>& xs, const std::vector<float>& ys,
                    const std::vector<float>& zs, float lod, int n, std::mt19937& rng, const std::string& what) {
  size_t compared = 0;
  std::bernoulli_distribution on(0.8);
  for (size_t first = 0; first + size_t(n) <= xs.size(); first += size_t(n)) {
    float x[16], y[16], z[16], out[64];
    int32_t mask[16];
    for (int i = 0; i < n; ++i) {
      x[i] = xs[first + size_t(i)];
      y[i] = ys[first + size_t(i)];
      z[i] = zs[first + size_t(i)];
      mask[i] = on(rng) ? -1 : 0;
    }
    std::fill(out, out + 64, -7.0f);
    detail::sampleFloatLanes(b, x, y, z, lod, mask, n, out);
    for (int i = 0; i < n; ++i) {
      if (!mask[i]) continue;
      const glm::vec4 want = detail::sampleFloat(b, glm::vec3(x[i], y[i], z[i]), lod, false);
      for (int c = 0; c < 4; ++c) {
        if (bitsOf(out[c * n + i]) != bitsOf(want[c])) {
          ADD_FAILURE() << what << ": lane " << i << " of " << n << " at (" << x[i] << ", " << y[i] << ", " << z[i]
                        << ") lod " << lod << " component " << c << ": lanes " << out[c * n + i] << " (0x" << std::hex
                        << bitsOf(out[c * n + i]) << "), scalar " << want[c] << " (0x" << bitsOf(want[c]) << std::dec
                        << ")";
          return compared;
        }
      }
      ++compared;
    }
  }
  return compared;
}

const char* modeName(AddressMode m) {
  return m == AddressMode::Repeat ? "repeat" : m == AddressMode::MirroredRepeat ? "mirror" : "clamp";
}

TEST(CpuGatherLanes, EveryFormatModeFilterAndLevelMatchesTheScalarLookup) {
  std::mt19937 rng(2026);
  size_t compared = 0;
  for (Format f : {Format::RGBA8Unorm, Format::R32F, Format::RGBA16F, Format::RGBA32F, Format::D32F, Format::RGBA8Srgb,
                   Format::R11G11B10F, Format::RG16F, Format::R8Unorm}) {
    // 13 x 7 (odd sizes: wraps that are not powers of two), 4 mips: 13x7, 6x3, 3x1, 1x1
    const OwnedTexture tex(f, 13, 7, 1, 4, uint32_t(f) + 1);
    for (AddressMode u : {AddressMode::Repeat, AddressMode::ClampToEdge, AddressMode::MirroredRepeat})
      for (AddressMode v : {AddressMode::Repeat, AddressMode::ClampToEdge, AddressMode::MirroredRepeat}) {
        const std::vector<float> xs = coordinates(13, rng), ys0 = coordinates(7, rng);
        std::vector<float> ys(xs.size()), zs(xs.size(), 0.0f);
        for (size_t i = 0; i < xs.size(); ++i) ys[i] = ys0[i % ys0.size()];
        for (Filter mag : {Filter::Nearest, Filter::Linear})
          for (Filter mip : {Filter::Nearest, Filter::Linear}) {
            rhi::SamplerDesc s{.minFilter = mag == Filter::Linear ? Filter::Nearest : Filter::Linear,
                               .magFilter = mag,
                               .mipFilter = mip,
                               .addressU = u,
                               .addressV = v,
                               .addressW = AddressMode::ClampToEdge};
            const TextureBinding b = bindingOf(tex.t, s);
            for (float lod : {-1.0f, 0.0f, 0.4f, 1.0f, 1.5f, 2.75f, 3.0f, 9.0f})
              for (int n : {8, 16})
                compared += compareLanes(b, xs, ys, zs, lod, n, rng,
                                         std::string(rhi::formatInfo(f).name) + " " + modeName(u) + "/" + modeName(v) +
                                             (mag == Filter::Linear ? " linear" : " nearest") +
                                             (mip == Filter::Linear ? " mip linear" : " mip nearest"));
          }
      }
  }
  // Every case compared (no vacuous pass): 9 formats x 9 modes x 4 filters x 8 lods x 2 widths
  EXPECT_GT(compared, 9u * 9 * 4 * 8 * 2 * 100);
}

TEST(CpuGatherLanes, BaseLevelAndArrayLayersMatchTheScalarLookup) {
  std::mt19937 rng(7);
  size_t compared = 0;
  for (Format f : {Format::RGBA8Unorm, Format::R32F, Format::RGBA16F}) {
    const OwnedTexture tex(f, 9, 11, 3, 3, 40 + uint32_t(f));
    rhi::SamplerDesc s{.minFilter = Filter::Linear,
                       .magFilter = Filter::Linear,
                       .mipFilter = Filter::Linear,
                       .addressU = AddressMode::Repeat,
                       .addressV = AddressMode::MirroredRepeat,
                       .minLod = 0.25f,
                       .maxLod = 1.75f};
    TextureBinding b = bindingOf(tex.t, s);
    b.baseMip = 1;  // the view's levels 1..2
    b.mipCount = 2;
    b.baseLayer = 1;  // layers 1..2 of 3
    b.layerCount = 2;
    const std::vector<float> xs = coordinates(9, rng), ys0 = coordinates(11, rng);
    std::vector<float> ys(xs.size()), zs(xs.size());
    std::uniform_real_distribution<float> layer(-1.5f, 3.5f);
    for (size_t i = 0; i < xs.size(); ++i) {
      ys[i] = ys0[i % ys0.size()];
      zs[i] = layer(rng);
    }
    for (float lod : {-2.0f, 0.0f, 0.5f, 1.0f, 1.3f, 4.0f})
      for (int n : {8, 16}) compared += compareLanes(b, xs, ys, zs, lod, n, rng, rhi::formatInfo(f).name);
  }
  EXPECT_GT(compared, 3u * 6 * 2 * 100);
}

// All 65536 halves, one per channel of a 128 x 128 RGBA16F texture, nearest at texel centres:
// the lanes' decode against glm::unpackHalf1x16, the scalar decoder (NaN payloads and signs,
// infinities, denormals, -0: the bits, through texelFetchLanes; sampleFloatLanes the same but
// for NaN, filtered to 0x7fc00000), and a few values from the format's definition.
TEST(CpuGatherLanes, TheHalfDecodeMatchesForEveryHalf) {
  const OwnedTexture tex(Format::RGBA16F, 128, 128, 1, 1, 1);
  auto& bytes = const_cast<std::vector<std::byte>&>(tex.bytes);
  for (uint32_t h = 0; h < 65536; ++h) {
    const uint16_t v = uint16_t(h);
    std::memcpy(bytes.data() + 2 * h, &v, 2);
  }
  const TextureBinding b =
      bindingOf(tex.t, rhi::SamplerDesc{.addressU = AddressMode::ClampToEdge, .addressV = AddressMode::ClampToEdge});
  size_t checked = 0;
  for (uint32_t y = 0; y < 128; ++y)
    for (uint32_t x0 = 0; x0 < 128; x0 += 16) {
      float xs[16], ys[16], zs[16] = {}, out[64];
      int32_t mask[16];
      for (int i = 0; i < 16; ++i) {
        xs[i] = (float(x0 + uint32_t(i)) + 0.5f) / 128.0f;
        ys[i] = (float(y) + 0.5f) / 128.0f;
        mask[i] = -1;
      }
      detail::sampleFloatLanes(b, xs, ys, zs, 0.0f, mask, 16, out);
      // texelFetch passes a texel's bits through (NaN payloads too); filtering canonicalises NaN
      int32_t ix[16], iy[16], outside[16];
      float raw[64];
      for (int i = 0; i < 16; ++i) {
        ix[i] = int32_t(x0) + i;
        iy[i] = int32_t(y);
      }
      detail::texelFetchLanes(b, ix, iy, 0, mask, 16, raw, outside);
      for (int i = 0; i < 16; ++i)
        for (int c = 0; c < 4; ++c) {
          const uint32_t h = ((y * 128 + x0 + uint32_t(i)) * 4 + uint32_t(c));
          const float want = glm::unpackHalf1x16(uint16_t(h));
          ASSERT_EQ(bitsOf(raw[c * 16 + i]), bitsOf(want)) << "texelFetch, half 0x" << std::hex << h;
          ASSERT_EQ(bitsOf(out[c * 16 + i]), std::isnan(want) ? 0x7fc00000u : bitsOf(want))
              << "textureLod, half 0x" << std::hex << h;
          ++checked;
        }
    }
  EXPECT_EQ(checked, 65536u);
  // IEEE 754 binary16: 0x3c00 = 1, 0xc000 = -2, 0x7bff = 65504, 0x0001 = 2^-24, 0x8000 = -0
  const auto at = [&](uint32_t h) {
    float xs[4] = {(float(h / 4 % 128) + 0.5f) / 128.0f}, ys[4] = {(float(h / 4 / 128) + 0.5f) / 128.0f}, zs[4] = {},
          out[16];
    int32_t mask[4] = {-1, 0, 0, 0};
    detail::sampleFloatLanes(b, xs, ys, zs, 0.0f, mask, 4, out);
    return out[(h % 4) * 4];
  };
  EXPECT_EQ(at(0x3c00), 1.0f);
  EXPECT_EQ(at(0xc000), -2.0f);
  EXPECT_EQ(at(0x7bff), 65504.0f);
  EXPECT_EQ(at(0x0001), std::ldexp(1.0f, -24));
  EXPECT_EQ(bitsOf(at(0x8000)), 0x80000000u);
}

// What the filter's definition gives (Vulkan "Texel Filtering"), independently of the scalar
// path: at a texel centre, bilinear returns that texel; halfway between two texels, their mean;
// clamp-to-edge beyond the edge, the edge texel; repeat one period over, the same texel.
TEST(CpuGatherLanes, BilinearLookupsGiveWhatTheFilterDefines) {
  const OwnedTexture tex(Format::R32F, 16, 8, 1, 1, 3);
  auto& bytes = const_cast<std::vector<std::byte>&>(tex.bytes);
  auto texel = [](int x, int y) { return float(x * 3 + y * 50); };
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 16; ++x) {
      const float v = texel(x, y);
      std::memcpy(bytes.data() + 4 * size_t(y * 16 + x), &v, 4);
    }
  for (AddressMode mode : {AddressMode::ClampToEdge, AddressMode::Repeat}) {
    const TextureBinding b = bindingOf(
        tex.t,
        rhi::SamplerDesc{.minFilter = Filter::Linear, .magFilter = Filter::Linear, .addressU = mode, .addressV = mode});
    float xs[16], ys[16], zs[16] = {}, out[64];
    int32_t mask[16];
    double want[16];
    for (int i = 0; i < 16; ++i) {
      const int tx = i, ty = i % 8;
      mask[i] = -1;
      ys[i] = (float(ty) + 0.5f) / 8.0f;
      if (i < 6) {  // centres
        xs[i] = (float(tx) + 0.5f) / 16.0f;
        want[i] = texel(tx, ty);
      } else if (i < 12) {  // halfway between tx and tx + 1
        xs[i] = float(tx + 1) / 16.0f;
        want[i] = 0.5 * (double(texel(tx, ty)) + double(texel(tx + 1, ty)));
      } else if (mode == AddressMode::ClampToEdge) {  // beyond the right edge: the last texel
        xs[i] = 1.0f + float(i);
        want[i] = texel(15, ty);
      } else {  // one period to the right: the same texel
        xs[i] = 1.0f + (float(i - 12) + 0.5f) / 16.0f;
        want[i] = texel(i - 12, ty);
      }
    }
    detail::sampleFloatLanes(b, xs, ys, zs, 0.0f, mask, 16, out);
    for (int i = 0; i < 16; ++i) {
      EXPECT_NEAR(out[i], want[i], 1e-4 * std::abs(want[i]) + 1e-6) << modeName(mode) << " lane " << i;
      EXPECT_EQ(out[16 + i], 0.0f);
      EXPECT_EQ(out[48 + i], 1.0f);
    }
  }
}

// A NaN coordinate gives NaN weights: every blended channel is NaN, returned as the one NaN
// 0x7fc00000 by sampleFloat and its lanes (canonicalNan), whichever NaN the blend produced.
TEST(CpuGatherLanes, NanResultsAreOneNan) {
  const OwnedTexture tex(Format::RGBA8Unorm, 8, 8, 1, 1, 9);
  const TextureBinding b = bindingOf(tex.t, rhi::SamplerDesc{.minFilter = Filter::Linear, .magFilter = Filter::Linear});
  const float nan = std::numeric_limits<float>::quiet_NaN();
  float xs[8] = {nan, -nan, 0.5f, nan, -nan, nan, 0.25f, -nan}, ys[8] = {0.5f, 0.5f, -nan, nan, -nan, 0.3f, nan, 0.1f},
        zs[8] = {}, out[32];
  int32_t mask[8] = {-1, -1, -1, -1, -1, -1, -1, -1};
  detail::sampleFloatLanes(b, xs, ys, zs, 0.0f, mask, 8, out);
  for (int i = 0; i < 8; ++i) {
    const glm::vec4 scalar = detail::sampleFloat(b, glm::vec3(xs[i], ys[i], 0.0f), 0.0f, false);
    for (int c = 0; c < 4; ++c) {
      EXPECT_EQ(bitsOf(out[c * 8 + i]), 0x7fc00000u) << "lane " << i << " component " << c;
      EXPECT_EQ(bitsOf(scalar[c]), 0x7fc00000u) << "lane " << i << " component " << c;
    }
  }
}

// texelFetchLanes (lanes.h; the runtime's part): in-range lanes decoded as loadTexelFloat (the
// scalar texelFetch's decoder) decodes the texel at (x, y) of the level; out-of-range lanes
// (texelFetch's bounds: x, y < 0 or >= the level's size, a level outside the view) flagged and
// left 0, for the caller's scalar texelFetch to report.
TEST(CpuGatherLanes, TexelFetchLanesDecodeInRangeAndFlagTheRest) {
  std::mt19937 rng(11);
  size_t fetched = 0, flagged = 0;
  for (Format f : {Format::RGBA8Unorm, Format::R32F, Format::RGBA16F, Format::RGBA32F, Format::RG16F}) {
    const OwnedTexture tex(f, 13, 7, 1, 3, 70 + uint32_t(f));
    TextureBinding b = bindingOf(tex.t, rhi::SamplerDesc{});
    b.baseMip = 1;
    b.mipCount = 2;
    std::uniform_int_distribution<int32_t> coord(-2, 6);
    for (int32_t lod : {-1, 0, 1, 2})
      for (int n : {8, 16})
        for (int rep = 0; rep < 40; ++rep) {
          int32_t x[16], y[16], mask[16], outside[16];
          float out[64];
          for (int i = 0; i < n; ++i) {
            x[i] = coord(rng);
            y[i] = rep == 0 && i == 0 ? INT32_MIN : coord(rng);
            mask[i] = (rng() & 7) ? -1 : 0;
          }
          detail::texelFetchLanes(b, x, y, lod, mask, n, out, outside);
          const bool level = lod >= 0 && uint32_t(lod) < b.mipCount;
          const uint32_t m = b.baseMip + uint32_t(lod);
          for (int i = 0; i < n; ++i) {
            const bool in = level && x[i] >= 0 && y[i] >= 0 && uint32_t(x[i]) < tex.t.mipWidth(m) &&
                            uint32_t(y[i]) < tex.t.mipHeight(m);
            ASSERT_EQ(outside[i] != 0, mask[i] && !in) << "lane " << i << " at (" << x[i] << ", " << y[i] << ")";
            const glm::vec4 want =
                mask[i] && in ? loadTexelFloat(f, tex.t.texel(m, 0, uint32_t(x[i]), uint32_t(y[i]))) : glm::vec4(0);
            for (int c = 0; c < 4; ++c)
              ASSERT_EQ(bitsOf(out[c * n + i]), bitsOf(want[c])) << rhi::formatInfo(f).name << " lane " << i;
            fetched += mask[i] && in;
            flagged += outside[i] != 0;
          }
        }
  }
  EXPECT_GT(fetched, 1000u);
  EXPECT_GT(flagged, 1000u);
}

// lanes::texelFetchLanes, the whole call the lane emitter would write: every lane against the
// scalar glsl::texelFetch (in range and out of range: its zeros), and B.at(l) called for exactly
// the out-of-range lanes (their reports name them).
TEST(CpuGatherLanes, TexelFetchLanesGiveTheScalarTexelFetch) {
  struct Batch {
    mutable std::vector<int> named;
    void at(int l) const { named.push_back(l); }
  };
  const OwnedTexture tex(Format::RGBA8Unorm, 9, 5, 1, 1, 5);
  const TextureBinding b = bindingOf(tex.t, rhi::SamplerDesc{});
  const glsl::sampler2D s(&b);
  lanes::I32<16> x, y, mask;
  std::vector<int> outside;
  for (int i = 0; i < 16; ++i) {
    x[i] = i - 3;
    y[i] = (i * 3) % 7 - 1;
    mask[i] = i % 5 == 4 ? 0 : -1;
    if (mask[i] && (x[i] < 0 || y[i] < 0 || x[i] >= 9 || y[i] >= 5)) outside.push_back(i);
  }
  Batch B;
  lanes::F32<16> r[4];
  lanes::texelFetchLanes<16>(s, x, y, 0, mask, B, r);
  EXPECT_EQ(B.named, outside);
  EXPECT_GE(outside.size(), 4u);
  for (int i = 0; i < 16; ++i) {
    if (!mask[i]) continue;
    const glm::vec4 want = glsl::texelFetch(s, glm::ivec2(x[i], y[i]), 0);
    for (int c = 0; c < 4; ++c) EXPECT_EQ(bitsOf(r[c][i]), bitsOf(want[c])) << "lane " << i;
  }
}

}  // namespace
}  // namespace squall::cpu

namespace squall::rhi {
namespace {

using lanes_test::Lanes;
using lanes_test::laneShader;
using lanes_test::moduleOf;

constexpr uint32_t kW = 61, kH = 37;  // two tiles by two, the right and bottom ones partial

struct WriteFrame {
  std::vector<std::byte> depthTested, depth, plain;
};

// 24 random perspective triangles, the last 4 repeating earlier ones (equal depths: Less keeps
// the first), into an RGBA8 UNORM target with a D32F Less test and write, then the same into a
// second RGBA8 target without depth; the shader's textureLod on an RGBA16F texture with 4 mips,
// repeat / mirrored repeat, trilinear at the level `lod`.
WriteFrame drawWrites(Device& d, float lod) {
  using V = lanes_test::ClipVertex;
  std::mt19937 rng(4242);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<V> verts = lanes_test::randomTriangles(rng, 20, 0.0f);
  for (int t = 0; t < 4; ++t)
    for (int k = 0; k < 3; ++k) {
      V v = verts[size_t(t * 5 * 3 + k)];
      v.c[0] = 1.0f - v.c[0];  // the same place, another colour: must lose the depth test
      verts.push_back(v);
    }
  Buffer vb =
      d.createBuffer({.size = verts.size() * sizeof(V), .usage = kBufferVertex, .name = "gather.vb"}, bytesOf(verts));
  Texture tex =
      d.createTexture({.format = Format::RGBA16F, .width = 24, .height = 20, .mips = 4, .name = "gather.tex"});
  for (uint32_t m = 0; m < 4; ++m) {
    const uint32_t w = std::max(24u >> m, 1u), h = std::max(20u >> m, 1u);
    std::vector<uint16_t> texels(size_t(w) * h * 4);
    for (auto& t : texels) t = uint16_t(glm::packHalf1x16(u(rng) * 4.0f - 2.0f));
    d.writeTexture(tex, bytesOf(texels), {.mip = m});
  }
  Sampler wrap = d.createSampler({.minFilter = Filter::Linear,
                                  .magFilter = Filter::Linear,
                                  .mipFilter = Filter::Linear,
                                  .addressU = AddressMode::Repeat,
                                  .addressV = AddressMode::MirroredRepeat,
                                  .name = "gather.wrap"});
  auto target = [&](const char* name) {
    return d.createTexture(
        {.format = Format::RGBA8Unorm, .width = kW, .height = kH, .usage = kTextureRenderTarget, .name = name});
  };
  Texture tested = target("gather.tested"), plain = target("gather.plain");
  Texture depth = d.createTexture(
      {.format = Format::D32F, .width = kW, .height = kH, .usage = kTextureRenderTarget, .name = "gather.depth"});
  const auto& vs = laneShader("lanes_frag.vert");
  const auto& fs = laneShader("lanes_write.frag");
  Shader vsh = d.createShader(vs.spirv(), vs.name), fsh = d.createShader(fs.spirv(), fs.name);
  const VertexLayout layout{.buffers = {{.stride = sizeof(V)}},
                            .attributes = {{.location = 0, .format = VertexFormat::Float4, .offset = 0},
                                           {.location = 1, .format = VertexFormat::Float4, .offset = 16}}};
  Pipeline withDepth = d.createPipeline(
      GraphicsPipelineDesc{.vertex = vsh,
                           .fragment = fsh,
                           .vertexLayout = layout,
                           .colorTargets = {{.format = Format::RGBA8Unorm}},
                           .depth = {.format = Format::D32F, .test = true, .write = true, .compare = CompareOp::Less},
                           .name = "gather.depth"});
  Pipeline noDepth = d.createPipeline(GraphicsPipelineDesc{.vertex = vsh,
                                                           .fragment = fsh,
                                                           .vertexLayout = layout,
                                                           .colorTargets = {{.format = Format::RGBA8Unorm}},
                                                           .name = "gather.plain"});
  CommandList cmd = d.commands("gather");
  cmd.beginRenderPass({.name = "gather.depth",
                       .colors = {{.texture = tested, .clear = {0.1f, 0.2f, 0.3f, 0.4f}}},
                       .depth = {.texture = depth, .clear = 1.0f}});
  cmd.setPipeline(withDepth);
  cmd.setVertexBuffer(0, vb);
  cmd.bindTexture("tex", tex, wrap);
  cmd.pushConstants(lod);
  cmd.draw(uint32_t(verts.size()));
  cmd.endRenderPass();
  cmd.beginRenderPass({.name = "gather.plain", .colors = {{.texture = plain, .clear = {0, 0, 0, 0}}}});
  cmd.setPipeline(noDepth);
  cmd.setVertexBuffer(0, vb);
  cmd.bindTexture("tex", tex, wrap);
  cmd.pushConstants(lod);
  cmd.draw(uint32_t(verts.size()));
  cmd.endRenderPass();
  d.submit(std::move(cmd));
  return {d.readTexture(tested).bytes, d.readTexture(depth).bytes, d.readTexture(plain).bytes};
}

TEST(CpuGatherLanes, TheWriteShaderHasALaneVariant) {
  const cpu::ShaderModule* m = moduleOf(laneShader("lanes_write.frag"));
  ASSERT_NE(m, nullptr);
  ASSERT_NE(m->lanes, nullptr) << m->scalarReason;
  EXPECT_NE(m->lanes->fragment16, nullptr);
}

// Lanes (the gather and the per-batch writes) against the scalar path, bit for bit, at two
// levels (a trilinear blend between levels 0 and 1, and the last level); and what the case's
// maths gives on the scalar run: NaN's blue byte is 0 (Vulkan: NaN converts to 0 in UNORM), a
// near-tie green byte within a half of its value, depth written where colour was.
TEST(CpuGatherLanes, BatchWritesAndLookupsMatchTheScalarPathBitForBit) {
  for (float lod : {0.5f, 3.0f}) {
    WriteFrame scalar;
    {
      Lanes l(1);
      auto d = test::validatedDevice("cpu");
      scalar = drawWrites(*d, lod);
    }
    size_t written = 0, nans = 0, ties = 0;
    std::string wrong;
    for (uint32_t y = 0; y < kH; ++y)
      for (uint32_t x = 0; x < kW; ++x) {
        const size_t i = size_t(y) * kW + x;
        float z;
        std::memcpy(&z, scalar.depth.data() + i * 4, 4);
        const uint8_t* c = reinterpret_cast<const uint8_t*>(scalar.depthTested.data() + i * 4);
        const uint8_t* q = reinterpret_cast<const uint8_t*>(scalar.plain.data() + i * 4);
        if (z == 1.0f) continue;  // no fragment here (every triangle's depth is below 1)
        ++written;
        if ((x * y) % 11 == 3) {
          ++nans;
          if ((c[2] != 0 || q[2] != 0) && wrong.empty()) wrong = "NaN blue at " + std::to_string(i);
        } else if ((x + y) % 5 == 0) {
          ++ties;
          const double want = double((x * 7 + y * 13) % 256) + 0.5;
          if (std::abs(double(c[1]) - want) > 0.5 && wrong.empty()) wrong = "tie green at " + std::to_string(i);
        }
      }
    EXPECT_TRUE(wrong.empty()) << wrong;
    EXPECT_GT(written, 600u);
    EXPECT_GT(nans, 20u);
    EXPECT_GT(ties, 50u);
    for (uint32_t n : {8u, 16u}) {
      Lanes l(n);
      auto d = test::validatedDevice("cpu");
      const WriteFrame lanes = drawWrites(*d, lod);
      EXPECT_EQ(lanes.depthTested, scalar.depthTested) << n << " lanes, lod " << lod << ": depth-tested colour differs";
      EXPECT_EQ(lanes.depth, scalar.depth) << n << " lanes, lod " << lod << ": depth differs";
      EXPECT_EQ(lanes.plain, scalar.plain) << n << " lanes, lod " << lod << ": colour without depth differs";
    }
  }
}

TEST(CpuGatherLanes, BatchWritesAreTheSameForAnyThreadCount) {
  Lanes l(16);
  WriteFrame one, three;
  {
    setenv("SQUALL_CPU_THREADS", "1", 1);
    auto d = test::validatedDevice("cpu");
    one = drawWrites(*d, 0.5f);
  }
  {
    setenv("SQUALL_CPU_THREADS", "3", 1);
    auto d = test::validatedDevice("cpu");
    three = drawWrites(*d, 0.5f);
  }
  unsetenv("SQUALL_CPU_THREADS");
  EXPECT_EQ(one.depthTested, three.depthTested);
  EXPECT_EQ(one.depth, three.depth);
  EXPECT_EQ(one.plain, three.plain);
}

}  // namespace
}  // namespace squall::rhi
