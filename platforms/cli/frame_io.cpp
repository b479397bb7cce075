#include "frame_io.h"

#include <squall/backends.h>
#include <squall/conformance.h>

#include <algorithm>
#include <cstdio>
#include <vector>

namespace squall::cli {

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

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

std::unique_ptr<rhi::Device> openListedBackend(const std::string& name, const std::string& backendOption,
                                               const std::string& platform, bool validation) {
  std::unique_ptr<rhi::Device> device;
  try {
    const auto choices = backendPlatforms(name);
    const bool applies = !backendOption.empty() || std::find(choices.begin(), choices.end(), platform) != choices.end();
    device = createDevice({.backend = name, .platform = applies ? platform : "", .validation = validation});
  } catch (const std::exception& e) {
    if (!backendOption.empty()) throw;
    std::printf("%s: not available here: %s\n\n", name.c_str(), e.what());
    return nullptr;
  }
  std::printf("%s (%s, %s)%s\n", name.c_str(), device->info().deviceName.c_str(), device->info().api.c_str(),
              device->info().validation ? ", validation on" : ", validation OFF");
  return device;
}

void checkImagePath(const std::filesystem::path& path) {
  const std::string ext = path.extension().string();
  if (ext != ".png" && ext != ".exr")
    throw Error("--out " + path.string() + ": squall writes .png (the tone-mapped frame) or .exr (linear radiance), not \"" +
                ext + "\"");
}

void writeImage(const std::filesystem::path& path, const rhi::ImageData& image) {
  // The one image writer of the project (the tests' too): PNG, 8 bits, the sRGB codes as they
  // are (RGB: alpha is always 1); EXR, 32-bit float RGBA, linear.
  std::vector<float> pixels;
  uint32_t channels = 0;
  if (image.format == rhi::Format::RGBA16F) {
    const conformance::Image values = conformance::decodeImage(image);
    pixels.assign(values.values.begin(), values.values.end());
    channels = 4;
  } else if (image.format == rhi::Format::RGBA8Srgb || image.format == rhi::Format::RGBA8Unorm) {
    channels = 3;
    pixels.reserve(size_t(image.width) * image.height * channels);
    for (size_t i = 0; i < image.bytes.size(); ++i)
      if (i % 4 != 3) pixels.push_back(float(uint8_t(image.bytes[i])) / 255.0f);
  } else {
    throw Error(path.string() + ": cannot write an image of format " + rhi::formatInfo(image.format).name);
  }
  if (std::string err = conformance::writeImageFile(path, image.width, image.height, channels, pixels.data());
      !err.empty())
    throw Error(err);
}

}  // namespace squall::cli
