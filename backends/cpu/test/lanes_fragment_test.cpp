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

#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>


namespace squall::rhi {
namespace {

using lanes_test::Lanes;
using lanes_test::laneShader;

constexpr uint32_t kW = 61, kH = 37;  // two tiles by two, the right and bottom ones partial
constexpr uint32_t kSentinel = 0xdeadbeefu;
constexpr float kClearW = 7.0f;  // outDerivs.w where no fragment wrote

struct Frame {
  std::vector<std::byte> color, derivs, depth, marks;
};

// 16 random triangles with per-vertex w in [1, 2.5] (perspective-correct varyings), overlapping
// (the depth test with gl_FragDepth decides), small and large, so that many quads are partly
// covered; one texture of 6 mips (trilinear: implicit LOD matters).
Frame draw(Device& d) {
  struct V {
    float p[4], c[4];
  };
  std::mt19937 rng(1812);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<V> verts;
  for (int t = 0; t < 16; ++t) {
    const float cx = u(rng) * 2.0f - 1.0f, cy = u(rng) * 2.0f - 1.0f, r = 0.3f + u(rng) * (t < 4 ? 1.6f : 0.6f);
    for (int k = 0; k < 3; ++k) {
      const float w = 1.0f + 1.5f * u(rng);
      const float x = cx + r * (u(rng) * 2 - 1), y = cy + r * (u(rng) * 2 - 1), z = 0.1f + 0.8f * u(rng);
      verts.push_back({{x * w, y * w, z * w, w}, {u(rng), u(rng), u(rng), 0.25f + u(rng)}});
    }
  }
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
  std::vector<uint32_t> sentinel(kW * kH, kSentinel);
  Buffer marks =
      d.createBuffer({.size = kW * kH * 4, .usage = kBufferStorage, .name = "lanesf.marks"}, bytesOf(sentinel));
  const auto& vs = laneShader("lanes_frag.vert");
  const auto& fs = laneShader("lanes_frag.frag");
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
  cmd.bindTexture("tex", tex, trilinear);
  cmd.bindBuffer("Marks", marks);
  cmd.pushConstants(kW);
  cmd.draw(uint32_t(verts.size()));
  cmd.endRenderPass();
  d.submit(std::move(cmd));
  return {d.readTexture(color).bytes, d.readTexture(derivs).bytes, d.readTexture(depth).bytes, d.readBuffer(marks)};
}

uint32_t pixelHash(uint32_t x, uint32_t y) { return (x * 73856093u) ^ (y * 19349663u); }  // the shader's

TEST(CpuFragmentLanes, TheTestShaderHasALaneVariant) {
  const auto& fs = laneShader("lanes_frag.frag");
  const cpu::ShaderModule* m = cpu::findModule(fs.words, fs.wordCount);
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
