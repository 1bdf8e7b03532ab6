// AnchoredSinCos against an independent oracle: glibc's long double sinl and cosl (x87, 64-bit
// mantissa: their error, about 1e-19, is a thousandth of the tolerances below).
#include "common/anchored_sincos.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

namespace mrac {
namespace {

// The contract's absolute bound, in units of 2^-53: glibc's anchor values within 0.52 (its ulp
// below 1 is 2^-53 at most), the sum's rounding 0.5, the series' first omitted term 0.044
// (2^-48 / 720), the correction's rounding 0.01 (it is below 2^-8): 1.08 at most.
constexpr double kAbsTolerance = 0x1p-53 * (1 + 0x1p-3);
// For |x| <= 2^-8 (anchor 0) sin x is sin d itself and cos x is 1 - (1 - cos d): one rounding
// of the result, half an ulp, and a series error below 1e-18 of sin x, or 5e-18 of cos x (0.05
// of its ulp): within an ulp of the exact value.
constexpr double kSmallAngleUlps = 1.0;

double ulp(double v) {
  const double a = std::abs(v);
  return std::nextafter(a, std::numeric_limits<double>::infinity()) - a;
}

bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

TEST(AnchoredSinCos, IsWithinTheBoundOfTheExactValues) {
  std::mt19937_64 rng(3);
  for (double range : {1.0, 10.0, 1000.0, 1e6, 0x1p40}) {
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
    // The bound is nearly reached (1.02 to 1.03 2^-53 here): 2^-53 alone would not hold, and a
    // series cut one term short exceeds it by orders.
    EXPECT_GT(worst, 0x1p-53) << "|x| < " << range;
  }
}

// The budget's first term: glibc's sine and cosine on the anchors themselves, k / 128 rad up to
// 512 rad, within 0.52 ulp of the exact values (0.515 at most here).
TEST(AnchoredSinCos, GlibcIsWithinTheBudgetOnTheAnchors) {
  double worst = 0;
  for (int k = -(1 << 16); k <= (1 << 16); ++k) {
    const double a = k / 128.0;
    const long double exact_s = sinl(static_cast<long double>(a)), exact_c = cosl(static_cast<long double>(a));
    if (k != 0) worst = std::max(worst, std::abs(static_cast<double>(std::sin(a) - exact_s)) / ulp(static_cast<double>(exact_s)));
    worst = std::max(worst, std::abs(static_cast<double>(std::cos(a) - exact_c)) / ulp(static_cast<double>(exact_c)));
  }
  EXPECT_LE(worst, 0.52);
}

TEST(AnchoredSinCos, IsRelativelyAccurateForSmallAngles) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> exponent(-1074, -8);
  std::bernoulli_distribution negative(0.5);
  // Subnormals, the smallest, and the ties at the anchor's edge (2^-8 rounds to the anchor 0).
  std::vector<double> xs = {0x1p-1074, 0x1p-1030, 0x1p-1022, 0x1p-8, std::nextafter(0x1p-8, 0.0)};
  for (int i = 0; i < 200000; ++i) xs.push_back(std::exp2(exponent(rng)));
  for (double magnitude : xs) {
    const double x = (negative(rng) ? -1 : 1) * magnitude;
    AnchoredSinCos f;
    double s, c;
    f.at(x, s, c);
    const double es = static_cast<double>(sinl(static_cast<long double>(x)));
    ASSERT_LE(std::abs(static_cast<double>(s - sinl(static_cast<long double>(x)))), kSmallAngleUlps * ulp(es)) << x;
    const double ec = static_cast<double>(cosl(static_cast<long double>(x)));
    ASSERT_LE(std::abs(static_cast<double>(c - cosl(static_cast<long double>(x)))), kSmallAngleUlps * ulp(ec)) << x;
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
      case 1: {  // astride an anchor, or on a tie between two
        const double a = std::nearbyint(x * 128) / 128;
        x = i % 3 == 0 ? a + 1.0 / 256 : std::nextafter(a, i % 2 ? 1e300 : -1e300);
        break;
      }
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
