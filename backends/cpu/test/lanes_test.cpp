// The lane path (translate/lanes.cpp, runtime lanes.h): lane-wide compute against the scalar
// translation, bit for bit, at 8 and 16 lanes (SQUALL_CPU_LANES); integer results against a
// C++ reference of the shader's arithmetic; the conformance suite with lanes on; and the
// modules the emitter leaves scalar, with their reasons.
#include <gtest/gtest.h>
#include <squall/backends.h>
#include <squall/conformance.h>
#include <squall/cpu/execution.h>
#include <squall/cpu/shader.h>
#include <squall/rhi/device.h>
#include <squall/shaders.h>
#include <squall/test/device.h>

#include "lanes_test_support.h"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <random>
#include <set>
#include <string>
#include <vector>

SQUALL_DECLARE_SHADER_LIBRARY(squall_conformance_shaders)

namespace squall::rhi {
namespace {

using lanes_test::Lanes;
using lanes_test::laneShader;
using lanes_test::moduleOf;

// The benchmark's SAO compute pass on a 61 x 37 depth texture (8 x 8 workgroups: the right and
// bottom groups are partly outside the image, their invocations return early).
struct SaoResult {
  ImageData image;
  std::vector<std::byte> values;
};
SaoResult runSao(Device& d) {
  constexpr uint32_t kW = 61, kH = 37;
  std::vector<float> depth(kW * kH);
  std::mt19937 rng(99);
  std::uniform_real_distribution<float> u(-0.002f, 0.002f);
  for (uint32_t y = 0; y < kH; ++y)  // a smooth surface with some noise: an obscurance that varies
    for (uint32_t x = 0; x < kW; ++x)
      depth[y * kW + x] = 0.5f + 0.05f * std::sin(0.3f * x) * std::cos(0.2f * y) + u(rng);
  Texture depthTex = d.createTexture({.format = Format::R32F, .width = kW, .height = kH, .name = "lanes.depth"});
  d.writeTexture(depthTex, bytesOf(depth));
  Texture out = d.createTexture(
      {.format = Format::RGBA32F, .width = kW, .height = kH, .usage = kTextureStorage, .name = "lanes.sao"});
  Buffer values = d.createBuffer({.size = kW * kH * 4, .usage = kBufferStorage, .name = "lanes.values"});
  Sampler linear = d.createSampler({.minFilter = Filter::Linear,
                                    .magFilter = Filter::Linear,
                                    .addressU = AddressMode::ClampToEdge,
                                    .addressV = AddressMode::ClampToEdge});
  const auto& e = laneShader("lanes_sao.comp");
  Pipeline p = d.createPipeline(ComputePipelineDesc{.compute = d.createShader(e.spirv(), e.name), .name = "lanes.sao"});
  CommandList cmd = d.commands("lanes.sao");
  cmd.setPipeline(p);
  cmd.bindTexture("depthTexture", depthTex, linear);
  cmd.bindStorageTexture("outImage", out);
  cmd.bindBuffer("Values", values);
  cmd.dispatch((kW + 7) / 8, (kH + 7) / 8);
  d.submit(std::move(cmd));
  return {d.readTexture(out), d.readBuffer(values)};
}

// lanes_divergent.comp over `count` invocations (61 per workgroup).
struct DivergentResult {
  std::vector<uint32_t> ints;
  std::vector<float> floats;
};
constexpr float kBias[4] = {0.25f, 1.5f, 0, 0};
constexpr int32_t kSteps[4] = {0, 7, 0, 0};
constexpr float kScale = 3.7f;
DivergentResult runDivergent(Device& d, uint32_t count, uint32_t inputs = 0) {
  std::vector<float> xs(inputs ? inputs : count);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-4.0f, 4.0f);
  for (auto& x : xs) x = u(rng);
  struct {
    float bias[4];
    int32_t steps[4];
  } params;
  std::memcpy(params.bias, kBias, sizeof kBias);
  std::memcpy(params.steps, kSteps, sizeof kSteps);
  Buffer ubo =
      d.createBuffer({.size = sizeof params, .usage = kBufferUniform, .name = "lanes.params"}, bytesOf(params));
  Buffer in = d.createBuffer({.size = xs.size() * 4, .usage = kBufferStorage, .name = "lanes.in"}, bytesOf(xs));
  // Sentinels: what the shader does not write must stay as it was (also 64 words past the end:
  // what a lane outside the last batch's mask would write).
  std::vector<uint32_t> ints(2 * count + 64, 0xdeadbeefu);
  std::vector<float> floats(2 * count + 64, -1234.5f);
  Buffer outI = d.createBuffer({.size = ints.size() * 4, .usage = kBufferStorage, .name = "lanes.ints"}, bytesOf(ints));
  Buffer outF =
      d.createBuffer({.size = floats.size() * 4, .usage = kBufferStorage, .name = "lanes.floats"}, bytesOf(floats));
  const auto& e = laneShader("lanes_divergent.comp");
  Pipeline p = d.createPipeline(ComputePipelineDesc{.compute = d.createShader(e.spirv(), e.name), .name = "lanes.div"});
  CommandList cmd = d.commands("lanes.div");
  cmd.setPipeline(p);
  cmd.bindBuffer("Params", ubo);
  cmd.bindBuffer("In", in);
  cmd.bindBuffer("OutInts", outI);
  cmd.bindBuffer("OutFloats", outF);
  struct {
    uint32_t count;
    float scale;
  } push{count, kScale};
  cmd.pushConstants(push);
  cmd.dispatch((count + 60) / 61);
  d.submit(std::move(cmd));
  const auto bi = d.readBuffer(outI), bf = d.readBuffer(outF);
  DivergentResult r{std::vector<uint32_t>(ints.size()), std::vector<float>(floats.size())};
  std::memcpy(r.ints.data(), bi.data(), bi.size());
  std::memcpy(r.floats.data(), bf.data(), bf.size());
  return r;
}

// The shader's integer arithmetic in C++ (GLSL's uint is mod 2^32, as uint32_t).
uint32_t hashOf(uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}
void referenceInts(uint32_t i, uint32_t& acc, uint32_t& k) {
  const uint32_t h = hashOf(i);
  acc = 0;
  if ((h & 3u) == 0u)
    acc = h % 1000u;
  else if ((h & 3u) == 1u)
    for (int32_t s = 0; s < kSteps[1]; ++s) acc += uint32_t(s) * 3u;
  const uint32_t trips = h >> 27;
  for (k = 0; k < 40u; ++k) {
    if (k >= trips) break;
    if ((k & 1u) == 1u && ((h >> k) & 1u) == 0u) continue;
    acc = acc * 31u + k;
    if (acc % 97u == 13u) break;
  }
}

TEST(CpuLanes, TheTestShadersHaveALaneVariant) {
  for (const char* n : {"lanes_sao.comp", "lanes_divergent.comp"}) {
    const cpu::ShaderModule* m = moduleOf(laneShader(n));
    ASSERT_NE(m, nullptr) << n;
    EXPECT_NE(m->lanes, nullptr) << n << " runs scalar only: " << (m->scalarReason ? m->scalarReason : "");
    EXPECT_EQ(m->scalarReason, nullptr) << n;
  }
}

// Lanes against the scalar path on the SAO pass: every texel and value bit for bit, at 8 and 16.
TEST(CpuLanes, SaoComputeMatchesTheScalarPathBitForBit) {
  auto d = test::validatedDevice("cpu");
  SaoResult scalar;
  {
    Lanes one(1);
    scalar = runSao(*d);
  }
  // Not trivially equal: the obscurance varies over the image.
  std::set<std::vector<std::byte>> distinct;
  for (size_t i = 0; i + 4 <= scalar.values.size(); i += 4)
    distinct.insert(std::vector<std::byte>(scalar.values.begin() + i, scalar.values.begin() + i + 4));
  EXPECT_GT(distinct.size(), 400u);  // of 61 x 37 (573 at this commit)
  for (uint32_t n : {8u, 16u}) {
    Lanes lanes(n);
    const SaoResult r = runSao(*d);
    EXPECT_EQ(r.image.bytes, scalar.image.bytes) << n << " lanes: the image differs from the scalar path's";
    EXPECT_EQ(r.values, scalar.values) << n << " lanes: the values differ from the scalar path's";
  }
  EXPECT_TRUE(d->takeMessages().empty());
}

// Divergent if/else, per-lane break/continue, values out of the loop, early returns: the
// integers against the C++ reference, the floats against the scalar path bit for bit, what no
// invocation writes untouched, at 8 and 16 lanes. 3 workgroups of 61 (each batch of 8 or 16
// lanes' tail masked: 61 = 7 * 8 + 5 = 3 * 16 + 13), all 183 invocations in range.
TEST(CpuLanes, DivergentControlFlowMatchesTheReferenceAndTheScalarPath) {
  constexpr uint32_t kCount = 183;
  auto d = test::validatedDevice("cpu");
  DivergentResult scalar;
  {
    Lanes one(1);
    scalar = runDivergent(*d, kCount);
  }
  uint32_t earlyBreaks = 0, continued = 0;
  for (uint32_t n : {1u, 8u, 16u}) {
    Lanes lanes(n);
    const DivergentResult r = n == 1 ? scalar : runDivergent(*d, kCount);
    for (uint32_t i = 0; i < kCount; ++i) {
      uint32_t acc, k;
      referenceInts(i, acc, k);
      ASSERT_EQ(r.ints[2 * i], acc) << n << " lanes, invocation " << i;
      ASSERT_EQ(r.ints[2 * i + 1], k) << n << " lanes, invocation " << i << ": the loop counter after the loop";
      if (n == 1) {
        earlyBreaks += k < (hashOf(i) >> 27);
        continued += (hashOf(i) >> 27) > 1;
      }
      const bool returned = hashOf(i) % 7u == 0u;
      float sentinel = -1234.5f;
      if (returned) {
        EXPECT_EQ(std::memcmp(&r.floats[kCount + i], &sentinel, 4), 0) << n << " lanes, invocation " << i;
      }
    }
    EXPECT_EQ(std::memcmp(r.floats.data(), scalar.floats.data(), r.floats.size() * 4), 0)
        << n << " lanes: the floats differ from the scalar path's";
    for (size_t j = 2 * kCount; j < r.ints.size(); ++j) {
      ASSERT_EQ(r.ints[j], 0xdeadbeefu) << n << " lanes: word " << j << " past the invocations' written";
      ASSERT_EQ(r.floats[j], -1234.5f) << n << " lanes: float " << j << " past the invocations' written";
    }
  }
  // The case is not degenerate: lanes broke out early, and others ran long.
  EXPECT_GT(earlyBreaks, 5u);
  EXPECT_GT(continued, 100u);
  EXPECT_TRUE(d->takeMessages().empty());
}

// Reads past a storage buffer's end on the lane path: zeros, as on the scalar path (the same
// outputs), and the same reports, naming the shader, the invocation and the buffer (one thread:
// the reports' order is the invocations').
TEST(CpuLanes, OutOfBoundsReadsAreReportedAsOnTheScalarPath) {
  setenv("SQUALL_CPU_THREADS", "1", 1);
  auto d = test::validatedDevice("cpu");
  unsetenv("SQUALL_CPU_THREADS");
  constexpr uint32_t kCount = 183, kInputs = 100;
  DivergentResult scalar;
  std::vector<std::string> scalarMessages;
  {
    Lanes one(1);
    scalar = runDivergent(*d, kCount, kInputs);
    scalarMessages = d->takeMessages();
  }
  ASSERT_FALSE(scalarMessages.empty());
  EXPECT_NE(
      scalarMessages[0].find("squall-cpu-out-of-bounds: shader 'lanes_divergent.comp', global invocation (100, 0, 0): "
                             "runtime array index 100 outside [0, 100) of buffer 'lanes.in'"),
      std::string::npos)
      << scalarMessages[0];
  for (uint32_t n : {8u, 16u}) {
    Lanes lanes(n);
    const DivergentResult r = runDivergent(*d, kCount, kInputs);
    EXPECT_EQ(r.ints, scalar.ints) << n << " lanes";
    EXPECT_EQ(std::memcmp(r.floats.data(), scalar.floats.data(), r.floats.size() * 4), 0) << n << " lanes";
    EXPECT_EQ(d->takeMessages(), scalarMessages) << n << " lanes";
  }
}

// Every conformance case with lanes at 8 and at 16 against scalar: each passes, every output
// bit-identical (the atomic append and timestamps excluded, as in the thread-count test).
TEST(CpuLanes, ConformanceOutputsAreTheSameWithLanesOn) {
  auto d = test::validatedDevice("cpu");
  const std::set<std::string> orderDependent = {"compute_atomic_append", "timestamps_monotonic"};
  std::vector<conformance::Result> scalar;
  {
    Lanes one(1);
    for (const auto& c : conformance::cases()) scalar.push_back(conformance::runCase(c, *d, {}));
  }
  size_t compared = 0;
  for (uint32_t n : {8u, 16u}) {
    Lanes lanes(n);
    size_t i = 0;
    for (const auto& c : conformance::cases()) {
      const auto& a = scalar[i++];
      if (orderDependent.count(c.name)) continue;
      const auto b = conformance::runCase(c, *d, {});
      if (a.status == conformance::Status::Skipped && b.status == conformance::Status::Skipped) continue;
      ASSERT_EQ(a.status, conformance::Status::Passed) << c.name << " scalar: " << a.message;
      ASSERT_EQ(b.status, conformance::Status::Passed) << c.name << " at " << n << " lanes: " << b.message;
      ASSERT_EQ(a.outputs.size(), b.outputs.size()) << c.name;
      for (size_t o = 0; o < a.outputs.size(); ++o) {
        EXPECT_EQ(a.outputs[o].image.bytes, b.outputs[o].image.bytes)
            << c.name << " at " << n << " lanes: " << a.outputs[o].what;
        EXPECT_EQ(a.outputs[o].bytes, b.outputs[o].bytes) << c.name << " at " << n << " lanes: " << a.outputs[o].what;
        compared += !a.outputs[o].image.bytes.empty() || !a.outputs[o].bytes.empty();
      }
    }
  }
  EXPECT_GT(compared, 100u);
  // Not vacuous: conformance compute shaders do run lane-wide.
  size_t withLanes = 0;
  for (const auto& e : shaders::squall_conformance_shaders()) {
    const auto* m = cpu::findModule(e.words, e.wordCount);
    withLanes += m && m->lanes;
  }
  EXPECT_GE(withLanes, 4u);
}

// The emitter's refusals: the module runs scalar only, and says why.
TEST(CpuLanes, ModulesOutsideTheLanePathRunScalarAndSayWhy) {
  const cpu::ShaderModule* barrier = moduleOf(laneShader("lanes_barrier.comp"));
  ASSERT_NE(barrier, nullptr);
  EXPECT_EQ(barrier->lanes, nullptr);
  ASSERT_NE(barrier->scalarReason, nullptr);
  EXPECT_NE(std::string(barrier->scalarReason).find("barrier()"), std::string::npos) << barrier->scalarReason;
  const auto& lib = shaders::squall_conformance_shaders();
  const cpu::ShaderModule* atomics = moduleOf(shaders::find(lib, "atomic_append.comp"));
  ASSERT_NE(atomics, nullptr);
  EXPECT_EQ(atomics->lanes, nullptr);
  EXPECT_NE(std::string(atomics->scalarReason).find("atomics"), std::string::npos) << atomics->scalarReason;
  // (fragment shaders have a lane path too: lanes_fragment_test.cpp; vertex shaders do not)
  const cpu::ShaderModule* vert = moduleOf(shaders::find(lib, "pos_color.vert"));
  ASSERT_NE(vert, nullptr);
  EXPECT_EQ(vert->lanes, nullptr);
  EXPECT_NE(std::string(vert->scalarReason).find("compute and fragment shaders"), std::string::npos)
      << vert->scalarReason;

  // And it still runs (scalar, through its fibers) with lanes asked for: reversed in a group.
  auto d = test::validatedDevice("cpu");
  Lanes lanes(16);
  std::vector<uint32_t> data(32);
  for (uint32_t i = 0; i < 32; ++i) data[i] = i * 3 + 1;
  Buffer buf = d->createBuffer({.size = 128, .usage = kBufferStorage, .name = "lanes.barrier"}, bytesOf(data));
  const auto& e = laneShader("lanes_barrier.comp");
  Pipeline p =
      d->createPipeline(ComputePipelineDesc{.compute = d->createShader(e.spirv(), e.name), .name = "lanes.bar"});
  CommandList cmd = d->commands("lanes.bar");
  cmd.setPipeline(p);
  cmd.bindBuffer("Data", buf);
  cmd.dispatch(2);
  d->submit(std::move(cmd));
  const auto out = d->readBuffer(buf);
  for (uint32_t i = 0; i < 32; ++i) {
    uint32_t v;
    std::memcpy(&v, out.data() + 4 * i, 4);
    EXPECT_EQ(v, (i / 16 * 16 + 15 - i % 16) * 3 + 1) << i;
  }
}

TEST(CpuLanes, TheLaneWidthIsOneEightOrSixteen) {
  unsetenv("SQUALL_CPU_LANES");
  EXPECT_EQ(cpu::laneWidth(), 16u);
  for (uint32_t n : {1u, 8u, 16u}) {
    Lanes l(n);
    EXPECT_EQ(cpu::laneWidth(), n);
  }
  setenv("SQUALL_CPU_LANES", "4", 1);
  try {
    cpu::laneWidth();
    ADD_FAILURE() << "SQUALL_CPU_LANES=4 accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("SQUALL_CPU_LANES='4'"), std::string::npos) << e.what();
  }
  // A dispatch with it is an error at submit, naming the variable (not a crash on a worker).
  {
    auto d = test::validatedDevice("cpu");
    try {
      runDivergent(*d, 61);
      ADD_FAILURE() << "a dispatch with SQUALL_CPU_LANES=4 ran";
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find("SQUALL_CPU_LANES='4'"), std::string::npos) << e.what();
    }
  }
  unsetenv("SQUALL_CPU_LANES");
}

}  // namespace
}  // namespace squall::rhi
