// Storage writes from the vertex and fragment stages on the CPU backend: past the end of their
// buffer they are dropped (the buffer's bytes stay) and reported like compute's, naming the
// shader, the invocation and the buffer.
#include <gtest/gtest.h>
#include <squall/backends.h>
#include <squall/rhi/device.h>
#include <squall/shaders.h>
#include <squall/test/device.h>

#include <cstring>

SQUALL_DECLARE_SHADER_LIBRARY(squall_conformance_shaders)

namespace squall::rhi {
namespace {

Shader shader(Device& d, const char* name) {
  return d.createShader(shaders::find(shaders::squall_conformance_shaders(), name).spirv(), name);
}

bool mentions(const std::vector<std::string>& messages, std::initializer_list<const char*> words) {
  for (const std::string& m : messages) {
    bool all = true;
    for (const char* w : words) all = all && m.find(w) != std::string::npos;
    if (all) return true;
  }
  return false;
}

// fragment_atomics.frag over a full-screen triangle on 8x8 with a Marks buffer of 4 words:
// pixels 0-3 store, the others write past the end. vertex_stores.vert drawn with 40 vertices
// into a record of 4 + 16 words: vertices 16 and up write past it.
TEST(CpuStores, OutOfBoundsStoresFromVertexAndFragmentShadersAreDroppedAndReported) {
  auto d = test::validatedDevice("cpu");
  const uint32_t w = 8, h = 8;
  Buffer counts = d->createBuffer({.size = 4 * (1 + w * h), .usage = kBufferStorage, .name = "counts"});
  Buffer marks = d->createBuffer({.size = 4 * 4 + 64, .usage = kBufferStorage, .name = "marks-small"});
  Buffer record = d->createBuffer({.size = 4 * (4 + 16) + 64, .usage = kBufferStorage, .name = "record-small"});
  Texture t = d->createTexture(
      {.format = Format::RGBA8Unorm, .width = w, .height = h, .usage = kTextureRenderTarget, .name = "stores"});
  struct V {
    float p[4], c[4];
  };
  const std::vector<V> tri{
      {{-1, -1, 0, 1}, {1, 1, 1, 1}}, {{3, -1, 0, 1}, {1, 1, 1, 1}}, {{-1, 3, 0, 1}, {1, 1, 1, 1}}};
  Buffer vb = d->createBuffer({.size = sizeof(V) * 3, .usage = kBufferVertex, .name = "tri"}, bytesOf(tri));
  Pipeline frag = d->createPipeline(GraphicsPipelineDesc{
      .vertex = shader(*d, "pos_color.vert"),
      .fragment = shader(*d, "fragment_atomics.frag"),
      .vertexLayout = {.buffers = {{.stride = sizeof(V)}},
                       .attributes = {{.location = 0, .format = VertexFormat::Float4, .offset = 0},
                                      {.location = 1, .format = VertexFormat::Float4, .offset = 16}}},
      .colorTargets = {{.format = Format::RGBA8Unorm}},
      .name = "fragment-oob"});
  Pipeline vert = d->createPipeline(GraphicsPipelineDesc{.vertex = shader(*d, "vertex_stores.vert"),
                                                         .fragment = shader(*d, "discard.frag"),
                                                         .colorTargets = {{.format = Format::RGBA8Unorm}},
                                                         .name = "vertex-oob"});
  CommandList cmd = d->commands("oob");
  cmd.fillBuffer(counts, 0, 4 * (1 + w * h), 0);
  cmd.fillBuffer(marks, 0, 4 * 4 + 64, 0xABABABABu);
  cmd.fillBuffer(record, 0, 4 * (4 + 16) + 64, 0xCDCDCDCDu);
  cmd.beginRenderPass({.name = "oob", .colors = {{.texture = t, .clear = {0, 0, 0, 0}}}});
  cmd.setPipeline(frag);
  cmd.setVertexBuffer(0, vb);
  cmd.bindBuffer("Counts", counts);
  cmd.bindBuffer("Marks", marks, 0, 16);
  cmd.pushConstants(w);
  cmd.draw(3);
  cmd.setPipeline(vert);
  cmd.bindBuffer("VertexRecord", record, 0, 4 * (4 + 16));
  cmd.draw(40);
  cmd.endRenderPass();
  d->submit(std::move(cmd));

  // In range: marks[i] = i + 1 for i < 4 (none of 0-3 is discarded: (x + 2y) % 5 == 0 only at
  // x = 0); past the bound range the bytes keep their fill.
  std::vector<std::byte> m = d->readBuffer(marks);
  uint32_t words[20];
  std::memcpy(words, m.data(), sizeof(words));
  EXPECT_EQ(words[0], 0xABABABABu);  // pixel 0 is discarded
  for (uint32_t i = 1; i < 4; ++i) EXPECT_EQ(words[i], i + 1);
  for (uint32_t i = 4; i < 20; ++i) EXPECT_EQ(words[i], 0xABABABABu) << "marks word " << i;
  std::vector<std::byte> r = d->readBuffer(record);
  std::memcpy(words, r.data() + 4 * (4 + 16), 64);
  for (uint32_t i = 0; i < 16; ++i) EXPECT_EQ(words[i], 0xCDCDCDCDu) << "past the record, word " << i;

  const auto messages = d->takeMessages();
  EXPECT_TRUE(mentions(messages, {"squall-cpu-out-of-bounds", "fragment_atomics.frag", "fragment (", "marks-small"}))
      << (messages.empty() ? "no message" : messages[0]);
  EXPECT_TRUE(mentions(messages, {"squall-cpu-out-of-bounds", "vertex_stores.vert", "vertex (", "record-small"}))
      << (messages.empty() ? "no message" : messages[0]);
}

}  // namespace
}  // namespace squall::rhi
