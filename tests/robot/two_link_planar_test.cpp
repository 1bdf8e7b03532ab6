// Oracles for the two-link arm: the regressor identity Y theta = D a + C q' + g, the
// skew-symmetry of D' - 2C (D' by central finite differences along q'), D against the closed
// form built from the physical parameters, and the gravity offset.
#include "robot/robot_model.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <random>

#include "test_util.h"

namespace mrac {
namespace {

// Exact identities in floating point up to rounding of O(10) operations on O(10) numbers.
constexpr double kRounding = 1e-12;
// Central difference with h = 1e-6: truncation ~h^2 |D'''| ~ 1e-11, rounding ~eps |D| / h ~ 1e-9.
constexpr double kFiniteDifference = 1e-7;

Eigen::VectorXd random_vector(std::mt19937& rng, int n, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = u(rng);
  return v;
}

Eigen::VectorXd paper_theta() {
  Eigen::VectorXd t(5);
  t << 8.33, 1.67, 2.5, 10, 2.5;
  return t;
}

TEST(TwoLinkPlanar, RegressorTimesThetaIsTheEquationOfMotion) {
  std::mt19937 rng(1);
  TwoLinkPlanar model(9.81, 0.3);
  Eigen::MatrixXd D(2, 2), C(2, 2), Y(2, 5);
  Eigen::VectorXd g(2);
  for (int trial = 0; trial < 500; ++trial) {
    const Eigen::VectorXd theta = random_vector(rng, 5, 10.0);
    const Eigen::VectorXd q = random_vector(rng, 2, 4.0), qd = random_vector(rng, 2, 5.0),
                          a = random_vector(rng, 2, 20.0);
    model.mass_matrix(theta, q, D);
    model.coriolis(theta, q, qd, C);
    model.gravity(theta, q, g);
    model.regressor(q, qd, a, Y);
    ASSERT_TRUE(testing::matrices_near(Y * theta, D * a + C * qd + g, kRounding * 1e3));
  }
}

// The closed form the simulator's plant uses: its q'' put back into the equation of motion
// (through the regressor, which shares no code with it) gives tau again, and it agrees with
// factoring D. Random physical arms (masses, lengths, offsets) keep D positive definite.
TEST(TwoLinkPlanar, ForwardDynamicsSolvesTheEquationOfMotion) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> mass(0.5, 20.0), length(0.2, 2.0);
  TwoLinkPlanar model(9.81, -0.7);
  Eigen::MatrixXd D(2, 2), C(2, 2), Y(2, 5);
  Eigen::VectorXd g(2), qdd(2);
  for (int trial = 0; trial < 500; ++trial) {
    const double m1 = mass(rng), m2 = mass(rng), l1 = length(rng), l2 = length(rng);
    Eigen::VectorXd theta(5);  // point masses at the link ends (the paper's section 4 arm)
    theta << m1 * l1 * l1, m2 * l2 * l2, m2 * l1 * l2, (m1 + m2) * l1, m2 * l2;
    theta[0] += m2 * l1 * l1;
    const Eigen::VectorXd q = random_vector(rng, 2, 4.0), qd = random_vector(rng, 2, 5.0),
                          tau = random_vector(rng, 2, 200.0);
    ASSERT_TRUE(model.forward_dynamics(theta, q, qd, tau, qdd));
    model.regressor(q, qd, qdd, Y);
    // Residual of O(10) products of terms up to |theta| |qdd| ~ 1e4: 1e3 ulps of that size.
    const double scale = theta.cwiseAbs().maxCoeff() * (qdd.cwiseAbs().maxCoeff() + 25.0) + tau.cwiseAbs().maxCoeff();
    ASSERT_TRUE(testing::matrices_near(Y * theta, tau, kRounding * scale));
    model.mass_matrix(theta, q, D);
    model.coriolis(theta, q, qd, C);
    model.gravity(theta, q, g);
    const Eigen::VectorXd factored = D.llt().solve(tau - C * qd - g);
    ASSERT_TRUE(testing::matrices_near(qdd, factored, kRounding * scale / D.eigenvalues().real().minCoeff()));
  }
}

TEST(TwoLinkPlanar, DdotMinusTwoCIsSkewSymmetric) {
  std::mt19937 rng(2);
  TwoLinkPlanar model;
  const Eigen::VectorXd theta = paper_theta();
  Eigen::MatrixXd Dp(2, 2), Dm(2, 2), C(2, 2);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::VectorXd q = random_vector(rng, 2, 4.0), qd = random_vector(rng, 2, 5.0);
    const double h = 1e-6;
    model.mass_matrix(theta, q + h * qd, Dp);
    model.mass_matrix(theta, q - h * qd, Dm);
    const Eigen::MatrixXd Ddot = (Dp - Dm) / (2 * h);
    model.coriolis(theta, q, qd, C);
    const Eigen::MatrixXd N = Ddot - 2 * C;
    ASSERT_TRUE(testing::matrices_near(N, Eigen::MatrixXd(-N.transpose()), kFiniteDifference * 10));
  }
}

TEST(TwoLinkPlanar, MassMatrixMatchesTheClosedFormOfThePhysicalArm) {
  // The paper's arm: m = (10, 5), l = (1, 1), lc = l/2, I = m l^2 / 12.
  const double m1 = 10, m2 = 5, l1 = 1, lc1 = 0.5, lc2 = 0.5, I1 = 10.0 / 12, I2 = 5.0 / 12;
  Eigen::VectorXd theta(5);
  theta << m1 * lc1 * lc1 + I1 + m2 * l1 * l1, I2 + m2 * lc2 * lc2, m2 * l1 * lc2, m1 * lc1 + m2 * l1, m2 * lc2;
  TwoLinkPlanar model;
  Eigen::MatrixXd D(2, 2);
  for (double q2 : {0.0, 0.7, -2.0, 3.1}) {
    model.mass_matrix(theta, Eigen::Vector2d(0.4, q2), D);
    // Textbook two-link inertia matrix (e.g. Spong, Hutchinson and Vidyasagar, ch. 7).
    const double c = std::cos(q2);
    Eigen::Matrix2d expected;
    expected << m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2 * l1 * lc2 * c) + I1 + I2,
        m2 * (lc2 * lc2 + l1 * lc2 * c) + I2, m2 * (lc2 * lc2 + l1 * lc2 * c) + I2, m2 * lc2 * lc2 + I2;
    EXPECT_TRUE(testing::matrices_near(D, expected, kRounding * 10));
    EXPECT_GT(D.determinant(), 0);
  }
}

TEST(TwoLinkPlanar, GravityOffsetTurnsTheZero) {
  // With q1_offset = -pi/2 the arm hangs down at q = 0: no gravity torque there.
  TwoLinkPlanar hanging(9.81, -M_PI / 2), horizontal(9.81, 0.0);
  Eigen::VectorXd g(2);
  hanging.gravity(paper_theta(), Eigen::Vector2d(0, 0), g);
  EXPECT_TRUE(testing::matrices_near(g, Eigen::Vector2d(0, 0), kRounding * 100));
  horizontal.gravity(paper_theta(), Eigen::Vector2d(0, 0), g);
  EXPECT_TRUE(testing::matrices_near(g, Eigen::Vector2d(9.81 * 12.5, 9.81 * 2.5), kRounding * 100));
}

TEST(TwoLinkPlanar, InertiaOnlyParametersHaveZeroColumnsWithoutAcceleration) {
  std::mt19937 rng(5);
  TwoLinkPlanar model;
  Eigen::MatrixXd Y(2, 5);
  for (int trial = 0; trial < 20; ++trial) {
    model.regressor(random_vector(rng, 2, 3), random_vector(rng, 2, 3), Eigen::Vector2d::Zero(), Y);
    for (int j : model.inertia_only_parameters()) EXPECT_EQ(Y.col(j).norm(), 0.0);
  }
}

// The model keeps the latest angles' sines and cosines: calls in any order, with angles that
// repeat, that change in one joint only, or that differ only in the sign of a zero, give the
// bits a model fresh for each call gives. (A cache compared by value would return sin(-0) = -0
// for +0: Y(1, 2) = c2 a1 + s2 q1'^2 is then -0 with a1 = -0 and q1' = 0, where it is +0.)
TEST(TwoLinkPlanar, KeptSinesAndCosinesGiveTheBitsOfAFreshModel) {
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> pick(0, 5);
  const Eigen::VectorXd theta = paper_theta();
  TwoLinkPlanar kept(9.81, 0.2);
  Eigen::MatrixXd Y(2, 5), Y_fresh(2, 5);
  Eigen::VectorXd qdd(2), qdd_fresh(2);
  Eigen::VectorXd q = random_vector(rng, 2, 3.0);
  int checked_zero_sign = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    switch (pick(rng)) {
      case 0: q = random_vector(rng, 2, 3.0); break;
      case 1: q[0] = random_vector(rng, 1, 3.0)[0]; break;  // joint 2's angle repeats
      case 2: q[1] = random_vector(rng, 1, 3.0)[0]; break;  // joint 1's angle repeats
      case 3: q[1] = std::signbit(q[1]) ? 0.0 : -0.0; break;  // only the zero's sign changes
      default: break;                                         // the same q again
    }
    const bool zero_case = q[1] == 0;
    const Eigen::VectorXd qd = zero_case ? Eigen::VectorXd(Eigen::Vector2d(0.0, 0.4)) : random_vector(rng, 2, 5.0);
    const Eigen::VectorXd a = zero_case ? Eigen::VectorXd(Eigen::Vector2d(-0.0, 1.0)) : random_vector(rng, 2, 20.0);
    const Eigen::VectorXd tau = random_vector(rng, 2, 100.0);
    kept.regressor(q, qd, a, Y);
    TwoLinkPlanar(9.81, 0.2).regressor(q, qd, a, Y_fresh);
    ASSERT_TRUE(kept.forward_dynamics(theta, q, qd, tau, qdd));
    ASSERT_TRUE(TwoLinkPlanar(9.81, 0.2).forward_dynamics(theta, q, qd, tau, qdd_fresh));
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 5; ++j)
        ASSERT_EQ(std::signbit(Y(i, j)), std::signbit(Y_fresh(i, j))) << "trial " << trial << " Y(" << i << ", " << j << ")";
      ASSERT_EQ(std::signbit(qdd[i]), std::signbit(qdd_fresh[i])) << "trial " << trial;
    }
    ASSERT_TRUE(testing::matrices_near(Y, Y_fresh, 0.0)) << "trial " << trial;
    ASSERT_TRUE(testing::matrices_near(qdd, qdd_fresh, 0.0)) << "trial " << trial;
    if (zero_case) ++checked_zero_sign;
  }
  EXPECT_GT(checked_zero_sign, 100);  // the signed-zero case came up
}

}  // namespace
}  // namespace mrac
