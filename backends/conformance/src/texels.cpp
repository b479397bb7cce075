#include <squall/conformance/texels.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

namespace squall::conformance {

using rhi::Format;
using rhi::FormatKind;

double decodeSmallFloat(uint32_t bits, int expBits, int manBits, bool hasSign) {
  const uint32_t man = bits & ((1u << manBits) - 1);
  const uint32_t exp = (bits >> manBits) & ((1u << expBits) - 1);
  const bool negative = hasSign && ((bits >> (manBits + expBits)) & 1u);
  const int bias = (1 << (expBits - 1)) - 1;
  double v;
  if (exp == 0) {
    v = std::ldexp(double(man), 1 - bias - manBits);
  } else if (exp == (1u << expBits) - 1) {
    v = man ? std::numeric_limits<double>::quiet_NaN() : std::numeric_limits<double>::infinity();
  } else {
    v = std::ldexp(double(man | (1u << manBits)), int(exp) - bias - manBits);
  }
  return negative ? -v : v;
}

uint32_t encodeSmallFloat(double v, int expBits, int manBits, bool hasSign) {
  const uint32_t maxExp = (1u << expBits) - 1;
  const uint32_t signBit = hasSign ? 1u << (expBits + manBits) : 0;
  if (std::isnan(v)) return (maxExp << manBits) | 1u;
  uint32_t sign = 0;
  if (std::signbit(v)) {
    if (!hasSign) return 0;
    sign = signBit;
    v = -v;
  }
  if (std::isinf(v)) return sign | (maxExp << manBits);
  if (v == 0) return sign;
  const int bias = (1 << (expBits - 1)) - 1;
  int e;
  std::frexp(v, &e);  // v = f * 2^e, f in [0.5, 1)
  const int biased = e - 1 + bias;
  uint32_t bits;
  if (biased <= 0) {
    // Subnormal: v = m * 2^(1 - bias - manBits); m rounding up to 2^manBits is the smallest normal.
    bits = static_cast<uint32_t>(std::nearbyint(std::ldexp(v, bias - 1 + manBits)));
  } else {
    const double m = std::nearbyint((std::ldexp(v, 1 - e) - 1.0) * double(1u << manBits));
    bits = (uint32_t(biased) << manBits) + uint32_t(m);  // a carry moves into the exponent
  }
  if ((bits >> manBits) >= maxExp) bits = maxExp << manBits;  // overflow: infinity
  return sign | bits;
}

uint32_t packR11G11B10(double r, double g, double b) {
  return encodeSmallFloat(r, 5, 6, false) | (encodeSmallFloat(g, 5, 6, false) << 11) |
         (encodeSmallFloat(b, 5, 5, false) << 22);
}

std::array<double, 3> unpackR11G11B10(uint32_t bits) {
  return {decodeSmallFloat(bits & 0x7ff, 5, 6, false), decodeSmallFloat((bits >> 11) & 0x7ff, 5, 6, false),
          decodeSmallFloat(bits >> 22, 5, 5, false)};
}

double srgbToLinear(double c) {
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

double linearToSrgb(double l) {
  l = std::clamp(l, 0.0, 1.0);
  return l <= 0.0031308 ? l * 12.92 : 1.055 * std::pow(l, 1.0 / 2.4) - 0.055;
}

namespace {

template <class T>
T load(const std::byte* p, size_t index) {
  T v;
  std::memcpy(&v, p + index * sizeof(T), sizeof(T));
  return v;
}

template <class T>
void store(std::byte* p, size_t index, T v) {
  std::memcpy(p + index * sizeof(T), &v, sizeof(T));
}

double clamp01(double v) { return std::clamp(v, 0.0, 1.0); }

}  // namespace

std::array<double, 4> decodeTexel(Format format, const std::byte* t) {
  const auto& info = rhi::formatInfo(format);
  std::array<double, 4> v{0, 0, 0, 0};
  switch (format) {
    case Format::R8Unorm:
    case Format::RG8Unorm:
    case Format::RGBA8Unorm:
      for (uint32_t c = 0; c < info.channels; ++c) v[c] = load<uint8_t>(t, c) / 255.0;
      break;
    case Format::RGBA8Srgb:
      for (uint32_t c = 0; c < 3; ++c) v[c] = srgbToLinear(load<uint8_t>(t, c) / 255.0);
      v[3] = load<uint8_t>(t, 3) / 255.0;
      break;
    case Format::R8Snorm:
    case Format::RG8Snorm:
      for (uint32_t c = 0; c < info.channels; ++c) v[c] = std::max(load<int8_t>(t, c) / 127.0, -1.0);
      break;
    case Format::R16F:
    case Format::RG16F:
    case Format::RGBA16F:
      for (uint32_t c = 0; c < info.channels; ++c) v[c] = halfToDouble(load<uint16_t>(t, c));
      break;
    case Format::R11G11B10F: {
      const auto rgb = unpackR11G11B10(load<uint32_t>(t, 0));
      v = {rgb[0], rgb[1], rgb[2], 0};
      break;
    }
    case Format::R32F:
    case Format::RG32F:
    case Format::RGBA32F:
    case Format::D32F:
      for (uint32_t c = 0; c < info.channels; ++c) v[c] = load<float>(t, c);
      break;
    case Format::R32Uint:
    case Format::RG32Uint:
    case Format::RGBA32Uint:
      for (uint32_t c = 0; c < info.channels; ++c) v[c] = load<uint32_t>(t, c);
      break;
    case Format::R32Sint:
      v[0] = load<int32_t>(t, 0);
      break;
    case Format::D16Unorm:
      v[0] = load<uint16_t>(t, 0) / 65535.0;
      break;
    case Format::Undefined:
    case Format::Count:
      break;
  }
  return v;
}

void encodeTexel(Format format, std::array<double, 4> v, std::byte* t) {
  const auto& info = rhi::formatInfo(format);
  auto unorm = [](double x, double scale) { return std::nearbyint(clamp01(x) * scale); };
  switch (format) {
    case Format::R8Unorm:
    case Format::RG8Unorm:
    case Format::RGBA8Unorm:
      for (uint32_t c = 0; c < info.channels; ++c) store<uint8_t>(t, c, uint8_t(unorm(v[c], 255)));
      break;
    case Format::RGBA8Srgb:
      for (uint32_t c = 0; c < 3; ++c) store<uint8_t>(t, c, uint8_t(unorm(linearToSrgb(v[c]), 255)));
      store<uint8_t>(t, 3, uint8_t(unorm(v[3], 255)));
      break;
    case Format::R8Snorm:
    case Format::RG8Snorm:
      for (uint32_t c = 0; c < info.channels; ++c)
        store<int8_t>(t, c, int8_t(std::nearbyint(std::clamp(v[c], -1.0, 1.0) * 127)));
      break;
    case Format::R16F:
    case Format::RG16F:
    case Format::RGBA16F:
      for (uint32_t c = 0; c < info.channels; ++c) store<uint16_t>(t, c, doubleToHalf(v[c]));
      break;
    case Format::R11G11B10F:
      store<uint32_t>(t, 0, packR11G11B10(v[0], v[1], v[2]));
      break;
    case Format::R32F:
    case Format::RG32F:
    case Format::RGBA32F:
    case Format::D32F:
      for (uint32_t c = 0; c < info.channels; ++c) store<float>(t, c, float(v[c]));
      break;
    case Format::R32Uint:
    case Format::RG32Uint:
    case Format::RGBA32Uint:
      for (uint32_t c = 0; c < info.channels; ++c) store<uint32_t>(t, c, uint32_t(v[c]));
      break;
    case Format::R32Sint:
      store<int32_t>(t, 0, int32_t(v[0]));
      break;
    case Format::D16Unorm:
      store<uint16_t>(t, 0, uint16_t(unorm(v[0], 65535)));
      break;
    case Format::Undefined:
    case Format::Count:
      break;
  }
}

std::vector<std::byte> encodeTexelBytes(Format format, std::array<double, 4> value) {
  std::vector<std::byte> bytes(rhi::formatInfo(format).bytesPerTexel);
  encodeTexel(format, value, bytes.data());
  return bytes;
}

double nativeValue(Format format, uint32_t channel, double value) {
  switch (format) {
    case Format::R8Unorm:
    case Format::RG8Unorm:
    case Format::RGBA8Unorm:
      return value * 255;
    case Format::RGBA8Srgb:
      return (channel < 3 ? linearToSrgb(value) : value) * 255;
    case Format::R8Snorm:
    case Format::RG8Snorm:
      return value * 127;
    case Format::D16Unorm:
      return value * 65535;
    default:
      return value;
  }
}

const char* nativeUnit(Format format) {
  switch (rhi::formatInfo(format).kind) {
    case FormatKind::Unorm:
    case FormatKind::Snorm:
    case FormatKind::Srgb:
      return "8-bit levels";
    default:
      return format == Format::D16Unorm ? "16-bit levels" : "abs";
  }
}

double ulpDistance(float a, float b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b) ? 0 : INFINITY;
  auto ordered = [](float f) {
    const int64_t i = std::bit_cast<int32_t>(f);
    return i < 0 ? int64_t(INT32_MIN) - i : i;  // monotonic; -0 and +0 both map to 0
  };
  return double(std::llabs(ordered(a) - ordered(b)));
}

}  // namespace squall::conformance
