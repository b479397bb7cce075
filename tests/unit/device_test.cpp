// The Device's validation, lifetimes and hazards, on every backend built in. Each bad call must
// throw an Error naming the resource and the reason, and leave no API validation message.
#include <squall/backends.h>
#include <squall/conformance.h>
#include <squall/rhi/backend_support.h>
#include <squall/shaders.h>
#include <squall/test/device.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <numeric>

SQUALL_DECLARE_SHADER_LIBRARY(squall_unit_shaders)

namespace squall::rhi {
namespace {

class DeviceTest : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    device_ = test::validatedDevice(GetParam());
  }
  Shader shader(const char* name) {
    return device_->createShader(shaders::find(shaders::squall_unit_shaders(), name).spirv(), name);
  }
  // f must throw an Error whose message names every string in `mentions`.
  static void expectError(const std::function<void()>& f, std::initializer_list<const char*> mentions) {
    try {
      f();
    } catch (const Error& e) {
      for (const char* m : mentions) EXPECT_NE(std::string(e.what()).find(m), std::string::npos) << e.what();
      return;
    }
    ADD_FAILURE() << "no error thrown";
  }
  // Tests of compute work skip (counted as skipped) on a device without it.
  bool lacksCompute() const { return !device_->caps().compute || !device_->caps().storageBuffers; }
  Pipeline fillPipeline() {
    return device_->createPipeline(ComputePipelineDesc{.compute = shader("fill.comp"), .name = "fill"});
  }

  test::TestDevice device_;  // checks its validation messages when the test ends
};

TEST(Backends, UnknownNameListsTheBuiltInBackends) {
  try {
    createDevice({.backend = "metal"});
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("'metal'"), std::string::npos) << msg;
    for (const auto& b : builtinBackends()) EXPECT_NE(msg.find(b), std::string::npos) << msg;
  }
}

TEST_P(DeviceTest, StaleAndNullHandlesAreErrorsNamingTheResource) {
  Buffer b = device_->createBuffer({.size = 64, .usage = kBufferVertex, .name = "drops"});
  device_->destroy(b);
  expectError([&] { device_->readBuffer(b); }, {"stale", "drops", "destroyed"});
  expectError([&] { device_->destroy(b); }, {"stale", "drops"});
  expectError([&] { device_->desc(Buffer{}); }, {"null"});
  expectError([&] { device_->desc(Texture{12345, 1}); }, {"never created"});
  // A new buffer in any slot does not revive the old handle.
  Buffer c = device_->createBuffer({.size = 64, .usage = kBufferVertex, .name = "other"});
  expectError([&] { device_->readBuffer(b); }, {"stale"});
  device_->destroy(c);
}

TEST_P(DeviceTest, DestroyWhileInUseIsDeferredUntilTheWorkCompletes) {
  if (lacksCompute()) GTEST_SKIP() << GetParam() << " has no compute with storage buffers";
  // Many dependent dispatches, then destroy everything before waiting: the GPU must finish with
  // valid objects (the validation layer would report a destroyed object in use) and the result
  // is still right.
  const uint32_t n = 4096;
  std::vector<uint32_t> src(n);
  std::iota(src.begin(), src.end(), 0u);
  Buffer in = device_->createBuffer({.size = n * 4, .usage = kBufferStorage, .name = "src"}, bytesOf(src));
  Buffer out = device_->createBuffer({.size = n * 4, .usage = kBufferStorage, .name = "dst"});
  Buffer readback = device_->createBuffer({.size = n * 4, .memory = Memory::Readback, .name = "readback"});
  Pipeline p = fillPipeline();
  CommandList cmd = device_->commands("deferred destroy");
  cmd.setPipeline(p);
  cmd.bindBuffer("Src", in);
  cmd.bindBuffer("Dst", out);
  struct {
    uint32_t add, count;
  } push{7, n};
  cmd.pushConstants(push);
  for (int i = 0; i < 50; ++i) cmd.dispatch(n / 64);
  cmd.copyBuffer(out, 0, readback, 0, n * 4);
  const SubmitId id = device_->submit(std::move(cmd));
  device_->destroy(p);
  device_->destroy(in);
  device_->destroy(out);
  device_->wait(id);
  auto bytes = device_->map(readback);
  const uint32_t* got = reinterpret_cast<const uint32_t*>(bytes.data());
  for (uint32_t i = 0; i < n; ++i) ASSERT_EQ(got[i], src[i] * 2 + 7) << "element " << i;
  device_->destroy(readback);
}

TEST_P(DeviceTest, ChainedDispatchesSeeEachOthersWrites) {
  if (lacksCompute()) GTEST_SKIP() << GetParam() << " has no compute with storage buffers";
  // a -> b -> a -> b: each dispatch reads what the previous one wrote (read after write) and
  // overwrites what an earlier one read (write after read). Expected: ((x*2+1)*2+1)*2+1 ...
  const uint32_t n = 1024;
  std::vector<uint32_t> init(n);
  std::iota(init.begin(), init.end(), 1u);
  Buffer a = device_->createBuffer({.size = n * 4, .usage = kBufferStorage, .name = "a"}, bytesOf(init));
  Buffer b = device_->createBuffer({.size = n * 4, .usage = kBufferStorage, .name = "b"});
  Pipeline p = fillPipeline();
  CommandList cmd = device_->commands("ping-pong");
  cmd.setPipeline(p);
  struct {
    uint32_t add, count;
  } push{1, n};
  cmd.pushConstants(push);
  for (int i = 0; i < 6; ++i) {
    cmd.bindBuffer("Src", i % 2 ? b : a);
    cmd.bindBuffer("Dst", i % 2 ? a : b);
    cmd.dispatch(n / 64);
  }
  device_->wait(device_->submit(std::move(cmd)));
  const auto bytes = device_->readBuffer(a);
  const uint32_t* got = reinterpret_cast<const uint32_t*>(bytes.data());
  for (uint32_t i = 0; i < n; ++i) {
    uint64_t x = init[i];
    for (int k = 0; k < 6; ++k) x = x * 2 + 1;
    ASSERT_EQ(got[i], uint32_t(x)) << "element " << i;
  }
  device_->destroy(a);
  device_->destroy(b);
  device_->destroy(p);
}

TEST_P(DeviceTest, InvalidSpirvIsRejectedBeforeTheBackend) {
  std::vector<uint32_t> words(shaders::find(shaders::squall_unit_shaders(), "fill.comp").spirv().begin(),
                              shaders::find(shaders::squall_unit_shaders(), "fill.comp").spirv().end());
  words.resize(words.size() - 3);
  expectError([&] { device_->createShader(words, "truncated.comp"); }, {"truncated.comp", "invalid SPIR-V"});
  expectError([&] { device_->createShader(std::vector<uint32_t>{1, 2, 3}, "junk.comp"); }, {"junk.comp", "magic"});
}

TEST_P(DeviceTest, PipelineInterfaceMismatchesNameStageAndLocation) {
  Shader vs = shader("interface.vert");
  Shader bad = shader("mismatch.frag");
  Shader fs = shader("interface.frag");
  const VertexLayout layout{{{.stride = 20}},
                            {{.location = 0, .format = VertexFormat::Float3, .offset = 0},
                             {.location = 1, .format = VertexFormat::Uint2, .offset = 12}}};
  GraphicsPipelineDesc d{.vertex = vs, .fragment = bad, .vertexLayout = layout,
                         .colorTargets = {{Format::RGBA8Unorm}}, .name = "mismatched"};
  expectError([&] { device_->createPipeline(d); }, {"mismatched", "mismatch.frag", "location 3", "interface.vert"});
  // Output 1 of interface.frag is a uint; a float target there is an error too.
  d.fragment = fs;
  d.colorTargets = {{Format::RGBA8Unorm}, {Format::RGBA8Unorm}};
  expectError([&] { device_->createPipeline(d); }, {"'id'", "uint", "RGBA8Unorm"});
  // A vertex attribute of the wrong scalar type.
  d.colorTargets = {{Format::RGBA8Unorm}, {Format::R32Uint}};
  d.vertexLayout.attributes[1].format = VertexFormat::Float2;
  expectError([&] { device_->createPipeline(d); }, {"location 1", "vec2", "uint"});
  d.vertexLayout.attributes[1].format = VertexFormat::Uint2;
  Pipeline ok = device_->createPipeline(d);
  device_->destroy(ok);
}

TEST_P(DeviceTest, FormatUsageTheDeviceLacksIsAnError) {
  // D32F as a storage image is not allowed by any backend squall has.
  ASSERT_FALSE(device_->caps().format(Format::D32F) & kFormatStorage);
  expectError([&] { device_->createTexture({.format = Format::D32F, .width = 4, .height = 4, .usage = kTextureStorage,
                                            .name = "depth-as-storage"}); },
              {"depth-as-storage", "D32F", "storage"});
  expectError([&] { device_->createTexture({.width = 0, .height = 4, .name = "empty"}); }, {"empty", "at least 1"});
  expectError([&] { device_->createTexture({.width = 16, .height = 16, .mips = 6, .name = "too-many-mips"}); },
              {"too-many-mips", "5"});
  const uint32_t huge = device_->caps().limits.maxTexture2D + 1;
  expectError([&] { device_->createTexture({.width = huge, .height = 1, .name = "huge"}); }, {"huge", "limit"});
}

TEST_P(DeviceTest, OutOfRangeCopiesAndBindings) {
  Buffer a = device_->createBuffer({.size = 256, .usage = kBufferVertex, .name = "small"});
  Buffer b = device_->createBuffer({.size = 128, .usage = kBufferVertex, .name = "smaller"});
  CommandList cmd = device_->commands("bad copies");
  expectError([&] { cmd.copyBuffer(a, 0, b, 64, 128); }, {"smaller", "out of range", "128 bytes"});
  expectError([&] { cmd.copyBuffer(a, 200, b, 0, 100); }, {"small", "out of range"});
  expectError([&] { cmd.bindBuffer(0, 0, a, 512); }, {"small", "out of range"});
  Texture t = device_->createTexture({.width = 8, .height = 8, .usage = kTextureSampled, .name = "tiny"});
  expectError([&] { cmd.copyBufferToTexture(a, t, {.x = 4, .width = 8, .height = 1}); }, {"tiny", "outside"});
  expectError([&] { cmd.copyTextureToBuffer(t, b, {}); }, {"smaller", "out of range"});  // 256 bytes into 128
  expectError([&] { cmd.copyBufferToTexture(a, t, {.bufferOffset = 6, .width = 1, .height = 1}); },
              {"offset 6", "texel size (4)"});
  EXPECT_EQ(cmd.commandCount(), 0u);  // nothing half-recorded
  // The list is still usable after the errors.
  cmd.copyBuffer(a, 0, b, 0, 128);
  device_->wait(device_->submit(std::move(cmd)));
  device_->destroy(a);
  device_->destroy(b);
  device_->destroy(t);
}

TEST_P(DeviceTest, DrawAndDispatchCheckWhatThePipelineNeeds) {
  if (lacksCompute()) GTEST_SKIP() << GetParam() << " has no compute with storage buffers";
  Pipeline p = fillPipeline();
  Buffer uniform = device_->createBuffer({.size = 256, .usage = kBufferUniform, .name = "not-storage"});
  CommandList cmd = device_->commands("checks");
  expectError([&] { cmd.dispatch(1); }, {"no pipeline"});
  cmd.setPipeline(p);
  expectError([&] { cmd.bindBuffer("Nope", uniform); }, {"no binding named 'Nope'", "Src", "Dst"});
  expectError([&] { cmd.dispatch(1); }, {"fill", "Src", "nothing is bound"});
  cmd.bindBuffer("Src", uniform);
  cmd.bindBuffer("Dst", uniform);
  expectError([&] { cmd.dispatch(1); }, {"not-storage", "storage buffer"});
  expectError([&] { cmd.draw(3); }, {"compute pipeline"});
  expectError([&] { cmd.pushConstants(std::array<uint32_t, 3>{1, 2, 3}); }, {"8-byte"});
  EXPECT_EQ(cmd.commandCount(), 1u);  // only setPipeline: the failed calls left nothing behind
  device_->destroy(uniform);
  device_->destroy(p);
}

// A draw with the state the previous draw validated is recorded without checking it again
// (CommandStream::drawReady); whatever changes that state must make the next draw check it all:
// the pass ended or another pass begun, the pipeline destroyed. Each draw counts as a command.
TEST_P(DeviceTest, DrawsAfterAStateChangeAreCheckedAgain) {
  const VertexLayout layout{{{.stride = 20}},
                            {{.location = 0, .format = VertexFormat::Float3, .offset = 0},
                             {.location = 1, .format = VertexFormat::Uint2, .offset = 12}}};
  Pipeline p = device_->createPipeline(GraphicsPipelineDesc{
      .vertex = shader("interface.vert"), .fragment = shader("interface.frag"), .vertexLayout = layout,
      .colorTargets = {{Format::RGBA8Unorm}, {Format::R32Uint}}, .name = "two-targets"});
  Texture color = device_->createTexture({.width = 4, .height = 4, .usage = kTextureRenderTarget, .name = "color"});
  Texture id = device_->createTexture(
      {.format = Format::R32Uint, .width = 4, .height = 4, .usage = kTextureRenderTarget, .name = "id"});
  Buffer vb = device_->createBuffer({.size = 60, .usage = kBufferVertex, .name = "vb"});
  CommandList cmd = device_->commands("state changes");
  cmd.beginRenderPass({.name = "both", .colors = {{.texture = color}, {.texture = id}}});
  cmd.setPipeline(p);
  cmd.setVertexBuffer(0, vb);
  cmd.draw(3);
  const size_t afterOne = cmd.commandCount();
  cmd.draw(3);
  cmd.draw(3, 1, 0, 0);
  EXPECT_EQ(cmd.commandCount(), afterOne + 2);
  cmd.endRenderPass();
  expectError([&] { cmd.draw(3); }, {"draw outside a render pass"});
  cmd.beginRenderPass({.name = "one", .colors = {{.texture = color}}});
  expectError([&] { cmd.draw(3); }, {"two-targets", "2 colour targets", "pass has 1"});
  cmd.endRenderPass();
  cmd.beginRenderPass({.name = "both again", .colors = {{.texture = color}, {.texture = id}}});
  cmd.draw(3);
  const size_t afterDraw = cmd.commandCount();
  device_->destroy(p);
  expectError([&] { cmd.draw(3); }, {"stale", "two-targets", "destroyed"});
  EXPECT_EQ(cmd.commandCount(), afterDraw);  // the failed draw left nothing behind
  for (Texture t : {color, id}) device_->destroy(t);
  device_->destroy(vb);
}

TEST_P(DeviceTest, UnfinishedPassesAndDestroyedResourcesFailTheSubmit) {
  Texture t = device_->createTexture({.width = 4, .height = 4, .usage = kTextureRenderTarget, .name = "target"});
  {
    CommandList cmd = device_->commands("open pass");
    cmd.beginRenderPass({.name = "unclosed", .colors = {{.texture = t}}});
    expectError([&] { device_->submit(std::move(cmd)); }, {"open pass", "unclosed", "not ended"});
  }
  CommandList cmd = device_->commands("uses a dead texture");
  cmd.beginRenderPass({.name = "clear", .colors = {{.texture = t}}});
  cmd.endRenderPass();
  device_->destroy(t);
  expectError([&] { device_->submit(std::move(cmd)); }, {"uses a dead texture", "target", "destroyed"});
}

TEST_P(DeviceTest, TimestampsArePerPassAndOrdered) {
  if (!device_->caps().timestamps) GTEST_SKIP() << "no timestamps on " << GetParam();
  Texture t = device_->createTexture({.width = 64, .height = 64, .usage = kTextureRenderTarget, .name = "ts"});
  Buffer b = device_->createBuffer({.size = 1 << 16, .name = "ts-buffer"});
  CommandList cmd = device_->commands("timed", {.timestamps = true});
  cmd.beginRenderPass({.name = "first", .colors = {{.texture = t}}});
  cmd.endRenderPass();
  cmd.beginPass("second");
  cmd.fillBuffer(b, 0, 1 << 16, 3);
  cmd.endPass();
  const auto timings = device_->timings(device_->submit(std::move(cmd)));
  ASSERT_EQ(timings.size(), 2u);
  EXPECT_EQ(timings[0].name, "first");
  EXPECT_EQ(timings[1].name, "second");
  EXPECT_LE(timings[0].beginNs, timings[0].endNs);
  EXPECT_LE(timings[0].endNs, timings[1].beginNs);
  EXPECT_LE(timings[1].beginNs, timings[1].endNs);
  device_->destroy(t);
  device_->destroy(b);
}

// One retention rule for the rhi's pass names and the driver's timestamps: the timings of the
// last kKeptTimedSubmissions timed submissions are kept, and asking for an older one is an error
// (it used to be an empty answer: the drivers kept 64 timestamp results, the rhi 256 name lists).
TEST_P(DeviceTest, TimingsOlderThanWhatIsKeptAreAnError) {
  if (!device_->caps().timestamps) GTEST_SKIP() << "no timestamps on " << GetParam();
  Buffer b = device_->createBuffer({.size = 256, .name = "kept"});
  auto submit = [&](const std::string& name, bool timestamps) {
    CommandList cmd = device_->commands(name, {.timestamps = timestamps});
    cmd.beginPass(name);
    cmd.fillBuffer(b, 0, 256, 1);
    cmd.endPass();
    return device_->submit(std::move(cmd));
  };
  const SubmitId dropped = submit("dropped", true);
  const SubmitId oldestKept = submit("oldest kept", true);
  SubmitId last = oldestKept;
  for (size_t i = 1; i < backend::kKeptTimedSubmissions; ++i) {
    submit("untimed", false);  // only timed submissions count
    last = submit("pass " + std::to_string(i), true);
  }
  const std::string message = "timings of submission " + std::to_string(dropped) + " are no longer kept";
  expectError([&] { device_->timings(dropped); }, {message.c_str()});
  const auto oldest = device_->timings(oldestKept);
  ASSERT_EQ(oldest.size(), 1u);
  EXPECT_EQ(oldest[0].name, "oldest kept");
  const auto newest = device_->timings(last);
  ASSERT_EQ(newest.size(), 1u);
  EXPECT_EQ(newest[0].name, "pass " + std::to_string(backend::kKeptTimedSubmissions - 1));
  EXPECT_TRUE(device_->timings(submit("untimed", false)).empty());  // recent, without timestamps
  device_->destroy(b);
}

TEST_P(DeviceTest, IndexedIndirectFromAnIndexOffsetNeedsTheCapability) {
  if (!device_->caps().drawIndirect) GTEST_SKIP() << GetParam() << " has no indirect draws";
  if (device_->caps().indirectIndexOffset) GTEST_SKIP() << GetParam() << " supports it";
  const VertexLayout layout{{{.stride = 20}},
                            {{.location = 0, .format = VertexFormat::Float3, .offset = 0},
                             {.location = 1, .format = VertexFormat::Uint2, .offset = 12}}};
  Pipeline p = device_->createPipeline(GraphicsPipelineDesc{
      .vertex = shader("interface.vert"), .fragment = shader("interface.frag"), .vertexLayout = layout,
      .colorTargets = {{Format::RGBA8Unorm}, {Format::R32Uint}}, .name = "indexed"});
  Texture color = device_->createTexture({.width = 4, .height = 4, .usage = kTextureRenderTarget, .name = "color"});
  Texture id = device_->createTexture(
      {.format = Format::R32Uint, .width = 4, .height = 4, .usage = kTextureRenderTarget, .name = "id"});
  Buffer vb = device_->createBuffer({.size = 60, .usage = kBufferVertex, .name = "vb"});
  Buffer ib = device_->createBuffer({.size = 64, .usage = kBufferIndex, .name = "ib"});
  Buffer args = device_->createBuffer({.size = 20, .usage = kBufferIndirect, .name = "args"});
  CommandList cmd = device_->commands("indexed indirect");
  cmd.beginRenderPass({.name = "pass", .colors = {{.texture = color}, {.texture = id}}});
  cmd.setPipeline(p);
  cmd.setVertexBuffer(0, vb);
  cmd.setIndexBuffer(ib, IndexType::Uint32, 16);
  expectError([&] { cmd.drawIndexedIndirect(args); }, {"offset 16", "offset 0 only"});
  cmd.setIndexBuffer(ib, IndexType::Uint32, 0);
  cmd.drawIndexedIndirect(args);
  cmd.endRenderPass();
  device_->destroy(p);
  for (Texture t : {color, id}) device_->destroy(t);
  for (Buffer b : {vb, ib, args}) device_->destroy(b);
}

// Lines and points reach the rasterizer only where the device says it rasterizes them; a
// geometry shader turning points into triangle strips needs no more than geometry shaders.
TEST_P(DeviceTest, LinesAndPointsNeedTheCapability) {
  const VertexLayout layout{{{.stride = 20}},
                            {{.location = 0, .format = VertexFormat::Float3, .offset = 0},
                             {.location = 1, .format = VertexFormat::Uint2, .offset = 12}}};
  for (Topology topology : {Topology::Points, Topology::Lines, Topology::LineStrip}) {
    const char* vs = topology == Topology::Points ? "points.vert" : "interface.vert";
    const GraphicsPipelineDesc desc{.vertex = shader(vs), .fragment = shader("interface.frag"),
                                    .vertexLayout = layout, .topology = topology,
                                    .colorTargets = {{Format::RGBA8Unorm}, {Format::R32Uint}}, .name = "lines"};
    if (device_->caps().linesAndPoints)
      device_->destroy(device_->createPipeline(desc));
    else
      expectError([&] { device_->createPipeline(desc); }, {"'lines'", "lines or points", "linesAndPoints"});
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, DeviceTest, ::testing::ValuesIn(builtinBackends()),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace squall::rhi

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
