// The per-sample operations stage. Takes a covered sample that survived its fragment shader
// (its position, its depth, the shader's outputs) and gives the framebuffer's new values: the
// depth test and write (Vulkan spec, "Depth Test"), then per colour target the conversion to
// the target's range, blending and the colour write mask (Vulkan spec, "The Framebuffer").
// What each target does was resolved with the pipeline; a draw only binds the textures.
#include <algorithm>
#include <cstring>

#include "raster/raster.h"

#include <squall/cpu/fastmath.h>

namespace squall::backends::cpu::raster {

namespace {

bool compare(rhi::CompareOp op, float a, float b) {
  switch (op) {
    case rhi::CompareOp::Never:
      return false;
    case rhi::CompareOp::Less:
      return a < b;
    case rhi::CompareOp::Equal:
      return a == b;
    case rhi::CompareOp::LessEqual:
      return a <= b;
    case rhi::CompareOp::Greater:
      return a > b;
    case rhi::CompareOp::NotEqual:
      return a != b;
    case rhi::CompareOp::GreaterEqual:
      return a >= b;
    case rhi::CompareOp::Always:
      return true;
  }
  return false;
}

// Vulkan spec, "Blend Factors" (s: source, d: destination).
glm::vec4 factor(rhi::BlendFactor f, const glm::vec4& s, const glm::vec4& d) {
  switch (f) {
    case rhi::BlendFactor::Zero:
      return glm::vec4(0);
    case rhi::BlendFactor::One:
      return glm::vec4(1);
    case rhi::BlendFactor::SrcColor:
      return s;
    case rhi::BlendFactor::OneMinusSrcColor:
      return glm::vec4(1) - s;
    case rhi::BlendFactor::DstColor:
      return d;
    case rhi::BlendFactor::OneMinusDstColor:
      return glm::vec4(1) - d;
    case rhi::BlendFactor::SrcAlpha:
      return glm::vec4(s.a);
    case rhi::BlendFactor::OneMinusSrcAlpha:
      return glm::vec4(1 - s.a);
    case rhi::BlendFactor::DstAlpha:
      return glm::vec4(d.a);
    case rhi::BlendFactor::OneMinusDstAlpha:
      return glm::vec4(1 - d.a);
  }
  return glm::vec4(0);
}

// Vulkan spec, "Blend Operations" (Min and Max take no factors).
glm::vec4 blendOp(rhi::BlendOp op, const glm::vec4& s, const glm::vec4& sf, const glm::vec4& d, const glm::vec4& df) {
  switch (op) {
    case rhi::BlendOp::Add:
      return s * sf + d * df;
    case rhi::BlendOp::Subtract:
      return s * sf - d * df;
    case rhi::BlendOp::ReverseSubtract:
      return d * df - s * sf;
    case rhi::BlendOp::Min:
      return glm::min(s, d);
    case rhi::BlendOp::Max:
      return glm::max(s, d);
  }
  return s;
}

}  // namespace

SampleOps::SampleOps(const Draw& d) : d_(d) {
  // The rhi has checked that the pass's attachments have the pipeline's formats, which the
  // operations were resolved for; a texture of another format here would be written wrongly.
  auto mismatch = [&](const std::string& what) {
    return Error("cpu backend: pipeline '" + d.pipeline.name + "': " + what + " has not the pipeline's format");
  };
  if (d.state.depth && d.state.depthFormat != d.resolved.depth.format) throw mismatch("the depth target");
  for (const TargetOp& op : d.resolved.targets) {
    if (op.location >= d.state.colors.size() || !d.state.colors[op.location].texture) continue;
    const DrawState::Target& target = d.state.colors[op.location];
    if (target.texture->data.format != op.format) throw mismatch("colour target " + std::to_string(op.location));
    targets_.push_back({&op, &target});
  }
  lanesWritable_ = targets_.size() <= 1 && (!d.state.depth || d.state.depthFormat == rhi::Format::D32F);
  if (!targets_.empty()) {
    const TargetOp& t = *targets_[0].op;
    lanesWritable_ = lanesWritable_ && t.format == rhi::Format::RGBA8Unorm && !t.integer && !t.readsDestination &&
                     t.bytes <= 16 && t.bytes % 4 == 0;
  }
}

void SampleOps::writeLanes(int n, const int32_t* x, const int32_t* y, const float* z, const float* const (&colour)[4],
                           const int32_t* write) const {
  using F4 = squall::cpu::lanes::F32<4>;
  using I4 = squall::cpu::lanes::I32<4>;
  namespace L = squall::cpu::lanes;
  const DrawState& s = d_.state;
  const rhi::DepthState& state = d_.pipeline.desc.depth;
  const float zlo = std::min(d_.zmin, d_.zmax), zhi = std::max(d_.zmin, d_.zmax);
  const BoundTarget* bound = targets_.empty() ? nullptr : &targets_[0];
  // glm::clamp(x, lo, hi) = min(max(x, lo), hi), glm's max (x < y ? y : x) and min (y < x ? y : x)
  const auto clamp = [](F4 v, F4 lo, F4 hi) {
    v = L::select<4>(L::lt<4>(v, lo), lo, v);
    return L::select<4>(L::lt<4>(hi, v), hi, v);
  };
  for (int k = 0; k < n; k += 4) {
    I4 m;
    std::memcpy(&m, write + k, sizeof m);
    if (!L::any<4>(m)) continue;
    if (s.depth) {
      // write()'s depth test and write, per lane: the clamp to the depth range, D32F's load
      // (a float) and store (TargetOp load / storeTexelFloat's D32F case).
      F4 zz;
      std::memcpy(&zz, z + k, sizeof zz);
      zz = clamp(zz, F4{} + zlo, F4{} + zhi);
      std::byte* dp[4] = {};
      F4 stored{};
      for (int i = 0; i < 4; ++i)
        if (m[i]) {
          dp[i] = s.depth->data.texel(s.depthMip, s.depthLayer, uint32_t(x[k + i]), uint32_t(y[k + i]));
          std::memcpy(&stored[i], dp[i], 4);
        }
      if (state.test) {
        I4 pass;
        switch (state.compare) {  // compare(op, z, stored)
          case rhi::CompareOp::Never: pass = I4{}; break;
          case rhi::CompareOp::Less: pass = L::lt<4>(zz, stored); break;
          case rhi::CompareOp::Equal: pass = L::eq<4>(zz, stored); break;
          case rhi::CompareOp::LessEqual: pass = L::le<4>(zz, stored); break;
          case rhi::CompareOp::Greater: pass = L::gt<4>(zz, stored); break;
          case rhi::CompareOp::NotEqual: pass = L::ne<4>(zz, stored); break;
          case rhi::CompareOp::GreaterEqual: pass = L::ge<4>(zz, stored); break;
          case rhi::CompareOp::Always:
          default: pass = I4{} - 1; break;
        }
        m &= pass;
      }
      if (state.write)
        for (int i = 0; i < 4; ++i)
          if (m[i]) std::memcpy(dp[i], &zz[i], 4);
    }
    if (!bound || !L::any<4>(m)) continue;
    // write()'s colour: the output's components over (0, 0, 0, 1), clamped to [0, 1] (a unorm
    // target), then storeTexelFloat's RGBA8 UNORM encoding: uint8_t(lrint(clamp(v, 0, 1) *
    // 255)) per channel (the clamp again: the same value), lrint rounding to nearest even as
    // the float's own rounding does when 1.5 * 2^23 is added and taken away (exact for |v| <
    // 2^22); NaN (kept by glm's clamp) to 0, as lrint's integer indefinite gives in the low byte.
    const TargetOp& t = *bound->op;
    const DrawState::Target& target = *bound->target;
    const F4 zero{}, one = F4{} + 1.0f;
    uint32_t packed[4] = {};
    I4 texel{};
    for (int c = 0; c < 4; ++c) {
      F4 v = c < 3 ? zero : one;
      if (uint32_t(c) < t.bytes / 4) std::memcpy(&v, colour[c] + k, sizeof v);
      if (t.clampUnorm) v = clamp(v, zero, one);
      v = clamp(v, zero, one) * 255.0f;
      v = (v + 12582912.0f) - 12582912.0f;
      const I4 i = __builtin_convertvector(L::select<4>(L::eq<4>(v, v), v, zero), I4);
      texel |= (i & 0xff) << (8 * c);
    }
    std::memcpy(packed, &texel, sizeof packed);
    for (int i = 0; i < 4; ++i)
      if (m[i])
        std::memcpy(target.texture->data.texel(target.mip, target.layer, uint32_t(x[k + i]), uint32_t(y[k + i])),
                    &packed[i], 4);
  }
}

void SampleOps::write(int32_t x, int32_t y, float z, const std::byte* fragment) const {
  const DrawState& s = d_.state;
  if (s.depth) {
    const DepthOp& depth = d_.resolved.depth;
    const rhi::DepthState& state = d_.pipeline.desc.depth;
    // Clamped to the viewport's depth range before the test, as Vulkan's depth test does with
    // depth clamping on (Vulkan spec, "Depth Test").
    z = glm::clamp(z, std::min(d_.zmin, d_.zmax), std::max(d_.zmin, d_.zmax));
    std::byte* dp = s.depth->data.texel(s.depthMip, s.depthLayer, uint32_t(x), uint32_t(y));
    const float stored = depth.load(dp).x;
    if (state.test && !compare(state.compare, z, stored)) return;
    if (state.write) squall::cpu::storeTexelFloat(depth.format, dp, glm::vec4(z));
  }
  if (!fragment) return;
  for (const BoundTarget& bound : targets_) {
    const TargetOp& t = *bound.op;
    const DrawState::Target& target = *bound.target;
    std::byte* cp = target.texture->data.texel(target.mip, target.layer, uint32_t(x), uint32_t(y));
    const rhi::BlendState& state = t.blend;
    if (t.integer) {
      glm::uvec4 v(0, 0, 0, 1);
      std::memcpy(static_cast<void*>(&v), fragment + t.source, t.bytes);
      if (t.readsDestination) {
        const glm::uvec4 dst = squall::cpu::loadTexelUint(t.format, cp);
        for (int c = 0; c < 4; ++c)
          if (!(state.writeMask & (1u << c))) v[c] = dst[c];
      }
      squall::cpu::storeTexelUint(t.format, cp, v);
      continue;
    }
    glm::vec4 sc(0, 0, 0, 1);
    std::memcpy(static_cast<void*>(&sc), fragment + t.source, t.bytes);
    // Fixed-point targets take the source clamped to their range (Vulkan spec, "Blending":
    // unorm to [0, 1], snorm to [-1, 1]), blended or not.
    if (t.clampUnorm) sc = glm::clamp(sc, 0.0f, 1.0f);
    if (t.clampSnorm) sc = glm::clamp(sc, -1.0f, 1.0f);
    glm::vec4 r = sc;
    if (t.readsDestination) {
      const glm::vec4 dst = t.load(cp);
      if (state.enabled) {
        const glm::vec4 sf(factor(state.srcColor, sc, dst)), df(factor(state.dstColor, sc, dst));
        const glm::vec4 sfa(factor(state.srcAlpha, sc, dst)), dfa(factor(state.dstAlpha, sc, dst));
        const glm::vec4 rc = blendOp(state.colorOp, sc, sf, dst, df);
        const glm::vec4 ra = blendOp(state.alphaOp, sc, sfa, dst, dfa);
        r = glm::vec4(glm::vec3(rc), ra.a);
      }
      for (int c = 0; c < 4; ++c)
        if (!(state.writeMask & (1u << c))) r[c] = dst[c];
    }
    squall::cpu::storeTexelFloat(t.format, cp, r);
  }
}

}  // namespace squall::backends::cpu::raster
