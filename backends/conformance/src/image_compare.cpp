// Image comparisons of a case's results, and the result/expected/difference images written when
// one fails (PNG for 8-bit unorm/sRGB formats, EXR for everything else).
#include <squall/conformance.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <sstream>

#include "image_io.h"
#include <squall/conformance/texels.h>

namespace squall::conformance {

using rhi::Format;

bool isPngFormat(Format f) {
  return f == Format::R8Unorm || f == Format::RG8Unorm || f == Format::RGBA8Unorm || f == Format::RGBA8Srgb;
}

std::string sanitize(std::string_view s) {
  std::string out;
  for (char c : s) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_') ? c : '_';
  return out.empty() ? "image" : out;
}

// A texel's values as the comparison sees them: 8-bit normalised formats as their codes.
std::string fmtTexel(Format f, const std::array<double, 4>& v, uint32_t n) {
  const bool codes = std::string_view(nativeUnit(f)) != "abs";
  std::ostringstream s;
  s.precision(7);
  s << "(";
  for (uint32_t c = 0; c < n; ++c) s << (c ? ", " : "") << (codes ? nativeValue(f, c, v[c]) : v[c]);
  s << ")" << (codes ? " codes" : "");
  return s.str();
}

const char* unitName(Unit u, Format f) {
  switch (u) {
    case Unit::Native: return nativeUnit(f);
    case Unit::Abs: return "abs";
    case Unit::Levels8: return "8-bit levels";
    case Unit::Ulp: return "ulp";
  }
  return "?";
}

double channelError(Unit u, Format f, uint32_t c, double got, double expected) {
  if (std::isnan(got) || std::isnan(expected)) return std::isnan(got) && std::isnan(expected) ? 0 : INFINITY;
  switch (u) {
    case Unit::Native: return std::abs(nativeValue(f, c, got) - nativeValue(f, c, expected));
    case Unit::Abs: return std::abs(got - expected);
    case Unit::Levels8: return std::abs(got - expected) * 255;
    case Unit::Ulp: return ulpDistance(float(got), float(expected));
  }
  return INFINITY;
}

namespace {

// Display values of an image of decoded values: sRGB channels encoded again for PNG; 2-channel
// images padded to RGB.
std::vector<float> displayPixels(const Image& img, Format f, uint32_t& channelsOut) {
  const uint32_t n = img.channels == 2 ? 3 : img.channels;
  channelsOut = n;
  std::vector<float> px(size_t(img.width) * img.height * n, 0.0f);
  for (uint32_t y = 0; y < img.height; ++y)
    for (uint32_t x = 0; x < img.width; ++x)
      for (uint32_t c = 0; c < img.channels; ++c) {
        double v = img.at(x, y, c);
        if (f == Format::RGBA8Srgb && c < 3) v = linearToSrgb(v);
        px[(size_t(y) * img.width + x) * n + c] = float(v);
      }
  return px;
}

}  // namespace

Image decodeImage(const rhi::ImageData& img) {
  const uint32_t n = rhi::formatInfo(img.format).channels;
  Image out(img.width, img.height, n);
  for (uint32_t y = 0; y < img.height; ++y)
    for (uint32_t x = 0; x < img.width; ++x) out.set(x, y, decodeTexel(img.format, img.texel(x, y)));
  return out;
}

std::string writeComparisonImages(const std::filesystem::path& dir, std::string_view what, Format format,
                                  const std::vector<std::pair<std::string, Image>>& images, const Image& diff,
                                  double maxError, std::vector<std::string>& written) {
  const bool png = isPngFormat(format);
  const char* ext = png ? "png" : "exr";
  uint32_t n = 0;
  std::string names, problems;
  auto emit = [&](std::string_view kind, const Image& img, Format displayFormat) {
    const auto path = dir / (sanitize(what) + "." + sanitize(kind) + "." + ext);
    const std::vector<float> px = displayPixels(img, displayFormat, n);
    if (std::string err = writeImageFile(path, img.width, img.height, n, px.data()); !err.empty()) {
      problems += "\n  " + err;
      return;
    }
    written.push_back(path.string());
    names += "\n  " + path.string();
  };
  for (const auto& [kind, img] : images) emit(kind, img, format);
  // The difference, scaled so that the largest error is white: small errors stay visible.
  Image scaled = diff;
  const double scale = maxError > 0 && std::isfinite(maxError) ? 1.0 / maxError : 1.0;
  for (double& v : scaled.values) v = std::isfinite(v) ? v * scale : 1.0;
  emit("difference", scaled, Format::R32F);
  std::string msg = "images (difference scaled x" + std::to_string(scale) + ", white = max error):" + names;
  if (!problems.empty()) msg += "\n could not write:" + problems;
  return msg;
}

void Context::writeFailureImages(const rhi::ImageData& got, const Image& expected, const Image& diff,
                                 double maxError, std::string_view what) {
  const auto dir = outputDir_ / sanitize(backend()) / sanitize(caseName_);
  messages_.push_back(writeComparisonImages(dir, what, got.format, {{"result", decodeImage(got)}, {"expected", expected}},
                                            diff, maxError, artifacts_));
}

bool Context::compareExact(const rhi::ImageData& got, const rhi::ImageData& expected, std::string_view what) {
  recordOutput({.what = std::string(what), .image = got});
  if (got.format != expected.format || got.width != expected.width || got.height != expected.height) {
    fail(std::string(what) + ": got a " + std::to_string(got.width) + "x" + std::to_string(got.height) + " " +
         rhi::formatInfo(got.format).name + " image, expected " + std::to_string(expected.width) + "x" +
         std::to_string(expected.height) + " " + rhi::formatInfo(expected.format).name);
    return false;
  }
  const Format f = got.format;
  const uint32_t bpt = rhi::formatInfo(f).bytesPerTexel;
  const uint32_t n = rhi::formatInfo(f).channels;
  const Image expectedValues = decodeImage(expected);
  Image diff(got.width, got.height, 1);
  size_t failing = 0;
  double maxError = 0;
  std::string first;
  for (uint32_t y = 0; y < got.height; ++y)
    for (uint32_t x = 0; x < got.width; ++x) {
      if (std::memcmp(got.texel(x, y), expected.texel(x, y), bpt) == 0) continue;
      const auto g = decodeTexel(f, got.texel(x, y));
      const auto e = decodeTexel(f, expected.texel(x, y));
      double err = 0;
      for (uint32_t c = 0; c < n; ++c) err = std::max(err, channelError(Unit::Native, f, c, g[c], e[c]));
      // Differing bits with equal values (NaN payloads, -0): still a failure of an exact compare.
      diff.at(x, y, 0) = err > 0 ? err : 1;
      maxError = std::max(maxError, err);
      if (++failing <= 8)
        first += "\n  (" + std::to_string(x) + ", " + std::to_string(y) + "): got " + fmtTexel(f, g, n) +
                 ", expected " + fmtTexel(f, e, n);
    }
  recordError(maxError, nativeUnit(f));
  if (failing == 0) return true;
  std::ostringstream msg;
  msg << what << ": " << failing << " of " << got.width * got.height << " texels differ from the exact "
      << rhi::formatInfo(f).name << " encoding (max error " << maxError << " " << nativeUnit(f) << ")" << first;
  fail(msg.str());
  writeFailureImages(got, expectedValues, diff, maxError, what);
  return false;
}

bool Context::compareImage(const rhi::ImageData& got, const Image& expected, const Tolerance& tol,
                           std::string_view what) {
  recordOutput({.what = std::string(what), .image = got, .exact = false, .tolerance = tol, .channels = expected.channels});
  const Format f = got.format;
  const uint32_t n = rhi::formatInfo(f).channels;
  if (got.width != expected.width || got.height != expected.height || expected.channels > n) {
    fail(std::string(what) + ": got a " + std::to_string(got.width) + "x" + std::to_string(got.height) + " " +
         rhi::formatInfo(f).name + " image, expected " + std::to_string(expected.width) + "x" +
         std::to_string(expected.height) + " with " + std::to_string(expected.channels) + " channels");
    return false;
  }
  const char* unit = unitName(tol.unit, f);
  Image diff(got.width, got.height, 1);
  size_t failing = 0;
  double maxError = 0;
  uint32_t maxX = 0, maxY = 0;
  std::string first;
  for (uint32_t y = 0; y < got.height; ++y)
    for (uint32_t x = 0; x < got.width; ++x) {
      const auto g = decodeTexel(f, got.texel(x, y));
      std::array<double, 4> e{0, 0, 0, 0};
      double err = 0;
      for (uint32_t c = 0; c < expected.channels; ++c) {
        e[c] = expected.at(x, y, c);
        err = std::max(err, channelError(tol.unit, f, c, g[c], e[c]));
      }
      diff.at(x, y, 0) = err;
      if (err > maxError) {
        maxError = err;
        maxX = x;
        maxY = y;
      }
      if (err > tol.threshold && ++failing <= 8)
        first += "\n  (" + std::to_string(x) + ", " + std::to_string(y) + "): got " +
                 fmtTexel(f, g, expected.channels) + ", expected " + fmtTexel(f, e, expected.channels);
    }
  recordError(maxError, unit);
  std::ostringstream msg;
  msg << what << ": " << failing << " of " << got.width * got.height << " pixels exceed " << tol.threshold << " "
      << unit << " (budget " << tol.budget << "); max error " << maxError << " at (" << maxX << ", " << maxY
      << ")";
  if (failing == 0) return true;
  if (failing <= tol.budget) {
    note(msg.str() + ": within budget");
    return true;
  }
  fail(msg.str() + first);
  writeFailureImages(got, expected, diff, maxError, what);
  return false;
}

}  // namespace squall::conformance
