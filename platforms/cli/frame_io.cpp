#include "frame_io.h"

#include <squall/backends.h>

#include <OpenImageIO/imageio.h>

#include <cstdio>
#include <system_error>

namespace squall::cli {

techniques::RenderSize parseSize(const std::string& text) {
  unsigned w = 0, h = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%ux%u%c", &w, &h, &tail) != 2 || text.find('-') != std::string::npos)
    throw Error("--size \"" + text + "\": expected WIDTHxHEIGHT, e.g. 1280x720");
  return {w, h};
}

namespace {

// An option's value within [lo, hi], or an error naming the option (e.g. "--time 25 is outside
// [0, 24] hours").
float checkedOption(const char* option, double value, double lo, double hi, const char* unit) {
  if (!(value >= lo && value <= hi)) {
    char text[96];
    std::snprintf(text, sizeof text, "%s %g is outside [%g, %g]%s", option, value, lo, hi, unit);
    throw Error(text);
  }
  return float(value);
}

}  // namespace

techniques::Scene makeScene(const std::string& path, double time, double rain) {
  techniques::Scene scene = path.empty() ? techniques::defaultScene() : techniques::loadScene(path);
  if (time != -1) scene.timeOfDay = checkedOption("--time", time, 0, 24, " hours");  // -1: not given
  if (rain != -1) scene.weather.rain = checkedOption("--rain", rain, 0, 1, "");
  return scene;
}

std::unique_ptr<rhi::Device> makeDevice(const std::string& backend, const std::string& platform, bool validation) {
  return createDevice({.backend = backend, .platform = platform, .validation = validation});
}

void checkImagePath(const std::filesystem::path& path) {
  const std::string ext = path.extension().string();
  if (ext.empty()) throw Error("--out " + path.string() + ": no file extension (.png, .exr, ...)");
  auto out = OIIO::ImageOutput::create(path.string());
  if (!out) throw Error("--out " + path.string() + ": OpenImageIO cannot write \"" + ext + "\" files");
}

void writeImage(const std::filesystem::path& path, const rhi::ImageData& image) {
  const bool half = image.format == rhi::Format::RGBA16F;
  if (!half && image.format != rhi::Format::RGBA8Srgb && image.format != rhi::Format::RGBA8Unorm)
    throw Error(path.string() + ": cannot write an image of format " + rhi::formatInfo(image.format).name);
  const std::filesystem::path tmp = path.parent_path() / ("." + path.filename().string() + ".partial" + path.extension().string());
  auto out = OIIO::ImageOutput::create(tmp.string());
  if (!out) throw Error(path.string() + ": OpenImageIO cannot write this kind of file");
  // PNG and the like: RGB (alpha is always 1); EXR: RGBA half floats, linear.
  const int channels = half ? 4 : 3;
  OIIO::ImageSpec spec(int(image.width), int(image.height), channels, half ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::UINT8);
  if (!half) spec.attribute("oiio:ColorSpace", "sRGB");
  const size_t texel = rhi::formatInfo(image.format).bytesPerTexel;
  bool ok = out->open(tmp.string(), spec) &&
            out->write_image(half ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::UINT8, image.bytes.data(), OIIO::stride_t(texel)) &&
            out->close();
  if (!ok) {
    const std::string why = out->geterror();
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw Error(path.string() + ": " + why);
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw Error(path.string() + ": cannot replace the file: " + ec.message());
  }
}

}  // namespace squall::cli
