// The CPU backend's own tests: determinism over thread counts, its checks (out-of-bounds
// reports, unknown shaders), lockstep barriers on workgroups larger than a quad, and pins on
// what the translator emits for SPIRV-Cross's C++ backend.
#include <squall/backends.h>
#include <squall/conformance.h>
#include <squall/cpu/shader.h>
#include <squall/rhi/device.h>
#include <squall/shaders.h>
#include <squall/test/device.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <cstring>
#include <algorithm>
#include <random>
#include <set>

SQUALL_DECLARE_SHADER_LIBRARY(squall_conformance_shaders)

namespace squall::rhi {
namespace {

test::TestDevice cpuDevice(uint32_t threads) {
  const std::string n = std::to_string(threads);
  setenv("SQUALL_CPU_THREADS", n.c_str(), 1);
  auto d = test::validatedDevice("cpu");
  unsetenv("SQUALL_CPU_THREADS");
  return d;
}

Shader shader(Device& d, const char* name) {
  return d.createShader(shaders::find(shaders::squall_conformance_shaders(), name).spirv(), name);
}

// 600 overlapping, alpha-blended triangles over a 200x120 target (many tiles), depth-tested and
// depth-written, then a second, additive pass over the same targets with the triangles again
// (depth test LessEqual, no writes): the order of blending and of depth writes per pixel is
// what threads could break. `reversed` draws the triangles in the opposite order (the negative
// control: a different order must give different bits, or the comparison could not see one).
std::pair<ImageData, ImageData> renderScene(Device& d, bool reversed = false) {
  struct V {
    float p[4], c[4];
  };
  std::mt19937 rng(1234);
  std::uniform_real_distribution<float> u(-1.2f, 1.2f), c(0.0f, 1.0f);
  std::vector<V> verts;
  for (int t = 0; t < 600; ++t) {
    const float cx = u(rng), cy = u(rng), z = c(rng), w = 0.5f + c(rng);
    const float col[4] = {c(rng), c(rng), c(rng), 0.2f + 0.8f * c(rng)};
    for (int k = 0; k < 3; ++k)
      verts.push_back({{(cx + 0.4f * u(rng)) * w, (cy + 0.4f * u(rng)) * w, z * w, w}, {col[0], col[1], col[2], col[3]}});
  }
  if (reversed)
    for (size_t a = 0, b = verts.size() - 3; a < b; a += 3, b -= 3) std::swap_ranges(&verts[a], &verts[a] + 3, &verts[b]);
  Buffer vb = d.createBuffer({.size = verts.size() * sizeof(V), .usage = kBufferVertex, .name = "scene"}, bytesOf(verts));
  Texture color = d.createTexture({.format = Format::RGBA16F, .width = 200, .height = 120,
                                   .usage = kTextureRenderTarget | kTextureSampled, .name = "scene-color"});
  Texture depth = d.createTexture(
      {.format = Format::D32F, .width = 200, .height = 120, .usage = kTextureRenderTarget, .name = "scene-depth"});
  const VertexLayout layout{.buffers = {{.stride = sizeof(V)}},
                            .attributes = {{.location = 0, .format = VertexFormat::Float4, .offset = 0},
                                           {.location = 1, .format = VertexFormat::Float4, .offset = 16}}};
  const BlendState alpha{.enabled = true, .srcColor = BlendFactor::SrcAlpha, .dstColor = BlendFactor::OneMinusSrcAlpha};
  const BlendState additive{.enabled = true, .srcColor = BlendFactor::One, .dstColor = BlendFactor::One};
  auto pipeline = [&](const BlendState& blend, bool write, CompareOp compare, const char* name) {
    return d.createPipeline(GraphicsPipelineDesc{.vertex = shader(d, "pos_color.vert"),
                                                 .fragment = shader(d, "color.frag"),
                                                 .vertexLayout = layout,
                                                 .colorTargets = {{.format = Format::RGBA16F, .blend = blend}},
                                                 .depth = {.format = Format::D32F, .test = true, .write = write, .compare = compare},
                                                 .name = name});
  };
  const Pipeline blended = pipeline(alpha, true, CompareOp::Less, "scene-blended");
  const Pipeline added = pipeline(additive, false, CompareOp::LessEqual, "scene-additive");
  CommandList cmd = d.commands("scene");
  cmd.beginRenderPass({.name = "blended", .colors = {{.texture = color, .clear = {0.1f, 0.2f, 0.3f, 1}}},
                       .depth = {.texture = depth, .clear = 0.9f}});
  cmd.setPipeline(blended);
  cmd.setVertexBuffer(0, vb);
  cmd.draw(uint32_t(verts.size()));
  cmd.endRenderPass();
  cmd.beginRenderPass({.name = "additive", .colors = {{.texture = color, .load = LoadOp::Load}},
                       .depth = {.texture = depth, .load = LoadOp::Load}});
  cmd.setPipeline(added);
  cmd.setVertexBuffer(0, vb);
  cmd.draw(uint32_t(verts.size()));
  cmd.endRenderPass();
  d.submit(std::move(cmd));
  return {d.readTexture(color), d.readTexture(depth)};
}

// The depth buffer's texels nearer than the 0.9 it was cleared to (the triangles wrote it).
size_t writtenDepth(const ImageData& depth) {
  size_t n = 0;
  for (size_t i = 0; i + 4 <= depth.bytes.size(); i += 4) {
    float z;
    std::memcpy(&z, &depth.bytes[i], 4);
    n += z < 0.9f;
  }
  return n;
}

TEST(CpuBackend, RendersTheSameBitsForAnyThreadCount) {
  auto one = cpuDevice(1);
  const auto reference = renderScene(*one);
  // What is compared is not trivially equal: depth was written over much of the target, and
  // the opposite draw order gives other colours and other depths.
  EXPECT_GT(writtenDepth(reference.second), 200u * 120 / 2);
  const auto reversed = renderScene(*one, true);
  EXPECT_NE(reference.first.bytes, reversed.first.bytes) << "the draw order changes nothing: the test could not see a thread-order bug";
  for (uint32_t threads : {2u, 3u, 8u}) {
    auto many = cpuDevice(threads);
    const auto other = renderScene(*many);
    EXPECT_EQ(reference.first.bytes, other.first.bytes) << "colour differs with " << threads << " threads";
    EXPECT_EQ(reference.second.bytes, other.second.bytes) << "depth differs with " << threads << " threads";
  }
}

// Every conformance case, on 1 and 4 threads: each passes on both, and every output is
// bit-identical. Excluded: the atomic append (its values land in the order the atomics ran:
// documented as the one thread-order dependence) and timestamps (time).
TEST(CpuBackend, ConformanceOutputsAreTheSameForAnyThreadCount) {
  auto one = cpuDevice(1);
  auto four = cpuDevice(4);
  const std::set<std::string> orderDependent = {"compute_atomic_append", "timestamps_monotonic"};
  size_t compared = 0;
  for (const auto& c : conformance::cases()) {
    if (orderDependent.count(c.name)) continue;
    const auto a = conformance::runCase(c, *one, {});
    const auto b = conformance::runCase(c, *four, {});
    if (a.status == conformance::Status::Skipped && b.status == conformance::Status::Skipped) continue;  // the device lacks a feature
    ASSERT_EQ(a.status, conformance::Status::Passed) << c.name << " on 1 thread: " << a.message;
    ASSERT_EQ(b.status, conformance::Status::Passed) << c.name << " on 4 threads: " << b.message;
    ASSERT_EQ(a.outputs.size(), b.outputs.size()) << c.name;
    for (size_t i = 0; i < a.outputs.size(); ++i) {
      EXPECT_EQ(a.outputs[i].image.bytes, b.outputs[i].image.bytes) << c.name << ": " << a.outputs[i].what;
      EXPECT_EQ(a.outputs[i].bytes, b.outputs[i].bytes) << c.name << ": " << a.outputs[i].what;
      compared += !a.outputs[i].image.bytes.empty() || !a.outputs[i].bytes.empty();
    }
  }
  EXPECT_GT(compared, 50u) << "too few outputs kept to compare";
}

// An index past the end of a storage buffer: the write is discarded (the buffer's neighbours
// keep their bytes) and the device reports it, naming the shader, the invocation and the buffer.
TEST(CpuBackend, OutOfBoundsStoresAreDiscardedAndReported) {
  auto d = cpuDevice(2);
  // storage_buffer.comp writes values[i] for i < pc.count: a count past the buffer's end.
  Buffer out = d->createBuffer({.size = 16 * 8, .usage = kBufferStorage, .name = "too-small"});
  Pipeline p = d->createPipeline(ComputePipelineDesc{.compute = shader(*d, "storage_buffer.comp"), .name = "oob"});
  CommandList cmd = d->commands("oob");
  cmd.setPipeline(p);
  cmd.bindBuffer("Output", out);
  cmd.pushConstants(uint32_t(64));
  cmd.dispatch(1, 1, 1);
  d->submit(std::move(cmd));
  const auto words = d->readBuffer(out, 0, 16 * 8);
  uint32_t first[2];
  std::memcpy(first, words.data(), 8);
  EXPECT_EQ(first[0], 7u);
  EXPECT_EQ(first[1], 63u);
  const auto messages = d->takeMessages();
  ASSERT_FALSE(messages.empty());
  EXPECT_NE(messages[0].find("squall-cpu-out-of-bounds"), std::string::npos) << messages[0];
  EXPECT_NE(messages[0].find("storage_buffer.comp"), std::string::npos) << messages[0];
  EXPECT_NE(messages[0].find("too-small"), std::string::npos) << messages[0];
  EXPECT_NE(messages[0].find("global invocation (16, 0, 0)"), std::string::npos) << messages[0];
}

// SPIR-V with no translation compiled in is compiled at run time: jit_test.cpp.

// The translator's output as the runtime relies on it (SPIRV-Cross's C++ backend is little
// maintained upstream: these pin the facts of its output that matter).
TEST(CpuBackend, TranslatedModulesDescribeThemselves) {
  const auto& lib = shaders::squall_conformance_shaders();
  for (const auto& e : lib) {
    const cpu::ShaderModule* m = cpu::findModule(e.words, e.wordCount);
    ASSERT_NE(m, nullptr) << e.name << " has no translation registered";
    // Identical SPIR-V (points.vert is pos_color.vert's twin) shares one translation.
    if (std::string(m->name) != e.name) {
      const auto& twin = shaders::find(lib, m->name);
      EXPECT_TRUE(twin.wordCount == e.wordCount && std::equal(e.words, e.words + e.wordCount, twin.words)) << e.name;
    }
  }
  const auto* sb = cpu::findModule(shaders::find(lib, "storage_buffer.comp").words,
                                   shaders::find(lib, "storage_buffer.comp").wordCount);
  EXPECT_TRUE(sb->usesBarrier);  // barrier() -> lockstep fibers
  EXPECT_EQ(sb->workgroupSize, (std::array<uint32_t, 3>{64, 1, 1}));
  EXPECT_EQ(sb->sharedBytes, 64u * 4u);
  const auto* lod = cpu::findModule(shaders::find(lib, "sample_fullscreen.frag").words,
                                    shaders::find(lib, "sample_fullscreen.frag").wordCount);
  EXPECT_TRUE(lod->usesDerivatives);  // implicit-LOD texture() -> 2x2 quads in lockstep
}

}  // namespace
}  // namespace squall::rhi

namespace squall::cpu {
namespace {

// The runtime's inline sin/cos against double-precision libm: its absolute error over a dense
// sweep of [-2^15, 2^15] and a geometric one up to 10^12 (Vulkan allows 2^-11 in [-pi, pi]),
// near the quadrant boundaries,
// where the reduction is hardest; NaN and infinities give NaN.
TEST(CpuRuntime, SinAndCosAreAccurateOverTheReducedRange) {
  double worstSin = 0, worstCos = 0;
  auto check = [&](float x) {
    worstSin = std::max(worstSin, std::abs(double(glsl::sin(x)) - std::sin(double(x))));
    worstCos = std::max(worstCos, std::abs(double(glsl::cos(x)) - std::cos(double(x))));
  };
  for (float x = -32768.0f; x < 32768.0f; x += 0.0137f) check(x);
  for (float x = 32768.0f; x < 1e12f; x *= 1.0001f) check(x), check(-x);  // SAO-style spins
  for (int k = -20000; k <= 20000; ++k) {
    const float centre = float(k * 1.5707963267948966);
    check(std::nextafter(centre, -1e9f));
    check(centre);
    check(std::nextafter(centre, 1e9f));
  }
  EXPECT_LT(worstSin, 1e-6);  // a few float ulps of 1 (measured 4.9e-7)
  EXPECT_LT(worstCos, 1e-6);
  EXPECT_EQ(glsl::sin(0.0f), 0.0f);
  EXPECT_EQ(glsl::cos(0.0f), 1.0f);
  EXPECT_TRUE(std::isnan(glsl::sin(std::numeric_limits<float>::quiet_NaN())));
  EXPECT_TRUE(std::isnan(glsl::cos(std::numeric_limits<float>::infinity())));
  const glm::vec3 v = glsl::sin(glm::vec3(0.5f, 1.0f, 1e13f));  // the last one through libm
  EXPECT_NEAR(v.z, std::sin(double(1e13f)), 1e-6);
  EXPECT_NEAR(v.x, std::sin(0.5), 1e-7);
}

}  // namespace
}  // namespace squall::cpu
