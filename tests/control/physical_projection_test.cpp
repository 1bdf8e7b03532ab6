// The physically consistent estimate of a chain's MRAC (control/physical_projection.h), against
// oracles: finite differences and the eigenvalues for the pseudo-inertia's soft minimum, the
// KKT conditions for the multipliers' QP, the base-parameter law and eq. (16) where no body
// constraint acts, and D(q, theta_hat) over a closed-loop run.
#include "control/physical_projection.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <functional>
#include <nlohmann/json.hpp>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "control/controller.h"
#include "control/projection.h"
#include "robot/chain_model.h"
#include "robot/pseudo_inertia.h"
#include "robot/robot_model.h"
#include "robot/serial_chain.h"
#include "sim/simulator.h"
#include "test_util.h"

namespace mrac {
namespace {

using Json = nlohmann::json;
using namespace mrac::testing;
using Vector10d = Eigen::Matrix<double, 10, 1>;

// A random physical body: mass, centre of mass and a rotated inertia with the triangle
// inequality, as standard parameters about a body origin away from the centre of mass.
Vector10d random_body(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1), pos(0.2, 1);
  const double m = 3 * pos(rng);
  const Eigen::Vector3d c = 0.3 * Eigen::Vector3d(u(rng), u(rng), u(rng));
  const Eigen::Vector3d d(pos(rng), pos(rng), pos(rng));
  const Eigen::Matrix3d R = Eigen::Quaterniond(Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
  const Eigen::Matrix3d Ic = 0.05 * R * Eigen::Vector3d(d[1] + d[2], d[0] + d[2], d[0] + d[1]).asDiagonal() * R.transpose();
  const Eigen::Matrix3d I = Ic + m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  Vector10d p;
  p << m, m * c, I(0, 0), I(0, 1), I(0, 2), I(1, 1), I(1, 2), I(2, 2);
  return p;
}

// A central difference with the step h = 1e-4 tau: the soft minimum curves on the scale tau, so
// the truncation error h^2 f''' / 6 ~ 2e-9 |g|, and rounding eps lambda / h ~ 2e-11; the
// gradient's entries are of order 1.
constexpr double kFdStepOfTau = 1e-4;
constexpr double kFdTolerance = 1e-7;

TEST(PseudoInertia, SoftMinimumBracketsTheSmallestEigenvalueAndItsGradientIsTheDerivative) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    Vector10d p = random_body(rng);
    const Eigen::Vector4d lambda = Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(pseudo_inertia(p.data())).eigenvalues();
    const double tau = 0.05 * lambda[0];
    double g[10], gmin[10];
    const double soft = pseudo_inertia_soft_min(p.data(), tau, g);
    EXPECT_NEAR(pseudo_inertia_min_eigenvalue(p.data(), gmin), lambda[0], 1e-14 * lambda[3]);
    EXPECT_LE(soft, lambda[0]);
    EXPECT_GE(soft, lambda[0] - tau * std::log(4.0) - 1e-15);
    for (int k = 0; k < 10; ++k) {
      Vector10d a = p, b = p;
      const double h = kFdStepOfTau * tau;
      a[k] += h, b[k] -= h;
      const double fd = (pseudo_inertia_soft_min(a.data(), tau) - pseudo_inertia_soft_min(b.data(), tau)) / (2 * h);
      EXPECT_NEAR(g[k], fd, kFdTolerance) << "trial " << trial << ", parameter " << k;
    }
  }
}

TEST(PseudoInertia, SoftMinimumIsSmoothWhereTheSmallestEigenvalueIsDouble) {
  // A uniform cylinder about its centre: two equal smallest eigenvalues (the radial second
  // moments m r^2 / 4 when its length makes them the smallest), where lambda_min's gradient jumps.
  const double m = 2, r = 0.3, h = 0.1;
  Vector10d p = Vector10d::Zero();
  p[0] = m;
  p[4] = p[7] = m * (3 * r * r + h * h) / 12;
  p[9] = m * r * r / 2;
  const Eigen::Vector4d lambda = Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(pseudo_inertia(p.data())).eigenvalues();
  ASSERT_LT(lambda[0], lambda[2]);
  const double tau = 0.05 * lambda[0];
  double g0[10], g1[10], g2[10];
  pseudo_inertia_soft_min(p.data(), tau, g0);
  Vector10d a = p, b = p;
  a[4] += 1e-9, b[7] += 1e-9;  // split the double eigenvalue one way, then the other
  pseudo_inertia_soft_min(a.data(), tau, g1);
  pseudo_inertia_soft_min(b.data(), tau, g2);
  for (int k = 0; k < 10; ++k) {
    EXPECT_NEAR(g1[k], g0[k], 1e-6) << k;
    EXPECT_NEAR(g2[k], g0[k], 1e-6) << k;
  }
}

// KKT of min 1/2 l^T M l + b^T l, l >= 0, the certificate of the convex QP's optimum.
TEST(BoundQp, SolutionsSatisfyTheOptimalityConditions) {
  std::mt19937 rng(3);
  std::normal_distribution<double> z;
  for (int trial = 0; trial < 300; ++trial) {
    const int k = 1 + trial % 12;
    Eigen::MatrixXd A(k + 2, k);
    for (int i = 0; i < A.size(); ++i) A.data()[i] = z(rng);
    Eigen::MatrixXd M = A.transpose() * A;
    if (trial % 3 == 0) M.diagonal().setOnes(), M = 0.5 * (M + M.transpose());  // nearly orthogonal normals
    Eigen::VectorXd b(k);
    for (int i = 0; i < k; ++i) b[i] = z(rng);
    M = (M + M.transpose()).eval() / 2;
    if (Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M).eigenvalues()[0] <= 1e-3) continue;
    BoundQp qp;
    qp.reserve(16);
    qp.M.topLeftCorner(k, k) = M;
    qp.b.head(k) = b;
    qp.solve(k, 1e-12);
    const Eigen::VectorXd l = qp.l.head(k);
    const Eigen::VectorXd r = b + M * l;
    for (int a = 0; a < k; ++a) {
      EXPECT_GE(l[a], 0) << "trial " << trial;
      EXPECT_GE(r[a], -1e-9) << "trial " << trial;
      EXPECT_LE(std::abs(l[a] * r[a]), 1e-9) << "trial " << trial;
    }
  }
}

Design ur5_design(const std::function<void(Json&)>& edit = {}) {
  Json j = Json::parse(read_text(source_path("data/examples/arms/ur5_mrac.json")));
  j["robot"]["urdf"]["file"] = source_path("data/examples/arms/ur5_like.urdf");
  if (edit) edit(j);
  return parse_design(j.dump(), "ur5.json");
}

struct Ur5 {
  Design design = ur5_design();
  std::unique_ptr<RobotModel> model = make_robot_model(design.robot);
  const ChainRobotModel& chain = dynamic_cast<const ChainRobotModel&>(*model);
  Eigen::VectorXd nominal = chain.chain().standard_parameters();
  const Eigen::MatrixXd& K = chain.base().K;
  int p = static_cast<int>(K.rows());
};

Eigen::VectorXd random_direction(int p, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> z;
  Eigen::VectorXd d(p);
  for (int i = 0; i < p; ++i) d[i] = z(rng);
  return d;
}

TEST(ChainPhysicalProjection, WhereNothingActsThetaHatFollowsTheBaseParameterLaw) {
  Ur5 arm;
  const MracSpec& spec = arm.design.controller.mrac;
  ChainPhysicalProjection proj(arm.K, arm.nominal, arm.nominal, spec.gamma, spec.projection, spec.projection.consistency_margin);
  const Eigen::VectorXd pi = 1.02 * arm.nominal;  // inside every bound and far above every floor
  Eigen::VectorXd theta = arm.K * pi, dpi(pi.size());
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const Eigen::VectorXd d = random_direction(arm.p, seed);
    proj.rate(pi.data(), theta, d, dpi.data());
    const Eigen::VectorXd expected = spec.gamma.cwiseProduct(d);
    // K K+ = I to rounding: relative 1e-12 of the update's size.
    EXPECT_LE((arm.K * dpi - expected).norm(), 1e-12 * expected.norm()) << "seed " << seed;
  }
}

TEST(ChainPhysicalProjection, ABoxAloneActsAsEquationSixteen) {
  Ur5 arm;
  const MracSpec& spec = arm.design.controller.mrac;
  const Eigen::VectorXd pi = arm.nominal;
  const Eigen::VectorXd theta = arm.K * pi;
  // Bounds moved so that three adapted parameters are beyond them (two above, one below), by a
  // fraction of delta: the estimate is within the projection's reach and every body physical.
  ProjectionSpec pr = spec.projection;
  std::vector<int> moved;
  for (int j = 0; j < arm.p && moved.size() < 3; ++j) {
    if (!(spec.gamma[j] > 0)) continue;
    if (moved.size() == 1) pr.lower[j] = theta[j] + 0.3 * pr.delta[j];
    else pr.upper[j] = theta[j] - 0.4 * pr.delta[j];
    moved.push_back(j);
  }
  ASSERT_EQ(moved.size(), 3u);
  ChainPhysicalProjection proj(arm.K, arm.nominal, arm.nominal, spec.gamma, pr, spec.projection.consistency_margin);
  ASSERT_TRUE(proj.admissible(pi.data()));
  Eigen::VectorXd dpi(pi.size());
  for (unsigned seed = 1; seed <= 8; ++seed) {
    const Eigen::VectorXd d = random_direction(arm.p, seed);
    proj.rate(pi.data(), theta, d, dpi.data());
    const Eigen::VectorXd got = arm.K * dpi;
    for (int j = 0; j < arm.p; ++j) {
      const double expected = project(theta[j], spec.gamma[j] * d[j], pr.lower[j], pr.upper[j], pr.delta[j]);
      // K K+ = I to rounding: relative 1e-12 of the largest rate.
      EXPECT_NEAR(got[j], expected, 1e-12 * spec.gamma.cwiseProduct(d).cwiseAbs().maxCoeff()) << "seed " << seed << ", j " << j;
    }
  }
}

TEST(ChainPhysicalProjection, ABodyAtItsFloorIsNotLoweredAndTheLyapunovFunctionStillDecreases) {
  Ur5 arm;
  const MracSpec& spec = arm.design.controller.mrac;
  ProjectionSpec wide = spec.projection;  // no box acts: the body constraint alone
  wide.lower.setConstant(-1e6), wide.upper.setConstant(1e6);
  ChainPhysicalProjection proj(arm.K, arm.nominal, arm.nominal, spec.gamma, wide, spec.projection.consistency_margin);
  const int body = 5;
  // pi_hat: body 5 shrunk about its origin (J scaled) until its soft minimum is at the floor.
  Eigen::VectorXd pi = arm.nominal;
  const double tau = proj.body_softness(body);
  double lo = 0, hi = 1;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    Eigen::VectorXd t = arm.nominal;
    t.segment<10>(10 * body) *= mid;
    (pseudo_inertia_soft_min(t.data() + 10 * body, tau) > proj.body_floor(body) ? hi : lo) = mid;
  }
  pi.segment<10>(10 * body) *= hi;
  const Eigen::VectorXd theta = arm.K * pi;
  const Eigen::MatrixXd& gain = proj.gain();
  const Eigen::VectorXd pi_star = arm.nominal;  // a physical parameter set above the floors
  double g[10];
  pseudo_inertia_soft_min(pi.data() + 10 * body, tau, g);
  Eigen::VectorXd normal = Eigen::VectorXd::Zero(pi.size());
  normal.segment<10>(10 * body) = Eigen::Map<const Vector10d>(g);
  // Concavity: n . (pi_hat - pi*) <= softmin(pi_hat) - softmin(pi*) < 0, so a correction
  // Gamma_pi n mu with mu >= 0 can only lower (pi_hat - pi*)^T Gamma_pi^-1 (pi_hat - pi*)'.
  ASSERT_LT(normal.dot(pi - pi_star), 0);
  int lowered = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const Eigen::VectorXd d = random_direction(arm.p, seed);
    Eigen::VectorXd dpi(pi.size());
    proj.rate(pi.data(), theta, d, dpi.data());
    const Eigen::VectorXd d0 = gain * arm.K.transpose() * d;
    const double free_rate = normal.dot(d0), rate = normal.dot(dpi);
    lowered += free_rate < 0;
    EXPECT_GE(rate, -1e-10 * std::abs(free_rate)) << "seed " << seed;  // fully removed at the floor
    const Eigen::VectorXd gn = gain * normal;
    const double mu = normal.dot(dpi - d0) / normal.dot(gn);
    EXPECT_GE(mu * normal.dot(gn), -1e-12 * normal.norm() * d0.norm()) << "seed " << seed;  // rounding
    EXPECT_LE((dpi - d0 - mu * gn).norm(), 1e-12 * d0.norm()) << "seed " << seed << ": the correction is along Gamma_pi n";
  }
  EXPECT_GT(lowered, 3) << "the directions must include ones the unconstrained law would lower the body by";
}

TEST(ChainPhysicalProjection, LiftsAScaledEstimateAndRefusesOneNoBodiesHave) {
  Ur5 arm;
  const PhysicalLift scaled = lift_to_physical(arm.K, arm.nominal, 0.7 * arm.K * arm.nominal, 0.1);
  EXPECT_EQ(scaled.body, -1);
  EXPECT_EQ(scaled.armature, -1);
  EXPECT_LE((arm.K * scaled.pi - 0.7 * arm.K * arm.nominal).norm(), 1e-12 * (arm.K * arm.nominal).norm());
  const PhysicalLift none = lift_to_physical(arm.K, arm.nominal, -arm.K * arm.nominal, 0.1);  // negative masses
  EXPECT_TRUE(none.body >= 0 || none.armature >= 0);
  EXPECT_LT(none.value, 0);
}

// The paper's run (data/paper/mrac.json: estimates from 0.75 theta, Gamma = 0.1, bounds
// [0.5, 1.5] theta) on the paper's arm described as a URDF chain: with the paper's law the
// estimate leaves the physical set (as the closed form's does: docs/theory.md, "Physical
// estimates"), and D(q, theta_hat) turns indefinite; with the physically consistent projection it
// stays positive definite, checked on a grid of q2 (D depends on q2 only) at every logged row.
struct InertiaOverRun {
  double min_eigenvalue = 0;  // smallest eigenvalue of D(q, theta_hat(t)) over t and the grid [kg m^2]
  double max_error = 0;       // [rad], joint 1
  bool diverged = false;
};

InertiaOverRun paper_run_on_the_chain(bool physical, bool discrete = false) {
  const Design design = parse_design(paper_run_on_chain(physical, discrete), "paper_on_chain.json");
  const auto model = make_robot_model(design.robot);
  const int p = model->num_parameters();
  const std::size_t first = log_columns(design).size() - static_cast<std::size_t>(p);
  InertiaOverRun out;
  out.min_eigenvalue = std::numeric_limits<double>::infinity();
  Eigen::MatrixXd D(2, 2);
  const SimulationResult r = simulate(design, [&](const std::vector<double>& row) {
    const Eigen::VectorXd theta = Eigen::Map<const Eigen::VectorXd>(row.data() + first, p);
    for (int k = 0; k < 36; ++k) {
      const Eigen::VectorXd q = Eigen::Vector2d(0, -M_PI + k * M_PI / 18);
      model->mass_matrix(theta, q, D);
      out.min_eigenvalue = std::min(out.min_eigenvalue, Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(D).eigenvalues()[0]);
    }
  });
  out.max_error = r.joints.at(0).max_abs_error;
  out.diverged = r.diverged;
  return out;
}

TEST(ChainPhysicalProjection, KeepsThePapersRunPhysicalWhereThePapersLawDoesNot) {
  const InertiaOverRun free = paper_run_on_the_chain(false), kept = paper_run_on_the_chain(true);
  std::printf("min eigenvalue of D(q, theta_hat) over the run: paper's law %.4g, physically consistent %.4g kg m^2; "
              "max |e1| %.4f / %.4f rad\n", free.min_eigenvalue, kept.min_eigenvalue, free.max_error, kept.max_error);
  EXPECT_FALSE(free.diverged);
  EXPECT_FALSE(kept.diverged);
  EXPECT_LT(free.min_eigenvalue, 0) << "the case must show what the projection prevents";
  EXPECT_GT(kept.min_eigenvalue, 0);
  // The discrete-time MRAC (1 kHz, ZOH): the step shortened to stay admissible at every sample.
  const InertiaOverRun sampled = paper_run_on_the_chain(true, true);
  std::printf("sampled at 1 kHz: min eigenvalue %.4g kg m^2, max |e1| %.4f rad\n", sampled.min_eigenvalue, sampled.max_error);
  EXPECT_FALSE(sampled.diverged);
  EXPECT_GT(sampled.min_eigenvalue, 0);
}

// theory.md's stiff case: the URDF arm (slender links) from 0.6 theta with a 0.5 rad step over
// 2 s, where the law pushes hard against the physical set. It completes; the right-hand sides
// it takes are the figure that keeps the projection opt-in.
TEST(ChainPhysicalProjection, CompletesTheStiffCaseOfSlenderLinks) {
  long rhs[2] = {0, 0};
  for (const bool physical : {false, true}) {
    Json j = Json::parse(paper_run_on_chain(physical, false, 2.0));
    j["scenario"]["reference"]["amplitude"] = 0.5;
    j["scenario"]["theta_hat0_scale"] = 0.6;
    const SimulationResult r = simulate(parse_design(j.dump(), "stiff_case.json"));
    EXPECT_FALSE(r.diverged) << r.divergence_reason;
    rhs[physical] = r.rhs_evaluations;
  }
  std::printf("stiff case: %ld right-hand sides with the projection, %ld without\n", rhs[1], rhs[0]);
}

}  // namespace
}  // namespace mrac
