// Image files for a person to look at (a failing case's result, expected and difference images,
// a frame test's pictures, `squall render`'s frames): PNG through stb_image_write, EXR through
// OpenEXR. The project's one image writer, and the reader its tests check written files with.
//
// Not OpenImageIO: its Debian build loads about 260 shared libraries at start-up (codecs,
// GStreamer, OpenVDB...), measured at 0.5 s of CPU per process here, and every CTest test is a
// process of its own: that was about half of the test suite's time. The two writers here load a
// handful of small libraries.
#include <squall/conformance.h>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>

#define STB_IMAGE_WRITE_STATIC  // its symbols stay in this file (tinygltf's library has its own)
#define STB_IMAGE_WRITE_IMPLEMENTATION
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wunused-function"
#include <stb/stb_image_write.h>
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#include <stb/stb_image.h>
#pragma GCC diagnostic pop

#include <squall/rhi/types.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <optional>
#include <system_error>
#include <vector>

namespace squall::conformance {

std::string writeImageFile(const std::filesystem::path& path, uint32_t width, uint32_t height, uint32_t channels,
                           const float* pixels) {
  const std::string ext = path.extension().string();
  if (ext != ".png" && ext != ".exr") return path.string() + ": only .png and .exr are written";
  if (width == 0 || height == 0 || channels == 0 || channels > 4)
    return path.string() + ": cannot write " + std::to_string(width) + "x" + std::to_string(height) + "x" +
           std::to_string(channels) + " pixels";
  std::error_code ec;
  std::filesystem::create_directories(path.parent_path(), ec);
  // Written beside the target and renamed when complete: never a half-written file.
  const std::filesystem::path part = path.string() + ".part" + ext;
  const size_t count = size_t(width) * height * channels;
  if (ext == ".png") {
    std::vector<uint8_t> bytes(count);
    for (size_t i = 0; i < count; ++i) {
      const float v = std::isnan(pixels[i]) ? 0.0f : std::clamp(pixels[i], 0.0f, 1.0f);
      bytes[i] = uint8_t(std::lround(v * 255.0f));
    }
    if (!stbi_write_png(part.c_str(), int(width), int(height), int(channels), bytes.data(), int(width * channels)))
      return "cannot write " + path.string();
  } else {
    static constexpr const char* kNames[4][4] = {{"Y"}, {"R", "G"}, {"R", "G", "B"}, {"R", "G", "B", "A"}};
    try {
      Imf::Header header(static_cast<int>(width), static_cast<int>(height));
      Imf::FrameBuffer frame;
      const size_t xStride = sizeof(float) * channels;
      for (uint32_t c = 0; c < channels; ++c) {
        const char* name = kNames[channels - 1][c];
        header.channels().insert(name, Imf::Channel(Imf::FLOAT));
        frame.insert(name, Imf::Slice(Imf::FLOAT, const_cast<char*>(reinterpret_cast<const char*>(pixels + c)), xStride,
                                      xStride * width));
      }
      Imf::OutputFile file(part.c_str(), header);
      file.setFrameBuffer(frame);
      file.writePixels(int(height));
    } catch (const std::exception& e) {
      std::filesystem::remove(part, ec);
      return "cannot write " + path.string() + ": " + e.what();
    }
  }
  std::filesystem::rename(part, path, ec);
  if (ec) {
    std::filesystem::remove(part, ec);
    return "cannot write " + path.string() + ": " + ec.message();
  }
  return "";
}

ImageFile readImageFile(const std::filesystem::path& path) {
  const std::string ext = path.extension().string();
  if (!std::filesystem::exists(path)) throw Error(path.string() + ": no such file");
  ImageFile out;
  if (ext == ".png") {
    int w = 0, h = 0, n = 0;
    stbi_uc* data = stbi_load(path.c_str(), &w, &h, &n, 0);
    if (!data) throw Error(path.string() + ": not a readable PNG (" + stbi_failure_reason() + ")");
    if (stbi_is_16_bit(path.c_str())) {
      stbi_image_free(data);
      throw Error(path.string() + ": a 16-bit PNG (squall writes 8 bits)");
    }
    out.pixels = Image(uint32_t(w), uint32_t(h), uint32_t(n));
    for (size_t i = 0; i < out.pixels.values.size(); ++i) out.pixels.values[i] = data[i] / 255.0;
    stbi_image_free(data);
    out.storage = "png 8-bit";
    return out;
  }
  if (ext != ".exr") throw Error(path.string() + ": only .png and .exr are read");
  try {
    Imf::InputFile file(path.c_str());
    const Imath::Box2i window = file.header().dataWindow();
    const uint32_t w = uint32_t(window.max.x - window.min.x + 1), h = uint32_t(window.max.y - window.min.y + 1);
    std::vector<std::string> names;
    std::optional<Imf::PixelType> type;
    for (auto c = file.header().channels().begin(); c != file.header().channels().end(); ++c) {
      names.push_back(c.name());
      if (type && *type != c.channel().type) throw Error(path.string() + ": channels of mixed pixel types");
      type = c.channel().type;
    }
    // OpenEXR lists channels alphabetically.
    static const std::vector<std::vector<std::string>> kLayouts = {{"Y"}, {"B", "G", "R"}, {"A", "B", "G", "R"}};
    if (std::find(kLayouts.begin(), kLayouts.end(), names) == kLayouts.end())
      throw Error(path.string() + ": channels other than Y, RGB or RGBA");
    const std::vector<std::string> order =
        names.size() == 1 ? names : std::vector<std::string>{"R", "G", "B", "A"};
    const uint32_t channels = uint32_t(names.size());
    std::vector<float> pixels(size_t(w) * h * channels);
    Imf::FrameBuffer frame;
    const size_t xStride = sizeof(float) * channels;
    char* base = reinterpret_cast<char*>(pixels.data()) - (size_t(window.min.y) * w + window.min.x) * xStride;
    for (uint32_t c = 0; c < channels; ++c)
      frame.insert(order[c], Imf::Slice(Imf::FLOAT, base + c * sizeof(float), xStride, xStride * w));
    file.setFrameBuffer(frame);
    file.readPixels(window.min.y, window.max.y);
    out.pixels = Image(w, h, channels);
    std::copy(pixels.begin(), pixels.end(), out.pixels.values.begin());
    out.storage = *type == Imf::FLOAT ? "exr float32" : *type == Imf::HALF ? "exr half" : "exr uint";
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(path.string() + ": not a readable EXR (" + e.what() + ")");
  }
  return out;
}

}  // namespace squall::conformance
