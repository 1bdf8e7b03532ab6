// The physically consistent estimate of a chain's MRAC (control/physical_projection.h), against
// oracles: linearity and the eigenvalues for the pseudo-inertia's cuts, the KKT conditions for
// the multipliers' QP, the base-parameter law and eq. (16) for the rate, the variational
// inequality of the nearest point for the projection, and D(q, theta_hat) over a closed-loop run.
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
#include "control/mrac_controller.h"
#include "control/projection.h"
#include "robot/chain_model.h"
#include "robot/pseudo_inertia.h"
#include "robot/robot_model.h"
#include "robot/serial_chain.h"
#include "sim/simulation_outputs.h"
#include "sim/simulator.h"
#include "synth/design_synthesis.h"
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

// v^T J(pi) v is linear in pi, so its gradient g satisfies v^T J(pi) v = g . pi exactly: the
// identity to rounding (1e-14 of the largest term), on random bodies and directions; and the
// smallest eigenvalue's gradient is the form's at its eigenvector.
TEST(PseudoInertia, TheFormsGradientIsExactAndGivesTheSmallestEigenvaluesGradient) {
  std::mt19937 rng(7);
  std::normal_distribution<double> z;
  for (int trial = 0; trial < 50; ++trial) {
    const Vector10d p = random_body(rng);
    const Eigen::Vector4d v = Eigen::Vector4d(z(rng), z(rng), z(rng), z(rng)).normalized();
    double g[10];
    pseudo_inertia_form_gradient(v, g);
    const double form = v.dot(pseudo_inertia(p.data()) * v);
    EXPECT_NEAR(Eigen::Map<const Vector10d>(g).dot(p), form, 1e-14 * p.cwiseAbs().maxCoeff()) << "trial " << trial;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(pseudo_inertia(p.data()));
    double gmin[10], gv[10];
    EXPECT_NEAR(pseudo_inertia_min_eigenvalue(p.data(), gmin), eig.eigenvalues()[0], 1e-14 * eig.eigenvalues()[3]);
    pseudo_inertia_form_gradient(eig.eigenvectors().col(0), gv);
    for (int k = 0; k < 10; ++k) EXPECT_NEAR(gmin[k], gv[k], 1e-12) << "trial " << trial;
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

// A warm start, as project()'s later rounds make it: the first cuts solved, more added, the solve
// continued from the last multipliers (the new cuts at 0; those violated there enter at once).
TEST(BoundQp, WarmStartsSatisfyTheOptimalityConditions) {
  std::mt19937 rng(7);
  std::normal_distribution<double> z;
  int warm_solves = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int k = 2 + trial % 14, k0 = 1 + trial % (k - 1);
    Eigen::MatrixXd A(k + 2, k);
    for (int i = 0; i < A.size(); ++i) A.data()[i] = z(rng);
    Eigen::MatrixXd M = A.transpose() * A;
    if (trial % 3 == 0) M.diagonal().setOnes();  // nearly orthogonal normals
    M = (M + M.transpose()).eval() / 2;
    if (Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M).eigenvalues()[0] <= 1e-3) continue;
    Eigen::VectorXd b(k);
    for (int i = 0; i < k; ++i) b[i] = z(rng);
    BoundQp qp;
    qp.reserve(16);
    qp.M.topLeftCorner(k, k) = M;
    qp.b.head(k) = b;
    qp.solve(k0, 1e-12);
    for (int a = k0; a < k; ++a) qp.l[a] = 0;
    warm_solves += qp.solve(k, 1e-12, true);
    const Eigen::VectorXd l = qp.l.head(k), r = b + M * l;
    for (int a = 0; a < k; ++a) {
      EXPECT_GE(l[a], 0) << "trial " << trial;
      EXPECT_GE(r[a], -1e-9) << "trial " << trial;
      EXPECT_LE(std::abs(l[a] * r[a]), 1e-9) << "trial " << trial;
    }
  }
  EXPECT_GT(warm_solves, 100);
}

// A warm solve keeps the last solve's factor (project()'s rounds only add cuts); reserve() starts
// a new problem, whose warm solve must not reuse it: the same multipliers as a fresh object's.
TEST(BoundQp, AWarmSolveAfterReserveFactorsAfresh) {
  const auto warm = [](BoundQp& qp) {
    qp.M.topLeftCorner(2, 2) << 2, 0.5, 0.5, 1;
    qp.b.head(2) << -1, -1;
    qp.l.head(2) << 1, 1;
    qp.solve(2, 1e-12, true);
    return Eigen::Vector2d(qp.l[0], qp.l[1]);
  };
  BoundQp fresh, reused;
  fresh.reserve(4);
  reused.reserve(4);
  reused.M.topLeftCorner(2, 2) = Eigen::Matrix2d::Identity();
  reused.b.head(2) << -1, -1;
  reused.solve(2, 1e-12);  // a factor of another M, both constraints passive
  reused.reserve(4);
  const Eigen::Vector2d expected(2.0 / 7, 6.0 / 7);  // M l = -b: 2 l0 + l1 / 2 = 1, l0 / 2 + l1 = 1
  EXPECT_LE((warm(fresh) - expected).norm(), 1e-14);
  EXPECT_LE((warm(reused) - expected).norm(), 1e-14);
}

// A passive set the ridge cannot keep regular (an indefinite matrix, as duplicated or
// mis-scaled cuts make): no multiplier at all rather than infinite ones (a UR10e's hybrid run went
// from such a solve to NaN estimates).
TEST(BoundQp, AnIndefiniteMatrixGivesFiniteMultipliers) {
  BoundQp qp;
  qp.reserve(4);
  // Two pivots clamped to 1e-150 each: the step overflows (it did, before the check).
  qp.M.topLeftCorner(3, 3) << 1, 2, 2, 2, 1, 2, 2, 2, 1;
  qp.b.head(3) << -1, -1, -1;
  qp.solve(3, 1e-12);
  for (int a = 0; a < 3; ++a) {
    EXPECT_TRUE(std::isfinite(qp.l[a])) << a;
    EXPECT_GE(qp.l[a], 0) << a;
  }
}

// Cuts whose normals are dependent, as successive rounds make for one body (a 10-parameter block
// spanned by its cuts, the same eigenvector cut twice): M is singular, and the optimum must still
// satisfy KKT. The problems are duals of feasible projections (h = A^T y_f - slack), so bounded.
// Before the null-space step the solver cycled (9 ms for one UR5 sample) or stopped with a cut
// violated by 1e-4 of the reference.
TEST(BoundQp, DependentCutsWithDifferentTargetsAreSolved) {
  BoundQp qp;
  qp.reserve(40);
  qp.M.topLeftCorner(2, 2) << 1, 1, 1, 1;  // one plane twice; the second target the stricter
  qp.b.head(2) << -1, -2;
  qp.solve(2, 1e-12);
  EXPECT_NEAR(qp.l[0], 0, 1e-12);
  EXPECT_NEAR(qp.l[1], 2, 1e-12);
  std::mt19937 rng(5);
  std::normal_distribution<double> z;
  for (int trial = 0; trial < 200; ++trial) {
    const int dim = 2 + trial % 6, k = dim + 1 + trial % 25;  // more cuts than dimensions
    Eigen::MatrixXd A(dim, k);
    for (int i = 0; i < A.size(); ++i) A.data()[i] = z(rng);
    if (trial % 2) A.col(k - 1) = A.col(0) + 1e-9 * A.col(1);  // nearly the same plane again
    for (int a = 0; a < k; ++a) A.col(a).normalize();  // unit metric, as project() scales them
    Eigen::VectorXd yf(dim), slack(k);
    for (int i = 0; i < dim; ++i) yf[i] = z(rng);
    for (int a = 0; a < k; ++a) slack[a] = trial % 3 == 0 ? 0.0 : std::abs(z(rng));
    const Eigen::MatrixXd M = A.transpose() * A;
    const Eigen::VectorXd b = -(A.transpose() * yf - slack);
    qp.M.topLeftCorner(k, k) = M;
    qp.b.head(k) = b;
    qp.solve(k, 1e-12);
    const Eigen::VectorXd l = qp.l.head(k), r = b + M * l;
    const double scale = std::max(1.0, b.cwiseAbs().maxCoeff());
    for (int a = 0; a < k; ++a) {
      EXPECT_GE(l[a], 0) << "trial " << trial;
      // The dependence test treats planes within 1e-4 rad as one: their targets may then be
      // met to that angle times the multipliers, well inside 1e-6 here.
      EXPECT_GE(r[a], -1e-6 * scale) << "trial " << trial << ", cut " << a;
      EXPECT_LE(std::abs(l[a] * r[a]), 1e-6 * scale * scale) << "trial " << trial << ", cut " << a;
    }
  }
}

// The cold start frees every violated constraint at once. One whose multiplier would go
// negative must leave alone: the others' rise from 0 is the step, not a block (the solver
// dropped them all, then took them back one by one, a passive-set solve each: 21 here).
TEST(BoundQp, AColdStartDropsOnlyTheConstraintsThatWouldTurnNegative) {
  constexpr int k = 20;
  BoundQp qp;
  qp.reserve(k);
  qp.M.topLeftCorner(k, k).setIdentity();
  qp.M(0, 1) = qp.M(1, 0) = 0.9;  // cut 1 nearly parallel to cut 0 and met once cut 0 acts
  qp.b.head(k).setConstant(-1);
  qp.b[1] = -0.5;
  const int used = qp.solve(k, 1e-12);
  // The optimum: l_1 = 0 (its residual -0.5 + 0.9 l_0 > 0), every other l = 1.
  for (int a = 0; a < k; ++a) EXPECT_NEAR(qp.l[a], a == 1 ? 0.0 : 1.0, 1e-12) << a;
  // One solve with all 20, one without cut 1: a property of the method, not of the machine.
  EXPECT_LE(used, 2);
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
    proj.rate(theta, d, dpi.data());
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
    proj.rate(theta, d, dpi.data());
    const Eigen::VectorXd got = arm.K * dpi;
    for (int j = 0; j < arm.p; ++j) {
      const double expected = project(theta[j], spec.gamma[j] * d[j], pr.lower[j], pr.upper[j], pr.delta[j]);
      // K K+ = I to rounding: relative 1e-12 of the largest rate.
      EXPECT_NEAR(got[j], expected, 1e-12 * spec.gamma.cwiseProduct(d).cwiseAbs().maxCoeff()) << "seed " << seed << ", j " << j;
    }
  }
}

// project() against the variational inequality that characterizes the nearest point P of a
// convex set C to x in the metric W = Gamma_pi^-1: P in C and (x - P)^T W (y - P) <= 0 for every y
// in C; hence also |P - y|_W <= |x - y|_W, the Lyapunov function's parameter term not growing.
// Gamma is made positive in every entry (so W exists) and the box wide (the bodies alone act);
// x: the nominal with one to three bodies shrunk below their floors (J scaled by 0.02-0.09,
// floors at 0.1) and the rest perturbed; y: the nominal with every body and armature scaled by
// 0.5-1.5 (physical, far above the floors).
// The UR5's projection with every gamma_j positive (so Gamma_pi^-1 exists) and the box wide
// enough that the bodies alone act.
ChainPhysicalProjection bodies_only_projection(const Ur5& arm) {
  const MracSpec& spec = arm.design.controller.mrac;
  const Eigen::VectorXd gamma = spec.gamma.cwiseMax(0.1 * spec.gamma.maxCoeff());
  ProjectionSpec wide = spec.projection;
  wide.lower.setConstant(-1e6), wide.upper.setConstant(1e6);
  return ChainPhysicalProjection(arm.K, arm.nominal, arm.nominal, gamma, wide, spec.projection.consistency_margin);
}

TEST(ChainPhysicalProjection, ProjectsOntoTheNearestPhysicalPoint) {
  Ur5 arm;
  ChainPhysicalProjection proj = bodies_only_projection(arm);
  const Eigen::LLT<Eigen::MatrixXd> metric(proj.gain());
  ASSERT_EQ(metric.info(), Eigen::Success);
  const auto inner = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) { return a.dot(metric.solve(b)); };
  const int n = static_cast<int>(arm.nominal.size() / 11);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  // Points of C_s (docs/theory.md: C with the bodies' floors raised by their cuts' target, a
  // thousandth of their scale): every body 0.5 to 1.5 times its nominal one, the floors at the
  // design margin's 0.1 of it.
  std::vector<Eigen::VectorXd> inside;
  for (int k = 0; k < 40; ++k) {
    Eigen::VectorXd y = arm.nominal;
    for (int b = 0; b < n; ++b) y.segment<10>(10 * b) *= 0.5 + u(rng);
    y.tail(n) *= 0.5 + u(rng);
    ASSERT_TRUE(proj.admissible(y.data()));
    Eigen::VectorXd same = y;
    EXPECT_FALSE(proj.project(same.data())) << "a point of the set is left alone";
    EXPECT_EQ(same, y);
    inside.push_back(y);
  }
  int cut_bodies = 0, most_rounds = 0;
  for (int trial = 0; trial < 30; ++trial) {
    Eigen::VectorXd x = arm.nominal;
    for (int b = 0; b < n; ++b) x.segment<10>(10 * b) *= 0.8 + 0.4 * u(rng);
    for (int c = 0; c < 1 + trial % 3; ++c) {
      const int b = static_cast<int>(u(rng) * n) % n;
      if (!proj.body_constrained(b)) continue;
      x.segment<10>(10 * b) = arm.nominal.segment<10>(10 * b) * (0.02 + 0.07 * u(rng));
      ++cut_bodies;
    }
    Eigen::VectorXd P = x;
    ASSERT_TRUE(proj.project(P.data())) << "trial " << trial;
    most_rounds = std::max(most_rounds, proj.last_rounds());
    EXPECT_TRUE(proj.admissible(P.data())) << "trial " << trial;
    const double dx = std::sqrt(inner(x - P, x - P));
    for (const Eigen::VectorXd& y : inside) {
      const double dy = std::sqrt(inner(y - P, y - P));
      // The multipliers' QP is solved to 1e-10 of the largest violation: relative 1e-8.
      EXPECT_LE(inner(x - P, y - P), 1e-8 * dx * dy) << "trial " << trial;
      EXPECT_LE(dy, std::sqrt(inner(y - x, y - x)) * (1 + 1e-12)) << "trial " << trial;
    }
  }
  EXPECT_GT(cut_bodies, 30);
  std::printf("cutting-plane rounds: at most %d over 30 points\n", most_rounds);
}

// Out of work (one round allowed), project() must still leave the estimate in the set: by
// bisection towards a point of it, on the segment from that point to the round's result.
TEST(ChainPhysicalProjection, RunningOutOfWorkKeepsThePointInTheSetByBisection) {
  Ur5 arm;
  ChainPhysicalProjection full = bodies_only_projection(arm);
  ChainPhysicalProjection brief = full;
  brief.set_budget(1, 96);
  const int n = static_cast<int>(arm.nominal.size() / 11);
  int fallbacks = 0;
  for (int trial = 0; trial < 12; ++trial) {
    Eigen::VectorXd x = arm.nominal;
    for (int b = 0; b < n; ++b)
      if (full.body_constrained(b) && (b + trial) % 3 == 0) x.segment<10>(10 * b) *= 0.02 + 0.005 * trial;
    const Eigen::VectorXd inside = 1.1 * arm.nominal;
    ASSERT_TRUE(full.admissible(inside.data()));
    Eigen::VectorXd P = x, Q = x, same = inside;
    ASSERT_TRUE(full.project(P.data(), false, inside.data()));
    EXPECT_FALSE(full.last_fallback()) << "trial " << trial << ": the default bound sufficed";
    const ProjectionWork before = brief.work();
    EXPECT_FALSE(brief.project(same.data(), false, inside.data()));  // in the set: not counted
    EXPECT_EQ(brief.work().projections, before.projections);
    ASSERT_TRUE(brief.project(Q.data(), false, inside.data()));
    EXPECT_EQ(brief.last_rounds(), 1);
    const ProjectionWork after = brief.work();  // the counters follow each call's own
    EXPECT_EQ(after.projections, before.projections + 1);
    EXPECT_EQ(after.rounds, before.rounds + brief.last_rounds());
    EXPECT_EQ(after.fallbacks, before.fallbacks + (brief.last_fallback() ? 1 : 0));
    EXPECT_EQ(after.most_rounds, 1);
    EXPECT_TRUE(brief.admissible(Q.data(), 1e-9)) << "trial " << trial;  // 1e-9: the box's trigger
    if (!brief.last_fallback()) continue;
    ++fallbacks;
    // On the segment from inside: Q - inside is parallel to the round's direction, which the
    // first round of the full projection shares (the same cuts and QP).
    Eigen::VectorXd R = x;
    ChainPhysicalProjection once = brief;
    once.project(R.data());  // no inside point: the round's result itself
    EXPECT_FALSE(once.admissible(R.data(), 0)) << "trial " << trial << ": one round fell short";
    const Eigen::VectorXd d = R - inside, e = Q - inside;
    const double t = e.dot(d) / d.squaredNorm();
    EXPECT_GT(t, 0) << "trial " << trial;
    EXPECT_LT(t, 1) << "trial " << trial;
    EXPECT_LE((e - t * d).norm(), 1e-12 * d.norm()) << "trial " << trial;
  }
  EXPECT_GT(fallbacks, 5);
}

// A box beyond its reach by a hair (3e-9 of delta, above the trigger of 1e-9) while bodies are
// far below their floors: the hair is far below the multipliers' tolerance (relative to the
// largest violation), so a cut on the reach's plane itself was left unmet: the result stayed
// beyond the reach (here within the trigger; beyond it, the rounds ended outside the set and fell
// back to bisection, on samples of bench runtime_step_chain_7joint). The box's cut
// lies inside its reach by 1e-6 of delta (the armatures' slack; a body's is 1e-3 of its scale),
// which the QP does meet.
TEST(ChainPhysicalProjection, ABoxBeyondItsReachByAHairEndsInsideWithoutTheFallback) {
  Ur5 arm;
  const MracSpec& spec = arm.design.controller.mrac;
  const int n = static_cast<int>(arm.nominal.size() / 11);
  Eigen::VectorXd x = arm.nominal;
  for (int b = 0; b < n; ++b) x.segment<10>(10 * b) *= b % 2 ? 0.05 : 0.9;  // every other body shrunk
  const Eigen::VectorXd inside = arm.nominal, theta = arm.K * x, theta_in = arm.K * inside;
  // Every bound wide; then the adapted parameter that moved most (relative to delta) gets the
  // bound its theta_j passes by a hair, which the nominal (the point inside) is within.
  ProjectionSpec pr = spec.projection;
  int hair = -1;
  for (int j = 0; j < arm.p; ++j) {
    const double reach = 10 * pr.delta[j] + std::abs(theta[j] - theta_in[j]);
    pr.lower[j] = std::min(pr.lower[j], std::min(theta[j], theta_in[j]) - reach);
    pr.upper[j] = std::max(pr.upper[j], std::max(theta[j], theta_in[j]) + reach);
    const auto moved = [&](int i) { return std::abs(theta[i] - theta_in[i]) / pr.delta[i]; };
    if (spec.gamma[j] > 0 && (hair < 0 || moved(j) > moved(hair))) hair = j;
  }
  ASSERT_GE(hair, 0);
  const bool up = theta[hair] > theta_in[hair];
  ASSERT_GT(std::abs(theta[hair] - theta_in[hair]), 1e-6 * pr.delta[hair]);
  if (up) pr.upper[hair] = theta[hair] - pr.delta[hair] * (1 + 3e-9);
  else pr.lower[hair] = theta[hair] + pr.delta[hair] * (1 + 3e-9);
  ChainPhysicalProjection proj(arm.K, arm.nominal, arm.nominal, spec.gamma, pr, spec.projection.consistency_margin);
  ASSERT_FALSE(proj.admissible(x.data()));
  ASSERT_GT(std::abs(theta[hair] - (up ? pr.upper[hair] : pr.lower[hair])), pr.delta[hair] * (1 + 1e-9))
      << "x is beyond the box's trigger";
  ASSERT_TRUE(proj.admissible(inside.data()));
  Eigen::VectorXd P = x;
  ASSERT_TRUE(proj.project(P.data(), true, inside.data()));
  EXPECT_FALSE(proj.last_fallback()) << "after " << proj.last_rounds() << " rounds";
  EXPECT_TRUE(proj.admissible(P.data()));
  // Inside the reach, and on the box cut's plane (1e-6 of delta inside it, met to the QP's
  // tolerance): the box acts, it is not the bodies' cuts that brought theta_j in.
  const double reached = (arm.K * P)[hair];
  const double beyond = up ? reached - (pr.upper[hair] + pr.delta[hair]) : (pr.lower[hair] - pr.delta[hair]) - reached;
  EXPECT_LE(beyond, 0);
  EXPECT_GE(beyond, -1e-5 * pr.delta[hair]);
}

// The continuous controller's projection (after each integration step) falls back as the
// discrete one does: with one round allowed, estimates with shrunk bodies end physical, by
// bisection towards the last step's estimate it moved into the set (pi_hat0 at first): on the
// segment from that point to the round's result. An output's projection (output true: an interpolated
// state, not the integration's) leaves that point as it was.
TEST(ChainPhysicalProjection, TheContinuousControllerFallsBackToItsLastPhysicalEstimate) {
  Ur5 arm;
  const MracSpec& spec = arm.design.controller.mrac;
  PhysicalEstimate e = physical_estimate(*arm.model, spec, arm.design.scenario.theta_hat0);
  ChainPhysicalProjection brief = *e.projection;
  brief.set_budget(1, 96);
  e.projection = std::make_shared<const ChainPhysicalProjection>(brief);
  MracController controller(*arm.model, spec, synthesize_design(arm.design), arm.design.scenario.theta_hat0,
                            arm.design.scenario.torque_limit, &e);
  std::vector<double> x(static_cast<std::size_t>(controller.num_states()));
  controller.initial_state(x.data());
  const int m = brief.num_standard(), n = m / 11;
  double* pi = x.data() + controller.estimate_offset();
  Eigen::VectorXd last = e.pi_hat0;  // the fallback point the controller should hold
  long fallbacks = 0;
  for (int trial = 0; trial < 12; ++trial) {
    for (int b = 0; b < n; ++b)
      if (brief.body_constrained(b) && (b + trial) % 3 == 0)
        for (int k = 0; k < 10; ++k) pi[10 * b + k] *= 0.02 + 0.005 * trial;
    if (trial % 2) {  // an output between steps, itself out of the set: it must not become the point
      std::vector<double> out = x;
      double* po = out.data() + controller.estimate_offset();
      for (int k = 0; k < 10; ++k) po[10 * ((trial + 1) % n) + k] *= 0.03;
      controller.project_state(out.data(), true);
    }
    const Eigen::VectorXd step = Eigen::Map<const Eigen::VectorXd>(pi, m);
    const long before = controller.projection_work()->fallbacks;
    ASSERT_TRUE(controller.project_state(x.data())) << "trial " << trial;
    const Eigen::VectorXd P = Eigen::Map<const Eigen::VectorXd>(pi, m);
    EXPECT_TRUE(brief.admissible(pi, 1e-9)) << "trial " << trial;  // 1e-9: the box's trigger
    if (controller.projection_work()->fallbacks > before) {
      ++fallbacks;
      // The bisection's segment ends at the round's result R (the same projection without a point
      // inside gives it); P is on it, from the last point (t = 0: no point beyond it passed).
      ChainPhysicalProjection once = brief;
      Eigen::VectorXd R = step;
      once.project(R.data());
      const Eigen::VectorXd d = R - last, f = P - last;
      const double t = f.dot(d) / d.squaredNorm();
      EXPECT_GE(t, 0) << "trial " << trial;
      EXPECT_LT(t, 1) << "trial " << trial;
      EXPECT_LE((f - t * d).norm(), 1e-12 * d.norm()) << "trial " << trial << ": not towards the last step's estimate";
    }
    last = P;
  }
  // One round is too few for some of these (the fallback test above): they fell back.
  EXPECT_GT(fallbacks, 0);
  EXPECT_EQ(controller.projection_work()->projections, 12 + 6);  // the outputs' too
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

// The default for a chain's MRAC (issue 13: the defaults keep estimates physical), stated in the
// effective design; the two-link arm's closed form has its own projection instead.
TEST(ChainPhysicalProjection, IsOnByDefaultForAChainsMrac) {
  Json j = Json::parse(read_text(source_path("data/examples/arms/ur5_mrac.json")));
  j["robot"]["urdf"]["file"] = source_path("data/examples/arms/ur5_like.urdf");
  ASSERT_FALSE(j["controller"]["projection"].contains("physically_consistent"));
  const Design chain = parse_design(j.dump(), "ur5.json");
  EXPECT_TRUE(chain.controller.mrac.projection.physically_consistent);
  EXPECT_EQ(Json::parse(chain.effective_json).at("controller").at("projection").at("physically_consistent"), true);
  const Design closed_form = load_design(source_path("data/paper/mrac.json"));
  EXPECT_FALSE(closed_form.controller.mrac.projection.physically_consistent);
}

// metrics.json's physical_projection: the run's projections counted by the controller's own
// projection, in both forms, against what they must satisfy: at most one a sample for the
// discrete controller, at least one round each, at most 12 (the bound), at least one QP solve a
// round, and no fallback on these runs. Absent (null) where nothing is projected that way (the
// paper's closed-form two-link law).
TEST(ChainPhysicalProjection, TheRunsMetricsSayWhatTheProjectionDid) {
  for (const bool discrete : {false, true}) {
    Json j = Json::parse(read_text(source_path("data/examples/arms/ur5_mrac.json")));
    j["robot"]["urdf"]["file"] = source_path("data/examples/arms/ur5_like.urdf");
    j["scenario"]["duration"] = 2.0;
    if (discrete) j["scenario"]["sampling_period"] = 1e-3, j["scenario"]["discretization"] = "zoh";
    const Design d = parse_design(j.dump(), "ur5.json");
    const SimulationResult r = simulate(d);
    ASSERT_FALSE(r.diverged);
    ASSERT_TRUE(r.projection.has_value());
    const ProjectionWork& w = *r.projection;
    std::printf("%s: %ld projections, %.3g rounds and %.3g QP solves each, at most %d rounds, %ld fallbacks\n",
                discrete ? "discrete" : "continuous", w.projections,
                static_cast<double>(w.rounds) / static_cast<double>(w.projections),
                static_cast<double>(w.solves) / static_cast<double>(w.projections), w.most_rounds, w.fallbacks);
    EXPECT_GT(w.projections, 100) << "the UR5's bodies sit at their floors for most of the run";
    if (discrete) {
      EXPECT_LE(w.projections, 2000);
    }
    EXPECT_GE(w.rounds, w.projections);
    EXPECT_GE(w.solves, w.rounds);
    EXPECT_GE(w.most_rounds, 1);
    EXPECT_LE(w.most_rounds, 12);
    EXPECT_EQ(w.fallbacks, 0);
    const Json m = Json::parse(metrics_to_json(d, r)).at("physical_projection");
    EXPECT_EQ(m.at("projections").get<long>(), w.projections);
    EXPECT_EQ(m.at("fallbacks").get<long>(), w.fallbacks);
    EXPECT_EQ(m.at("most_rounds").get<int>(), w.most_rounds);
    EXPECT_NEAR(m.at("rounds_per_projection").get<double>() * static_cast<double>(w.projections),
                static_cast<double>(w.rounds), 1e-9 * static_cast<double>(w.rounds));
    EXPECT_NEAR(m.at("qp_solves_per_projection").get<double>() * static_cast<double>(w.projections),
                static_cast<double>(w.solves), 1e-9 * static_cast<double>(w.solves));
  }
  Json paper = Json::parse(read_text(source_path("data/paper/mrac.json")));
  paper["scenario"]["duration"] = 0.2;
  const Design closed_form = parse_design(paper.dump(), "mrac.json");
  const SimulationResult none = simulate(closed_form);
  EXPECT_FALSE(none.projection.has_value());
  EXPECT_TRUE(Json::parse(metrics_to_json(closed_form, none)).at("physical_projection").is_null());
}

// The fixed-step RK4 projects after each step too: the paper's run on the URDF arm keeps D(q,
// theta_hat) positive definite, and its errors agree with dopri5's to the first order of the
// catching-up scheme (1 ms steps: the estimates move by about 1e-3 of their size per step where
// the projection acts; 2 % of the error).
TEST(ChainPhysicalProjection, KeepsTheEstimatePhysicalWithTheFixedStepIntegrator) {
  Json j = Json::parse(paper_run_on_chain(true, false, 5.0));
  const SimulationResult adaptive = simulate(parse_design(j.dump(), "paper_on_chain.json"));
  j["scenario"]["integrator"] = {{"method", "rk4"}, {"dt", 1e-3}};
  const Design design = parse_design(j.dump(), "paper_on_chain_rk4.json");
  const auto model = make_robot_model(design.robot);
  const int p = model->num_parameters();
  const std::size_t first = log_columns(design).size() - static_cast<std::size_t>(p);
  double lowest = std::numeric_limits<double>::infinity();
  Eigen::MatrixXd D(2, 2);
  const SimulationResult fixed = simulate(design, [&](const std::vector<double>& row) {
    const Eigen::VectorXd theta = Eigen::Map<const Eigen::VectorXd>(row.data() + first, p);
    for (int k = 0; k < 36; ++k) {
      model->mass_matrix(theta, Eigen::Vector2d(0, -M_PI + k * M_PI / 18), D);
      lowest = std::min(lowest, Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(D).eigenvalues()[0]);
    }
  });
  ASSERT_FALSE(fixed.diverged) << fixed.divergence_reason;
  EXPECT_GT(lowest, 0);
  for (int i = 0; i < 2; ++i)
    EXPECT_NEAR(fixed.joints[i].max_abs_error, adaptive.joints[i].max_abs_error, 0.02 * adaptive.joints[i].max_abs_error)
        << "joint " << i + 1;
}

// theory.md's stiff case: the URDF arm (slender links) from 0.6 theta with a 0.5 rad step over
// 2 s, where the law pushes hard against the physical set. With the bodies' constraints in the
// right-hand side it took 48 626 right-hand sides against 1508 without (theory.md); projected
// after each step it must cost no more than a restart per step (dopri5: 6 right-hand sides a
// step, 7 with the restart), so under twice the unconstrained count.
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
  EXPECT_LT(rhs[1], 2 * rhs[0]);
}

}  // namespace
}  // namespace mrac
