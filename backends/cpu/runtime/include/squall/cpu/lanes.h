// squall CPU backend — what lane-wide translated shaders call (the translator's lane emitter,
// backends/cpu/translate/lanes.cpp, writes code against this header).
//
// A lane-wide shader runs N invocations (8 or 16) at once: a value that differs between them
// ("varying") is a GCC vector of N lanes (fastmath.h's F32<N>, I32<N>, U32<N>; a varying bool is
// a lane mask, all ones or zero per lane, as vector comparisons give), a value the same for all
// of them ("uniform") a plain scalar. Ops<N> holds the operations the emitter writes, each one
// computing per lane exactly what the scalar translation computes for one invocation: the same
// IEEE operations in the same order as GLM's and the runtime's (sources beside each), so that a
// lane-wide run gives the scalar run's bits.
#pragma once

#include <squall/cpu/execution.h>
#include <squall/cpu/fastmath.h>
#include <squall/cpu/shader.h>

#include <bit>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"
#define SQUALL_LANE_OP static inline __attribute__((always_inline))

namespace squall::cpu::detail {
// sampleFloat over the lanes of a mask (sampling.cpp): the decoder chosen once per call; each
// lane sampled by sampleFloat's own code. out[c * n + i]: component c of lane i.
void sampleFloatLanes(const TextureBinding& b, const float* x, const float* y, const float* z, float lod,
                      const int32_t* mask, int n, float* out);
// texelFetch on a float 2D sampler over the lanes of a mask at a uniform level: in-range lanes
// decoded to out[c * n + i]; lanes out of range (or at a level outside the view) set in
// `outside`, for the caller to fetch through glsl::texelFetch (which reports them).
void texelFetchLanes(const TextureBinding& b, const int32_t* x, const int32_t* y, int32_t lod, const int32_t* mask,
                     int n, float* out, int32_t* outside);
}  // namespace squall::cpu::detail

namespace squall::cpu::lanes {

template <int N>
struct Ops {
  using F = F32<N>;
  using I = I32<N>;
  using U = U32<N>;
  using M = I32<N>;  // a lane mask

  // -- uniform -> varying (broadcast), and reinterpretation between the integer kinds --------
  SQUALL_LANE_OP F bcF(float x) { return splat<N>(x); }
  SQUALL_LANE_OP F bcF(F x) { return x; }
  SQUALL_LANE_OP I bcI(int32_t x) { return I{} + x; }
  SQUALL_LANE_OP I bcI(uint32_t x) { return I{} + int32_t(x); }
  SQUALL_LANE_OP I bcI(I x) { return x; }
  SQUALL_LANE_OP I bcI(U x) { return (I)x; }
  SQUALL_LANE_OP U bcU(uint32_t x) { return U{} + x; }
  SQUALL_LANE_OP U bcU(int32_t x) { return U{} + uint32_t(x); }
  SQUALL_LANE_OP U bcU(U x) { return x; }
  SQUALL_LANE_OP U bcU(I x) { return (U)x; }
  SQUALL_LANE_OP M bm(bool b) { return M{} - int32_t(b); }  // true -> all ones
  SQUALL_LANE_OP M bm(M m) { return m; }

  // -- lanes --------------------------------------------------------------------------------
  SQUALL_LANE_OP M first(uint32_t count) {  // lanes [0, count)
    M m;
    for (int i = 0; i < N; ++i) m[i] = uint32_t(i) < count ? -1 : 0;
    return m;
  }
  SQUALL_LANE_OP bool any(M m) { return lanes::any<N>(m); }
  SQUALL_LANE_OP int firstLane(M m) {
    for (int i = 0; i < N; ++i)
      if (m[i]) return i;
    return 0;
  }
  SQUALL_LANE_OP float at(float x, int) { return x; }
  SQUALL_LANE_OP int32_t at(int32_t x, int) { return x; }
  SQUALL_LANE_OP uint32_t at(uint32_t x, int) { return x; }
  SQUALL_LANE_OP float at(F x, int l) { return x[l]; }
  SQUALL_LANE_OP int32_t at(I x, int l) { return x[l]; }
  SQUALL_LANE_OP uint32_t at(U x, int l) { return x[l]; }
  SQUALL_LANE_OP bool atB(bool x, int) { return x; }
  SQUALL_LANE_OP bool atB(M x, int l) { return x[l] != 0; }

  // c ? a : b per lane (the mask's lanes are all ones or zero), bitwise and in 16-byte pieces
  // where GCC's vector ?: would go lane by lane (fastmath.h compare4).
  template <class T>
  SQUALL_LANE_OP T sel(M c, T a, T b) {
    return lanes::select<N>(c, a, b);
  }
  // Comparisons (the emitter's, and the ones below): fastmath.h's, 4 lanes at a time.
#define SQUALL_LANE_COMPARES(T)                                      \
  SQUALL_LANE_OP M lt(T a, T b) { return lanes::lt<N>(a, b); }       \
  SQUALL_LANE_OP M gt(T a, T b) { return lanes::gt<N>(a, b); }       \
  SQUALL_LANE_OP M le(T a, T b) { return lanes::le<N>(a, b); }       \
  SQUALL_LANE_OP M ge(T a, T b) { return lanes::ge<N>(a, b); }       \
  SQUALL_LANE_OP M eq(T a, T b) { return lanes::eq<N>(a, b); }       \
  SQUALL_LANE_OP M ne(T a, T b) { return lanes::ne<N>(a, b); }
  SQUALL_LANE_COMPARES(F)
  SQUALL_LANE_COMPARES(I)
  SQUALL_LANE_COMPARES(U)
#undef SQUALL_LANE_COMPARES
  // A varying bool's not (a uniform one is C++'s !).
  SQUALL_LANE_OP M lnot(M a) { return ~a; }

  // -- conversions (the scalar translation's C++ casts, lane by lane) ------------------------
  SQUALL_LANE_OP F s2f(I x) { return __builtin_convertvector(x, F); }
  SQUALL_LANE_OP F u2f(U x) {
    F r;
    for (int i = 0; i < N; ++i) r[i] = float(x[i]);  // float(uint32_t): one rounding, as scalar
    return r;
  }
  SQUALL_LANE_OP I f2s(F x) {
    I r;
    for (int i = 0; i < N; ++i) r[i] = int32_t(x[i]);
    return r;
  }
  SQUALL_LANE_OP U f2u(F x) {
    U r;
    for (int i = 0; i < N; ++i) r[i] = uint32_t(x[i]);
    return r;
  }
  SQUALL_LANE_OP F asF(I x) { return (F)x; }
  SQUALL_LANE_OP F asF(U x) { return (F)x; }
  SQUALL_LANE_OP I asI(F x) { return (I)x; }
  SQUALL_LANE_OP U asU(F x) { return (U)x; }

  // -- integer division: per lane; a zero divisor (and INT_MIN / -1) gives 0 instead of
  // trapping, because lanes outside the mask run the division too (SPIR-V: undefined result).
  SQUALL_LANE_OP I sdiv(I a, I b) {
    I r;
    for (int i = 0; i < N; ++i) r[i] = (b[i] == 0 || (a[i] == INT_MIN && b[i] == -1)) ? 0 : a[i] / b[i];
    return r;
  }
  SQUALL_LANE_OP I srem(I a, I b) {
    I r;
    for (int i = 0; i < N; ++i) r[i] = (b[i] == 0 || (a[i] == INT_MIN && b[i] == -1)) ? 0 : a[i] % b[i];
    return r;
  }
  SQUALL_LANE_OP U udiv(U a, U b) {
    U r;
    for (int i = 0; i < N; ++i) r[i] = b[i] == 0 ? 0u : a[i] / b[i];
    return r;
  }
  SQUALL_LANE_OP U umod(U a, U b) {
    U r;
    for (int i = 0; i < N; ++i) r[i] = b[i] == 0 ? 0u : a[i] % b[i];
    return r;
  }
  // Shifts: the count reinterpreted as the shifted value's kind (GCC's vector shifts want both).
  // Shifts by the count's low 5 bits: the same as C++'s (and the scalar translation's) for counts
  // 0-31, the only ones SPIR-V defines; a lane outside the mask may hold any count, and C++ leaves
  // a larger shift (and a negative value shifted left) undefined.
  SQUALL_LANE_OP I shl(I a, I s) { return (I)((U)a << ((U)s & 31u)); }
  SQUALL_LANE_OP U shl(U a, U s) { return a << (s & 31u); }
  SQUALL_LANE_OP I sar(I a, I s) { return a >> (s & 31); }
  SQUALL_LANE_OP U shr(U a, U s) { return a >> (s & 31u); }
  // Signed +, -, * and negation wrapping (SPIR-V's OpIAdd, OpISub, OpIMul, OpSNegate are modulo
  // 2^32): computed unsigned, the same bits as C++'s signed operators wherever those are defined;
  // a lane outside the mask (computed all the same) may overflow, which C++ leaves undefined.
  SQUALL_LANE_OP I iadd(I a, I b) { return (I)((U)a + (U)b); }
  SQUALL_LANE_OP I isub(I a, I b) { return (I)((U)a - (U)b); }
  SQUALL_LANE_OP I imul(I a, I b) { return (I)((U)a * (U)b); }
  SQUALL_LANE_OP I ineg(I a) { return (I)(U{} - (U)a); }

  // -- GLSL.std.450 as GLM computes it (glm/detail/func_common.inl, func_geometric.inl) -------
  SQUALL_LANE_OP F fmax(F x, F y) { return sel(lt(x, y), y, x); }  // glm::max: (x < y) ? y : x
  SQUALL_LANE_OP F fmin(F x, F y) { return sel(lt(y, x), y, x); }  // glm::min: (y < x) ? y : x
  SQUALL_LANE_OP I smax(I x, I y) { return sel(lt(x, y), y, x); }
  SQUALL_LANE_OP I smin(I x, I y) { return sel(lt(y, x), y, x); }
  SQUALL_LANE_OP U umax(U x, U y) { return sel(lt(x, y), y, x); }
  SQUALL_LANE_OP U umin(U x, U y) { return sel(lt(y, x), y, x); }
  // glm::clamp: min(max(x, minVal), maxVal)
  SQUALL_LANE_OP F fclamp(F x, F lo, F hi) { return fmin(fmax(x, lo), hi); }
  SQUALL_LANE_OP I sclamp(I x, I lo, I hi) { return smin(smax(x, lo), hi); }
  SQUALL_LANE_OP U uclamp(U x, U lo, U hi) { return umin(umax(x, lo), hi); }
  // glm::abs for floats (compute_abs<T, true>): x >= 0 ? x : -x (keeps -0's sign, as GLM does)
  SQUALL_LANE_OP F fabs(F x) { return sel(ge(x, F{}), x, -x); }
  SQUALL_LANE_OP I sabs(I x) { return sel(ge(x, I{}), x, ineg(x)); }
  SQUALL_LANE_OP F floor(F x) {
    F r;
    for (int i = 0; i < N; ++i) r[i] = std::floor(x[i]);  // glm::floor is std::floor
    return r;
  }
  SQUALL_LANE_OP F ceil(F x) {
    F r;
    for (int i = 0; i < N; ++i) r[i] = std::ceil(x[i]);
    return r;
  }
  SQUALL_LANE_OP F trunc(F x) {
    F r;
    for (int i = 0; i < N; ++i) r[i] = std::trunc(x[i]);
    return r;
  }
  SQUALL_LANE_OP F fract(F x) { return x - floor(x); }                    // glm: x - floor(x)
  SQUALL_LANE_OP F fmod(F a, F b) { return a - b * floor(a / b); }        // glm::mod (compute_mod)
  SQUALL_LANE_OP F mix(F x, F y, F a) { return x * (1.0f - a) + y * a; }  // compute_mix
  SQUALL_LANE_OP F step(F edge, F x) { return sel(lt(x, edge), splat<N>(0.0f), splat<N>(1.0f)); }
  SQUALL_LANE_OP F smoothstep(F e0, F e1, F x) {  // glm::smoothstep
    const F t = fclamp((x - e0) / (e1 - e0), splat<N>(0.0f), splat<N>(1.0f));
    return t * t * (3.0f - 2.0f * t);
  }
  SQUALL_LANE_OP F sqrt(F x) { return lanes::sqrt<N>(x); }                // correctly rounded, as std::sqrt
  SQUALL_LANE_OP F inversesqrt(F x) { return 1.0f / lanes::sqrt<N>(x); }  // glm: 1 / sqrt(x)
  SQUALL_LANE_OP F sin(F x) {
    F s, c;
    lanes::sinCos<N>(x, s, c);
    return s;
  }
  SQUALL_LANE_OP F cos(F x) {
    F s, c;
    lanes::sinCos<N>(x, s, c);
    return c;
  }
  SQUALL_LANE_OP F exp(F x) { return lanes::exp<N>(x); }
  SQUALL_LANE_OP F exp2(F x) { return lanes::exp2<N>(x); }
  SQUALL_LANE_OP F log(F x) { return lanes::log<N>(x); }
  SQUALL_LANE_OP F log2(F x) { return lanes::log2<N>(x); }
  SQUALL_LANE_OP F pow(F x, F y) { return lanes::pow<N>(x, y); }
  SQUALL_LANE_OP F atan(F x) { return lanes::atan<N>(x); }
  SQUALL_LANE_OP F atan2(F y, F x) { return lanes::atan2<N>(y, x); }

  // -- derivatives across each 2x2 quad of a fragment batch (lanes 4q..4q+3: top-left,
  // top-right, bottom-left, bottom-right), as FragmentInvocation::dFdx/dFdy compute them
  // (shader.h): dFdx = v[row | 1] - v[row] (row = lane & 2), dFdy = v[2 | col] - v[col] (col =
  // lane & 1); fine and coarse alike, as there. fwidth = abs(dFdx) + abs(dFdy) (glm::abs).
  SQUALL_LANE_OP F dfdx(F v) {
    I hi, lo;
    for (int i = 0; i < N; ++i) {
      hi[i] = (i & ~3) | (i & 2) | 1;
      lo[i] = (i & ~3) | (i & 2);
    }
    return __builtin_shuffle(v, hi) - __builtin_shuffle(v, lo);
  }
  SQUALL_LANE_OP F dfdy(F v) {
    I hi, lo;
    for (int i = 0; i < N; ++i) {
      hi[i] = (i & ~3) | 2 | (i & 1);
      lo[i] = (i & ~3) | (i & 1);
    }
    return __builtin_shuffle(v, hi) - __builtin_shuffle(v, lo);
  }
  SQUALL_LANE_OP F fwidth(F v) { return fabs(dfdx(v)) + fabs(dfdy(v)); }
};

// fwidth of a uniform value: four equal lanes' abs(x - x) + abs(x - x), as the scalar path.
inline float uniformFwidth(float x) {
  const float d = x - x;
  const float a = d >= 0.0f ? d : -d;  // glm::abs
  return a + a;
}

// A batch of N / 4 fragment quads of one primitive in one tile, as the rasterizer's quad loop
// would shade them one after the other (raster/rasterization.cpp): per lane, its built-ins and
// its interpolated inputs (the bits the scalar path's fillInputs gives), in; its outputs,
// gl_FragDepth and whether it discarded, out.
template <int N>
struct FragmentBatch {
  using F = F32<N>;
  using M = I32<N>;
  static constexpr int kInputs = 16;   // locations (raster::kMaxVaryings)
  static constexpr int kOutputs = 8;   // colour outputs (locations)
  F fragCoord[4];
  M front;     // gl_FrontFacing
  M helper;    // gl_HelperInvocation: outside the primitive, run for derivatives only
  M live;      // the lanes to run (a partial batch's tail and, without derivatives, helpers out)
  F in[kInputs][4];    // each input location's four 32-bit words (integers as their bits)
  F out[kOutputs][4];  // each output location's (zero unless written, as the scalar struct's)
  F depth;             // gl_FragDepth: the interpolated depth unless the shader writes it
  M discarded;         // set where the lane executed discard
  int32_t x[N], y[N];
  // Names lane l's invocation in diagnostics, and whether it is a helper (its stores and
  // atomics have no effect), as the scalar path's setInvocation per lane.
  void at(int l) const { setInvocation("fragment", glm::ivec3(x[l], y[l], 0), helper[l] != 0); }
};

// textureLod(s, coord, lod) for the lanes of `mask`, lod uniform, not a cube: lane l's
// coordinate (x[l], y[l], z[l]) (z 0 for 2D). Component c of the result to r[c].
template <int N, class S>
inline void textureLodLanes(const S& s, F32<N> x, F32<N> y, F32<N> z, float lod, I32<N> mask, F32<N> (&r)[4]) {
  alignas(64) float cx[N], cy[N], cz[N], out[4 * N] = {};
  alignas(64) int32_t m[N];
  std::memcpy(cx, &x, sizeof cx);
  std::memcpy(cy, &y, sizeof cy);
  std::memcpy(cz, &z, sizeof cz);
  std::memcpy(m, &mask, sizeof m);
  detail::sampleFloatLanes(*s.b, cx, cy, cz, lod, m, N, out);
  for (int c = 0; c < 4; ++c) std::memcpy(&r[c], out + c * N, sizeof r[c]);
}

// texelFetch(s, ivec2(x, y), lod) for the lanes of `mask` of a float 2D sampler (sampler2D),
// lod uniform: lane-wide in range; a lane outside the texture (or the level outside the view)
// through glsl::texelFetch itself, after B.at(l) names its invocation, so that its report and
// its zeros are the scalar path's. Component c to r[c]. (For the lane emitter's OpImageFetch on
// a sampler2D in place of its per-lane texelFetch calls.)
template <int N, class S, class Batch>
inline void texelFetchLanes(const S& s, I32<N> x, I32<N> y, int32_t lod, I32<N> mask, const Batch& B,
                            F32<N> (&r)[4]) {
  alignas(64) int32_t cx[N], cy[N], m[N], outside[N];
  alignas(64) float out[4 * N];
  std::memcpy(cx, &x, sizeof cx);
  std::memcpy(cy, &y, sizeof cy);
  std::memcpy(m, &mask, sizeof m);
  detail::texelFetchLanes(*s.b, cx, cy, lod, m, N, out, outside);
  for (int l = 0; l < N; ++l)
    if (outside[l]) {
      B.at(l);
      const glm::vec4 v = glsl::texelFetch(s, glm::ivec2(cx[l], cy[l]), lod);
      for (int c = 0; c < 4; ++c) out[c * N + l] = v[c];
    }
  for (int c = 0; c < 4; ++c) std::memcpy(&r[c], out + c * N, sizeof r[c]);
}

// The batch a lane-wide compute entry runs: invocations [first, first + count) of one workgroup
// (local index order, x fastest), their built-ins per lane.
template <int N>
struct ComputeBatch {
  using U = U32<N>;
  U gid[3], lid[3], lidx;
  glm::uvec3 group, groups, size;
  ComputeBatch(glm::uvec3 wg, glm::uvec3 nwg, glm::uvec3 sz, uint32_t first) : group(wg), groups(nwg), size(sz) {
    for (int i = 0; i < N; ++i) {
      const uint32_t index = first + uint32_t(i);
      const uint32_t l[3] = {index % sz.x, (index / sz.x) % sz.y, index / (sz.x * sz.y)};
      lidx[i] = index;
      for (int c = 0; c < 3; ++c) {
        lid[c][i] = l[c];
        gid[c][i] = wg[c] * sz[c] + l[c];
      }
    }
  }
  // Names lane l's invocation in diagnostics (as the scalar path names each invocation).
  void at(int l) const { setInvocation("global invocation", glm::ivec3(glm::uvec3(gid[0][l], gid[1][l], gid[2][l]))); }
};

// A buffer access of `bytes` bytes at byte `offset` of a bound buffer, checked as the scalar
// translation's RuntimeArray::operator[] checks an element (shader.h): the element index
// `index` of the runtime array at `array` (stride `stride`, element `elemBytes`); null (and the
// first such access reported) when it falls outside the bound range.
inline std::byte* runtimeElement(std::byte* array, size_t index, size_t stride, size_t elemBytes) {
  const size_t bound = detail::boundBytesFrom(array);
  if ((index + 1) * stride > bound + (stride - elemBytes)) {
    detail::reportOutOfBounds("runtime array", array, index, bound / stride);
    return nullptr;
  }
  return array + index * stride;
}

}  // namespace squall::cpu::lanes

#undef SQUALL_LANE_OP
#pragma GCC diagnostic pop
