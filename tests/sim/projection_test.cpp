// The projection operator of eq. (16): the five cases of its piecewise definition with values
// computed by hand, and the invariance of [a - delta, b + delta] under an explicit Euler
// integration driven by an adversarial update direction.
#include "control/projection.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace mrac {
namespace {

// The hand-computed values below are short decimal expressions; the operator evaluates
// (1 + (b - theta) / delta) phi, a handful of roundings of O(1) numbers.
constexpr double kRounding = 1e-14;

// a = 1, b = 3, delta = 0.1 throughout the case tests.
constexpr double kA = 1.0, kB = 3.0, kDelta = 0.1;

TEST(Projection, Case1InsideTheBoxPassesPhi) {
  EXPECT_EQ(project(2.0, 0.7, kA, kB, kDelta), 0.7);
  EXPECT_EQ(project(2.0, -0.7, kA, kB, kDelta), -0.7);
  EXPECT_EQ(project(2.999, 5.0, kA, kB, kDelta), 5.0);   // just inside b: no scaling yet
  EXPECT_EQ(project(1.001, -5.0, kA, kB, kDelta), -5.0); // just inside a
}

TEST(Projection, Case2AtOrAboveUpperBoundMovingInwardPassesPhi) {
  EXPECT_EQ(project(3.05, -0.4, kA, kB, kDelta), -0.4);
  EXPECT_EQ(project(3.0, -0.4, kA, kB, kDelta), -0.4);
  EXPECT_EQ(project(3.1, -2.0, kA, kB, kDelta), -2.0);   // even at b + delta
  EXPECT_EQ(project(3.05, 0.0, kA, kB, kDelta), 0.0);    // phi = 0: both branches give 0
}

TEST(Projection, Case3AtOrBelowLowerBoundMovingInwardPassesPhi) {
  EXPECT_EQ(project(0.95, 0.4, kA, kB, kDelta), 0.4);
  EXPECT_EQ(project(1.0, 0.4, kA, kB, kDelta), 0.4);
  EXPECT_EQ(project(0.9, 2.0, kA, kB, kDelta), 2.0);
  EXPECT_EQ(project(0.95, 0.0, kA, kB, kDelta), 0.0);
}

TEST(Projection, Case4AboveUpperBoundMovingOutwardIsScaledDown) {
  // (1 + (b - theta) / delta) phi
  EXPECT_NEAR(project(3.0, 2.0, kA, kB, kDelta), 2.0, kRounding);            // factor 1 at b
  EXPECT_NEAR(project(3.025, 2.0, kA, kB, kDelta), 0.75 * 2.0, kRounding);   // 1 - 0.25
  EXPECT_NEAR(project(3.05, 3.0, kA, kB, kDelta), 0.5 * 3.0, kRounding);     // 1 - 0.5
  EXPECT_NEAR(project(3.1, 2.0, kA, kB, kDelta), 0.0, kRounding);            // 0 at b + delta
  EXPECT_NEAR(project(3.2, 2.0, kA, kB, kDelta), -2.0, kRounding);           // 1 - 2: pulls back
  // delta scales the band: delta = 0.5, theta = b + 0.1 -> factor 0.8.
  EXPECT_NEAR(project(3.1, 2.0, kA, kB, 0.5), 0.8 * 2.0, kRounding);
}

TEST(Projection, Case5BelowLowerBoundMovingOutwardIsScaledDown) {
  // (1 + (theta - a) / delta) phi
  EXPECT_NEAR(project(1.0, -2.0, kA, kB, kDelta), -2.0, kRounding);
  EXPECT_NEAR(project(0.96, -2.0, kA, kB, kDelta), 0.6 * -2.0, kRounding);  // 1 - 0.4
  EXPECT_NEAR(project(0.92, -1.0, kA, kB, kDelta), 0.2 * -1.0, kRounding);  // 1 - 0.8
  EXPECT_NEAR(project(0.9, -2.0, kA, kB, kDelta), 0.0, kRounding);
  EXPECT_NEAR(project(0.8, -2.0, kA, kB, kDelta), 2.0, kRounding);          // pulls back
}

TEST(Projection, ContinuousInThetaAcrossTheBounds) {
  // Lipschitz in theta_hat (the reason for eq. 16 over a hard clip): at theta = b +- eps the
  // outputs differ by O(eps / delta).
  constexpr double kEps = 1e-9;
  // |f(b + eps) - f(b - eps)| = (eps / delta) |phi| = 1e-8 * 5; allow a factor 2.
  constexpr double kJump = 2 * kEps / kDelta * 5.0;
  EXPECT_NEAR(project(kB + kEps, 5.0, kA, kB, kDelta), project(kB - kEps, 5.0, kA, kB, kDelta), kJump);
  EXPECT_NEAR(project(kA - kEps, -5.0, kA, kB, kDelta), project(kA + kEps, -5.0, kA, kB, kDelta), kJump);
}

// theta' = project(theta, phi(t)) integrated by explicit Euler with step h under |phi| <= Phi.
// Analysis for the upper band (s = theta - b >= 0, phi > 0): Euler gives
// delta - s' = (delta - s)(1 - h phi / delta). With h Phi <= delta the factor is in [0, 1], so
// from the band theta stays <= b + delta exactly, and from inside (theta < b) one step reaches
// at most b + h Phi <= b + delta. With delta < h Phi < 2 delta a step from inside can overshoot
// to b + h Phi, from the band the largest reachable value is also b + h Phi (at s = 0), and
// beyond b + delta the factor is negative and pulls theta back. Same below a. So
// theta in [a - max(delta, h Phi), b + max(delta, h Phi)].
struct EulerResult {
  double lo, hi;
};

EulerResult euler_extremes(double theta0, double a, double b, double delta, double h, double Phi,
                           unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> magnitude(0.5, 1.0);
  std::bernoulli_distribution flip(0.02);  // long outward pushes with rare reversals
  double theta = theta0, dir = 1.0, lo = theta0, hi = theta0;
  for (int k = 0; k < 200000; ++k) {
    if (flip(rng)) dir = -dir;
    const double phi = dir * Phi * magnitude(rng);
    theta += h * project(theta, phi, a, b, delta);
    lo = std::min(lo, theta);
    hi = std::max(hi, theta);
  }
  return {lo, hi};
}

// Rounding of theta ~ O(1) accumulated over the band's contraction (no growth: factor <= 1).
constexpr double kEulerRounding = 1e-12;

TEST(Projection, EulerIntegrationStaysInTheInflatedBoxWhenTheStepIsSmall) {
  const double a = 0.5, b = 1.5, delta = 0.1, Phi = 1e3, h = 0.5 * delta / Phi;  // h Phi = delta / 2
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const EulerResult r = euler_extremes(1.0, a, b, delta, h, Phi, seed);
    EXPECT_LE(r.hi, b + delta + kEulerRounding) << "seed " << seed;
    EXPECT_GE(r.lo, a - delta - kEulerRounding) << "seed " << seed;
    // Non-vacuous: the adversary does drive theta deep into both bands.
    EXPECT_GT(r.hi, b + 0.9 * delta) << "seed " << seed;
    EXPECT_LT(r.lo, a - 0.9 * delta) << "seed " << seed;
  }
}

TEST(Projection, EulerOvershootIsBoundedByOneStep) {
  const double a = 0.5, b = 1.5, delta = 0.1, Phi = 1e3, h = 1.5 * delta / Phi;  // h Phi = 1.5 delta
  const double overshoot = std::max(delta, h * Phi);
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const EulerResult r = euler_extremes(1.0, a, b, delta, h, Phi, seed);
    EXPECT_LE(r.hi, b + overshoot + kEulerRounding) << "seed " << seed;
    EXPECT_GE(r.lo, a - overshoot - kEulerRounding) << "seed " << seed;
    EXPECT_GT(r.hi, b + delta) << "seed " << seed;  // the overshoot does happen here
  }
}

}  // namespace
}  // namespace mrac
