// The lane-wide maths (squall/cpu/fastmath.h) against libm in double, over each function's
// range, and the lanes against the scalar path bit for bit (N = 1 is the scalar path; 4, 8 and
// 16 lanes must give the same bits in every lane). The bounds are fastmath.h's stated errors;
// each sits below what the polynomial gives with its last term cut (checked by cutting it:
// see the notes of issue #18).
#pragma GCC diagnostic ignored "-Wpsabi"  // 16-float vectors on a baseline x86-64 build (see fastmath.h)
#include <gtest/gtest.h>
#include <squall/cpu/fastmath.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <vector>

namespace squall::cpu::lanes {
namespace {

// Evaluates f over xs in batches of N lanes (the tail padded with the last value).
template <int N, class F>
std::vector<float> onLanes(const std::vector<float>& xs, F f) {
  std::vector<float> out(xs.size());
  for (size_t i = 0; i < xs.size(); i += N) {
    F32<N> v;
    for (int l = 0; l < N; ++l) v[l] = xs[std::min(i + l, xs.size() - 1)];
    const F32<N> r = f.template operator()<N>(v);
    for (int l = 0; l < N && i + l < xs.size(); ++l) out[i + l] = r[l];
  }
  return out;
}

uint32_t bitsOf(float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}

// The same results, bit for bit, at 1, 4, 8 and 16 lanes; returns the scalar results.
template <class F>
std::vector<float> sameOnEveryWidth(const char* name, const std::vector<float>& xs, F f) {
  const std::vector<float> one = onLanes<1>(xs, f);
  const std::vector<float> four = onLanes<4>(xs, f), eight = onLanes<8>(xs, f), sixteen = onLanes<16>(xs, f);
  size_t differ = 0;
  for (size_t i = 0; i < xs.size(); ++i) {
    const bool nan = std::isnan(one[i]);
    for (const auto* w : {&four, &eight, &sixteen})
      differ += nan ? !std::isnan((*w)[i]) : bitsOf((*w)[i]) != bitsOf(one[i]);
  }
  EXPECT_EQ(differ, 0u) << name << ": lanes differ from the scalar path";
  return one;
}

std::vector<float> linear(float from, float to, float step) {
  std::vector<float> v;
  for (float x = from; x < to; x += step) v.push_back(x);
  return v;
}
// Every `stride`-th positive float from the smallest denormal to the largest finite.
std::vector<float> allPositive(uint32_t stride) {
  std::vector<float> v;
  for (uint64_t b = 1; b < 0x7f800000u; b += stride) {
    float f;
    const uint32_t u = uint32_t(b);
    std::memcpy(&f, &u, 4);
    v.push_back(f);
  }
  return v;
}

struct Worst {
  double error = 0;
  float at = 0;
  void take(double e, float x) {
    if (e > error || std::isnan(e)) error = std::isnan(e) ? std::numeric_limits<double>::infinity() : e, at = x;
  }
};

#define SQUALL_LANE_FN(expr) []<int N>(F32<N> x) -> F32<N> { return expr; }

TEST(CpuFastMath, SinAndCosLanesMatchTheScalarPathAndLibm) {
  std::vector<float> xs = linear(-32768.0f, 32768.0f, 0.0537f);
  for (float x = 32768.0f; x < 1e12f; x *= 1.001f) xs.push_back(x), xs.push_back(-x);  // spiral-tap spins
  for (float x : {1e13f, -3e15f, std::numeric_limits<float>::infinity(), std::numeric_limits<float>::quiet_NaN()})
    xs.push_back(x);  // through libm, lane by lane
  const auto s = sameOnEveryWidth("sin", xs, SQUALL_LANE_FN(([&] {
                                    F32<N> a, b;
                                    sinCos<N>(x, a, b);
                                    return a;
                                  }())));
  const auto c = sameOnEveryWidth("cos", xs, SQUALL_LANE_FN(([&] {
                                    F32<N> a, b;
                                    sinCos<N>(x, a, b);
                                    return b;
                                  }())));
  Worst ws, wc;
  for (size_t i = 0; i + 2 < xs.size(); ++i) {
    ws.take(std::abs(double(s[i]) - std::sin(double(xs[i]))), xs[i]);
    wc.take(std::abs(double(c[i]) - std::cos(double(xs[i]))), xs[i]);
  }
  std::printf("sin: worst absolute error %.3g at %.9g; cos: %.3g at %.9g\n", ws.error, ws.at, wc.error, wc.at);
  EXPECT_LT(ws.error, 2e-7);  // measured 9.2e-8
  EXPECT_LT(wc.error, 2e-7);
  EXPECT_TRUE(std::isnan(s[xs.size() - 2]));  // sin(inf)
  EXPECT_TRUE(std::isnan(c.back()));
}

TEST(CpuFastMath, Exp2AndExpAreWithinTheirStatedRelativeError) {
  const std::vector<float> x2 = linear(-126.0f, 128.0f, 0.000731f);
  const auto e2 = sameOnEveryWidth("exp2", x2, SQUALL_LANE_FN(exp2<N>(x)));
  Worst w2;
  for (size_t i = 0; i < x2.size(); ++i) {
    const double ref = std::exp2(double(x2[i]));
    w2.take(std::abs(double(e2[i]) - ref) / ref, x2[i]);
  }
  const std::vector<float> xe = linear(-87.0f, 88.7f, 0.000517f);
  const auto e = sameOnEveryWidth("exp", xe, SQUALL_LANE_FN(exp<N>(x)));
  Worst we;
  for (size_t i = 0; i < xe.size(); ++i) {
    const double ref = std::exp(double(xe[i]));
    we.take(std::abs(double(e[i]) - ref) / ref, xe[i]);
  }
  std::printf("exp2: worst relative error %.3g at %.9g; exp: %.3g at %.9g\n", w2.error, w2.at, we.error, we.at);
  EXPECT_LT(w2.error, 1.5e-7);  // measured 9.6e-8
  EXPECT_LT(we.error, 1.5e-7);  // measured 9.7e-8
  // Outside the normal range: underflow to zero, overflow to infinity, NaN through; denormals
  // within one denormal step of libm's.
  EXPECT_EQ(scalar::exp2(-200.0f), 0.0f);
  EXPECT_EQ(scalar::exp2(200.0f), std::numeric_limits<float>::infinity());
  EXPECT_EQ(scalar::exp(100.0f), std::numeric_limits<float>::infinity());
  EXPECT_EQ(scalar::exp(-200.0f), 0.0f);
  EXPECT_TRUE(std::isnan(scalar::exp2(std::numeric_limits<float>::quiet_NaN())));
  EXPECT_NEAR(scalar::exp2(-140.5f), std::exp2(-140.5), std::ldexp(1.0, -149));
  EXPECT_EQ(scalar::exp2(10.0f), 1024.0f);
  EXPECT_EQ(scalar::exp(0.0f), 1.0f);
}

TEST(CpuFastMath, Log2AndLogAreWithinTheirStatedError) {
  const std::vector<float> xs = allPositive(2039);  // about a million floats, denormals included
  const auto l2 = sameOnEveryWidth("log2", xs, SQUALL_LANE_FN(log2<N>(x)));
  const auto l = sameOnEveryWidth("log", xs, SQUALL_LANE_FN(log<N>(x)));
  Worst a2, r2, a, r;
  for (size_t i = 0; i < xs.size(); ++i) {
    const double x = xs[i], ref2 = std::log2(x), ref = std::log(x);
    if (x >= 0.5 && x <= 2.0) {  // absolute near 1, where the result goes to zero (Vulkan's rule)
      a2.take(std::abs(l2[i] - ref2), xs[i]);
      a.take(std::abs(l[i] - ref), xs[i]);
    } else {
      r2.take(std::abs(l2[i] - ref2) / std::abs(ref2), xs[i]);
      r.take(std::abs(l[i] - ref) / std::abs(ref), xs[i]);
    }
  }
  std::printf("log2: worst absolute error in [0.5, 2] %.3g at %.9g, relative elsewhere %.3g at %.9g\n", a2.error, a2.at,
              r2.error, r2.at);
  std::printf("log:  worst absolute error in [0.5, 2] %.3g at %.9g, relative elsewhere %.3g at %.9g\n", a.error, a.at,
              r.error, r.at);
  EXPECT_LT(a2.error, 1.3e-7);  // measured 1.08e-7
  EXPECT_LT(r2.error, 1.3e-7);  // 9.7e-8
  EXPECT_LT(a.error, 1.3e-7);   // 5.7e-8
  EXPECT_LT(r.error, 1.3e-7);   // 1.08e-7
  EXPECT_EQ(scalar::log2(1.0f), 0.0f);
  EXPECT_EQ(scalar::log2(8.0f), 3.0f);
  EXPECT_EQ(scalar::log(1.0f), 0.0f);
  EXPECT_EQ(scalar::log2(0.0f), -std::numeric_limits<float>::infinity());
  EXPECT_EQ(scalar::log(std::numeric_limits<float>::infinity()), std::numeric_limits<float>::infinity());
  EXPECT_TRUE(std::isnan(scalar::log(-1.0f)));
  EXPECT_TRUE(std::isnan(scalar::log2(std::numeric_limits<float>::quiet_NaN())));
}

TEST(CpuFastMath, PowIsExp2OfYLog2XWithinItsBound) {
  std::vector<float> xs, ys;
  for (float x = 1e-3f; x < 1e3f; x *= 1.0173f)
    for (float y = -4.0f; y <= 4.0f; y += 0.0371f) xs.push_back(x), ys.push_back(y);
  // Two arguments: the lanes take x, y from the two sweeps by index.
  std::vector<float> index(xs.size());
  for (size_t i = 0; i < index.size(); ++i) index[i] = float(i);
  const auto p = sameOnEveryWidth("pow", index, [&]<int N>(F32<N> i) -> F32<N> {
    F32<N> x, y;
    for (int l = 0; l < N; ++l) x[l] = xs[size_t(i[l])], y[l] = ys[size_t(i[l])];
    return pow<N>(x, y);
  });
  Worst w;
  for (size_t i = 0; i < xs.size(); ++i) {
    const double ref = std::pow(double(xs[i]), double(ys[i]));
    w.take(std::abs(p[i] - ref) / ref / (1.0 + std::abs(double(ys[i]) * std::log2(double(xs[i])))), xs[i]);
  }
  std::printf("pow: worst relative error / (1 + |y log2 x|) %.3g at x = %.9g\n", w.error, w.at);
  EXPECT_LT(w.error, 1.2e-7);  // measured 9.9e-8
  EXPECT_EQ(scalar::pow(2.0f, 10.0f), 1024.0f);
  EXPECT_EQ(scalar::pow(0.0f, 2.0f), 0.0f);
}

TEST(CpuFastMath, SqrtIsCorrectlyRoundedAndInverseSqrtWithinTwoRoundings) {
  const std::vector<float> xs = allPositive(4093);
  const auto s = sameOnEveryWidth("sqrt", xs, SQUALL_LANE_FN(sqrt<N>(x)));
  const auto r = sameOnEveryWidth("inversesqrt", xs, SQUALL_LANE_FN(inversesqrt<N>(x)));
  size_t notRounded = 0;
  Worst w;
  for (size_t i = 0; i < xs.size(); ++i) {
    notRounded += s[i] != float(std::sqrt(double(xs[i])));  // double's sqrt rounded to float is exact
    const double ref = 1.0 / std::sqrt(double(xs[i]));
    if (ref < 3.4e38) w.take(std::abs(r[i] - ref) / ref, xs[i]);
  }
  std::printf("inversesqrt: worst relative error %.3g at %.9g\n", w.error, w.at);
  EXPECT_EQ(notRounded, 0u);
  EXPECT_LT(w.error, 1.2e-7);  // measured 8.8e-8
}

TEST(CpuFastMath, AtanAndAtan2AreWithinTheirStatedError) {
  std::vector<float> xs = linear(-8.0f, 8.0f, 0.0000531f);
  for (float x = 8.0f; x < 1e30f; x *= 1.0011f) xs.push_back(x), xs.push_back(-x);
  const auto a = sameOnEveryWidth("atan", xs, SQUALL_LANE_FN(atan<N>(x)));
  Worst w;
  for (size_t i = 0; i < xs.size(); ++i) w.take(std::abs(a[i] - std::atan(double(xs[i]))), xs[i]);
  // atan2 around the circle, at radii from 1e-3 to 1e3.
  std::vector<float> ys, xs2, index;
  for (int k = 0; k < 20000; ++k)
    for (float radius : {1e-3f, 1.0f, 1e3f}) {
      const double t = -3.14159 + 6.28318 * k / 20000.0;
      ys.push_back(float(radius * std::sin(t)));
      xs2.push_back(float(radius * std::cos(t)));
      index.push_back(float(index.size()));
    }
  const auto a2 = sameOnEveryWidth("atan2", index, [&]<int N>(F32<N> i) -> F32<N> {
    F32<N> y, x;
    for (int l = 0; l < N; ++l) y[l] = ys[size_t(i[l])], x[l] = xs2[size_t(i[l])];
    return atan2<N>(y, x);
  });
  Worst w2;
  for (size_t i = 0; i < ys.size(); ++i) w2.take(std::abs(a2[i] - std::atan2(double(ys[i]), double(xs2[i]))), ys[i]);
  std::printf("atan: worst absolute error %.3g at %.9g; atan2: %.3g\n", w.error, w.at, w2.error);
  EXPECT_LT(w.error, 2e-7);     // measured 1.39e-7
  EXPECT_LT(w2.error, 3.5e-7);  // measured 2.58e-7
  EXPECT_EQ(scalar::atan(0.0f), 0.0f);
  EXPECT_FLOAT_EQ(scalar::atan(std::numeric_limits<float>::infinity()), 1.5707963f);
  EXPECT_FLOAT_EQ(scalar::atan2(0.0f, -1.0f), 3.14159265f);
  EXPECT_FLOAT_EQ(scalar::atan2(-1.0f, 0.0f), -1.5707963f);
}

}  // namespace
}  // namespace squall::cpu::lanes
