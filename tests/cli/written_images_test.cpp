// What `squall render` wrote, read back (tests/cli/CMakeLists.txt runs these after the render
// tests that write the files): each file has the size and storage asked for, and is the frame:
// the same pixels as the same frame rendered here, through the library, on the same backend.
#include <squall/conformance.h>
#include <squall/techniques/frame.h>
#include <squall/techniques/scene.h>
#include <squall/techniques/tiers.h>
#include <squall/test/device.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

namespace squall::techniques {
namespace {

const std::filesystem::path kOut = SQUALL_CLI_OUT_DIR;

// The frame `squall render --size WxH --tier T [--time H]` draws, rendered here: its tone-mapped
// output, or its radiance.
conformance::Image frame(RenderSize size, const char* tier, float time, bool radiance) {
  auto device = test::validatedDevice("");  // "": the first backend that runs here, as the CLI's default
  Scene scene = defaultScene();
  if (time >= 0) scene.timeOfDay = time;
  Renderer r(*device, scene, resolveTier(frameSchema(), tier, {}, device->caps()), size, {.keepRadiance = radiance});
  r.render();
  if (radiance) return conformance::decodeImage(r.readRadiance());
  // The output's sRGB codes / 255, as a PNG stores them (decodeImage would linearise them).
  const rhi::ImageData ldr = r.readOutput();
  conformance::Image codes(ldr.width, ldr.height, 4);
  for (size_t i = 0; i < ldr.bytes.size(); ++i) codes.values[i] = uint8_t(ldr.bytes[i]) / 255.0;
  return codes;
}

// Channels of `file` (RGB or RGBA) that differ from `expected` (RGBA) by more than `tolerance`.
size_t differences(const conformance::Image& file, const conformance::Image& expected, double tolerance) {
  size_t n = 0;
  for (uint32_t y = 0; y < file.height; ++y)
    for (uint32_t x = 0; x < file.width; ++x)
      for (uint32_t c = 0; c < file.channels; ++c) {
        const double a = file.at(x, y, c), b = expected.at(x, y, c);
        n += !(std::abs(a - b) <= tolerance);
      }
  return n;
}

// The PNG: 8-bit RGB (alpha is always 1, so not stored), 160x90, code for code the next-gen
// frame (the same backend renders the same bits: no tolerance).
TEST(WrittenImages, RenderedPngIsTheFrame) {
  const conformance::ImageFile png = conformance::readImageFile(kOut / "render.png");
  EXPECT_EQ(png.storage, "png 8-bit");
  ASSERT_EQ(png.pixels.width, 160u);
  ASSERT_EQ(png.pixels.height, 90u);
  ASSERT_EQ(png.pixels.channels, 3u);
  const conformance::Image expected = frame({160, 90}, "next-gen", -1, false);
  EXPECT_EQ(differences(png.pixels, expected, 0), 0u);
  // Negative controls: the comparison tells this frame from a uniform grey image of its size
  // and from the frame an hour later.
  EXPECT_GT(differences(conformance::Image(160, 90, 3, {0.5, 0.5, 0.5, 1}), expected, 0), 160u * 90);
  EXPECT_GT(differences(png.pixels, frame({160, 90}, "next-gen", 11, false), 0), 160u * 90);
}

// The EXR: 32-bit float RGBA, the current-gen radiance at 17:30 value for value (the device's
// RGBA16F values widen to float exactly).
TEST(WrittenImages, RenderedExrIsTheRadiance) {
  const conformance::ImageFile exr = conformance::readImageFile(kOut / "render.exr");
  EXPECT_EQ(exr.storage, "exr float32");
  ASSERT_EQ(exr.pixels.width, 160u);
  ASSERT_EQ(exr.pixels.height, 90u);
  ASSERT_EQ(exr.pixels.channels, 4u);
  const conformance::Image expected = frame({160, 90}, "current-gen", 17.5f, true);
  EXPECT_EQ(differences(exr.pixels, expected, 0), 0u);
  EXPECT_GT(differences(exr.pixels, frame({160, 90}, "current-gen", 16.5f, true), 0), 160u * 90);
}

// The default output, at its size; and a missing file is an error naming it.
TEST(WrittenImages, DefaultOutputAndMissingFiles) {
  const conformance::ImageFile png = conformance::readImageFile(kOut / "frame.png"  /* the default out/frame.png, from the tests' working directory */);
  EXPECT_EQ(png.pixels.width, 96u);
  EXPECT_EQ(png.pixels.height, 54u);
  EXPECT_EQ(differences(png.pixels, frame({96, 54}, "next-gen", -1, false), 0), 0u);
  try {
    conformance::readImageFile(kOut / "never-written.png");
    FAIL() << "reading a missing file did not throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("never-written.png"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace squall::techniques
