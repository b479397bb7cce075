// squall CPU backend — storage images and sampled textures as translated shaders use them.
// Names are GLSL's: image2D, uimage2D, sampler2D, sampler2DShadow, ...
//
// Part of the runtime of shader.h, which includes this header at its end; included first, this
// header includes shader.h, whose closing include of it is then skipped.
#pragma once

#include <squall/cpu/shader.h>

#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace squall::cpu {

namespace detail {
// Sampling (sampling.cpp). coord: normalized (x, y, layer or z); cube: a direction.
glm::vec4 sampleFloat(const TextureBinding& b, glm::vec3 coord, float lod, bool cube);
float sampleCompare(const TextureBinding& b, glm::vec3 coord, float ref, float lod, bool cube);
// The image texel at c of a storage binding, or nullptr (reported) outside it.
std::byte* imageTexel(const TextureBinding& b, glm::ivec3 c, const char* op);
}  // namespace detail

namespace glsl {

// ---------------------------------------------------------------------------------------------
// Storage images.
template <class T, rhi::TextureType K>
struct Image {
  using Value = glm::vec<4, T>;
  using Coord = std::conditional_t<K == rhi::TextureType::Tex2D, glm::ivec2, glm::ivec3>;
  explicit Image(const TextureBinding* binding) : b(binding) {}
  const TextureBinding* b;
  static glm::ivec3 c3(const Coord& c) {
    if constexpr (K == rhi::TextureType::Tex2D)
      return glm::ivec3(c, 0);
    else
      return c;
  }
};
using image2D = Image<float, rhi::TextureType::Tex2D>;
using iimage2D = Image<int32_t, rhi::TextureType::Tex2D>;
using uimage2D = Image<uint32_t, rhi::TextureType::Tex2D>;
using image2DArray = Image<float, rhi::TextureType::Tex2DArray>;
using iimage2DArray = Image<int32_t, rhi::TextureType::Tex2DArray>;
using uimage2DArray = Image<uint32_t, rhi::TextureType::Tex2DArray>;
using image3D = Image<float, rhi::TextureType::Tex3D>;
using iimage3D = Image<int32_t, rhi::TextureType::Tex3D>;
using uimage3D = Image<uint32_t, rhi::TextureType::Tex3D>;

template <class T, rhi::TextureType K>
glm::vec<4, T> imageLoad(const Image<T, K>& img, typename Image<T, K>::Coord c) {
  const std::byte* p = detail::imageTexel(*img.b, Image<T, K>::c3(c), "imageLoad");
  if (!p) return glm::vec<4, T>(0);
  if constexpr (std::is_same_v<T, float>)
    return loadTexelFloat(img.b->texture->format, p);
  else
    return glm::vec<4, T>(loadTexelUint(img.b->texture->format, p));
}

template <class T, rhi::TextureType K>
void imageStore(const Image<T, K>& img, typename Image<T, K>::Coord c, glm::vec<4, T> v) {
  if (detail::helperInvocation()) return;  // a helper's store has no effect (Vulkan spec, "Helper Invocations")
  std::byte* p = detail::imageTexel(*img.b, Image<T, K>::c3(c), "imageStore");
  if (!p) return;
  if constexpr (std::is_same_v<T, float>)
    storeTexelFloat(img.b->texture->format, p, v);
  else
    storeTexelUint(img.b->texture->format, p, glm::uvec4(v));
}

template <class T, rhi::TextureType K>
typename Image<T, K>::Coord imageSize(const Image<T, K>& img) {
  const TextureData& t = *img.b->texture;
  const uint32_t m = img.b->baseMip;
  if constexpr (K == rhi::TextureType::Tex2D)
    return glm::ivec2(t.mipWidth(m), t.mipHeight(m));
  else if constexpr (K == rhi::TextureType::Tex3D)
    return glm::ivec3(t.mipWidth(m), t.mipHeight(m), t.mipDepth(m));
  else
    return glm::ivec3(t.mipWidth(m), t.mipHeight(m), img.b->layerCount);
}

// Atomics on 32-bit integer texels (R32Uint / R32Sint).
template <class T, rhi::TextureType K, class F>
T imageAtomic(const Image<T, K>& img, typename Image<T, K>::Coord c, F op) {
  static_assert(!std::is_same_v<T, float>, "image atomics on integer images only");
  std::byte* p = detail::imageTexel(*img.b, Image<T, K>::c3(c), "imageAtomic");
  if (!p) return T(0);
  return op(*reinterpret_cast<T*>(p));
}
#define SQUALL_IMAGE_ATOMIC(name, fn)                                                              \
  template <class T, rhi::TextureType K>                                                           \
  T name(const Image<T, K>& img, typename Image<T, K>::Coord c, T v) {                             \
    return imageAtomic(img, c, [v](T& m) { return fn(m, v); });                                     \
  }
SQUALL_IMAGE_ATOMIC(imageAtomicAdd, atomicAdd)
SQUALL_IMAGE_ATOMIC(imageAtomicMin, atomicMin)
SQUALL_IMAGE_ATOMIC(imageAtomicMax, atomicMax)
SQUALL_IMAGE_ATOMIC(imageAtomicAnd, atomicAnd)
SQUALL_IMAGE_ATOMIC(imageAtomicOr, atomicOr)
SQUALL_IMAGE_ATOMIC(imageAtomicXor, atomicXor)
SQUALL_IMAGE_ATOMIC(imageAtomicExchange, atomicExchange)
#undef SQUALL_IMAGE_ATOMIC
template <class T, rhi::TextureType K>
T imageAtomicCompSwap(const Image<T, K>& img, typename Image<T, K>::Coord c, T compare, T v) {
  return imageAtomic(img, c, [compare, v](T& m) { return atomicCompSwap(m, compare, v); });
}

// ---------------------------------------------------------------------------------------------
// Sampled textures (combined image samplers).
template <class T, rhi::TextureType K, bool Shadow>
struct Sampler {
  explicit Sampler(const TextureBinding* binding) : b(binding) {}
  const TextureBinding* b;
};
using sampler2D = Sampler<float, rhi::TextureType::Tex2D, false>;
using isampler2D = Sampler<int32_t, rhi::TextureType::Tex2D, false>;
using usampler2D = Sampler<uint32_t, rhi::TextureType::Tex2D, false>;
using sampler2DArray = Sampler<float, rhi::TextureType::Tex2DArray, false>;
using usampler2DArray = Sampler<uint32_t, rhi::TextureType::Tex2DArray, false>;
using sampler3D = Sampler<float, rhi::TextureType::Tex3D, false>;
using usampler3D = Sampler<uint32_t, rhi::TextureType::Tex3D, false>;
using samplerCube = Sampler<float, rhi::TextureType::Cube, false>;
using sampler2DShadow = Sampler<float, rhi::TextureType::Tex2D, true>;
using sampler2DArrayShadow = Sampler<float, rhi::TextureType::Tex2DArray, true>;
using samplerCubeShadow = Sampler<float, rhi::TextureType::Cube, true>;

template <class T, rhi::TextureType K, bool S>
auto textureSize(const Sampler<T, K, S>& s, int32_t lod) {
  const TextureData& t = *s.b->texture;
  const uint32_t m = s.b->baseMip + uint32_t(lod);
  if constexpr (K == rhi::TextureType::Tex2D || K == rhi::TextureType::Cube)
    return glm::ivec2(t.mipWidth(m), t.mipHeight(m));
  else if constexpr (K == rhi::TextureType::Tex3D)
    return glm::ivec3(t.mipWidth(m), t.mipHeight(m), t.mipDepth(m));
  else
    return glm::ivec3(t.mipWidth(m), t.mipHeight(m), s.b->layerCount);
}

template <class T, rhi::TextureType K, bool S>
int32_t textureQueryLevels(const Sampler<T, K, S>& s) {
  return int32_t(s.b->mipCount);
}

template <class T, rhi::TextureType K, bool S, class C>
glm::vec<4, T> texelFetch(const Sampler<T, K, S>& s, const C& coord, int32_t lod) {
  const TextureBinding& b = *s.b;
  glm::ivec3 c(0);
  for (int i = 0; i < C::length(); ++i) c[i] = coord[i];
  const uint32_t m = b.baseMip + uint32_t(lod);
  const TextureData& t = *b.texture;
  const uint32_t layer = K == rhi::TextureType::Tex2DArray ? b.baseLayer + uint32_t(c.z)
                         : K == rhi::TextureType::Tex3D   ? uint32_t(c.z)
                                                          : b.baseLayer;
  const uint32_t layers = K == rhi::TextureType::Tex2DArray ? b.baseLayer + b.layerCount : t.mipLayers(m);
  if (lod < 0 || uint32_t(lod) >= b.mipCount || c.x < 0 || c.y < 0 || uint32_t(c.x) >= t.mipWidth(m) ||
      uint32_t(c.y) >= t.mipHeight(m) || (K != rhi::TextureType::Tex2D && (c.z < 0 || layer >= layers))) {
    detail::reportOutOfBounds("texelFetch (x + y * width + layer * width * height)", b.texture,
                              size_t(c.x) + size_t(c.y) * t.mipWidth(m) +
                                  size_t(c.z) * t.mipWidth(m) * t.mipHeight(m),
                              size_t(t.mipWidth(m)) * t.mipHeight(m) * (K == rhi::TextureType::Tex2D ? 1 : layers));
    return glm::vec<4, T>(0);
  }
  const std::byte* p = t.texel(m, layer, uint32_t(c.x), uint32_t(c.y));
  if constexpr (std::is_same_v<T, float>)
    return loadTexelFloat(t.format, p);
  else
    return glm::vec<4, T>(loadTexelUint(t.format, p));
}

template <rhi::TextureType K, class C>
glm::vec3 samplingCoord(const C& coord) {
  if constexpr (C::length() == 2)
    return glm::vec3(coord, 0.0f);
  else
    return glm::vec3(coord);
}

template <rhi::TextureType K, bool S, class C>
glm::vec4 textureLod(const Sampler<float, K, S>& s, const C& coord, float lod) {
  static_assert(!S, "textureLod on shadow samplers: use the compare overloads");
  return detail::sampleFloat(*s.b, samplingCoord<K>(coord), lod, K == rhi::TextureType::Cube);
}

// The level of detail of an implicit-LOD lookup: from the coordinates' derivatives across the
// invocation's 2x2 quad (Vulkan's scale factor, isotropic: the larger of the two axes).
template <rhi::TextureType K, class C>
float implicitLod(const TextureBinding& b, const C& coord) {
  C all[4];
  uint32_t lane = 0;
  detail::quadExchange(&coord, all, sizeof(C), lane);
  const uint32_t row = lane & 2u;
  const C dx = all[row | 1u] - all[row];
  const C dy = all[2u | (lane & 1u)] - all[lane & 1u];
  const TextureData& t = *b.texture;
  const uint32_t m = b.baseMip;
  glm::vec3 size(float(t.mipWidth(m)), float(t.mipHeight(m)), float(t.mipDepth(m)));
  float rho2 = 0.0f;
  float ex = 0.0f, ey = 0.0f;
  const int n = K == rhi::TextureType::Tex3D ? 3 : K == rhi::TextureType::Cube ? 3 : 2;
  for (int i = 0; i < n; ++i) {
    const float sx = K == rhi::TextureType::Cube ? size.x * 0.5f : size[i];
    ex += dx[i] * sx * dx[i] * sx;
    ey += dy[i] * sx * dy[i] * sx;
  }
  rho2 = ex > ey ? ex : ey;
  return rho2 > 0.0f ? 0.5f * glm::log2(rho2) : -1000.0f;
}

// The level of detail of an explicit-gradient lookup (textureGrad): the same scale factor from
// the given derivatives (SPIR-V's OpImageSample*ExplicitLod with Grad; SPIRV-Cross writes it for
// shadow lookups in compute shaders, where there is no quad to take derivatives across).
template <rhi::TextureType K, class G>
float gradientLod(const TextureBinding& b, const G& dx, const G& dy) {
  const TextureData& t = *b.texture;
  const uint32_t m = b.baseMip;
  const glm::vec3 size(float(t.mipWidth(m)), float(t.mipHeight(m)), float(t.mipDepth(m)));
  float ex = 0.0f, ey = 0.0f;
  for (int i = 0; i < G::length(); ++i) {
    const float sx = K == rhi::TextureType::Cube ? size.x * 0.5f : size[i];
    ex += dx[i] * sx * dx[i] * sx;
    ey += dy[i] * sx * dy[i] * sx;
  }
  const float rho2 = ex > ey ? ex : ey;
  return rho2 > 0.0f ? 0.5f * glm::log2(rho2) : -1000.0f;
}

template <rhi::TextureType K, class C>
glm::vec4 texture(const Sampler<float, K, false>& s, const C& coord) {
  return detail::sampleFloat(*s.b, samplingCoord<K>(coord), implicitLod<K>(*s.b, coord), K == rhi::TextureType::Cube);
}
template <rhi::TextureType K, class C>
glm::vec4 texture(const Sampler<float, K, false>& s, const C& coord, float bias) {
  return detail::sampleFloat(*s.b, samplingCoord<K>(coord), implicitLod<K>(*s.b, coord) + bias,
                             K == rhi::TextureType::Cube);
}

// Shadow lookups: the last coordinate component is the reference.
template <rhi::TextureType K, class C>
float texture(const Sampler<float, K, true>& s, const C& coord) {
  constexpr int n = C::length();
  glm::vec<n - 1, float> c;
  for (int i = 0; i < n - 1; ++i) c[i] = coord[i];
  return detail::sampleCompare(*s.b, samplingCoord<K>(c), coord[n - 1], implicitLod<K>(*s.b, c),
                               K == rhi::TextureType::Cube);
}
template <rhi::TextureType K, class C>
float textureLod(const Sampler<float, K, true>& s, const C& coord, float lod) {
  constexpr int n = C::length();
  glm::vec<n - 1, float> c;
  for (int i = 0; i < n - 1; ++i) c[i] = coord[i];
  return detail::sampleCompare(*s.b, samplingCoord<K>(c), coord[n - 1], lod, K == rhi::TextureType::Cube);
}

template <rhi::TextureType K, class C, class G>
glm::vec4 textureGrad(const Sampler<float, K, false>& s, const C& coord, const G& dx, const G& dy) {
  return detail::sampleFloat(*s.b, samplingCoord<K>(coord), gradientLod<K>(*s.b, dx, dy), K == rhi::TextureType::Cube);
}
template <rhi::TextureType K, class C, class G>
float textureGrad(const Sampler<float, K, true>& s, const C& coord, const G& dx, const G& dy) {
  return textureLod(s, coord, gradientLod<K>(*s.b, dx, dy));
}

}  // namespace glsl
}  // namespace squall::cpu
