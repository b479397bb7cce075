// Host-side encodings of squall's formats, from their definitions (IEEE 754 binary16, the
// unsigned 11/10-bit floats of R11G11B10F, the sRGB transfer function, unorm/snorm scaling):
// the "maths of the case" against which backends are compared, for the cases and for any test.
#pragma once

#include <squall/rhi/types.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace squall::conformance {

// Small floats: sign (optional), expBits of exponent, manBits of mantissa, IEEE-style.
double decodeSmallFloat(uint32_t bits, int expBits, int manBits, bool hasSign);
// Round to nearest even; negative values clamp to 0 when there is no sign bit.
uint32_t encodeSmallFloat(double value, int expBits, int manBits, bool hasSign);

inline double halfToDouble(uint16_t h) { return decodeSmallFloat(h, 5, 10, true); }
inline uint16_t doubleToHalf(double v) { return static_cast<uint16_t>(encodeSmallFloat(v, 5, 10, true)); }
// R11G11B10F: R in bits 0..10, G in 11..21 (5-bit exponent, 6-bit mantissa), B in 22..31
// (5-bit exponent, 5-bit mantissa); no sign.
uint32_t packR11G11B10(double r, double g, double b);
std::array<double, 3> unpackR11G11B10(uint32_t bits);

double srgbToLinear(double encoded);
double linearToSrgb(double linear);

// The values a shader reads from one texel (channels() of them; the rest 0).
std::array<double, 4> decodeTexel(rhi::Format format, const std::byte* texel);
// Encodes shader-visible values into one texel (round to nearest; clamped to the format).
void encodeTexel(rhi::Format format, std::array<double, 4> value, std::byte* texel);
std::vector<std::byte> encodeTexelBytes(rhi::Format format, std::array<double, 4> value);

// A value in the format's native comparison domain: the stored code for 8- and 16-bit
// normalised formats (sRGB colour channels: of the encoded value), the value itself otherwise.
double nativeValue(rhi::Format format, uint32_t channel, double value);
const char* nativeUnit(rhi::Format format);  // "8-bit levels", "16-bit levels", "abs"

// Distance in float32 units in the last place (0 for equal values, +0 and -0 equal).
double ulpDistance(float a, float b);

// An ImageData whose texels are encode(fn(x, y)).
template <class F>
rhi::ImageData makeImage(rhi::Format format, uint32_t width, uint32_t height, F&& fn) {
  rhi::ImageData image{.format = format, .width = width, .height = height, .bytes = {}};
  const uint32_t bpt = rhi::formatInfo(format).bytesPerTexel;
  image.bytes.resize(size_t(width) * height * bpt);
  for (uint32_t y = 0; y < height; ++y)
    for (uint32_t x = 0; x < width; ++x)
      encodeTexel(format, fn(x, y), image.bytes.data() + (size_t(y) * width + x) * bpt);
  return image;
}

}  // namespace squall::conformance
