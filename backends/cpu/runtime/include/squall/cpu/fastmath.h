// squall CPU backend — GLSL's transcendental functions as polynomials over N lanes.
//
// Every function is one template over the lane count N, written with GCC's vector extensions
// (portable: GCC and Clang lower them to the target's SIMD, or to scalar code where there is
// none). The scalar path is the same template at N = 1, so a lane computes exactly what a
// scalar invocation computes, for any N: the same operations in the same order, IEEE-rounded
// each (no FMA unless the whole build allows contraction, and then scalar and lanes alike; the
// runtime's test checks N = 1, 4, 8 and 16 bit for bit).
//
// Errors against libm in double, measured by backends/cpu/test/fastmath_test.cpp over each
// function's range (the test's bounds are the figures here):
//   sin, cos     |x| < 2^40 (else libm, per lane)     absolute 2e-7 (measured 9.2e-8; Vulkan: 2^-11)
//   exp2         [-126, 128)                          relative 1.5e-7 (9.6e-8; Vulkan: 3 + 2|x| ulp)
//   exp          [-87, 88.7]                          relative 1.5e-7 (9.7e-8; Vulkan: 3 + 2|x| ulp)
//   log2, log    (0, inf) incl. denormals             absolute 1.3e-7 in [0.5, 2] (1.08e-7), relative
//                                                     1.3e-7 elsewhere (1.08e-7; Vulkan: 2^-21 / 3 ulp)
//   pow          exp2(y * log2(x)) as GLSL defines it  relative 1.2e-7 (1 + |y log2 x|) (9.9e-8)
//   sqrt         correctly rounded (hardware)         0.5 ulp
//   inversesqrt  1 / sqrt(x), two roundings           relative 1.2e-7 (8.8e-8; Vulkan: 2 ulp)
//   atan, atan2  Cephes atanf                         absolute 2e-7, 3.5e-7 (1.39e-7, 2.58e-7;
//                                                     Vulkan: 4096 ulp)
// Sources: Cody & Waite, "Software Manual for the Elementary Functions" (1980), for the
// argument reductions; Moshier's Cephes library (sinf.c, cosf.c, atanf.c, expf.c) for the
// sin/cos/atan minimax coefficients and exp's split of ln 2; Taylor series of e^r and of
// atanh(t) = ln((1+t)/(1-t))/2 for exp and log (bounds of the first omitted term below).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

// Lane vectors wider than the target's registers (16 floats on a build for baseline x86-64) are
// passed in memory; GCC warns (-Wpsabi) that AVX-512 builds would pass them in registers. Every
// function here is always inlined, so no call with either convention exists.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"
#define SQUALL_LANES_INLINE inline __attribute__((always_inline))

namespace squall::cpu::lanes {

template <int N>
struct Types {
  static_assert(N == 1 || N == 2 || N == 4 || N == 8 || N == 16, "lane counts are powers of two up to 16");
  typedef float F __attribute__((vector_size(4 * N)));
  typedef int32_t I __attribute__((vector_size(4 * N)));
  typedef uint32_t U __attribute__((vector_size(4 * N)));
  typedef double D __attribute__((vector_size(8 * N)));
  typedef int64_t L __attribute__((vector_size(8 * N)));
};
template <int N>
using F32 = typename Types<N>::F;
template <int N>
using I32 = typename Types<N>::I;
template <int N>
using U32 = typename Types<N>::U;
template <int N>
using F64 = typename Types<N>::D;
template <int N>
using I64 = typename Types<N>::L;

// Lane masks are what vector comparisons give: all ones (true) or zero per lane.
template <int N>
SQUALL_LANES_INLINE bool any(I32<N> m) {
  if constexpr (N == 1) {
    return m[0] != 0;
  } else {  // an OR of 64-bit words (por, one test) where a loop over the lanes branched per lane
    uint64_t w[N / 2];
    std::memcpy(w, &m, sizeof w);
    uint64_t a = 0;
    for (int i = 0; i < N / 2; ++i) a |= w[i];
    return a != 0;
  }
}
template <int N>
SQUALL_LANES_INLINE F32<N> asFloat(I32<N> v) {
  F32<N> r;
  std::memcpy(&r, &v, sizeof r);
  return r;
}
template <int N>
SQUALL_LANES_INLINE I32<N> asInt(F32<N> v) {
  I32<N> r;
  std::memcpy(&r, &v, sizeof r);
  return r;
}
template <int N>
SQUALL_LANES_INLINE F32<N> splat(float x) {
  F32<N> r;
  for (int i = 0; i < N; ++i) r[i] = x;
  return r;
}
// Comparisons and selects in 16-byte pieces. GCC lowers a comparison or a `?:` of vectors wider
// than the target's (the 32- and 64-byte lane vectors on baseline x86-64, SSE2) lane by lane in
// scalar code (seen in the assembly: a comiss, seta and store per lane); in pieces of 4 lanes
// each is one SSE instruction. The per-lane results are the same bits: IEEE comparisons are
// exact, and a select by a mask of all-ones or zero lanes is bitwise.
template <int N, class E, class T, class Fn>
SQUALL_LANES_INLINE I32<N> compare4(T a, T b, Fn f) {
  if constexpr (N <= 4) {
    return f(a, b);
  } else {
    typedef E V4 __attribute__((vector_size(16)));
    I32<N> r;
    for (int k = 0; k < N / 4; ++k) {
      V4 x, y;
      std::memcpy(&x, reinterpret_cast<const char*>(&a) + 16 * k, 16);
      std::memcpy(&y, reinterpret_cast<const char*>(&b) + 16 * k, 16);
      const I32<4> m = f(x, y);
      std::memcpy(reinterpret_cast<char*>(&r) + 16 * k, &m, 16);
    }
    return r;
  }
}
#define SQUALL_LANES_COMPARE(name, T, E, op)                                            \
  template <int N>                                                                      \
  SQUALL_LANES_INLINE I32<N> name(T a, T b) {                                           \
    return compare4<N, E>(a, b, [](auto x, auto y) { return x op y; });                 \
  }
SQUALL_LANES_COMPARE(lt, F32<N>, float, <)
SQUALL_LANES_COMPARE(gt, F32<N>, float, >)
SQUALL_LANES_COMPARE(le, F32<N>, float, <=)
SQUALL_LANES_COMPARE(ge, F32<N>, float, >=)
SQUALL_LANES_COMPARE(eq, F32<N>, float, ==)
SQUALL_LANES_COMPARE(ne, F32<N>, float, !=)
SQUALL_LANES_COMPARE(lt, I32<N>, int32_t, <)
SQUALL_LANES_COMPARE(gt, I32<N>, int32_t, >)
SQUALL_LANES_COMPARE(le, I32<N>, int32_t, <=)
SQUALL_LANES_COMPARE(ge, I32<N>, int32_t, >=)
SQUALL_LANES_COMPARE(eq, I32<N>, int32_t, ==)
SQUALL_LANES_COMPARE(ne, I32<N>, int32_t, !=)
SQUALL_LANES_COMPARE(lt, U32<N>, uint32_t, <)
SQUALL_LANES_COMPARE(gt, U32<N>, uint32_t, >)
SQUALL_LANES_COMPARE(le, U32<N>, uint32_t, <=)
SQUALL_LANES_COMPARE(ge, U32<N>, uint32_t, >=)
SQUALL_LANES_COMPARE(eq, U32<N>, uint32_t, ==)
SQUALL_LANES_COMPARE(ne, U32<N>, uint32_t, !=)
#undef SQUALL_LANES_COMPARE
// m ? a : b per lane, for masks of all-ones or zero lanes (what comparisons give).
template <int N, class T>
SQUALL_LANES_INLINE T select(I32<N> m, T a, T b) {
  return (T)(((I32<N>)a & m) | ((I32<N>)b & ~m));
}
// A function of 4 lanes over N lanes, 4 at a time (where N > 4): see compare4.
template <int N, class Fn>
SQUALL_LANES_INLINE F32<N> by4(F32<N> x, Fn f) {
  F32<N> r;
  for (int k = 0; k < N / 4; ++k) {
    F32<4> p;
    std::memcpy(&p, reinterpret_cast<const char*>(&x) + 16 * k, 16);
    const F32<4> q = f(p);
    std::memcpy(reinterpret_cast<char*>(&r) + 16 * k, &q, 16);
  }
  return r;
}
template <int N, class Fn>
SQUALL_LANES_INLINE F32<N> by4(F32<N> x, F32<N> y, Fn f) {
  F32<N> r;
  for (int k = 0; k < N / 4; ++k) {
    F32<4> p, q;
    std::memcpy(&p, reinterpret_cast<const char*>(&x) + 16 * k, 16);
    std::memcpy(&q, reinterpret_cast<const char*>(&y) + 16 * k, 16);
    const F32<4> o = f(p, q);
    std::memcpy(reinterpret_cast<char*>(&r) + 16 * k, &o, 16);
  }
  return r;
}

template <int N>
SQUALL_LANES_INLINE F32<N> abs(F32<N> x) {
  return asFloat<N>(asInt<N>(x) & 0x7fffffff);
}
// Round to the nearest integer (ties to even) for |x| < 2^22: adding and subtracting 1.5 * 2^23
// leaves the integer part in the float's mantissa.
template <int N>
SQUALL_LANES_INLINE F32<N> roundSmall(F32<N> x) {
  constexpr float kRound = 12582912.0f;  // 1.5 * 2^23
  return (x + kRound) - kRound;
}
// 2^n for integer n in [-252, 254]: two normal powers of two, so that the product with a
// normal m is rounded once (to a denormal or to infinity where it falls outside).
template <int N>
SQUALL_LANES_INLINE F32<N> scaleByPow2(F32<N> m, I32<N> n) {
  const I32<N> a = n >> 1, b = n - a;
  return m * asFloat<N>((a + 127) << 23) * asFloat<N>((b + 127) << 23);
}

// ---------------------------------------------------------------------------------------------
// sin and cos: Cody-Waite reduction by pi/2 in double (pi/2 in three parts, the first two of
// 12 bits, so k * part is exact for every |x| < 2^40: spiral-tap shaders feed hashes of the
// pixel's coordinates), then Cephes' minimax polynomials (sinf.c, cosf.c) on [-pi/4, pi/4] in
// float. Larger arguments and NaN go to libm, lane by lane.
template <int N>
SQUALL_LANES_INLINE void sinCos(F32<N> x, F32<N>& s, F32<N>& c) {
  using D = F64<N>;
  // |x| < 2^40 tested in float (2^40 is a float; the same lanes as in double; false for NaN);
  // the others reduced as 0 and replaced below.
  const I32<N> inRange = lt<N>(x, splat<N>(1099511627776.0f)) & gt<N>(x, splat<N>(-1099511627776.0f));
  const D d = __builtin_convertvector(select<N>(inRange, x, F32<N>{}), D);
  constexpr double kRound = 6755399441055744.0;  // 1.5 * 2^52: adding and subtracting it rounds to integer
  const D t = d * 0.63661977236758134308 + kRound;
  const D k = t - kRound;
  const F32<N> r =
      __builtin_convertvector(((d - k * 1.5703125) - k * 4.837512969970703125e-4) - k * 7.549789954891882e-08, F32<N>);
  const F32<N> r2 = r * r;
  const F32<N> ps = r + r * r2 * (-1.6666654611e-1f + r2 * (8.3321608736e-3f + r2 * -1.9515295891e-4f));
  const F32<N> pc =
      1.0f - 0.5f * r2 + r2 * r2 * (4.166664568298827e-2f + r2 * (-1.388731625493765e-3f + r2 * 2.443315711809948e-5f));
  // The quadrant, k mod 4: t = 1.5 * 2^52 + k exactly (|k| < 2^51), whose mantissa's low word is
  // k mod 2^32 in two's complement (as int64(k) & 3 for negative k too).
  int32_t words[2 * N];
  std::memcpy(words, &t, sizeof words);
  I32<N> q;
  for (int i = 0; i < N; ++i) q[i] = words[2 * i] & 3;
  const I32<N> odd = ne<N>(q & 1, I32<N>{});
  s = select<N>(odd, pc, ps);
  c = select<N>(odd, ps, pc);
  s = select<N>(ne<N>(q & 2, I32<N>{}), -s, s);
  c = select<N>(ne<N>((q + 1) & 2, I32<N>{}), -c, c);
  if (any<N>(~inRange)) [[unlikely]]
    for (int i = 0; i < N; ++i)
      if (!inRange[i]) {
        s[i] = std::sin(x[i]);
        c[i] = std::cos(x[i]);
      }
}

// ---------------------------------------------------------------------------------------------
// exp2: x = n + f with n = round(x), f in [-1/2, 1/2]; 2^f = e^(f ln 2) by its Taylor series to
// degree 7 (first omitted term (ln2 / 2)^8 / 8! = 5.2e-9 relative), 2^n by exponent bits.
template <int N>
SQUALL_LANES_INLINE F32<N> exp2(F32<N> x) {
  if constexpr (N > 4) return by4<N>(x, [](F32<4> p) { return exp2<4>(p); });  // see compare4
  const F32<N> xc = x < -152.0f ? splat<N>(-152.0f) : (x > 129.0f ? splat<N>(129.0f) : x);
  const F32<N> n = roundSmall<N>(xc);
  const F32<N> t = (xc - n) * 0.693147180559945309f;
  // e^t, Horner: 1 + t(1 + t(1/2 + t(1/6 + t(1/24 + t(1/120 + t(1/720 + t/5040))))))
  F32<N> p = splat<N>(1.0f / 5040.0f);
  p = p * t + 1.0f / 720.0f;
  p = p * t + 1.0f / 120.0f;
  p = p * t + 1.0f / 24.0f;
  p = p * t + 1.0f / 6.0f;
  p = p * t + 0.5f;
  p = p * t + 1.0f;
  p = p * t + 1.0f;
  const F32<N> r = scaleByPow2<N>(p, __builtin_convertvector(n, I32<N>));
  return x != x ? x : r;  // NaN stays NaN
}

// exp: n = round(x log2 e), r = x - n ln2 with ln 2 split as in Cephes' expf.c (0.693359375,
// whose product with n is exact, minus 2.12194440e-4), |r| <= 0.347; e^r by Taylor to degree 7
// (first omitted term 0.347^8 / 8! = 5.2e-9 relative).
template <int N>
SQUALL_LANES_INLINE F32<N> exp(F32<N> x) {
  if constexpr (N > 4) return by4<N>(x, [](F32<4> p) { return exp<4>(p); });  // see compare4
  const F32<N> xc = x < -105.0f ? splat<N>(-105.0f) : (x > 89.0f ? splat<N>(89.0f) : x);
  const F32<N> n = roundSmall<N>(xc * 1.44269504088896341f);
  const F32<N> r = (xc - n * 0.693359375f) - n * -2.12194440e-4f;
  F32<N> p = splat<N>(1.0f / 5040.0f);
  p = p * r + 1.0f / 720.0f;
  p = p * r + 1.0f / 120.0f;
  p = p * r + 1.0f / 24.0f;
  p = p * r + 1.0f / 6.0f;
  p = p * r + 0.5f;
  p = p * r + 1.0f;
  p = p * r + 1.0f;
  const F32<N> y = scaleByPow2<N>(p, __builtin_convertvector(n, I32<N>));
  return x != x ? x : y;
}

// ln of x > 0 as e ln 2 + ln m, with m in [sqrt(1/2), sqrt(2)) from the float's bits (denormals
// scaled by 2^23 first), and ln m = 2 atanh(t), t = (m - 1) / (m + 1), |t| <= 0.1716, by its
// series 2t (1 + t^2/3 + t^4/5 + t^6/7 + t^8/9) (first omitted term t^10 / 11 = 2e-9 relative).
// Returns e and ln m apart, for log2 and log to combine without losing ln m's small values.
template <int N>
SQUALL_LANES_INLINE void logParts(F32<N> x, F32<N>& e, F32<N>& lnm) {
  const auto denormal = x < 1.17549435e-38f;
  const F32<N> xs = denormal ? x * 8388608.0f : x;
  const I32<N> bits = asInt<N>(xs);
  I32<N> ex = ((bits >> 23) & 0xff) - 127 - (denormal & 23);
  F32<N> m = asFloat<N>((bits & 0x7fffff) | 0x3f800000);  // [1, 2)
  const auto high = m > 1.41421356237309505f;
  m = high ? m * 0.5f : m;
  ex = ex - high;  // high is -1 where true
  const F32<N> t = (m - 1.0f) / (m + 1.0f), t2 = t * t;
  F32<N> p = splat<N>(1.0f / 9.0f);
  p = p * t2 + 1.0f / 7.0f;
  p = p * t2 + 1.0f / 5.0f;
  p = p * t2 + 1.0f / 3.0f;
  p = p * t2 + 1.0f;
  lnm = 2.0f * t * p;
  e = __builtin_convertvector(ex, F32<N>);
}
// The special values: NaN and x < 0 give NaN, 0 gives -inf, +inf gives +inf.
template <int N>
SQUALL_LANES_INLINE F32<N> logSpecials(F32<N> x, F32<N> y) {
  constexpr float kInf = __builtin_inff();
  y = x == 0.0f ? splat<N>(-kInf) : y;
  y = x == kInf ? splat<N>(kInf) : y;
  return ((x < 0.0f) | (x != x)) ? splat<N>(__builtin_nanf("")) : y;
}
template <int N>
SQUALL_LANES_INLINE F32<N> log2(F32<N> x) {
  if constexpr (N > 4) return by4<N>(x, [](F32<4> p) { return log2<4>(p); });  // see compare4
  F32<N> e, lnm;
  logParts<N>(x, e, lnm);
  return logSpecials<N>(x, e + lnm * 1.44269504088896341f);
}
template <int N>
SQUALL_LANES_INLINE F32<N> log(F32<N> x) {
  if constexpr (N > 4) return by4<N>(x, [](F32<4> p) { return log<4>(p); });  // see compare4
  F32<N> e, lnm;
  logParts<N>(x, e, lnm);
  // e ln 2 with ln 2 split (Cephes' logf.c): e * 0.693359375 is exact.
  return logSpecials<N>(x, (lnm + e * -2.12194440e-4f) + e * 0.693359375f);
}

// pow as GLSL defines it: "inherited from exp2(y * log2(x))" (GLSL 4.60 §8.2 and the Vulkan
// spec's precision table); undefined for x < 0, and for x = 0 with y <= 0.
template <int N>
SQUALL_LANES_INLINE F32<N> pow(F32<N> x, F32<N> y) {
  return exp2<N>(y * log2<N>(x));
}

template <int N>
SQUALL_LANES_INLINE F32<N> sqrt(F32<N> x) {
  F32<N> r;
  for (int i = 0; i < N; ++i) r[i] = __builtin_sqrtf(x[i]);  // correctly rounded (IEEE 754)
  return r;
}
template <int N>
SQUALL_LANES_INLINE F32<N> inversesqrt(F32<N> x) {
  return 1.0f / sqrt<N>(x);
}

// atan: Cephes' atanf.c: reduced to [-tan(pi/8), tan(pi/8)] (by pi/2 - atan(1/x) above
// tan(3pi/8), pi/4 + atan((x-1)/(x+1)) above tan(pi/8)), then its minimax polynomial.
template <int N>
SQUALL_LANES_INLINE F32<N> atan(F32<N> x) {
  if constexpr (N > 4) return by4<N>(x, [](F32<4> p) { return atan<4>(p); });  // see compare4
  const F32<N> ax = abs<N>(x);
  const auto big = ax > 2.414213562373095f, mid = ax > 0.4142135623730950f;
  const F32<N> y0 = big ? splat<N>(1.5707963267948966f) : (mid ? splat<N>(0.7853981633974483f) : F32<N>{});
  const F32<N> z0 = big ? -1.0f / ax : (mid ? (ax - 1.0f) / (ax + 1.0f) : ax);
  const F32<N> z = z0 * z0;
  const F32<N> y =
      ((((8.05374449538e-2f * z - 1.38776856032e-1f) * z + 1.99777106478e-1f) * z - 3.33329491539e-1f) * z) * z0 + z0;
  const F32<N> r = y0 + y;
  const F32<N> signed_ = asFloat<N>(asInt<N>(r) | (asInt<N>(x) & int32_t(0x80000000u)));
  return x != x ? x : signed_;
}
// atan(y, x) (atan2): the angle of (x, y) in [-pi, pi]; atan of the smaller over the larger of
// |x|, |y|, then the octant's identities. GLSL leaves x = y = 0 undefined; this gives +-0 (the
// sign of y), or +-pi where x < 0.
template <int N>
SQUALL_LANES_INLINE F32<N> atan2(F32<N> y, F32<N> x) {
  if constexpr (N > 4) return by4<N>(y, x, [](F32<4> p, F32<4> q) { return atan2<4>(p, q); });  // see compare4
  const F32<N> ax = abs<N>(x), ay = abs<N>(y);
  const auto swap = ay > ax;
  const F32<N> num = swap ? ax : ay, den = swap ? ay : ax;
  F32<N> a = atan<N>(den == 0.0f ? F32<N>{} : num / den);
  a = swap ? 1.5707963267948966f - a : a;
  a = x < 0.0f ? 3.14159265358979324f - a : a;
  const F32<N> r = asFloat<N>(asInt<N>(a) | (asInt<N>(y) & int32_t(0x80000000u)));
  return ((x != x) | (y != y)) ? x + y : r;
}

// ---------------------------------------------------------------------------------------------
// Scalar entry points: the N = 1 instantiation (what the scalar path and the lanes share).
namespace scalar {
#define SQUALL_LANES_UNARY(name)                \
  SQUALL_LANES_INLINE float name(float x) {     \
    const F32<1> v = {x};                       \
    return ::squall::cpu::lanes::name<1>(v)[0]; \
  }
SQUALL_LANES_UNARY(exp2)
SQUALL_LANES_UNARY(exp)
SQUALL_LANES_UNARY(log2)
SQUALL_LANES_UNARY(log)
SQUALL_LANES_UNARY(sqrt)
SQUALL_LANES_UNARY(inversesqrt)
SQUALL_LANES_UNARY(atan)
#undef SQUALL_LANES_UNARY
SQUALL_LANES_INLINE float pow(float x, float y) {
  const F32<1> a = {x}, b = {y};
  return lanes::pow<1>(a, b)[0];
}
SQUALL_LANES_INLINE float atan2(float y, float x) {
  const F32<1> a = {y}, b = {x};
  return lanes::atan2<1>(a, b)[0];
}
SQUALL_LANES_INLINE void sinCos(float x, float& s, float& c) {
  const F32<1> v = {x};
  F32<1> vs, vc;
  lanes::sinCos<1>(v, vs, vc);
  s = vs[0];
  c = vc[0];
}
}  // namespace scalar

}  // namespace squall::cpu::lanes

#undef SQUALL_LANES_INLINE
#pragma GCC diagnostic pop
