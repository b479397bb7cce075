// Filtering as Vulkan specifies it: texel-space coordinates u = s * size - 0.5 for linear
// filtering, floor(s * size) for nearest; address modes per axis; mip selection by LOD clamped
// to the sampler's range and the binding's mips; depth compare before filtering.
#include "texel_decode.h"

#include <squall/cpu/fastmath.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <string>
#include <type_traits>

namespace squall::cpu::detail {

namespace {

inline __attribute__((always_inline)) int wrap(int i, int size, rhi::AddressMode mode) {
  switch (mode) {
    case rhi::AddressMode::Repeat: {
      const int r = i % size;
      return r < 0 ? r + size : r;
    }
    case rhi::AddressMode::MirroredRepeat: {
      const int period = 2 * size;
      int r = i % period;
      if (r < 0) r += period;
      return r < size ? r : period - 1 - r;
    }
    case rhi::AddressMode::ClampToEdge:
    default: return i < 0 ? 0 : (i >= size ? size - 1 : i);
  }
}

// Cube direction -> face and 2D coordinates in [0, 1] (Vulkan's major-axis table).
uint32_t cubeFace(glm::vec3 d, glm::vec2& st) {
  const glm::vec3 a = glm::abs(d);
  uint32_t face;
  float sc, tc, ma;
  if (a.x >= a.y && a.x >= a.z) {
    face = d.x >= 0 ? 0 : 1;
    ma = a.x;
    sc = d.x >= 0 ? -d.z : d.z;
    tc = -d.y;
  } else if (a.y >= a.z) {
    face = d.y >= 0 ? 2 : 3;
    ma = a.y;
    sc = d.x;
    tc = d.y >= 0 ? d.z : -d.z;
  } else {
    face = d.z >= 0 ? 4 : 5;
    ma = a.z;
    sc = d.z >= 0 ? d.x : -d.x;
    tc = -d.y;
  }
  st = glm::vec2(0.5f * (sc / ma + 1.0f), 0.5f * (tc / ma + 1.0f));
  return face;
}

// Texel decoders: one format's, inline (the formats render targets and the frame sample), or
// any format's through its function.
template <rhi::Format F>
struct Decode {
  glm::vec4 operator()(const std::byte* p) const { return texel::loadAs<F>(p); }
};
struct DecodeAny {
  TexelLoader load;
  glm::vec4 operator()(const std::byte* p) const { return load(p); }
};

template <class Fn>
auto withDecoder(rhi::Format f, Fn&& fn) {
  using rhi::Format;
  switch (f) {
    case Format::R8Unorm: return fn(Decode<Format::R8Unorm>{});
    case Format::RG8Unorm: return fn(Decode<Format::RG8Unorm>{});
    case Format::RGBA8Unorm: return fn(Decode<Format::RGBA8Unorm>{});
    case Format::RGBA8Srgb: return fn(Decode<Format::RGBA8Srgb>{});
    case Format::R16F: return fn(Decode<Format::R16F>{});
    case Format::RG16F: return fn(Decode<Format::RG16F>{});
    case Format::RGBA16F: return fn(Decode<Format::RGBA16F>{});
    case Format::R11G11B10F: return fn(Decode<Format::R11G11B10F>{});
    case Format::R32F: return fn(Decode<Format::R32F>{});
    case Format::RGBA32F: return fn(Decode<Format::RGBA32F>{});
    case Format::D32F: return fn(Decode<Format::D32F>{});
    default: return fn(DecodeAny{texelLoader(f)});
  }
}

template <class Load>
struct Lookup {
  const TextureBinding& b;
  const TextureData& t;
  bool compare;
  float ref;
  Load load;

  float compareOne(float d) const {
    bool pass = false;
    switch (b.sampler.compareOp) {
      case rhi::CompareOp::Never: pass = false; break;
      case rhi::CompareOp::Less: pass = ref < d; break;
      case rhi::CompareOp::Equal: pass = ref == d; break;
      case rhi::CompareOp::LessEqual: pass = ref <= d; break;
      case rhi::CompareOp::Greater: pass = ref > d; break;
      case rhi::CompareOp::NotEqual: pass = ref != d; break;
      case rhi::CompareOp::GreaterEqual: pass = ref >= d; break;
      case rhi::CompareOp::Always: pass = true; break;
    }
    return pass ? 1.0f : 0.0f;
  }

  glm::vec4 fetch(const std::byte* p) const {
    glm::vec4 v = load(p);
    if (compare) v = glm::vec4(compareOne(v.x), 0, 0, 1);
    return v;
  }
  glm::vec4 fetch(uint32_t mip, uint32_t layer, int x, int y) const {
    return fetch(t.texel(mip, layer, uint32_t(x), uint32_t(y)));
  }

  // One mip level: 2D (with a layer) or 3D (z normalized).
  glm::vec4 level(uint32_t mip, glm::vec3 c, uint32_t layer, bool linear, bool is3d) const {
    const int w = int(t.mipWidth(mip)), h = int(t.mipHeight(mip)), d = int(t.mipDepth(mip));
    const auto& s = b.sampler;
    if (!linear) {
      const int x = wrap(int(std::floor(c.x * float(w))), w, s.addressU);
      const int y = wrap(int(std::floor(c.y * float(h))), h, s.addressV);
      const uint32_t z = is3d ? uint32_t(wrap(int(std::floor(c.z * float(d))), d, s.addressW)) : layer;
      return fetch(mip, z, x, y);
    }
    const float u = c.x * float(w) - 0.5f, v = c.y * float(h) - 0.5f;
    const float fu = std::floor(u), fv = std::floor(v);
    const float au = u - fu, av = v - fv;
    const int x0 = wrap(int(fu), w, s.addressU), x1 = wrap(int(fu) + 1, w, s.addressU);
    const int y0 = wrap(int(fv), h, s.addressV), y1 = wrap(int(fv) + 1, h, s.addressV);
    auto bilinear = [&](uint32_t z) {
      const std::byte* r0 = t.texel(mip, z, 0, uint32_t(y0));
      const std::byte* r1 = t.texel(mip, z, 0, uint32_t(y1));
      const size_t c0 = size_t(x0) * t.texelBytes, c1 = size_t(x1) * t.texelBytes;
      const glm::vec4 a = glm::mix(fetch(r0 + c0), fetch(r0 + c1), au);
      const glm::vec4 bb = glm::mix(fetch(r1 + c0), fetch(r1 + c1), au);
      return glm::mix(a, bb, av);
    };
    if (!is3d) return bilinear(layer);
    const float ww = c.z * float(d) - 0.5f;
    const float fw = std::floor(ww);
    const int z0 = wrap(int(fw), d, s.addressW), z1 = wrap(int(fw) + 1, d, s.addressW);
    return glm::mix(bilinear(uint32_t(z0)), bilinear(uint32_t(z1)), ww - fw);
  }

  glm::vec4 sample(glm::vec3 coord, float lod, bool cube) const {
    const auto& s = b.sampler;
    const bool is3d = t.type == rhi::TextureType::Tex3D;
    uint32_t layer = b.baseLayer;
    glm::vec3 c = coord;
    if (cube) {
      glm::vec2 st;
      layer = b.baseLayer + cubeFace(coord, st);
      c = glm::vec3(st, 0.0f);
    } else if (t.type == rhi::TextureType::Tex2DArray) {
      const float l = std::floor(coord.z + 0.5f);
      layer = b.baseLayer + uint32_t(glm::clamp(l, 0.0f, float(b.layerCount - 1)));
    }
    // LOD: clamped to the sampler's range, then to the view's levels.
    const float maxLevel = float(b.mipCount - 1);
    float l = glm::clamp(lod, s.minLod, s.maxLod);
    const bool magnify = l <= 0.0f;
    const bool linear = (magnify ? s.magFilter : s.minFilter) == rhi::Filter::Linear;
    l = glm::clamp(l, 0.0f, maxLevel);
    if (s.mipFilter == rhi::Filter::Nearest || b.mipCount == 1) {
      // Vulkan: level = ceil(lod + 0.5) - 1 for nearest mip selection.
      const float level = glm::clamp(std::ceil(l + 0.5f) - 1.0f, 0.0f, maxLevel);
      return this->level(b.baseMip + uint32_t(level), c, layer, linear, is3d);
    }
    const uint32_t m0 = uint32_t(std::floor(l));
    const uint32_t m1 = m0 + 1 <= uint32_t(maxLevel) ? m0 + 1 : m0;
    const float f = l - float(m0);
    const glm::vec4 a = this->level(b.baseMip + m0, c, layer, linear, is3d);
    if (f == 0.0f || m1 == m0) return a;
    return glm::mix(a, this->level(b.baseMip + m1, c, layer, linear, is3d), f);
  }
};

}  // namespace


// ---------------------------------------------------------------------------------------------
// Lane-wide 2D lookups (issue #18): Lookup::level's arithmetic lifted to lanes, four at a time
// (16-byte vectors: one SSE instruction each on the baseline x86-64 target, where GCC lowers
// wider comparisons lane by lane; fastmath.h's compare4 says why). Each operation is the one the
// scalar path performs for one lane, in the same order, IEEE-rounded the same: so each lane
// gets sampleFloat's bits. Only the loads are a loop over the lanes (a gather).
namespace gather {

using F4 = lanes::F32<4>;
using I4 = lanes::I32<4>;
using U4 = lanes::U32<4>;
#define SQUALL_GATHER static inline __attribute__((always_inline))
#define SQUALL_GATHER_INLINE inline __attribute__((always_inline))

SQUALL_GATHER bool all4(I4 m) { return !lanes::any<4>(~m); }
SQUALL_GATHER F4 splat4(float v) { return F4{v, v, v, v}; }

// std::floor per lane, bit for bit (C's floor: exact; -0 stays -0, NaN and |x| >= 2^23, which
// are integers already, are returned as they are): truncation through int32 where |x| < 2^23,
// minus one where that rounded up (x negative and not an integer), then x's sign (only -0 and
// (-1, 0) -> -1 can lose it, and -1 keeps its own).
SQUALL_GATHER F4 floor4(F4 x) {
  const I4 bits = lanes::asInt<4>(x);
  const I4 small = lanes::lt<4>(lanes::asFloat<4>(bits & 0x7fffffff), splat4(8388608.0f));
  const F4 xs = lanes::select<4>(small, x, F4{});  // only in-range values converted
  const F4 t0 = __builtin_convertvector(__builtin_convertvector(xs, I4), F4);
  const F4 t1 = lanes::select<4>(lanes::gt<4>(t0, xs), t0 - 1.0f, t0);
  const F4 t = lanes::asFloat<4>(lanes::asInt<4>(t1) | (bits & INT32_MIN));
  return lanes::select<4>(small, t, x);
}
// int(f) as the scalar path's conversion gives it on x86-64 (cvttss2si: truncation; NaN and
// values outside [-2^31, 2^31) give INT32_MIN, "the integer indefinite"), without converting an
// out-of-range value in C++ (undefined there). f is an integer here (a floor's result).
SQUALL_GATHER I4 toInt4(F4 f) {
  const I4 in = lanes::lt<4>(lanes::asFloat<4>(lanes::asInt<4>(f) & 0x7fffffff), splat4(2147483648.0f));
  const I4 i = __builtin_convertvector(lanes::select<4>(in, f, F4{}), I4);
  return lanes::select<4>(in, i, I4{} + INT32_MIN);
}
// wrap() per lane: the address mode's arithmetic as vector operations over the ranges where it
// is exact without a division (repeat: i in [-size, 2 size), i % size being i, i - size or
// i + size there, the C++ remainder's sign corrected as wrap() does; mirrored repeat: i in
// [-2 size, 2 size)); other values through wrap() itself, lane by lane.
SQUALL_GATHER I4 wrap4(I4 i, int size, rhi::AddressMode mode) {
  const I4 s = I4{} + size, zero = I4{};
  switch (mode) {
    case rhi::AddressMode::Repeat:
      if (all4(lanes::ge<4>(i, -s) & lanes::lt<4>(i, s + s)))
        return i - (lanes::ge<4>(i, s) & s) + (lanes::lt<4>(i, zero) & s);
      break;
    case rhi::AddressMode::MirroredRepeat: {
      const I4 period = s + s;
      if (all4(lanes::ge<4>(i, -period) & lanes::lt<4>(i, period))) {
        const I4 r = i + (lanes::lt<4>(i, zero) & period);
        return lanes::select<4>(lanes::lt<4>(r, s), r, period - 1 - r);
      }
      break;
    }
    case rhi::AddressMode::ClampToEdge:
    default: return lanes::select<4>(lanes::lt<4>(i, zero), zero, lanes::select<4>(lanes::ge<4>(i, s), s - 1, i));
  }
  return I4{wrap(i[0], size, mode), wrap(i[1], size, mode), wrap(i[2], size, mode), wrap(i[3], size, mode)};
}

// glm::unpackHalf1x16 (glm/detail/type_half.inl toFloat32) per lane: sign, exponent and
// mantissa moved to float's positions; exponent 31 -> infinity or NaN with the mantissa kept;
// exponent 0 -> +-0 or a denormal, whose value m * 2^-24 float holds exactly (toFloat32's
// renormalisation gives the same bits).
SQUALL_GATHER F4 halfToFloat4(U4 h) {
  const U4 sign = (h >> 15) << 31, e = (h >> 10) & 31u, m = h & 0x3ffu;
  const U4 normal = sign | ((e + 112u) << 23) | (m << 13);
  const U4 special = sign | 0x7f800000u | (m << 13);
  const U4 denormal = sign | (U4)lanes::asInt<4>(__builtin_convertvector((I4)m, F4) * 5.9604644775390625e-8f);
  U4 r = lanes::select<4>(lanes::eq<4>(e, U4{} + 31u), special, normal);
  return (F4)lanes::select<4>(lanes::eq<4>(e, U4{}), denormal, r);
}

template <class T>
SQUALL_GATHER T readAt(const std::byte* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// The texels at p[0..3] (one per lane) decoded as the format's decoder (texel_decode.h loadAs)
// decodes each: RGBA8 UNORM, R32F/D32F, RGBA16F and RGBA32F lane-wide, other formats through
// their decoder lane by lane.
template <class Load>
SQUALL_GATHER void fetch4(const Load& load, const std::byte* const (&p)[4], F4 (&c)[4]) {
  using rhi::Format;
  if constexpr (std::is_same_v<Load, Decode<Format::RGBA8Unorm>>) {
    const U4 v{readAt<uint32_t>(p[0]), readAt<uint32_t>(p[1]), readAt<uint32_t>(p[2]), readAt<uint32_t>(p[3])};
    // unorm8Table: float(i) / 255.0f (the same division, correctly rounded, the same bits).
    for (int ch = 0; ch < 4; ++ch)
      c[ch] = __builtin_convertvector((I4)((v >> (8 * ch)) & 0xffu), F4) / 255.0f;
  } else if constexpr (std::is_same_v<Load, Decode<Format::R32F>> || std::is_same_v<Load, Decode<Format::D32F>>) {
    c[0] = F4{readAt<float>(p[0]), readAt<float>(p[1]), readAt<float>(p[2]), readAt<float>(p[3])};
    c[1] = c[2] = F4{};
    c[3] = splat4(1.0f);
  } else if constexpr (std::is_same_v<Load, Decode<Format::RGBA32F>>) {
    for (int ch = 0; ch < 4; ++ch)
      c[ch] = F4{readAt<float>(p[0] + 4 * ch), readAt<float>(p[1] + 4 * ch), readAt<float>(p[2] + 4 * ch),
                 readAt<float>(p[3] + 4 * ch)};
  } else if constexpr (std::is_same_v<Load, Decode<Format::RGBA16F>>) {
    for (int ch = 0; ch < 4; ++ch)
      c[ch] = halfToFloat4(U4{readAt<uint16_t>(p[0] + 2 * ch), readAt<uint16_t>(p[1] + 2 * ch),
                              readAt<uint16_t>(p[2] + 2 * ch), readAt<uint16_t>(p[3] + 2 * ch)});
  } else {
    const glm::vec4 v[4] = {load(p[0]), load(p[1]), load(p[2]), load(p[3])};
    for (int ch = 0; ch < 4; ++ch) c[ch] = F4{v[0][ch], v[1][ch], v[2][ch], v[3][ch]};
  }
}

// glm::mix(x, y, a) for vec4 and a float (compute_mix: x * (1 - a) + y * a), a per lane.
SQUALL_GATHER void mix4(const F4 (&x)[4], const F4 (&y)[4], F4 a, F4 (&r)[4]) {
  for (int ch = 0; ch < 4; ++ch) r[ch] = x[ch] * (1.0f - a) + y[ch] * a;
}

// Lookup::level for a 2D (or 2D array) texture at mip m, for lanes k..k+3: coordinates cx, cy
// (lanes outside the mask given 0: in range, their results unused), base[i] the lane's layer's
// first texel of that mip.
template <class Load>
SQUALL_GATHER void level4(const Load& load, const TextureData& t, const rhi::SamplerDesc& s, uint32_t m, bool linear,
                          F4 cx, F4 cy, const std::byte* const (&base)[4], F4 (&r)[4]) {
  const int w = int(t.mipWidth(m)), h = int(t.mipHeight(m));
  const size_t tb = t.texelBytes;
  auto addresses = [&](I4 x, I4 y, const std::byte* (&p)[4]) {
    // TextureData::texel: ((layer * height + y) * width + x) * texelBytes, the layer's part in base
    for (int k = 0; k < 4; ++k) p[k] = base[k] + (size_t(uint32_t(y[k])) * uint32_t(w) + uint32_t(x[k])) * tb;
  };
  if (!linear) {
    const I4 x = wrap4(toInt4(floor4(cx * float(w))), w, s.addressU);
    const I4 y = wrap4(toInt4(floor4(cy * float(h))), h, s.addressV);
    const std::byte* p[4];
    addresses(x, y, p);
    fetch4(load, p, r);
    return;
  }
  const F4 u = cx * float(w) - 0.5f, v = cy * float(h) - 0.5f;
  const F4 fu = floor4(u), fv = floor4(v);
  const F4 au = u - fu, av = v - fv;
  const I4 iu = toInt4(fu), iv = toInt4(fv);
  const I4 x0 = wrap4(iu, w, s.addressU), x1 = wrap4(iu + 1, w, s.addressU);
  const I4 y0 = wrap4(iv, h, s.addressV), y1 = wrap4(iv + 1, h, s.addressV);
  const std::byte *p00[4], *p01[4], *p10[4], *p11[4];
  addresses(x0, y0, p00);
  addresses(x1, y0, p01);
  addresses(x0, y1, p10);
  addresses(x1, y1, p11);
  F4 t00[4], t01[4], t10[4], t11[4], a[4], bb[4];
  fetch4(load, p00, t00);
  fetch4(load, p01, t01);
  fetch4(load, p10, t10);
  fetch4(load, p11, t11);
  mix4(t00, t01, au, a);
  mix4(t10, t11, au, bb);
  mix4(a, bb, av, r);
}
// The level (or two) Lookup::sample selects for a lod: its code, unchanged.
struct Level {
  uint32_t m0 = 0, m1 = 0;  // mips of the texture (the view's base added)
  float f = 0.0f;           // the blend weight of m1 where two
  bool two = false, linear = false;
};
SQUALL_GATHER Level selectLevel(const TextureBinding& b, float lod) {
  const auto& s = b.sampler;
  Level lv;
  // LOD: clamped to the sampler's range, then to the view's levels.
  const float maxLevel = float(b.mipCount - 1);
  float l = glm::clamp(lod, s.minLod, s.maxLod);
  const bool magnify = l <= 0.0f;
  lv.linear = (magnify ? s.magFilter : s.minFilter) == rhi::Filter::Linear;
  l = glm::clamp(l, 0.0f, maxLevel);
  if (s.mipFilter == rhi::Filter::Nearest || b.mipCount == 1) {
    // Vulkan: level = ceil(lod + 0.5) - 1 for nearest mip selection.
    lv.m0 = b.baseMip + uint32_t(glm::clamp(std::ceil(l + 0.5f) - 1.0f, 0.0f, maxLevel));
  } else {
    const uint32_t l0 = uint32_t(std::floor(l));
    const uint32_t l1 = l0 + 1 <= uint32_t(maxLevel) ? l0 + 1 : l0;
    lv.f = l - float(l0);
    lv.two = !(lv.f == 0.0f || l1 == l0);
    lv.m0 = b.baseMip + l0;
    lv.m1 = b.baseMip + l1;
  }
  return lv;
}
// Lookup::sample's layer of a 2D array: floor(z + 0.5) clamped to the view's layers.
SQUALL_GATHER uint32_t arrayLayer(const TextureBinding& b, float z) {
  const float l = std::floor(z + 0.5f);
  return b.baseLayer + uint32_t(glm::clamp(l, 0.0f, float(b.layerCount - 1)));
}
// A 2D (or 2D-array) lookup for four lanes at the level(s) lv: Lookup::sample's 2D case (level4
// at m0, then glm::mix with level4 at m1 where two).
template <class Load>
SQUALL_GATHER_INLINE void sample2D4(const Load& load, const TextureData& t, const rhi::SamplerDesc& s, const Level& lv,
                                    F4 cx, F4 cy, const std::byte* const (&base0)[4],
                                    const std::byte* const (&base1)[4], F4 (&r)[4]) {
  level4(load, t, s, lv.m0, lv.linear, cx, cy, base0, r);
  if (!lv.two) return;
  F4 a[4] = {r[0], r[1], r[2], r[3]}, r1[4];
  level4(load, t, s, lv.m1, lv.linear, cx, cy, base1, r1);
  mix4(a, r1, splat4(lv.f), r);  // glm::mix(level(m0), level(m1), f)
}
#undef SQUALL_GATHER
#undef SQUALL_GATHER_INLINE

}  // namespace gather

// A NaN result as one NaN, 0x7fc00000 (the quiet NaN, positive, payload 0), in sampleFloat and
// its lanes alike. The values are the same bits in both but for NaN: which NaN an IEEE operation
// with two NaN operands returns (its sign and payload) is the first operand's on x86, and the
// compiler orders the operands of a commutative + or * as it likes, differently in GLM's scalar
// code and in the lane vectors (NaN coordinates give NaN weights and texels in each of a
// blend's terms). Vulkan leaves a NaN's bits open; squall keeps them the same in every path.
inline float canonicalNan(float v) { return v != v ? std::bit_cast<float>(0x7fc00000u) : v; }

glm::vec4 sampleFloat(const TextureBinding& b, glm::vec3 coord, float lod, bool cube) {
  const glm::vec4 v = withDecoder(b.texture->format, [&](auto load) {
    return Lookup<decltype(load)>{b, *b.texture, false, 0.0f, load}.sample(coord, lod, cube);
  });
  return {canonicalNan(v.x), canonicalNan(v.y), canonicalNan(v.z), canonicalNan(v.w)};
}

// sampleFloat for the lanes of a lane-wide invocation batch (lanes.h): the decoder chosen once,
// the level once (the lod is uniform), then 2D and 2D-array lookups four lanes at a time
// (gather::sample2D4: Lookup::sample's and Lookup::level's operations per lane, in their
// order), other textures each lane through Lookup::sample; NaN results as sampleFloat gives
// them (canonicalNan). Each lane gets sampleFloat's bits. out: n x components, component-major (out[c * n + i]); lanes outside
// the mask get 0 (the 2D path) or are left as they were.
void sampleFloatLanes(const TextureBinding& b, const float* x, const float* y, const float* z, float lod,
                      const int32_t* mask, int n, float* out) {
  withDecoder(b.texture->format, [&](auto load) {
    const TextureData& t = *b.texture;
    const bool is2d = t.type == rhi::TextureType::Tex2D, isArray = t.type == rhi::TextureType::Tex2DArray;
    if ((is2d || isArray) && n % 4 == 0 && n <= 16) {
      using gather::F4;
      using gather::I4;
      const gather::Level lv = gather::selectLevel(b, lod);
      for (int k = 0; k < n; k += 4) {
        I4 mk;
        F4 cx, cy;
        std::memcpy(&mk, mask + k, sizeof mk);
        F4 r[4] = {};
        if (lanes::any<4>(mk)) {
          std::memcpy(&cx, x + k, sizeof cx);
          std::memcpy(&cy, y + k, sizeof cy);
          // lanes outside the mask at 0 (in range; their results dropped below)
          cx = lanes::select<4>(mk, cx, F4{});
          cy = lanes::select<4>(mk, cy, F4{});
          const std::byte *base0[4], *base1[4];
          for (int i = 0; i < 4; ++i) {
            const uint32_t layer = isArray && mask[k + i] ? gather::arrayLayer(b, z[k + i]) : b.baseLayer;
            base0[i] = t.texel(lv.m0, layer, 0, 0);
            base1[i] = lv.two ? t.texel(lv.m1, layer, 0, 0) : base0[i];
          }
          gather::sample2D4(load, t, b.sampler, lv, cx, cy, base0, base1, r);
          const F4 nan = lanes::asFloat<4>(I4{} + 0x7fc00000);  // canonicalNan
          for (int c = 0; c < 4; ++c)
            r[c] = lanes::select<4>(mk, lanes::select<4>(lanes::eq<4>(r[c], r[c]), r[c], nan), F4{});
        }
        for (int c = 0; c < 4; ++c) std::memcpy(out + c * n + k, &r[c], sizeof r[c]);
      }
      return 0;
    }
    const Lookup<decltype(load)> lookup{b, t, false, 0.0f, load};
    for (int i = 0; i < n; ++i) {
      if (!mask[i]) continue;
      const glm::vec4 v = lookup.sample(glm::vec3(x[i], y[i], z[i]), lod, false);
      for (int c = 0; c < 4; ++c) out[c * n + i] = canonicalNan(v[c]);
    }
    return 0;
  });
}

// texelFetch on a float 2D sampler for the lanes of a batch (lanes.h texelFetchLanes), the level
// uniform: images.h texelFetch's bounds test per lane, in-range lanes' texels decoded by the
// format's decoder (loadTexelFloat's, texel_decode.h loadAs) lane-wide; lanes out of range are
// left to the caller (set in `outside`), which fetches them through texelFetch itself so that
// each is reported naming its invocation. out[c * n + i]; 0 outside the mask and out of range.
void texelFetchLanes(const TextureBinding& b, const int32_t* x, const int32_t* y, int32_t lod, const int32_t* mask,
                     int n, float* out, int32_t* outside) {
  withDecoder(b.texture->format, [&](auto load) {
    const TextureData& t = *b.texture;
    const bool level = lod >= 0 && uint32_t(lod) < b.mipCount;
    const uint32_t m = b.baseMip + uint32_t(lod);
    const int32_t w = level ? int32_t(t.mipWidth(m)) : 0, h = level ? int32_t(t.mipHeight(m)) : 0;
    for (int k = 0; k < n; k += 4) {
      using gather::F4;
      using gather::I4;
      I4 mk, xs, ys;
      std::memcpy(&mk, mask + k, sizeof mk);
      std::memcpy(&xs, x + k, sizeof xs);
      std::memcpy(&ys, y + k, sizeof ys);
      // texelFetch: c.x < 0 || c.y < 0 || c.x >= width || c.y >= height (and the level) fail
      const I4 in = lanes::ge<4>(xs, I4{}) & lanes::ge<4>(ys, I4{}) & lanes::lt<4>(xs, I4{} + w) &
                    lanes::lt<4>(ys, I4{} + h);
      const I4 fetch = mk & in;
      const I4 out4 = mk & ~in;
      std::memcpy(outside + k, &out4, sizeof out4);
      F4 r[4] = {};
      if (lanes::any<4>(fetch)) {
        const std::byte* p[4];
        const std::byte* base = level ? t.texel(m, b.baseLayer, 0, 0) : nullptr;
        for (int i = 0; i < 4; ++i)  // TextureData::texel(m, baseLayer, x, y); lanes not fetched read texel 0
          p[i] = base + (fetch[i] ? (size_t(uint32_t(ys[i])) * uint32_t(w) + uint32_t(xs[i])) * t.texelBytes : 0);
        gather::fetch4(load, p, r);
        for (int c = 0; c < 4; ++c) r[c] = lanes::select<4>(fetch, r[c], F4{});
      }
      for (int c = 0; c < 4; ++c) std::memcpy(out + c * n + k, &r[c], sizeof r[c]);
    }
    return 0;
  });
}

float sampleCompare(const TextureBinding& b, glm::vec3 coord, float ref, float lod, bool cube) {
  // D16/D32F references are clamped to [0, 1] (Vulkan: for unorm formats; D32F too in GL).
  if (b.texture->format == rhi::Format::D16Unorm) ref = glm::clamp(ref, 0.0f, 1.0f);
  return withDecoder(b.texture->format, [&](auto load) {
    return Lookup<decltype(load)>{b, *b.texture, true, ref, load}.sample(coord, lod, cube).x;
  });
}

std::byte* imageTexel(const TextureBinding& b, glm::ivec3 c, const char* op) {
  const TextureData& t = *b.texture;
  const uint32_t m = b.baseMip;
  const bool layered = t.type != rhi::TextureType::Tex2D;
  const uint32_t layers = t.type == rhi::TextureType::Tex3D ? t.mipDepth(m) : b.layerCount;
  if (c.x < 0 || c.y < 0 || uint32_t(c.x) >= t.mipWidth(m) || uint32_t(c.y) >= t.mipHeight(m) ||
      (layered && (c.z < 0 || uint32_t(c.z) >= layers))) {
    reportOutOfBounds((std::string(op) + " (x + y * width + layer * width * height)").c_str(), b.texture,
                      size_t(c.x) + size_t(c.y) * t.mipWidth(m) + size_t(c.z) * t.mipWidth(m) * t.mipHeight(m),
                      size_t(t.mipWidth(m)) * t.mipHeight(m) * (layered ? layers : 1));
    return nullptr;
  }
  const uint32_t layer = t.type == rhi::TextureType::Tex3D ? uint32_t(c.z) : b.baseLayer + (layered ? uint32_t(c.z) : 0);
  return t.texel(m, layer, uint32_t(c.x), uint32_t(c.y));
}

}  // namespace squall::cpu::detail
