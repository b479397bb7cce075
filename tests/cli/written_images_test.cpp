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

// The file's pixels, after checking how they are stored and their size (fails the test and
// returns an empty image otherwise).
conformance::Image readChecked(const std::filesystem::path& path, const char* storage, uint32_t w, uint32_t h,
                               uint32_t channels) {
  const conformance::ImageFile file = conformance::readImageFile(path);
  EXPECT_EQ(file.storage, storage) << path;
  const conformance::Image& p = file.pixels;
  if (p.width == w && p.height == h && p.channels == channels) return p;
  ADD_FAILURE() << path << ": " << p.width << "x" << p.height << "x" << p.channels << ", expected " << w << "x" << h
                << "x" << channels;
  return {};
}

// The PNG: 8-bit RGB (alpha is always 1, so not stored), 160x90, code for code the next-gen
// frame (the same backend renders the same bits: no tolerance).
TEST(WrittenImages, RenderedPngIsTheFrame) {
  const conformance::Image png = readChecked(kOut / "render.png", "png 8-bit", 160, 90, 3);
  ASSERT_FALSE(png.values.empty());
  const conformance::Image expected = frame({160, 90}, "next-gen", -1, false);
  EXPECT_EQ(differences(png, expected, 0), 0u);
  // Negative controls: the comparison tells this frame from a uniform grey image of its size
  // and from the frame an hour later.
  EXPECT_GT(differences(conformance::Image(160, 90, 3, {0.5, 0.5, 0.5, 1}), expected, 0), 160u * 90);
  EXPECT_GT(differences(png, frame({160, 90}, "next-gen", 11, false), 0), 160u * 90);
}

// The EXR: 32-bit float RGBA, the current-gen radiance at 17:30 value for value (the device's
// RGBA16F values widen to float exactly).
TEST(WrittenImages, RenderedExrIsTheRadiance) {
  const conformance::Image exr = readChecked(kOut / "render.exr", "exr float32", 160, 90, 4);
  ASSERT_FALSE(exr.values.empty());
  EXPECT_EQ(differences(exr, frame({160, 90}, "current-gen", 17.5f, true), 0), 0u);
  EXPECT_GT(differences(exr, frame({160, 90}, "current-gen", 16.5f, true), 0), 160u * 90);
}

// The default output, at its size; and a missing file is an error naming it.
TEST(WrittenImages, DefaultOutputAndMissingFiles) {
  // The default out/frame.png, from the tests' working directory.
  const conformance::Image png = readChecked(kOut / "frame.png", "png 8-bit", 96, 54, 3);
  ASSERT_FALSE(png.values.empty());
  EXPECT_EQ(differences(png, frame({96, 54}, "next-gen", -1, false), 0), 0u);
  try {
    conformance::readImageFile(kOut / "never-written.png");
    FAIL() << "reading a missing file did not throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("never-written.png"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace squall::techniques
