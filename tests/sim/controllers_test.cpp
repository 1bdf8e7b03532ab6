// One evaluation of each controller at a hand-chosen state against the paper's equations
// written out here independently: MRAC (18), (19), (31), (24)-(25), (34), (37)-(38) with the
// paper's printed design parameters; Hajjir-Schwartz (11), (14), (15a)-(15b) with the
// saturation; computed torque (3), (5).
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <random>

#include "control/controller.h"
#include "control/projection.h"
#include "robot/robot_model.h"
#include "sim_test_util.h"

namespace mrac {
namespace {

using simtest::design_from;
using simtest::paper_json;

// The expected values repeat the implementation's arithmetic in a different order on numbers
// of size up to ~1e4 (L2 = 1e4, d2 = 1000): relative rounding ~1e-15 of ~1e5.
constexpr double kRounding = 1e-9;

Eigen::VectorXd estimate(const Controller& c, const double* x, int p) {
  Eigen::VectorXd out(p);
  c.theta_hat(x, out);
  return out;
}

ControlInput make_input(const Eigen::Vector2d& q, const Eigen::Vector2d& qdot) {
  ControlInput in;
  in.t = 0.3;
  in.q = q;
  in.qdot = qdot;
  in.r = Eigen::Vector2d(1.0, 0.5);
  in.qd = Eigen::Vector2d(0.2, 0.1);
  in.qd_dot = Eigen::Vector2d(1.1, 0.6);
  in.qd_ddot = Eigen::Vector2d(2.5, -1.5);
  return in;
}

TEST(ControllerMrac, OneEvaluationMatchesThePaperEquations) {
  const Design d = design_from(paper_json("mrac"));
  const auto model = make_robot_model(d.robot);
  auto ctrl = make_controller(d, *model);
  constexpr int n = 2, p = 5, m = 3;  // W_phi has the order of the closed loop (23): 3
  // The layout (mrac_controller.h): w1, w2, qhat, qhat_dot, theta_hat, then the zeta filters.
  constexpr int th0 = 4 * n, z0 = 4 * n + p;
  ASSERT_EQ(ctrl->num_states(), 4 * n + n * p * m + p);
  EXPECT_EQ(ctrl->output_states(), z0);

  std::vector<double> x(static_cast<std::size_t>(ctrl->num_states()));
  ctrl->initial_state(x.data());
  // Initial state: all filters and the observer at rest, theta_hat = 0.75 theta.
  for (int k = 0; k < ctrl->num_states(); ++k) {
    if (k >= th0 && k < z0) continue;  // theta_hat
    EXPECT_EQ(x[static_cast<std::size_t>(k)], 0.0) << k;
  }
  EXPECT_TRUE(testing::matrices_near(estimate(*ctrl, x.data(), 5), 0.75 * d.robot.theta, 1e-15));

  const Eigen::Vector2d w1(0.1, -0.2), w2(0.3, 0.05), qhat(0.2, 0.4), qhat_dot(0.5, -0.3);
  for (int i = 0; i < n; ++i) {
    x[static_cast<std::size_t>(i)] = w1[i];
    x[static_cast<std::size_t>(n + i)] = w2[i];
    x[static_cast<std::size_t>(2 * n + i)] = qhat[i];
    x[static_cast<std::size_t>(3 * n + i)] = qhat_dot[i];
  }
  Eigen::MatrixXd zf(n * p, m);  // zeta filter states, (joint, parameter) rows
  for (int r = 0; r < n * p; ++r)
    for (int k = 0; k < m; ++k) zf(r, k) = 0.01 * (r + 1) * (k % 2 ? -1.0 : 1.0) + 0.003 * k;
  for (int r = 0; r < n * p; ++r)
    for (int k = 0; k < m; ++k) x[static_cast<std::size_t>(z0 + r * m + k)] = zf(r, k);
  Eigen::VectorXd th(5);
  th << 8.0, 1.5, 2.2, 9.0, 2.8;  // inside [0.5 theta, 1.5 theta]: no projection scaling
  for (int j = 0; j < p; ++j) x[static_cast<std::size_t>(th0 + j)] = th[j];

  const ControlInput in = make_input(Eigen::Vector2d(0.25, 0.35), Eigen::Vector2d(9.0, 9.0));
  std::vector<double> dx(x.size(), -999.0);
  Eigen::VectorXd u(n);
  ctrl->evaluate(in, x.data(), dx.data(), u);

  // The paper's design parameters (section 4): lambda = 10, d0 = -125, d1 = -10, d2 = 1000,
  // k = 25, l = 1; observer L1 = 200, L2 = 1e4; Gamma = 0.1 I.
  Eigen::Vector2d v, ev;
  for (int i = 0; i < n; ++i) {
    v[i] = -125 * in.q[i] - 10 * w1[i] + 1000 * w2[i] + 25 * in.r[i];  // eq. (18)
    ev[i] = v[i] - in.qd_ddot[i];                                     // eq. (34)
    EXPECT_NEAR(dx[static_cast<std::size_t>(i)], -10 * w1[i] + v[i], kRounding) << "w1' " << i;
    EXPECT_NEAR(dx[static_cast<std::size_t>(n + i)], -10 * w2[i] + in.q[i], kRounding) << "w2' " << i;
    const double innovation = in.q[i] - qhat[i];
    EXPECT_NEAR(dx[static_cast<std::size_t>(2 * n + i)], qhat_dot[i] + 200 * innovation, kRounding);
    EXPECT_NEAR(dx[static_cast<std::size_t>(3 * n + i)], 1e4 * innovation + v[i], kRounding);
  }
  // Torque (24): D_hat(q) v + C_hat(q, qhat_dot) qhat_dot + g_hat(q), the velocity estimate
  // (not the true qdot = 9) in C.
  Eigen::MatrixXd D(2, 2), C(2, 2);
  Eigen::VectorXd g(2);
  const Eigen::VectorXd q = in.q, qh = qhat_dot;
  model->mass_matrix(th, q, D);
  model->coriolis(th, q, qh, C);
  model->gravity(th, q, g);
  EXPECT_TRUE(testing::matrices_near(u, D * v + C * qh + g, kRounding));

  // zeta = W_phi[Y^T], W_phi = (d0 lambda(s) + d2(s)) / (s^2 (lambda(s) - d1(s)) - d0 lambda(s) - d2(s))
  //      = (-125 s - 250) / (s^3 + 20 s^2 + 125 s + 250)  (eq. 36 with the paper's numbers),
  // in controllable canonical form z' = [z2, z3, Y_ij - 250 z1 - 125 z2 - 20 z3],
  // output -250 z1 - 125 z2.
  Eigen::MatrixXd Y(2, 5);
  model->regressor(q, qh, Eigen::VectorXd(v), Y);
  Eigen::VectorXd zeta_ev = Eigen::VectorXd::Zero(p);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < p; ++j) {
      const int r = i * p + j;
      const std::size_t base = static_cast<std::size_t>(z0 + r * m);
      EXPECT_NEAR(dx[base], zf(r, 1), kRounding);
      EXPECT_NEAR(dx[base + 1], zf(r, 2), kRounding);
      EXPECT_NEAR(dx[base + 2], Y(i, j) - 250 * zf(r, 0) - 125 * zf(r, 1) - 20 * zf(r, 2), kRounding);
      zeta_ev[j] += (-250 * zf(r, 0) - 125 * zf(r, 1)) * ev[i];
    }
  // Adaptation (37) with gain and sign fixed: theta_hat' = -Gamma zeta e_v (inside the bounds).
  for (int j = 0; j < p; ++j)
    EXPECT_NEAR(dx[static_cast<std::size_t>(th0 + j)], -0.1 * zeta_ev[j],
                kRounding * std::max(1.0, std::abs(zeta_ev[j])))
        << "theta_hat'" << j + 1;
  Eigen::VectorXd vel(n);
  ctrl->velocity_estimate(in, x.data(), vel);
  EXPECT_TRUE(testing::matrices_near(vel, qh, 0.0));
  EXPECT_TRUE(testing::matrices_near(estimate(*ctrl, x.data(), 5), th, 0.0));
}

TEST(ControllerMrac, AdaptationIsProjectedOutsideTheBounds) {
  const Design d = design_from(paper_json("mrac"));
  const auto model = make_robot_model(d.robot);
  auto ctrl = make_controller(d, *model);
  constexpr int n = 2, p = 5, m = 3;
  std::vector<double> x(static_cast<std::size_t>(ctrl->num_states()));
  ctrl->initial_state(x.data());
  const std::size_t th0 = 4 * n, z0 = th0 + p;  // the layout of mrac_controller.h
  for (int k = 0; k < n * p * m; ++k) x[z0 + static_cast<std::size_t>(k)] = 0.01 * (k + 1);
  const ControlInput in = make_input(Eigen::Vector2d(0.25, 0.35), Eigen::Vector2d(0, 0));
  Eigen::VectorXd u(n);
  // Unprojected direction phi = -Gamma zeta e_v: estimates at the true theta, inside the box.
  // zeta and e_v do not depend on theta_hat (u does, but the adaptation does not use u).
  for (int j = 0; j < p; ++j) x[th0 + static_cast<std::size_t>(j)] = d.robot.theta[j];
  std::vector<double> dx(x.size());
  ctrl->evaluate(in, x.data(), dx.data(), u);
  Eigen::VectorXd phi(p);
  for (int j = 0; j < p; ++j) phi[j] = dx[th0 + static_cast<std::size_t>(j)];
  ASSERT_GT(phi.cwiseAbs().minCoeff(), 0.0) << "phi = " << phi.transpose();
  // Halfway into the band (b + delta / 2 or a - delta / 2, delta = 0.1) on the side phi points
  // to: eq. (16) cases 4-5 halve the update. On the opposite side: cases 2-3 pass it.
  for (const bool outward : {true, false}) {
    for (int j = 0; j < p; ++j) {
      const bool up = (phi[j] > 0) == outward;
      x[th0 + static_cast<std::size_t>(j)] = up ? 1.5 * d.robot.theta[j] + 0.05 : 0.5 * d.robot.theta[j] - 0.05;
    }
    ctrl->evaluate(in, x.data(), dx.data(), u);
    for (int j = 0; j < p; ++j)
      EXPECT_NEAR(dx[th0 + static_cast<std::size_t>(j)], (outward ? 0.5 : 1.0) * phi[j], kRounding * std::abs(phi[j]))
          << (outward ? "outward" : "inward") << " theta_hat" << j + 1;
  }
}

TEST(ControllerHajjirSchwartz, OneEvaluationMatchesEquations11To15) {
  const Design d = design_from(paper_json("hajjir_schwartz"));
  const auto model = make_robot_model(d.robot);
  auto ctrl = make_controller(d, *model);
  constexpr int n = 2, p = 5;
  ASSERT_EQ(ctrl->num_states(), 3 * n + p);
  std::vector<double> x(static_cast<std::size_t>(ctrl->num_states()));
  ctrl->initial_state(x.data());
  const Eigen::VectorXd theta0 = 0.75 * d.robot.theta;
  EXPECT_TRUE(testing::matrices_near(estimate(*ctrl, x.data(), 5), theta0, 1e-15));
  // x_hat1 = [2, -0.3] (joint 1 beyond sat_e = 1), x_hat2 = [15, -3] (joint 1 beyond
  // sat_edot = 10), eta = [0.4, -0.2]; theta_hat moved away from theta_hat(0) in 3..5.
  const Eigen::Vector2d xh1(2.0, -0.3), xh2(15.0, -3.0), eta(0.4, -0.2);
  Eigen::VectorXd th = theta0;
  th[2] = 2.0, th[3] = 8.5, th[4] = 2.2;
  for (int i = 0; i < n; ++i) {
    x[static_cast<std::size_t>(i)] = xh1[i];
    x[static_cast<std::size_t>(n + i)] = xh2[i];
    x[static_cast<std::size_t>(2 * n + i)] = eta[i];
  }
  for (int j = 0; j < p; ++j) x[static_cast<std::size_t>(3 * n + j)] = th[j];
  const ControlInput in = make_input(Eigen::Vector2d(0.25, 0.35), Eigen::Vector2d(9.0, 9.0));
  std::vector<double> dx(x.size(), -999.0);
  Eigen::VectorXd u(n);
  ctrl->evaluate(in, x.data(), dx.data(), u);

  // Gains: G = 10, L1 = 20, L2 = 100, KP = 900, KD = 60, c0 = 2, c1 = 1.
  const Eigen::Vector2d xb1(1.0, -0.3), xb2(10.0, -3.0);  // Sat_Omega, by hand
  const Eigen::Vector2d Kxb = 900 * xb1 + 60 * xb2;
  const Eigen::Vector2d e = in.q - in.qd;
  for (int i = 0; i < n; ++i) {
    EXPECT_NEAR(dx[static_cast<std::size_t>(i)], xh2[i] + 10 * 20 * (e[i] - xh1[i]), kRounding);   // (14)
    EXPECT_NEAR(dx[static_cast<std::size_t>(n + i)], 100 * 100 * (e[i] - xh1[i]) - Kxb[i], kRounding);
    EXPECT_NEAR(dx[static_cast<std::size_t>(2 * n + i)], 2 * (xb2[i] - eta[i]) - Kxb[i], kRounding); // (15a)
  }
  // (11) with C_hat(q_bar, q_bar') q_bar' (eq. 12), D_hat at the initial estimate.
  const Eigen::VectorXd qbar = in.qd + xb1, qbar_dot = in.qd_dot + xb2, q = in.q;
  Eigen::MatrixXd Dhat(2, 2), C(2, 2), Y(2, 5);
  Eigen::VectorXd g(2);
  model->mass_matrix(theta0, q, Dhat);
  model->coriolis(th, qbar, qbar_dot, C);
  model->gravity(th, qbar, g);
  const Eigen::VectorXd accel = in.qd_ddot - Kxb;
  EXPECT_TRUE(testing::matrices_near(u, Dhat * accel + C * qbar_dot + g, kRounding));
  // (15b): theta_hat' = Proj(-c1 Ybar^T D_hat^{-1} (x_bar2 - eta)) for theta3..theta5 only.
  model->regressor(qbar, qbar_dot, Eigen::VectorXd::Zero(2), Y);
  const Eigen::VectorXd phi = -Y.transpose() * (Dhat.inverse() * (xb2 - eta));
  for (int j = 0; j < p; ++j) {
    const double expected =
        j >= 2 ? project(th[j], phi[j], 0.5 * d.robot.theta[j], 1.5 * d.robot.theta[j], 0.1) : 0.0;
    EXPECT_NEAR(dx[static_cast<std::size_t>(3 * n + j)], expected, kRounding * std::max(1.0, std::abs(phi[j])))
        << "theta_hat'" << j + 1;
  }
  EXPECT_NE(phi[2], 0.0);  // the adapted rates are not trivially zero
  Eigen::VectorXd vel(n);
  ctrl->velocity_estimate(in, x.data(), vel);
  EXPECT_TRUE(testing::matrices_near(vel, in.qd_dot + Eigen::VectorXd(xh2), 0.0));  // q_d' + x_hat2
}

TEST(ControllerComputedTorque, IsEquations3And5WithTrueParameters) {
  simtest::Json j = paper_json("mrac");
  j["controller"] = {{"type", "computed_torque"}, {"KP", 100}, {"KD", 20}};
  const Design d = design_from(j);
  const auto model = make_robot_model(d.robot);
  auto ctrl = make_controller(d, *model);
  EXPECT_EQ(ctrl->num_states(), 0);
  const ControlInput in = make_input(Eigen::Vector2d(0.25, 0.35), Eigen::Vector2d(0.7, -0.4));
  Eigen::VectorXd u(2);
  ctrl->evaluate(in, nullptr, nullptr, u);
  const Eigen::VectorXd a = in.qd_ddot - 20 * (in.qdot - in.qd_dot) - 100 * (in.q - in.qd);  // (5)
  Eigen::MatrixXd D(2, 2), C(2, 2);
  Eigen::VectorXd g(2);
  model->mass_matrix(d.robot.theta, in.q, D);
  model->coriolis(d.robot.theta, in.q, in.qdot, C);
  model->gravity(d.robot.theta, in.q, g);
  EXPECT_TRUE(testing::matrices_near(u, D * a + C * in.qdot + g, kRounding));  // (3)
  EXPECT_TRUE(testing::matrices_near(estimate(*ctrl, nullptr, 5), d.robot.theta, 0.0));
}

// torque() is what the simulator's outputs call, without the state derivative: the same bits as
// evaluate()'s torque at any state, and (with an output's projection) from the states before
// output_states() alone, for the paper's MRAC, one with friction compensation and the
// applied-torque remedy at its limits, a chain's physically consistent MRAC, and the controllers
// that keep the default (Hajjir-Schwartz, computed torque).
TEST(ControllerTorque, IsTheTorqueOfEvaluateBitForBit) {
  simtest::Json friction = paper_json("mrac");
  friction["controller"]["friction_compensation"] = {{"viscous", {0.5, 0.3}}, {"coulomb", {0.2, 0.1}}};
  friction["controller"]["saturation_adaptation"] = "applied";
  friction["scenario"]["torque_limit"] = {40, 10};
  simtest::Json computed = paper_json("mrac");
  computed["controller"] = {{"type", "computed_torque"}, {"KP", 100}, {"KD", 20}};
  const std::vector<Design> designs{design_from(paper_json("mrac")), design_from(friction),
                                    load_design(testing::source_path("data/examples/arms/ur5_mrac.json")),
                                    design_from(paper_json("hajjir_schwartz")), design_from(computed)};
  std::mt19937 rng(4);
  std::normal_distribution<double> normal(0.0, 1.0);
  int saturated = 0;
  for (const Design& d : designs) {
    const auto model = make_robot_model(d.robot);
    auto ctrl = make_controller(d, *model);
    const int n = model->dof(), states = ctrl->num_states();
    std::vector<double> x0(static_cast<std::size_t>(states)), x(x0.size()), dx(x0.size() + 1), scratch(dx.size());
    ctrl->initial_state(x0.data());
    Eigen::VectorXd u(n), u_alone(n);
    for (int trial = 0; trial < 50; ++trial) {
      for (std::size_t k = 0; k < x.size(); ++k) x[k] = x0[k] * (1 + 0.1 * normal(rng)) + 0.3 * normal(rng);
      ControlInput in;
      for (auto* v : {&in.q, &in.qdot, &in.r, &in.qd, &in.qd_dot, &in.qd_ddot}) {
        v->resize(n);
        for (int i = 0; i < n; ++i) (*v)[i] = normal(rng);
      }
      ctrl->evaluate(in, x.data(), dx.data(), u);
      ctrl->torque(in, x.data(), scratch.data(), u_alone);
      ASSERT_TRUE(testing::matrices_near(u_alone, u, 0.0)) << d.controller.type << " trial " << trial;
      // An output's state is interpolated up to output_states() only (the simulator's outputs):
      // the states after it, NaN here, must reach neither the torque nor what is logged.
      ASSERT_LE(ctrl->output_states(), states);
      std::vector<double> x_out = x;
      for (std::size_t k = static_cast<std::size_t>(ctrl->output_states()); k < x_out.size(); ++k) x_out[k] = NAN;
      Eigen::VectorXd u_out(n), theta(model->num_parameters()), theta_out(theta.size()), vel(n), vel_out(n);
      ctrl->torque(in, x_out.data(), scratch.data(), u_out);
      ASSERT_TRUE(testing::matrices_near(u_out, u, 0.0)) << d.controller.type << " trial " << trial;
      ctrl->theta_hat(x.data(), theta);
      ctrl->theta_hat(x_out.data(), theta_out);
      ASSERT_TRUE(testing::matrices_near(theta_out, theta, 0.0)) << d.controller.type << " trial " << trial;
      ctrl->velocity_estimate(in, x.data(), vel);
      ctrl->velocity_estimate(in, x_out.data(), vel_out);
      ASSERT_TRUE(testing::matrices_near(vel_out, vel, 0.0)) << d.controller.type << " trial " << trial;
      if (ctrl->projects()) {  // an output's projection (the chain's physically consistent estimate)
        std::vector<double> whole = x, leading = x_out;
        const bool moved = ctrl->project_state(whole.data(), true);
        ASSERT_EQ(ctrl->project_state(leading.data(), true), moved) << "trial " << trial;
        for (int k = 0; k < ctrl->output_states(); ++k)
          ASSERT_EQ(leading[static_cast<std::size_t>(k)], whole[static_cast<std::size_t>(k)]) << "trial " << trial << " state " << k;
      }
      if (d.scenario.torque_limit.size() == n && (u.cwiseAbs().array() > d.scenario.torque_limit.array()).any()) ++saturated;
    }
  }
  EXPECT_GT(saturated, 0);  // the applied-torque remedy's deficit filters ran
}

}  // namespace
}  // namespace mrac
