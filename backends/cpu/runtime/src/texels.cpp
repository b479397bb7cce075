// Texel encodings of every rhi::Format, as Vulkan defines the conversions (round to nearest
// for normalized formats, IEEE half and the 11/11/10 packed floats).
#include <squall/cpu/shader.h>

#include <glm/gtc/packing.hpp>

#include <cmath>

namespace squall::cpu {

namespace {

using rhi::Format;

float srgbToLinear(float c) { return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f); }
float linearToSrgb(float l) {
  l = glm::clamp(l, 0.0f, 1.0f);
  return l <= 0.0031308f ? l * 12.92f : 1.055f * std::pow(l, 1.0f / 2.4f) - 0.055f;
}

uint8_t unorm8(float v) { return uint8_t(std::lrint(glm::clamp(v, 0.0f, 1.0f) * 255.0f)); }
int8_t snorm8(float v) { return int8_t(std::lrint(glm::clamp(v, -1.0f, 1.0f) * 127.0f)); }
float fromSnorm8(int8_t c) { return glm::max(float(c) / 127.0f, -1.0f); }

template <class T>
T read(const std::byte* p, size_t i = 0) {
  T v;
  std::memcpy(&v, p + i * sizeof(T), sizeof(T));
  return v;
}
template <class T>
void write(std::byte* p, T v, size_t i = 0) {
  std::memcpy(p + i * sizeof(T), &v, sizeof(T));
}

}  // namespace

glm::vec4 loadTexelFloat(Format f, const std::byte* p) {
  const auto u8 = [&](int i) { return float(read<uint8_t>(p, i)) / 255.0f; };
  const auto s8 = [&](int i) { return fromSnorm8(read<int8_t>(p, i)); };
  const auto h = [&](int i) { return glm::unpackHalf1x16(read<uint16_t>(p, i)); };
  const auto f32 = [&](int i) { return read<float>(p, i); };
  switch (f) {
    case Format::R8Unorm: return {u8(0), 0, 0, 1};
    case Format::R8Snorm: return {s8(0), 0, 0, 1};
    case Format::RG8Unorm: return {u8(0), u8(1), 0, 1};
    case Format::RG8Snorm: return {s8(0), s8(1), 0, 1};
    case Format::RGBA8Unorm: return {u8(0), u8(1), u8(2), u8(3)};
    case Format::RGBA8Srgb: return {srgbToLinear(u8(0)), srgbToLinear(u8(1)), srgbToLinear(u8(2)), u8(3)};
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
