// AnchoredSinCos against an independent oracle: glibc's long double sinl and cosl (x87, 64-bit
// mantissa: their error, about 1e-19, is a thousandth of the tolerances below).
#include "common/anchored_sincos.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

namespace mrac {
namespace {

// The contract's absolute bound: the anchor's sine or cosine and the final sum are each rounded
// once (half an ulp of a value below 1: 2^-54 each), the correction's own rounding is below
// 2^-8 of that and the series' error 5e-18; 2^-53 (1 + 2^-4) leaves room for glibc's sin, within 0.52 ulp rather than 0.5.
constexpr double kAbsTolerance = 0x1p-53 * (1 + 0x1p-4);
// For |x| <= 2^-8 (anchor 0) sin x is sin d itself and cos x is 1 - (1 - cos d): one rounding
// of the result, half an ulp, and a series error below 1e-18 of it (sin d) or 5e-18 (1 - cos d, of 1): within an ulp.
constexpr double kSmallAngleUlps = 1.0;

double ulp(double v) {
  const double a = std::abs(v);
  return std::nextafter(a, std::numeric_limits<double>::infinity()) - a;
}

bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

TEST(AnchoredSinCos, IsWithinTheBoundOfTheExactValues) {
  std::mt19937_64 rng(3);
  for (double range : {1.0, 10.0, 1000.0, 1e6}) {
    std::uniform_real_distribution<double> pick(-range, range);
    double worst = 0;
    for (int i = 0; i < 200000; ++i) {
      const double x = pick(rng);
      AnchoredSinCos f;
      double s, c;
      f.at(x, s, c);
      const long double xs = x;
      worst = std::max({worst, std::abs(static_cast<double>(s - sinl(xs))), std::abs(static_cast<double>(c - cosl(xs)))});
    }
    EXPECT_LE(worst, kAbsTolerance) << "|x| < " << range;
    // The bound is reached, not loose by orders: a series cut one term short would exceed it.
    EXPECT_GT(worst, 0.25 * kAbsTolerance) << "|x| < " << range;
  }
}

TEST(AnchoredSinCos, IsRelativelyAccurateForSmallAngles) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> exponent(-300, -8);
  std::bernoulli_distribution negative(0.5);
  for (int i = 0; i < 200000; ++i) {
    const double x = (negative(rng) ? -1 : 1) * std::exp2(exponent(rng));
    AnchoredSinCos f;
    double s, c;
    f.at(x, s, c);
    const double es = static_cast<double>(sinl(static_cast<long double>(x)));
    ASSERT_LE(std::abs(static_cast<double>(s - sinl(static_cast<long double>(x)))), kSmallAngleUlps * ulp(es)) << x;
    ASSERT_LE(std::abs(static_cast<double>(c - cosl(static_cast<long double>(x)))), kSmallAngleUlps * ulp(1.0)) << x;
    ASSERT_EQ(std::signbit(s), std::signbit(x)) << x;
  }
}

// The value at x does not depend on what came before: angles that creep (as RK4's stages do),
// jump, cross anchors back and forth or repeat give the bits a fresh object gives.
TEST(AnchoredSinCos, GivesTheBitsOfAFreshObjectWhateverCameBefore) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> creep(0, 1e-3), jump(0, 5);
  std::uniform_int_distribution<int> kind(0, 3);
  AnchoredSinCos kept;
  double x = 0.3;
  for (int i = 0; i < 100000; ++i) {
    switch (kind(rng)) {
      case 0: x = jump(rng); break;
      case 1: x = std::nearbyint(x * 128) / 128 + (i % 2 ? 1e-17 : -1e-17); break;  // astride an anchor
      case 2: break;                                                              // the same x again
      default: x += creep(rng);
    }
    double s, c, s_fresh, c_fresh;
    kept.at(x, s, c);
    AnchoredSinCos().at(x, s_fresh, c_fresh);
    ASSERT_TRUE(same_bits(s, s_fresh) && same_bits(c, c_fresh)) << "call " << i << ", x = " << x;
  }
}

TEST(AnchoredSinCos, GivesGlibcsValuesWhereItDoesNotReduce) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> xs = {0.0, -0.0, 0x1p40, -0x1p40, 3e15, 1e300, inf, -inf, std::numeric_limits<double>::quiet_NaN()};
  for (int k = -800; k <= 800; k += 27) xs.push_back(k / 128.0);  // anchors themselves: d = 0
  for (double x : xs) {
    AnchoredSinCos f;
    double s, c;
    f.at(x, s, c);
    if (std::isnan(std::sin(x))) {
      EXPECT_TRUE(std::isnan(s) && std::isnan(c)) << x;
      continue;
    }
    EXPECT_TRUE(same_bits(s, std::sin(x))) << x << ": " << s << " against " << std::sin(x);
    EXPECT_TRUE(same_bits(c, std::cos(x))) << x << ": " << c << " against " << std::cos(x);
  }
}

}  // namespace
}  // namespace mrac
