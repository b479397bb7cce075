// The OpenGL backend's conventions against Vulkan's maths, on both GL entries: which triangles
// are front-facing (glFrontFace is inverted, see gl_internal.h), where NDC y = -1 lands (row 0)
// and what depth an NDC z gives (z itself, [0, 1]).
#include <squall/backends.h>
#include <squall/rhi/device.h>
#include <squall/shaders.h>
#include <squall/test/device.h>

#include <gtest/gtest.h>

#include <cstring>

SQUALL_DECLARE_SHADER_LIBRARY(squall_conformance_shaders)

namespace squall::rhi {
namespace {

class GLConventions : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override { device_ = test::validatedDevice(GetParam()); }
  Shader shader(const char* name) {
    return device_->createShader(shaders::find(shaders::squall_conformance_shaders(), name).spirv(), name);
  }
  // Draws one triangle (x, y, z per vertex, NDC) into an 8x8 RGBA8 target with a D32F depth
  // target; returns colour and depth.
  std::pair<ImageData, ImageData> draw(const std::array<float, 9>& tri, CullMode cull, FrontFace front) {
    struct V {
      float p[4], c[4];
    };
    std::vector<V> verts;
    for (int i = 0; i < 3; ++i) verts.push_back({{tri[3 * i], tri[3 * i + 1], tri[3 * i + 2], 1}, {1, 0, 0, 1}});
    Buffer vb = device_->createBuffer({.size = sizeof(V) * 3, .usage = kBufferVertex, .name = "tri"}, bytesOf(verts));
    Texture color = device_->createTexture(
        {.format = Format::RGBA8Unorm, .width = 8, .height = 8, .usage = kTextureRenderTarget, .name = "color"});
    Texture depth = device_->createTexture(
        {.format = Format::D32F, .width = 8, .height = 8, .usage = kTextureRenderTarget, .name = "depth"});
    Pipeline p = device_->createPipeline(GraphicsPipelineDesc{
        .vertex = shader("pos_color.vert"),
        .fragment = shader("color.frag"),
        .vertexLayout = {{{.stride = sizeof(V)}},
                         {{.location = 0, .format = VertexFormat::Float4, .offset = 0},
                          {.location = 1, .format = VertexFormat::Float4, .offset = 16}}},
        .cull = cull,
        .frontFace = front,
        .colorTargets = {{Format::RGBA8Unorm}},
        .depth = {.format = Format::D32F, .test = true, .write = true, .compare = CompareOp::Always},
        .name = "winding"});
    CommandList cmd = device_->commands("winding");
    cmd.beginRenderPass({.name = "winding", .colors = {{.texture = color}}, .depth = {.texture = depth}});
    cmd.setPipeline(p);
    cmd.setVertexBuffer(0, vb);
    cmd.draw(3);
    cmd.endRenderPass();
    device_->wait(device_->submit(std::move(cmd)));
    auto out = std::make_pair(device_->readTexture(color), device_->readTexture(depth));
    device_->destroy(p);
    device_->destroy(vb);
    device_->destroy(color);
    device_->destroy(depth);
    return out;
  }
  static bool drawn(const ImageData& img, uint32_t x, uint32_t y) { return uint8_t(*img.texel(x, y)) == 255; }

  test::TestDevice device_;  // checks its debug output when the test ends
};

// Framebuffer coordinates (row 0 first): (0,0), (0,8), (8,0). Vulkan's signed area
// a = -1/2 * sum(x_i y_i+1 - x_i+1 y_i) = +32 > 0: counter-clockwise, so front-facing with
// FrontFace::CounterClockwise. The triangle covers the top-left half (row 0 is NDC y = -1).
constexpr std::array<float, 9> kTopLeftCCW = {-1, -1, 0.25f, -1, 1, 0.25f, 1, -1, 0.25f};

TEST_P(GLConventions, CounterClockwiseInFramebufferSpaceIsFrontFacing) {
  EXPECT_TRUE(drawn(draw(kTopLeftCCW, CullMode::Back, FrontFace::CounterClockwise).first, 1, 1));
  EXPECT_FALSE(drawn(draw(kTopLeftCCW, CullMode::Front, FrontFace::CounterClockwise).first, 1, 1));
  EXPECT_FALSE(drawn(draw(kTopLeftCCW, CullMode::Back, FrontFace::Clockwise).first, 1, 1));
  EXPECT_TRUE(drawn(draw(kTopLeftCCW, CullMode::Front, FrontFace::Clockwise).first, 1, 1));
}

TEST_P(GLConventions, NdcMinusOneIsRowZeroAndDepthIsNdcZ) {
  const auto [color, depth] = draw(kTopLeftCCW, CullMode::None, FrontFace::CounterClockwise);
  EXPECT_TRUE(drawn(color, 0, 0));   // NDC (-1, -1) corner: row 0, column 0
  EXPECT_FALSE(drawn(color, 7, 7));  // the other half stays clear
  float z = 0;
  std::memcpy(&z, depth.texel(0, 0), 4);
  EXPECT_NEAR(z, 0.25f, 1e-6f);  // Vulkan's z in [0, 1] lands as is
}

INSTANTIATE_TEST_SUITE_P(OpenGL, GLConventions, ::testing::Values("opengl", "opengl33"),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace squall::rhi
