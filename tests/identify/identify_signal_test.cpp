// The pre-processing primitives against closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <numbers>

#include "common/error.h"
#include "identify/identify_spec.h"
#include "identify/signal.h"

namespace mrac::identify {
namespace {

const double pi = std::numbers::pi;

// The cascade's magnitude, evaluated from its coefficients, against the closed form of the
// bilinear-transformed Butterworth, 1 / sqrt(1 + (tan(pi f/fs) / tan(pi fc/fs))^(2N)).
// Both are exact formulas in double precision: tolerance 1e-12 (rounding of the coefficients).
TEST(IdentifyFilter, ButterworthMagnitudeMatchesClosedForm) {
  const double fs = 500;
  for (int order : {1, 2, 3, 4, 5, 8}) {
    for (double fc : {1.0, 5.0, 50.0, 200.0}) {
      const auto sos = butterworth_lowpass(order, fc, fs);
      EXPECT_EQ(sos.size(), static_cast<std::size_t>((order + 1) / 2));
      for (double f : {0.0, 0.5 * fc, fc, 1.7 * fc, 0.49 * fs}) {
        if (f >= fs / 2) continue;
        EXPECT_NEAR(cascade_magnitude(sos, f, fs), butterworth_magnitude(order, fc, f, fs), 1e-12)
            << "order " << order << " fc " << fc << " f " << f;
      }
      // -3 dB at the cutoff, unit gain at DC: properties of every Butterworth.
      EXPECT_NEAR(cascade_magnitude(sos, fc, fs), 1 / std::sqrt(2.0), 1e-12);
      EXPECT_NEAR(cascade_magnitude(sos, 0, fs), 1.0, 1e-12);
    }
  }
}

// Forward-backward filtering of a long sine multiplies its amplitude by |H(f)|^2 with no phase
// shift. Away from the edges (the first and last 2 s), the steady state holds to the decay of the
// filter's start-up transient: its slowest pole pair decays as exp(-2 pi fc sin(pi/8) t), a factor
// 1e-10 after 2 s; tolerance 1e-8 absolute on a unit sine.
TEST(IdentifyFilter, FiltfiltIsZeroPhaseWithSquaredMagnitude) {
  const double fs = 500, fc = 5;
  const auto sos = butterworth_lowpass(4, fc, fs);
  for (double f : {1.0, 4.0, 5.0, 7.0}) {
    const int n = 6000;
    Eigen::VectorXd x(n), expected(n);
    const double gain = std::pow(butterworth_magnitude(4, fc, f, fs), 2);
    for (int i = 0; i < n; ++i) {
      x[i] = std::sin(2 * pi * f * i / fs + 0.3);
      expected[i] = gain * x[i];
    }
    const Eigen::VectorXd y = filtfilt(sos, x);
    EXPECT_LT((y - expected).segment(1000, n - 2000).cwiseAbs().maxCoeff(), 1e-8) << "f " << f;
  }
}

// A ramp passes unchanged away from the edges (unit DC gain and zero phase: the forward pass's
// delay is undone by the backward pass), and a constant passes unchanged everywhere (steady-state
// start). Near the edges the ramp shows the start-up transient, which is what `trim` removes.
TEST(IdentifyFilter, FiltfiltKeepsConstantsAndRamps) {
  const auto sos = butterworth_lowpass(4, 5, 500);
  const Eigen::VectorXd c = Eigen::VectorXd::Constant(300, 2.5);
  EXPECT_LT((filtfilt(sos, c) - c).cwiseAbs().maxCoeff(), 1e-12);
  const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(3000, -1.0, 3.0);
  const Eigen::VectorXd y = filtfilt(sos, x);
  EXPECT_LT((y - x).segment(1000, 1000).cwiseAbs().maxCoeff(), 1e-8);
}

// Central differences are exact for quadratics (interior and the second-order one-sided ends).
TEST(IdentifyFilter, CentralDifferencesExactForQuadratics) {
  const double h = 0.01;
  Eigen::VectorXd x(50), d(50);
  for (int i = 0; i < 50; ++i) {
    const double t = i * h;
    x[i] = 3 * t * t - 2 * t + 1;
    d[i] = 6 * t - 2;
  }
  EXPECT_LT((central_difference(x, h) - d).cwiseAbs().maxCoeff(), 1e-10);
}

TEST(IdentifyFilter, LinearInterpolationOntoAGrid) {
  Eigen::VectorXd t(4), x(4), grid(5);
  t << 0, 1, 3, 4;
  x << 0, 2, 6, 4;
  grid << 0, 0.5, 2, 3.5, 4;
  Eigen::VectorXd expected(5);
  expected << 0, 1, 4, 5, 4;
  EXPECT_LT((interpolate_linear(t, x, grid) - expected).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(IdentifyPaths, EnvironmentExpansionWithDefault) {
  ::setenv("MRAC_TEST_ID_DIR", "/data/arm", 1);
  EXPECT_EQ(expand_environment("${MRAC_TEST_ID_DIR:-../x}/a.csv", "p"), "/data/arm/a.csv");
  ::unsetenv("MRAC_TEST_ID_DIR");
  EXPECT_EQ(expand_environment("${MRAC_TEST_ID_DIR:-../x}/a.csv", "p"), "../x/a.csv");
  EXPECT_EQ(expand_environment("plain/a.csv", "p"), "plain/a.csv");
  try {
    expand_environment("${MRAC_TEST_ID_DIR}/a.csv", "identify.log.file");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "identify.log.file");
    EXPECT_NE(e.rule().find("MRAC_TEST_ID_DIR is not set"), std::string::npos);
  }
}

}  // namespace
}  // namespace mrac::identify
