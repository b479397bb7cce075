// Texel encodings of every rhi::Format, as Vulkan defines the conversions (round to nearest
// for normalized formats, IEEE half and the 11/11/10 packed floats).
#include "texel_decode.h"

#include <glm/gtc/packing.hpp>

#include <array>
#include <cmath>
#include <utility>

namespace squall::cpu {

namespace {

using rhi::Format;
using texel::loadAs;
using texel::read;
using texel::srgbToLinear;

float linearToSrgb(float l) {
  l = glm::clamp(l, 0.0f, 1.0f);
  return l <= 0.0031308f ? l * 12.92f : 1.055f * std::pow(l, 1.0f / 2.4f) - 0.055f;
}

uint8_t unorm8(float v) { return uint8_t(std::lrint(glm::clamp(v, 0.0f, 1.0f) * 255.0f)); }
int8_t snorm8(float v) { return int8_t(std::lrint(glm::clamp(v, -1.0f, 1.0f) * 127.0f)); }

template <class T>
void write(std::byte* p, T v, size_t i = 0) {
  std::memcpy(p + i * sizeof(T), &v, sizeof(T));
}

template <size_t... I>
constexpr std::array<TexelLoader, sizeof...(I)> loaderTable(std::index_sequence<I...>) {
  return {&loadAs<Format(I)>...};
}
constexpr auto kLoaders = loaderTable(std::make_index_sequence<rhi::kFormatCount>());
}  // namespace

TexelLoader texelLoader(Format f) { return kLoaders[size_t(f)]; }

glm::vec4 loadTexelFloat(Format f, const std::byte* p) { return kLoaders[size_t(f)](p); }

glm::uvec4 loadTexelUint(Format f, const std::byte* p) {
  switch (f) {
    case Format::R32Uint:
    case Format::R32Sint: return {read<uint32_t>(p), 0, 0, 1};
    case Format::RG32Uint: return {read<uint32_t>(p, 0), read<uint32_t>(p, 1), 0, 1};
    case Format::RGBA32Uint: return {read<uint32_t>(p, 0), read<uint32_t>(p, 1), read<uint32_t>(p, 2), read<uint32_t>(p, 3)};
    default: return glm::uvec4(0, 0, 0, 1);
  }
}

void storeTexelFloat(Format f, std::byte* p, const glm::vec4& v) {
  switch (f) {
    case Format::R8Unorm: write(p, unorm8(v.x)); break;
    case Format::R8Snorm: write(p, snorm8(v.x)); break;
    case Format::RG8Unorm:
      write(p, unorm8(v.x), 0);
      write(p, unorm8(v.y), 1);
      break;
    case Format::RG8Snorm:
      write(p, snorm8(v.x), 0);
      write(p, snorm8(v.y), 1);
      break;
    case Format::RGBA8Unorm:
      for (int i = 0; i < 4; ++i) write(p, unorm8(v[i]), i);
      break;
    case Format::RGBA8Srgb:
      for (int i = 0; i < 3; ++i) write(p, unorm8(linearToSrgb(v[i])), i);
      write(p, unorm8(v.w), 3);
      break;
    case Format::R16F: write(p, glm::packHalf1x16(v.x)); break;
    case Format::RG16F:
      for (int i = 0; i < 2; ++i) write(p, glm::packHalf1x16(v[i]), i);
      break;
    case Format::RGBA16F:
      for (int i = 0; i < 4; ++i) write(p, glm::packHalf1x16(v[i]), i);
      break;
    case Format::R11G11B10F: write(p, glm::packF2x11_1x10(glm::vec3(v))); break;
    case Format::R32F:
    case Format::D32F: write(p, v.x); break;
    case Format::RG32F:
      write(p, v.x, 0);
      write(p, v.y, 1);
      break;
    case Format::RGBA32F:
      for (int i = 0; i < 4; ++i) write(p, v[i], i);
      break;
    case Format::D16Unorm: write(p, uint16_t(std::lrint(glm::clamp(v.x, 0.0f, 1.0f) * 65535.0f))); break;
    default: storeTexelUint(f, p, glm::uvec4(v)); break;
  }
}

void storeTexelUint(Format f, std::byte* p, const glm::uvec4& v) {
  switch (f) {
    case Format::R32Uint:
    case Format::R32Sint: write(p, v.x); break;
    case Format::RG32Uint:
      write(p, v.x, 0);
      write(p, v.y, 1);
      break;
    case Format::RGBA32Uint:
      for (int i = 0; i < 4; ++i) write(p, v[i], i);
      break;
    default: break;
  }
}

}  // namespace squall::cpu
