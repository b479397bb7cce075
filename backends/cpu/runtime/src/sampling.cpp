// Filtering as Vulkan specifies it: texel-space coordinates u = s * size - 0.5 for linear
// filtering, floor(s * size) for nearest; address modes per axis; mip selection by LOD clamped
// to the sampler's range and the binding's mips; depth compare before filtering.
#include "texel_decode.h"

#include <cmath>
#include <string>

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

glm::vec4 sampleFloat(const TextureBinding& b, glm::vec3 coord, float lod, bool cube) {
  return withDecoder(b.texture->format, [&](auto load) {
    return Lookup<decltype(load)>{b, *b.texture, false, 0.0f, load}.sample(coord, lod, cube);
  });
}

// sampleFloat for the lanes of a lane-wide invocation batch (lanes.h): the decoder chosen once,
// then each lane of the mask as sampleFloat samples it (the same operations in the same order,
// so each lane gets sampleFloat's bits). out: n x components, component-major (out[c * n + i]);
// lanes outside the mask get 0 (the fast path) or are left as they were.
void sampleFloatLanes(const TextureBinding& b, const float* x, const float* y, const float* z, float lod,
                      const int32_t* mask, int n, float* out) {
  withDecoder(b.texture->format, [&](auto load) {
    const Lookup<decltype(load)> lookup{b, *b.texture, false, 0.0f, load};
    const TextureData& t = *b.texture;
    const auto& s = b.sampler;
    if (t.type == rhi::TextureType::Tex2D && n <= 16) {
      // The level and filter Lookup::sample selects, once for the batch (the lod is uniform):
      // its code, unchanged but for the blend between two levels, which takes the general path.
      const float maxLevel = float(b.mipCount - 1);
      float l = glm::clamp(lod, s.minLod, s.maxLod);
      const bool magnify = l <= 0.0f;
      const bool linear = (magnify ? s.magFilter : s.minFilter) == rhi::Filter::Linear;
      l = glm::clamp(l, 0.0f, maxLevel);
      int64_t mip = -1;
      if (s.mipFilter == rhi::Filter::Nearest || b.mipCount == 1) {
        mip = b.baseMip + uint32_t(glm::clamp(std::ceil(l + 0.5f) - 1.0f, 0.0f, maxLevel));
      } else {
        const uint32_t m0 = uint32_t(std::floor(l));
        const uint32_t m1 = m0 + 1 <= uint32_t(maxLevel) ? m0 + 1 : m0;
        if (l - float(m0) == 0.0f || m1 == m0) mip = b.baseMip + m0;
      }
      if (mip >= 0 && linear) {
        // Lookup::level's bilinear case, lane by lane for the addresses and texels, then its
        // three glm::mix (x * (1 - a) + y * a per component) over the lanes at once.
        const uint32_t m = uint32_t(mip);
        const int w = int(t.mipWidth(m)), h = int(t.mipHeight(m));
        alignas(64) float q[4][4][16] = {}, au[16] = {}, av[16] = {};
        for (int i = 0; i < n; ++i) {
          if (!mask[i]) continue;
          const float u = x[i] * float(w) - 0.5f, v = y[i] * float(h) - 0.5f;
          const float fu = std::floor(u), fv = std::floor(v);
          au[i] = u - fu;
          av[i] = v - fv;
          const int x0 = wrap(int(fu), w, s.addressU), x1 = wrap(int(fu) + 1, w, s.addressU);
          const int y0 = wrap(int(fv), h, s.addressV), y1 = wrap(int(fv) + 1, h, s.addressV);
          const std::byte* r0 = t.texel(m, b.baseLayer, 0, uint32_t(y0));
          const std::byte* r1 = t.texel(m, b.baseLayer, 0, uint32_t(y1));
          const size_t c0 = size_t(x0) * t.texelBytes, c1 = size_t(x1) * t.texelBytes;
          // the decoder itself: Lookup::fetch's, without its depth compare (this lookup has none)
          const glm::vec4 t00 = lookup.load(r0 + c0), t01 = lookup.load(r0 + c1);
          const glm::vec4 t10 = lookup.load(r1 + c0), t11 = lookup.load(r1 + c1);
          for (int c = 0; c < 4; ++c) {
            q[0][c][i] = t00[c];
            q[1][c][i] = t01[c];
            q[2][c][i] = t10[c];
            q[3][c][i] = t11[c];
          }
        }
        for (int c = 0; c < 4; ++c)
          for (int i = 0; i < n; ++i) {
            const float a = q[0][c][i] * (1.0f - au[i]) + q[1][c][i] * au[i];
            const float bb = q[2][c][i] * (1.0f - au[i]) + q[3][c][i] * au[i];
            out[c * n + i] = a * (1.0f - av[i]) + bb * av[i];
          }
        return 0;
      }
    }
    for (int i = 0; i < n; ++i) {
      if (!mask[i]) continue;
      const glm::vec4 v = lookup.sample(glm::vec3(x[i], y[i], z[i]), lod, false);
      for (int c = 0; c < 4; ++c) out[c * n + i] = v[c];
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
