// Texel decoding, inline: texels.cpp's loadTexelFloat and the sampler's per-format filtering
// loops (sampling.cpp) share these, so a bilinear lookup decodes its four texels without a
// call per texel.
#pragma once

#include <squall/cpu/shader.h>

#include <glm/gtc/packing.hpp>

#include <array>
#include <cmath>
#include <cstring>

namespace squall::cpu::texel {

using rhi::Format;

inline float srgbToLinear(float c) { return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f); }
// The 256 values an sRGB byte decodes to (the same function, tabulated once: a pow per channel
// per texel made sRGB sampling the most expensive part of a lookup).
inline const std::array<float, 256>& srgbTable() {
  static const std::array<float, 256> table = [] {
    std::array<float, 256> t{};
    for (int i = 0; i < 256; ++i) t[size_t(i)] = srgbToLinear(float(i) / 255.0f);
    return t;
  }();
  return table;
}
// The 256 values of a unorm byte (c / 255, tabulated: a division per channel otherwise).
inline const std::array<float, 256>& unorm8Table() {
  static const std::array<float, 256> table = [] {
    std::array<float, 256> t{};
    for (int i = 0; i < 256; ++i) t[size_t(i)] = float(i) / 255.0f;
    return t;
  }();
  return table;
}
inline float fromSnorm8(int8_t c) { return glm::max(float(c) / 127.0f, -1.0f); }

template <class T>
inline T read(const std::byte* p, size_t i = 0) {
  T v;
  std::memcpy(&v, p + i * sizeof(T), sizeof(T));
  return v;
}
// One format's decoder: the switch below folds to one case per instantiation.
template <Format F>
inline glm::vec4 loadAs(const std::byte* p) {
  constexpr Format f = F;
  const auto u8 = [&](int i) { return unorm8Table()[read<uint8_t>(p, i)]; };
  const auto s8 = [&](int i) { return fromSnorm8(read<int8_t>(p, i)); };
  const auto h = [&](int i) { return glm::unpackHalf1x16(read<uint16_t>(p, i)); };
  const auto f32 = [&](int i) { return read<float>(p, i); };
  switch (f) {
    case Format::R8Unorm: return {u8(0), 0, 0, 1};
    case Format::R8Snorm: return {s8(0), 0, 0, 1};
    case Format::RG8Unorm: return {u8(0), u8(1), 0, 1};
    case Format::RG8Snorm: return {s8(0), s8(1), 0, 1};
    case Format::RGBA8Unorm: return {u8(0), u8(1), u8(2), u8(3)};
    case Format::RGBA8Srgb: {
      const auto& t = srgbTable();
      return {t[read<uint8_t>(p, 0)], t[read<uint8_t>(p, 1)], t[read<uint8_t>(p, 2)], u8(3)};
    }
    case Format::R16F: return {h(0), 0, 0, 1};
    case Format::RG16F: return {h(0), h(1), 0, 1};
    case Format::RGBA16F: return {h(0), h(1), h(2), h(3)};
    case Format::R11G11B10F: return glm::vec4(glm::unpackF2x11_1x10(read<uint32_t>(p)), 1.0f);
    case Format::R32F:
    case Format::D32F: return {f32(0), 0, 0, 1};
    case Format::RG32F: return {f32(0), f32(1), 0, 1};
    case Format::RGBA32F: return {f32(0), f32(1), f32(2), f32(3)};
    case Format::D16Unorm: return {float(read<uint16_t>(p)) / 65535.0f, 0, 0, 1};
    default: return glm::vec4(loadTexelUint(f, p));  // integer formats read as floats: not in GLSL
  }
}

}  // namespace squall::cpu::texel
