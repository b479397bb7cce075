// images.h is self-contained: it is this file's first include, with nothing before it, and
// an image round trip through it runs.
#include <squall/cpu/images.h>

#include <gtest/gtest.h>

#include <vector>

namespace squall::cpu {
namespace {

TEST(CpuRuntime, ImagesHeaderCompilesAloneAndStoresWhatItLoads) {
  std::vector<std::byte> texels(2 * 2 * 16);
  TextureData data;
  data.format = rhi::Format::RGBA32F;
  data.width = data.height = 2;
  data.texelBytes = 16;
  data.bytes = texels.data();
  TextureBinding binding;
  binding.texture = &data;
  const glsl::image2D image(&binding);
  glsl::imageStore(image, glm::ivec2(1, 0), glm::vec4(0.25f, 0.5f, 0.75f, 1.0f));
  EXPECT_EQ(glsl::imageLoad(image, glm::ivec2(1, 0)), glm::vec4(0.25f, 0.5f, 0.75f, 1.0f));
  EXPECT_EQ(glsl::imageSize(image), glm::ivec2(2, 2));
}

}  // namespace
}  // namespace squall::cpu
