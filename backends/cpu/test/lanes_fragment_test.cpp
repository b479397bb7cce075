// The lane path for fragment shaders (translate/lanes.cpp, raster/rasterization.cpp LaneQuads):
// lane-wide quads against the scalar quad loop, bit for bit, at 8 and 16 lanes
// (SQUALL_CPU_LANES), on a shader with derivatives, implicit-LOD lookups, discard, divergent
// if/else, a per-pixel trip count, a storage store, two colour outputs and gl_FragDepth, over
// overlapping perspective triangles whose edges cut through quads (helper lanes). Values that
// follow from the maths of the case (the derivatives of gl_FragCoord, the stores' pixel hashes,
// which pixels discard) are checked against those, not against the output.
#include <gtest/gtest.h>
#include <squall/backends.h>
#include <squall/cpu/shader.h>
#include <squall/rhi/device.h>
#include <squall/shaders.h>
#include <squall/test/device.h>

#include "lanes_test_support.h"

#include <algorithm>
#include <bit>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>


namespace squall::rhi {
namespace {

using lanes_test::Lanes;
using lanes_test::laneShader;
using lanes_test::moduleOf;

constexpr uint32_t kW = 61, kH = 37;  // two tiles by two, the right and bottom ones partial
constexpr uint32_t kSentinel = 0xdeadbeefu;
constexpr float kClearW = 7.0f;  // outDerivs.w where no fragment wrote

struct Frame {
  std::vector<std::byte> color, derivs, depth, marks;
};

// The draw's fragment shader: lanes_frag.frag (one mark per pixel), or lanes_locals.frag (four,
// and a shadow map and a block of matrices besides).
enum class Shader { Frag, Locals };

// The matrices of lanes_locals.frag's block (std140: mat4 at 0, mat3's columns at 64, 80, 96,
// mat2's at 112, 128), column by column. m4's second row is (2, 3, 5, -1): the test's exact value.
constexpr float kM4[16] = {1.0f, 2.0f, 0.25f, -0.5f, 0.75f, 3.0f, 1.5f, 0.125f,
                           -1.25f, 5.0f, 1.0f, 0.375f, 2.5f, -1.0f, -0.625f, 1.0f};
constexpr float kM3[9] = {0.3f, -1.7f, 0.9f, 1.1f, 0.45f, -0.2f, -0.8f, 0.6f, 1.3f};
constexpr float kM2[4] = {0.7f, -0.35f, 1.9f, 0.55f};

// 16 random triangles with per-vertex w in [1, 2.5] (perspective-correct varyings), overlapping
// (the depth test with gl_FragDepth decides), small and large, so that many quads are partly
// covered; one texture of 6 mips (trilinear: implicit LOD matters).
Frame draw(Device& d, Shader shader = Shader::Frag) {
  const bool locals = shader == Shader::Locals;
  const uint32_t marksPerPixel = locals ? 4 : 1;
  using V = lanes_test::ClipVertex;
  std::mt19937 rng(1812);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const std::vector<V> verts = lanes_test::randomTriangles(rng, 16, 0.25f);
  Buffer vb =
      d.createBuffer({.size = verts.size() * sizeof(V), .usage = kBufferVertex, .name = "lanesf.vb"}, bytesOf(verts));
  Texture tex =
      d.createTexture({.format = Format::RGBA8Unorm, .width = 32, .height = 32, .mips = 6, .name = "lanesf.tex"});
  for (uint32_t m = 0; m < 6; ++m) {
    const uint32_t s = 32u >> m;
    std::vector<uint8_t> texels(size_t(s) * s * 4);
    for (auto& b : texels) b = uint8_t(rng() & 0xffu);
    d.writeTexture(tex, bytesOf(texels), {.mip = m});
  }
  Sampler trilinear = d.createSampler(
      {.minFilter = Filter::Linear, .magFilter = Filter::Linear, .mipFilter = Filter::Linear, .name = "lanesf"});
  Texture color = d.createTexture(
      {.format = Format::RGBA32F, .width = kW, .height = kH, .usage = kTextureRenderTarget, .name = "lanesf.color"});
  Texture derivs = d.createTexture(
      {.format = Format::RGBA32F, .width = kW, .height = kH, .usage = kTextureRenderTarget, .name = "lanesf.derivs"});
  Texture depth = d.createTexture(
      {.format = Format::D32F, .width = kW, .height = kH, .usage = kTextureRenderTarget, .name = "lanesf.depth"});
  std::vector<uint32_t> sentinel(kW * kH * marksPerPixel, kSentinel);
  Buffer marks = d.createBuffer({.size = sentinel.size() * 4, .usage = kBufferStorage, .name = "lanesf.marks"},
                                bytesOf(sentinel));
  // lanes_locals.frag's: a 2-layer D32F shadow map of 2 mips with random depths, compared Less
  // (nearest between mips, linear within one: the level picks the filter), and the matrices
  Texture shadow = d.createTexture({.type = TextureType::Tex2DArray, .format = Format::D32F, .width = 16,
                                    .height = 16, .layers = 2, .mips = 2, .name = "lanesf.shadow"});
  for (uint32_t m = 0; m < 2; ++m)
    for (uint32_t layer = 0; layer < 2; ++layer) {
      std::vector<float> z(size_t(16u >> m) * (16u >> m));
      for (auto& x : z) x = u(rng);
      d.writeTexture(shadow, bytesOf(z), {.mip = m, .layer = layer});
    }
  Sampler compare = d.createSampler({.minFilter = Filter::Nearest, .magFilter = Filter::Linear,
                                     .mipFilter = Filter::Nearest, .addressU = AddressMode::ClampToEdge,
                                     .addressV = AddressMode::ClampToEdge, .compare = true,
                                     .compareOp = CompareOp::Less, .name = "lanesf.compare"});
  std::vector<float> block(36, 0.0f);
  std::copy(kM4, kM4 + 16, block.begin());
  for (int c = 0; c < 3; ++c) std::copy(kM3 + 3 * c, kM3 + 3 * c + 3, block.begin() + 16 + 4 * c);
  for (int c = 0; c < 2; ++c) std::copy(kM2 + 2 * c, kM2 + 2 * c + 2, block.begin() + 28 + 4 * c);
  Buffer mats = d.createBuffer({.size = block.size() * 4, .usage = kBufferUniform, .name = "lanesf.mats"},
                               bytesOf(block));
  const auto& vs = laneShader("lanes_frag.vert");
  const auto& fs = laneShader(locals ? "lanes_locals.frag" : "lanes_frag.frag");
  Pipeline p = d.createPipeline(GraphicsPipelineDesc{
      .vertex = d.createShader(vs.spirv(), vs.name),
      .fragment = d.createShader(fs.spirv(), fs.name),
      .vertexLayout = {.buffers = {{.stride = sizeof(V)}},
                       .attributes = {{.location = 0, .format = VertexFormat::Float4, .offset = 0},
                                      {.location = 1, .format = VertexFormat::Float4, .offset = 16}}},
      .colorTargets = {{.format = Format::RGBA32F}, {.format = Format::RGBA32F}},
      .depth = {.format = Format::D32F, .test = true, .write = true, .compare = CompareOp::LessEqual},
      .name = "lanesf"});
  CommandList cmd = d.commands("lanesf");
  cmd.beginRenderPass(
      {.name = "lanesf",
       .colors = {{.texture = color, .clear = {-1, -1, -1, -1}}, {.texture = derivs, .clear = {0, 0, 0, kClearW}}},
       .depth = {.texture = depth, .clear = 1.0f}});
  cmd.setPipeline(p);
  cmd.setVertexBuffer(0, vb);
  cmd.bindBuffer("Marks", marks);
  if (!locals) {
    cmd.bindTexture("tex", tex, trilinear);
  } else {
    cmd.bindTexture("shadowMap", shadow, compare);
    cmd.bindBuffer("Mats", mats);
  }
  cmd.pushConstants(kW);
  cmd.draw(uint32_t(verts.size()));
  cmd.endRenderPass();
  d.submit(std::move(cmd));
  return {d.readTexture(color).bytes, d.readTexture(derivs).bytes, d.readTexture(depth).bytes, d.readBuffer(marks)};
}

uint32_t pixelHash(uint32_t x, uint32_t y) { return (x * 73856093u) ^ (y * 19349663u); }  // the shader's

TEST(CpuFragmentLanes, TheTestShaderHasALaneVariant) {
  const cpu::ShaderModule* m = moduleOf(laneShader("lanes_frag.frag"));
  ASSERT_NE(m, nullptr);
  ASSERT_NE(m->lanes, nullptr) << m->scalarReason;
  EXPECT_NE(m->lanes->fragment8, nullptr);
  EXPECT_NE(m->lanes->fragment16, nullptr);
  EXPECT_TRUE(m->usesDerivatives);
}

TEST(CpuFragmentLanes, QuadsMatchTheScalarPathBitForBit) {
  Frame scalar;
  {
    Lanes l(1);
    auto d = test::validatedDevice("cpu");
    scalar = draw(*d);
  }
  // What follows from the case's maths, on the scalar run (the reference the lanes must equal):
  // where a fragment was written, dFdx(x) = dFdy(y) = 1, fwidth(x + 2y) = 3, not a helper; the
  // pixels whose hash discards were never written; a pixel's mark is its hash | 1 exactly where
  // a fragment was written (the first fragment at a pixel always passes LessEqual against the
  // clear depth 1, gl_FragDepth clamped to [0, 1]), the sentinel elsewhere (no helper stores).
  size_t written = 0, partialQuads = 0;
  std::string wrong;
  auto wasWritten = [&](uint32_t x, uint32_t y) {
    float w;
    std::memcpy(&w, scalar.derivs.data() + (size_t(y) * kW + x) * 16 + 12, 4);
    return w != kClearW;
  };
  for (uint32_t y = 0; y < kH; ++y)
    for (uint32_t x = 0; x < kW; ++x) {
      const size_t i = size_t(y) * kW + x;
      float dv[4];
      std::memcpy(dv, scalar.derivs.data() + i * 16, 16);
      uint32_t mark;
      std::memcpy(&mark, scalar.marks.data() + i * 4, 4);
      const uint32_t h = pixelHash(x, y);
      const bool in = wasWritten(x, y);
      written += in;
      if (in && (dv[0] != 1.0f || dv[1] != 1.0f || dv[2] != 3.0f || dv[3] != 0.0f) && wrong.empty())
        wrong = "derivatives at (" + std::to_string(x) + ", " + std::to_string(y) + ")";
      if (in && (h & 7u) == 0 && wrong.empty()) wrong = "a discarding pixel written at " + std::to_string(i);
      if (mark != (in ? (h | 1u) : kSentinel) && wrong.empty())
        wrong = "mark at (" + std::to_string(x) + ", " + std::to_string(y) + ")";
      if (in && (x & 1) == 0 && (y & 1) == 0 && x + 1 < kW && y + 1 < kH) {
        int n = 0;
        for (uint32_t k = 0; k < 4; ++k)
          n += wasWritten(x + (k & 1), y + (k >> 1)) || (pixelHash(x + (k & 1), y + (k >> 1)) & 7u) == 0;
        partialQuads += n < 4;
      }
    }
  EXPECT_TRUE(wrong.empty()) << wrong;
  EXPECT_GT(written, 600u) << "too few fragments for the comparison to mean much";
  EXPECT_GT(partialQuads, 20u) << "too few partly covered quads (helper lanes)";

  for (uint32_t n : {8u, 16u}) {
    Lanes l(n);
    auto d = test::validatedDevice("cpu");
    const Frame lanes = draw(*d);
    EXPECT_EQ(lanes.color, scalar.color) << n << " lanes: colour output 0 differs";
    EXPECT_EQ(lanes.derivs, scalar.derivs) << n << " lanes: colour output 1 differs";
    EXPECT_EQ(lanes.depth, scalar.depth) << n << " lanes: depth (gl_FragDepth) differs";
    EXPECT_EQ(lanes.marks, scalar.marks) << n << " lanes: storage stores differ";
  }
}

// lanes_locals.frag's marks, recomputed from the pixel's hash alone with the shader's operations
// in its order (float arithmetic as the SPIR-V states it; the 4x4 product's row is exact).
void referenceLocals(uint32_t h, uint32_t width, uint32_t out[4]) {
  const float weights[5] = {0.125f, 0.25f, 0.5f, 0.25f, 0.125f};
  const int j = int(h % 6u);
  float acc[6];
  for (int i = 0; i < 6; ++i) acc[i] = float(i) * 0.5f;
  acc[j] += 10.0f;
  acc[width % 6u] -= 1.0f;
  if ((h & 16u) != 0u) acc[2] = -3.0f;
  float s = 0.0f;
  for (int i = 0; i < int(h % 5u) + 1; ++i) s += weights[(i + j) % 5] * acc[(i * 7 + j) % 6];
  float v[3] = {0.25f, 0.5f, 0.75f};
  v[j % 3] = s;
  int k[2] = {1, 2};
  k[(h >> 3) & 1u] += 5;
  const int ax = std::abs(int(h & 0xffu) - 128), ay = std::abs(int((h >> 8) & 0xffu) - 128);
  const float mqy = float(2 * int(h & 255u) + 3 * int((h >> 8) & 255u) + 5 - 2);
  out[0] = h | 1u;
  out[1] = std::bit_cast<uint32_t>(s);
  out[2] = uint32_t(k[0]) | (uint32_t(k[1]) << 8) | (uint32_t(ax) << 16) | (uint32_t(ay) << 24);
  out[3] = std::bit_cast<uint32_t>(((mqy + v[0]) + v[1]) + v[2]);
}

TEST(CpuFragmentLanes, TheLocalsShaderHasALaneVariant) {
  const cpu::ShaderModule* m = moduleOf(laneShader("lanes_locals.frag"));
  ASSERT_NE(m, nullptr);
  ASSERT_NE(m->lanes, nullptr) << m->scalarReason;
  EXPECT_NE(m->lanes->fragment16, nullptr);
}

// Function variables (arrays, a struct array, vectors indexed at run time), matrix products,
// the shadow lookup, reflect/sign/abs/isnan/isinf: the scalar run's marks equal the reference,
// and 8 and 16 lanes give the scalar run's bits in every output.
TEST(CpuFragmentLanes, LocalsMatchTheirMathsAndTheScalarPathBitForBit) {
  Frame scalar;
  {
    Lanes l(1);
    auto d = test::validatedDevice("cpu");
    scalar = draw(*d, Shader::Locals);
  }
  size_t written = 0;
  std::string wrong;
  for (uint32_t y = 0; y < kH && wrong.empty(); ++y)
    for (uint32_t x = 0; x < kW && wrong.empty(); ++x) {
      uint32_t got[4], want[4];
      std::memcpy(got, scalar.marks.data() + (size_t(y) * kW + x) * 16, 16);
      if (got[0] == kSentinel) {
        if (got[1] != kSentinel || got[2] != kSentinel || got[3] != kSentinel) wrong = "a half-written pixel";
        continue;
      }
      ++written;
      referenceLocals(pixelHash(x, y), kW, want);
      for (int k = 0; k < 4; ++k)
        if (got[k] != want[k])
          wrong = "mark " + std::to_string(k) + " at (" + std::to_string(x) + ", " + std::to_string(y) + "): " +
                  std::to_string(got[k]) + ", want " + std::to_string(want[k]);
    }
  EXPECT_TRUE(wrong.empty()) << wrong;
  EXPECT_GT(written, 600u);
  for (uint32_t n : {8u, 16u}) {
    Lanes l(n);
    auto d = test::validatedDevice("cpu");
    const Frame lanes = draw(*d, Shader::Locals);
    EXPECT_EQ(lanes.color, scalar.color) << n << " lanes: colour output 0 differs";
    EXPECT_EQ(lanes.derivs, scalar.derivs) << n << " lanes: colour output 1 differs";
    EXPECT_EQ(lanes.depth, scalar.depth) << n << " lanes: depth differs";
    EXPECT_EQ(lanes.marks, scalar.marks) << n << " lanes: storage stores differ";
  }
}

// SQUALL_CPU_LANES=4 is an error at the draw naming the variable (the rasterizer reads it per
// tile, on the workers), not a crash.
TEST(CpuFragmentLanes, ABadLaneWidthIsAnErrorAtTheDraw) {
  Lanes l(4);
  auto d = test::validatedDevice("cpu");
  std::string what;
  try {
    draw(*d);
  } catch (const std::exception& e) {
    what = e.what();
  }
  EXPECT_NE(what.find("SQUALL_CPU_LANES='4'"), std::string::npos) << what;
}

// The same frame on 1 and 3 threads with lanes on: tiles in parallel, the same bits.
TEST(CpuFragmentLanes, QuadsAreTheSameForAnyThreadCount) {
  Lanes l(16);
  Frame one, three;
  {
    setenv("SQUALL_CPU_THREADS", "1", 1);
    auto d = test::validatedDevice("cpu");
    one = draw(*d);
  }
  {
    setenv("SQUALL_CPU_THREADS", "3", 1);
    auto d = test::validatedDevice("cpu");
    three = draw(*d);
  }
  unsetenv("SQUALL_CPU_THREADS");
  EXPECT_EQ(one.color, three.color);
  EXPECT_EQ(one.derivs, three.derivs);
  EXPECT_EQ(one.depth, three.depth);
  EXPECT_EQ(one.marks, three.marks);
}

}  // namespace
}  // namespace squall::rhi
