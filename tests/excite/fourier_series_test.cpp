// The Fourier series of mrac excite against closed forms and finite differences.
#include "excite/fourier_series.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <numbers>
#include <random>

#include "test_util.h"

namespace mrac::testing {
namespace {

using excite::FourierSeries;

Eigen::MatrixXd random_coefficients(const FourierSeries& f, int joints, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g;
  Eigen::MatrixXd C(f.coefficients(), joints);
  for (int j = 0; j < joints; ++j) {
    Eigen::VectorXd z(f.free_variables());
    for (auto& x : z) x = g(rng);
    C.col(j) = f.null_basis() * z;
  }
  return C;
}

TEST(FourierSeries, NullBasisIsOrthonormalAndSatisfiesTheRestConditions) {
  for (int N : {2, 3, 5, 10, 20}) {
    const FourierSeries f(N, 7.0);
    const Eigen::MatrixXd& B = f.null_basis();
    ASSERT_EQ(B.rows(), 2 * N);
    ASSERT_EQ(B.cols(), 2 * N - 2);
    // Householder QR: orthonormal to a few rounding errors of a 2N-dimensional product.
    EXPECT_TRUE(matrices_near(B.transpose() * B, Eigen::MatrixXd::Identity(2 * N - 2, 2 * N - 2), 1e-13));
    for (int c = 0; c < B.cols(); ++c) {
      double sum_a = 0, sum_kb = 0;
      for (int k = 0; k < N; ++k) {
        sum_a += B(k, c);
        sum_kb += (k + 1) * B(N + k, c);
      }
      EXPECT_NEAR(sum_a, 0, 1e-13) << "N " << N;
      EXPECT_NEAR(sum_kb, 0, 1e-12) << "N " << N;
    }
  }
}

TEST(FourierSeries, StartsAndEndsAtRestAtQ0OverEveryPeriod) {
  const FourierSeries f(6, 4.0);
  const Eigen::Vector3d q0(0.3, -0.2, 1.0);
  const Eigen::MatrixXd C = random_coefficients(f, 3, 7);
  Eigen::VectorXd t(4);
  t << 0.0, 4.0, 8.0, 400.0;  // whole periods, including a long run (phase reduced per period)
  const excite::SampledTrajectory s = excite::sample(f, q0, C, t);
  for (int i = 0; i < t.size(); ++i) {
    // 1e-12: coefficients of order 1 times sums of N sines evaluated at multiples of 2 pi.
    EXPECT_TRUE(matrices_near(s.q.row(i).transpose(), q0, 1e-12)) << "t " << t[i];
    EXPECT_TRUE(matrices_near(s.qd.row(i).transpose(), Eigen::Vector3d::Zero(), 1e-12)) << "t " << t[i];
    EXPECT_TRUE(matrices_near(s.qdd.row(i).transpose(), Eigen::Vector3d::Zero(), 1e-11)) << "t " << t[i];
  }
}

TEST(FourierSeries, VelocityAndAccelerationAreTheDerivatives) {
  const FourierSeries f(5, 3.0);
  const Eigen::Vector2d q0(0.1, 0.2);
  const Eigen::MatrixXd C = random_coefficients(f, 2, 11);
  const double h = 1e-5;
  for (double t : {0.1, 0.77, 1.9, 2.95}) {
    Eigen::Vector3d times(t - h, t, t + h);
    const excite::SampledTrajectory s = excite::sample(f, q0, C, times);
    // Central differences: error h^2/6 |q'''| <= 1e-10 * (w N)^3 |c| ~ 1e-7 here, plus rounding
    // |q| eps / h ~ 1e-11.
    EXPECT_TRUE(matrices_near(((s.q.row(2) - s.q.row(0)) / (2 * h)).transpose(), s.qd.row(1).transpose(), 1e-6));
    EXPECT_TRUE(matrices_near(((s.qd.row(2) - s.qd.row(0)) / (2 * h)).transpose(), s.qdd.row(1).transpose(), 1e-5));
  }
}

TEST(FourierSeries, OneHarmonicPairHasTheClosedForm) {
  // N = 2 leaves 2 free coefficients per joint; c = (a1, a2, b1, b2) = (1, -1, 0, 0) satisfies
  // the rest conditions: q = q0 + sin(w t) / w - sin(2 w t) / (2 w).
  const double T = 2.0, w = 2 * std::numbers::pi / T;
  const FourierSeries f(2, T);
  Eigen::MatrixXd C(4, 1);
  C << 1, -1, 0, 0;
  Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(9, 0, T);
  const excite::SampledTrajectory s = excite::sample(f, Eigen::VectorXd::Constant(1, 0.5), C, t);
  for (int i = 0; i < t.size(); ++i) {
    EXPECT_NEAR(s.q(i, 0), 0.5 + std::sin(w * t[i]) / w - std::sin(2 * w * t[i]) / (2 * w), 1e-14);
    EXPECT_NEAR(s.qd(i, 0), std::cos(w * t[i]) - std::cos(2 * w * t[i]), 1e-14);
    EXPECT_NEAR(s.qdd(i, 0), -w * std::sin(w * t[i]) + 2 * w * std::sin(2 * w * t[i]), 1e-13);
  }
}

}  // namespace
}  // namespace mrac::testing
