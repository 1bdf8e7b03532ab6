// The sine and cosine of an angle that moves little between calls: a joint angle at a plant's
// RK4 stages, at a controller's samples, at a continuous run's right-hand sides.
//
// glibc's sincos was most of a sampled run's cost (docs/runtime.md, "Speed"). Here
// sin x and cos x come from those of the nearest multiple a of 2^-7 rad, which are kept, by the
// angle-addition formulas with d = x - a, |d| <= 2^-8:
//   sin x = sin a + (cos a sin d - sin a (1 - cos d)),
//   cos x = cos a - (sin a sin d + cos a (1 - cos d)),
// sin d and 1 - cos d by their Taylor series, truncated where the next term is below 5e-18 of
// the result's scale. Only a change of anchor calls glibc; an angle crosses one every 0.45
// degrees. A coarser grid needs longer series, which cost more than the calls they save (the
// figures, against glibc's sincos: docs/runtime.md, "Speed").
//
// A function of x alone: the same x gives the same bits whatever was asked before, so a model
// that keeps one gives what a fresh model gives (results do not depend on the order of calls).
// Accuracy (tests/common/anchored_sincos_test.cpp): within 2^-53 (1 + 2^-3) (1.25e-16)
// absolutely for |x| < 2^40 rad (glibc's 0.52 ulp on the anchor's values, half an ulp for the
// sum's rounding, 0.044 2^-53 for the series' first omitted term, 0.01 for the correction's
// rounding: 1.08 2^-53 at most; the test's samples reach 1.03), and within an ulp relatively
// for |x| <= 2^-8 rad, where sin x is small. glibc's functions, used on the anchors (tested
// there: within 0.52 ulp), for larger |x|, NaN and infinities, are within about half an ulp.
// Near a zero of sin or cos away from x = 0 the error is absolute, not relative: an angle error
// of 1e-16 rad, far below any physical one.
#pragma once

#include <cmath>
#include <limits>

namespace mrac {

class AnchoredSinCos {
 public:
  // s = sin(x), c = cos(x), x [rad].
  void at(double x, double& s, double& c) {
    if (!(std::abs(x) < kLargest) || x == 0) {  // NaN, infinities, x - a inexact; sin(-0) = -0
      s = std::sin(x);
      c = std::cos(x);
      return;
    }
    // The nearest multiple of 2^-7 by adding and removing 1.5 * 2^52 (round to nearest, the
    // default mode; |128 x| < 2^47; ties to even). Never -0: (K + y) - K is +0 when it is 0.
    const double a = ((128 * x + kRound) - kRound) * (1.0 / 128);
    if (a != anchor_) {
      anchor_ = a;
      sa_ = std::sin(a);
      ca_ = std::cos(a);
    }
    // Exact: for |x| <= 2^-8, a = 0 and d = x; above, a is a multiple of ulp(x) (|x| < 2^46), and
    // so is x - a, with |x - a| <= 2^-8.
    const double d = x - a;
    if (d == 0) {
      s = sa_;
      c = ca_;
      return;
    }
    const double z = d * d;
    // sin d: the first omitted term, d^7 / 7!, is below 2^-48 / 5040 = 7e-19 of d;
    // 1 - cos d: the first omitted, d^6 / 6!, is below 2^-48 / 720 = 4.9e-18 (of 1).
    const double sd = d + d * z * (-1.0 / 6 + z * (1.0 / 120));
    const double vd = z * (0.5 + z * (-1.0 / 24));
    s = sa_ + (ca_ * sd - sa_ * vd);
    c = ca_ - (sa_ * sd + ca_ * vd);
  }

 private:
  static constexpr double kLargest = 0x1p40;  // [rad]
  static constexpr double kRound = 0x1.8p52;
  double anchor_ = std::numeric_limits<double>::quiet_NaN(), sa_ = anchor_, ca_ = anchor_;
};

}  // namespace mrac
