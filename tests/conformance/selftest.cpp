// The suite's own maths, checked without a device: the host encodings that expected values are
// built from, the ULP distance, bilinear filtering, the validation allow-list's format and the
// comparison of two backends' outputs (compareBackends).
#include <gtest/gtest.h>

#include <squall/conformance.h>
#include <squall/conformance/texels.h>

#include <bit>
#include <cmath>
#include <filesystem>
#include <set>

#include <unistd.h>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#include <stb/stb_image.h>
#pragma GCC diagnostic pop

#include <squall/conformance/texels.h>

namespace squall::conformance {
namespace {

TEST(conformance_selftest, HalfEncoding) {
  EXPECT_EQ(doubleToHalf(0.5), 0x3800);
  EXPECT_EQ(doubleToHalf(-2.0), 0xC000);
  EXPECT_EQ(doubleToHalf(65504.0), 0x7BFF);
  EXPECT_EQ(doubleToHalf(1.0 / 3.0), 0x3555);
  EXPECT_EQ(doubleToHalf(std::ldexp(1.0, -24)), 0x0001);      // smallest subnormal
  EXPECT_EQ(doubleToHalf(70000.0), 0x7C00);                   // overflow: infinity
  EXPECT_EQ(doubleToHalf(1.0 + std::ldexp(1.0, -11)), 0x3C00);      // tie: to even
  EXPECT_EQ(doubleToHalf(1.0 + 3 * std::ldexp(1.0, -11)), 0x3C02);  // tie: to even
  EXPECT_EQ(doubleToHalf(-0.0), 0x8000);
  for (uint32_t h = 0; h < 0x10000; ++h) {
    const double v = halfToDouble(uint16_t(h));
    if (std::isnan(v)) continue;
    ASSERT_EQ(doubleToHalf(v), h) << "half 0x" << std::hex << h;
  }
}

TEST(conformance_selftest, R11G11B10Encoding) {
  EXPECT_EQ(packR11G11B10(1.015625, 2.0, 0.28125), 0x3C1u | (0x400u << 11) | (0x1A4u << 22));
  EXPECT_EQ(packR11G11B10(-1.0, 0.0, 0.0), 0u);  // no sign: negative clamps to 0
  for (uint32_t r = 0; r < 0x7C0; ++r) {          // every finite 11-bit value round-trips
    const auto rgb = unpackR11G11B10(r | (r << 11) | ((r >> 1) << 22));
    ASSERT_EQ(packR11G11B10(rgb[0], rgb[1], rgb[2]), r | (r << 11) | ((r >> 1) << 22)) << r;
  }
}

TEST(conformance_selftest, Srgb) {
  EXPECT_NEAR(linearToSrgb(0.5) * 255, 187.516, 1e-3);
  EXPECT_EQ(linearToSrgb(0.0), 0.0);
  EXPECT_NEAR(linearToSrgb(1.0), 1.0, 1e-12);
  for (int c = 0; c < 256; ++c) EXPECT_NEAR(linearToSrgb(srgbToLinear(c / 255.0)) * 255, c, 1e-9);
}

TEST(conformance_selftest, TexelsRoundTrip) {
  const std::array<double, 4> v{51 / 255.0, 1.0, 0.0, 204 / 255.0};
  const auto bytes = encodeTexelBytes(rhi::Format::RGBA8Unorm, v);
  EXPECT_EQ(std::to_integer<int>(bytes[0]), 51);
  EXPECT_EQ(std::to_integer<int>(bytes[3]), 204);
  const auto snorm = encodeTexelBytes(rhi::Format::RG8Snorm, {-1.0, -64 / 127.0, 0, 0});
  EXPECT_EQ(int8_t(std::to_integer<int>(snorm[0])), -127);
  EXPECT_EQ(int8_t(std::to_integer<int>(snorm[1])), -64);
  EXPECT_DOUBLE_EQ(decodeTexel(rhi::Format::RG8Snorm, snorm.data())[1], -64 / 127.0);
}

TEST(conformance_selftest, UlpDistance) {
  EXPECT_EQ(ulpDistance(1.0f, std::nextafter(1.0f, 2.0f)), 1);
  EXPECT_EQ(ulpDistance(-0.0f, 0.0f), 0);
  const float tiny = std::bit_cast<float>(1u);
  EXPECT_EQ(ulpDistance(-tiny, tiny), 2);
  EXPECT_TRUE(std::isinf(ulpDistance(NAN, 1.0f)));
}

TEST(conformance_selftest, Bilinear) {
  Image t(2, 1, 1);
  t.at(0, 0, 0) = 0;
  t.at(1, 0, 0) = 1;
  EXPECT_DOUBLE_EQ(bilinearClamp(t, 0.5, 0.5)[0], 0.0);    // a texel centre
  EXPECT_DOUBLE_EQ(bilinearClamp(t, 1.0, 0.5)[0], 0.5);    // between centres
  EXPECT_DOUBLE_EQ(bilinearClamp(t, 1.25, 0.5)[0], 0.75);
  EXPECT_DOUBLE_EQ(bilinearClamp(t, 0.1, 0.5)[0], 0.0);    // clamped at the edge
}

TEST(conformance_selftest, AllowList) {
  const auto list = parseAllowList("# comment\n\nVUID-vkCmdDraw-None-1  # a reason\n", "test.txt");
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0].id, "VUID-vkCmdDraw-None-1");
  EXPECT_EQ(list[0].reason, "a reason");
  EXPECT_TRUE(isAllowed("VUID-vkCmdDraw-None-1: Validation Error: ...", list));
  EXPECT_TRUE(isAllowed("VUID-vkCmdDraw-None-1", list));
  EXPECT_FALSE(isAllowed("VUID-vkCmdDraw-None-10: another message", list));
  EXPECT_FALSE(isAllowed("UNASSIGNED-x: VUID-vkCmdDraw-None-1", list));
  try {
    parseAllowList("\nVUID-x-1\n", "test.txt");
    ADD_FAILURE() << "an entry without a reason must be rejected";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("test.txt:2"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(validationAllowList());  // the embedded list is well-formed
}

TEST(conformance_selftest, CaseTable) {
  std::set<std::string> names;
  for (const Case& c : cases()) {
    EXPECT_TRUE(names.insert(c.name).second) << "duplicate case " << c.name;
    EXPECT_FALSE(c.description.empty()) << c.name;
    EXPECT_NE(c.run, nullptr) << c.name;
  }
  EXPECT_EQ(findCase("clear_rgba8")->name, "clear_rgba8");
  EXPECT_EQ(findCase("no such case"), nullptr);
}

// compareBackends: exact outputs demand identical bits; compareImage outputs get the case's
// threshold and budget; buffers count differing words; skips and unmatched outputs.
Output imageOutput(std::string what, rhi::Format f, std::array<double, 4> fill, bool exact = true,
                   Tolerance tol = {}) {
  return {.what = std::move(what),
          .image = makeImage(f, 4, 2, [&](uint32_t, uint32_t) { return fill; }),
          .exact = exact,
          .tolerance = tol};
}

TEST(conformance_selftest, AgreementExact) {
  Result a, b;
  a.outputs.push_back(imageOutput("img", rhi::Format::RGBA8Unorm, {0.2, 0.4, 0.6, 1}));
  b.outputs = a.outputs;
  AgreementResult r = compareBackends(a, b);
  EXPECT_EQ(r.status, Status::Passed) << r.message;
  EXPECT_EQ(r.summary(), "0 8-bit levels");
  encodeTexel(rhi::Format::RGBA8Unorm, {0.2, 0.4 + 2 / 255.0, 0.6, 1}, b.outputs[0].image.bytes.data() + 4);
  r = compareBackends(a, b);
  ASSERT_EQ(r.status, Status::Failed);
  ASSERT_EQ(r.outputs.size(), 1u);
  EXPECT_EQ(r.outputs[0].differing, 1u);
  EXPECT_NEAR(r.outputs[0].maxDifference, 2, 1e-9);
  EXPECT_NE(r.message.find("(1, 0)"), std::string::npos) << r.message;
  // +0 and -0: equal values, different bits: an exact check disagrees.
  Result za, zb;
  za.outputs.push_back(imageOutput("z", rhi::Format::R32F, {0, 0, 0, 0}));
  zb.outputs.push_back(imageOutput("z", rhi::Format::R32F, {-0.0, 0, 0, 0}));
  r = compareBackends(za, zb);
  EXPECT_EQ(r.status, Status::Failed);
  EXPECT_EQ(r.outputs[0].maxDifference, 0);
  EXPECT_EQ(r.outputs[0].differing, 8u);
}

TEST(conformance_selftest, AgreementTolerance) {
  const Tolerance one{.threshold = 1.0, .budget = 1};
  Result a, b;
  a.outputs.push_back(imageOutput("blend", rhi::Format::RGBA8Unorm, {0.2, 0.4, 0.6, 1}, false, one));
  b.outputs.push_back(imageOutput("blend", rhi::Format::RGBA8Unorm, {0.2 + 1 / 255.0, 0.4, 0.6, 1}, false, one));
  AgreementResult r = compareBackends(a, b);
  EXPECT_EQ(r.status, Status::Passed) << r.message;  // 1 level everywhere: within the threshold
  EXPECT_EQ(r.summary(), "1 8-bit levels");
  encodeTexel(rhi::Format::RGBA8Unorm, {0.2 + 2 / 255.0, 0.4, 0.6, 1}, b.outputs[0].image.bytes.data());
  r = compareBackends(a, b);
  EXPECT_EQ(r.status, Status::Passed) << r.message;  // 2 levels at one pixel: within the budget
  encodeTexel(rhi::Format::RGBA8Unorm, {0.2, 0.4, 0.6 - 3 / 255.0, 1}, b.outputs[0].image.bytes.data() + 12);
  const auto dir = std::filesystem::temp_directory_path() / "squall-agreement-selftest";
  std::filesystem::remove_all(dir);
  r = compareBackends(a, b, {.referenceBackend = "ref", .otherBackend = "oth", .caseName = "c", .outputDir = dir});
  ASSERT_EQ(r.status, Status::Failed);  // a second pixel beyond: over the budget of 1
  EXPECT_EQ(r.outputs[0].differing, 2u);
  EXPECT_NEAR(r.outputs[0].maxDifference, 3, 1e-9);
  ASSERT_EQ(r.artifacts.size(), 3u) << r.message;  // both images and their difference
  for (const auto& path : r.artifacts) {
    EXPECT_TRUE(std::filesystem::exists(path)) << path;
    EXPECT_NE(r.message.find(path), std::string::npos) << r.message;
  }
  EXPECT_EQ(std::filesystem::path(r.artifacts[0]).filename(), "blend.ref.png");
  std::filesystem::remove_all(dir);
}

TEST(conformance_selftest, AgreementBuffersAndSkips) {
  const std::vector<uint32_t> words{1, 2, 3, 4};
  Result a, b;
  a.outputs.push_back({.what = "words", .bytes = std::vector<std::byte>(rhi::bytesOf(words).begin(), rhi::bytesOf(words).end())});
  a.outputs.push_back({.what = "only here", .bytes = a.outputs[0].bytes});
  b.outputs.push_back(a.outputs[0]);
  b.outputs[0].bytes[8] = std::byte{9};
  AgreementResult r = compareBackends(a, b, {.referenceBackend = "vulkan", .otherBackend = "opengl"});
  ASSERT_EQ(r.status, Status::Failed);
  ASSERT_EQ(r.outputs.size(), 1u);  // "only here" is not compared
  EXPECT_EQ(r.outputs[0].differing, 1u);
  EXPECT_EQ(r.summary(), "1 words differing");
  EXPECT_NE(r.message.find("'only here' (vulkan only)"), std::string::npos) << r.message;
  b.status = Status::Skipped;
  b.message = "no compute";
  r = compareBackends(a, b, {.referenceBackend = "vulkan", .otherBackend = "opengl"});
  EXPECT_EQ(r.status, Status::Skipped);
  EXPECT_EQ(r.message, "skipped on opengl: no compute");
  EXPECT_EQ(r.summary(), "-");
  EXPECT_EQ(compareBackends(Result{}, Result{}).status, Status::Skipped);
}

// The failure images read back by independent readers (stb_image, OpenEXR's InputFile): PNG
// values quantised to round(v * 255) and clamped to [0, 1]; EXR values bit for bit, NaN and
// infinities included; a bad request names the file and leaves nothing behind.
TEST(conformance_selftest, ImageFilesReadBack) {
  const auto dir = std::filesystem::temp_directory_path() / ("squall_image_file_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const std::vector<float> png = {0.0f, 1.0f, 0.5f, 1.0f, 2.0f, -1.0f, 0.2f, 0.0f};  // 2x1 RGBA
  ASSERT_EQ(writeImageFile(dir / "a.png", 2, 1, 4, png.data()), "");
  int w = 0, h = 0, n = 0;
  uint8_t* px = stbi_load((dir / "a.png").c_str(), &w, &h, &n, 0);
  ASSERT_TRUE(px) << stbi_failure_reason();
  EXPECT_EQ(w, 2);
  EXPECT_EQ(h, 1);
  ASSERT_EQ(n, 4);
  const uint8_t expected[8] = {0, 255, 128, 255, 255, 0, 51, 0};
  for (int i = 0; i < 8; ++i) EXPECT_EQ(px[i], expected[i]) << i;
  stbi_image_free(px);

  const std::vector<float> exr = {1.5f, -2.25f, NAN, INFINITY, -INFINITY, 1e-30f};  // 1x2 RGB
  ASSERT_EQ(writeImageFile(dir / "b.exr", 1, 2, 3, exr.data()), "");
  Imf::InputFile in((dir / "b.exr").c_str());
  const auto box = in.header().dataWindow();
  ASSERT_EQ(box.max.x - box.min.x + 1, 1);
  ASSERT_EQ(box.max.y - box.min.y + 1, 2);
  std::vector<float> back(6, 7.0f);
  Imf::FrameBuffer fb;
  const char* names[3] = {"R", "G", "B"};
  for (int c = 0; c < 3; ++c) {
    ASSERT_TRUE(in.header().channels().findChannel(names[c])) << names[c];
    fb.insert(names[c], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(back.data() + c), 12, 12));
  }
  in.setFrameBuffer(fb);
  in.readPixels(box.min.y, box.max.y);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(std::bit_cast<uint32_t>(back[i]), std::bit_cast<uint32_t>(exr[i])) << i;

  EXPECT_NE(writeImageFile(dir / "c.tif", 1, 1, 1, exr.data()).find("c.tif"), std::string::npos);
  EXPECT_NE(writeImageFile(dir / "d.png", 0, 1, 1, exr.data()).find("d.png"), std::string::npos);
  EXPECT_NE(writeImageFile(dir / "a.png" / "e.exr", 1, 1, 1, exr.data()).find("e.exr"), std::string::npos);
  std::set<std::string> left;
  for (const auto& e : std::filesystem::directory_iterator(dir)) left.insert(e.path().filename().string());
  EXPECT_EQ(left, (std::set<std::string>{"a.png", "b.exr"}));
  std::filesystem::remove_all(dir);
}

TEST(conformance_selftest, AgreementMatchesByName) {
  Result a;
  a.outputs.push_back(imageOutput("x", rhi::Format::R32F, {1, 0, 0, 0}));
  a.outputs.push_back(imageOutput("x #2", rhi::Format::R32F, {2, 0, 0, 0}));
  Result b = a;
  std::swap(b.outputs[0], b.outputs[1]);  // matched by name, not by position
  EXPECT_EQ(compareBackends(a, b).status, Status::Passed);
}

}  // namespace
}  // namespace squall::conformance
