// The paper's two-link arm as a URDF (data/examples/arms/two_link_paper.urdf) against the
// closed-form two_link_planar model: the same dynamics, the same closed loop when nothing adapts
// or when only corresponding parameters adapt, and a comparable one when the MRAC adapts all of
// its (differently parametrized) estimates.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <random>

#include "config/design.h"
#include "robot/robot_model.h"
#include "sim/simulator.h"
#include "robot/same_dynamics.h"
#include "test_util.h"

namespace mrac {
namespace {

using Json = nlohmann::json;
using testing::matrices_near;

Json urdf_robot() {
  return {{"urdf",
           {{"file", testing::source_path("data/examples/arms/two_link_paper.urdf")},
            {"base_link", "base_link"},
            {"tip_link", "tool0"}}},
          {"gravity", {0, -9.81, 0}}};
}

Json closed_form_robot() {
  return {{"model", "two_link_planar"}, {"physical", {{"masses", {10, 5}}, {"lengths", {1, 1}}}}};
}

// The scenario of tests/robot/chain_model_test.cpp's DH comparison, with either robot.
Json short_design(const Json& robot, const Json& controller) {
  return {{"robot", robot},
          {"reference_model", {{"num", {25}}, {"den", {1, 10, 25}}}},
          {"controller", controller},
          {"scenario",
           {{"duration", 3},
            {"reference", {{"type", "step"}, {"amplitude", 1}}},
            {"theta_hat0_scale", 0.75},
            {"output_interval", 0.01}}}};
}

Design parse(const Json& d, const std::string& name) { return parse_design(d.dump(), name); }

std::vector<std::vector<double>> run(const Design& d) {
  std::vector<std::vector<double>> rows;
  const SimulationResult r = simulate(d, [&](const std::vector<double>& row) { rows.push_back(row); });
  EXPECT_FALSE(r.diverged) << r.divergence_reason;
  return rows;
}

// Exact identities between algorithms (values O(1-100)): rounding only.
constexpr double kExact = 1e-9;
// Columns t, r, q, qdot, q_ref, e, u for 2 joints: the first 1 + 6 * 2 columns.
constexpr int kCompared = 13;
// As for the DH table (chain_model_test.cpp): under computed torque the right-hand sides differ
// by rounding only, so dopri5 (rtol 1e-6) takes the same steps and the logs agree far below rtol;
// the MRAC's regressor filters have one state per parameter (5 closed-form, 7 base parameters),
// so the step-size control sees other states and the runs agree to the integration tolerance.
constexpr double kSameSimulation = 1e-7;
constexpr double kSameClosedLoopOtherSteps = 1e-5;

TEST(TwoLinkUrdf, LoadsAsTheTwoJointChainWithSevenBaseParameters) {
  const Design d = parse(short_design(urdf_robot(), {{"type", "computed_torque"}}), "urdf.json");
  EXPECT_EQ(d.robot.model, "serial_chain");
  EXPECT_EQ(d.robot.joints, 2);
  // ZZ1R, MX1R, MY1R, ZZ2R, MX2, MY2, armature 2 (Khalil & Dombre 14.5; the world and base
  // links, fixed to the world, and the massless tool frame add nothing).
  EXPECT_EQ(d.robot.theta.size(), 7);
}

TEST(TwoLinkUrdf, GivesTheClosedFormDynamics) {
  const Design chain = parse(short_design(urdf_robot(), {{"type", "computed_torque"}}), "urdf.json");
  const Design closed = parse(short_design(closed_form_robot(), {{"type", "computed_torque"}}), "cf.json");
  testing::expect_same_dynamics(chain, closed, 2, kExact);
}

TEST(TwoLinkUrdf, SimulatesAsTheClosedFormWhenNothingAdapts) {
  // Computed torque and the MRAC with gamma = 0 use theta_hat0 = 0.75 theta in either
  // parametrization, and D, C, g are linear in theta: the same closed loop.
  const std::pair<Json, double> cases[] = {
      {{{"type", "computed_torque"}}, kSameSimulation},
      {{{"type", "mrac"},
        {"lambda", 10},
        {"observer", {{"L1", 200}, {"L2", 10000}}},
        {"gamma", 0},
        {"projection", {{"bounds_scale", {0.5, 1.5}}, {"delta", 0.1}}}},
       kSameClosedLoopOtherSteps}};
  for (const auto& [controller, tolerance] : cases) {
    const auto a = run(parse(short_design(urdf_robot(), controller), "urdf.json"));
    const auto b = run(parse(short_design(closed_form_robot(), controller), "cf.json"));
    ASSERT_EQ(a.size(), b.size()) << controller;
    const auto [worst, worst_column] = testing::worst_log_difference(a, b, kCompared);
    EXPECT_LT(worst, tolerance) << controller << ", column " << worst_column;
  }
}

// The paper's MRAC (data/paper/mrac.json: 10 s step, Gamma = 0.1, estimates from 0.75 theta) on
// either robot; gamma replaced when given.
Json paper_mrac(const Json& robot, const Json& gamma = nullptr) {
  Json d = Json::parse(testing::read_text(testing::source_path("data/paper/mrac.json")));
  d["scenario"]["output_interval"] = 0.01;  // the log's grid; the integration is unchanged
  if (robot != nullptr) d["robot"] = robot;
  if (gamma != nullptr) d["controller"]["gamma"] = gamma;
  // The paper's law on both: the closed form's physical projection is off in mrac.json, so the
  // chain's is off too (on this run both would act: the paper's estimate leaves the physical set).
  if (robot != nullptr) d["controller"]["projection"]["physically_consistent"] = false;
  return d;
}

// Log columns after t, r, q, qdot, q_ref, e, u, qhat_dot (2 joints each): theta_hat.
constexpr int kThetaHat = 1 + 7 * 2;

TEST(TwoLinkUrdf, AdaptsAsTheClosedFormWhenTheParametrizationsCorrespond) {
  // The base parameters map onto the closed form's: b1 = MX1R = theta4, b3 = ZZ1R = theta1,
  // b6 = ZZ2R = theta2 and b4 = MX2 = theta5 = theta3 / l1; b2 = MY1R, b5 = MY2, b7 = armature 2
  // are zero for this arm. With Y_chain = Y_cf A on the common part, the chain's law
  // theta_b' = -Gamma Y_chain^T ... is the closed form's with gain A Gamma A^T: diagonal, and equal
  // to the closed form's, when MX2 (which feeds theta3 and theta5 at once) and the extra
  // parameters do not adapt. Then the two adaptive loops are the same ODE.
  const Design chain_design = parse(paper_mrac(urdf_robot(), {0.1, 0, 0.1, 0, 0, 0.1, 0}), "urdf.json");
  const Design closed_design = parse(paper_mrac(nullptr, {0.1, 0.1, 0, 0.1, 0}), "mrac.json");
  Eigen::VectorXd b(7), t(5);
  b << 10, 0, 25.0 / 3, 2.5, 0, 5.0 / 3, 0;
  t << 25.0 / 3, 5.0 / 3, 2.5, 10, 2.5;
  ASSERT_TRUE(matrices_near(chain_design.robot.theta, b, kExact)) << "the base parameters are not in the order assumed";
  ASSERT_TRUE(matrices_near(closed_design.robot.theta, t, kExact));
  const auto a = run(chain_design), c = run(closed_design);
  ASSERT_EQ(a.size(), c.size());
  // (chain column, closed-form column) of each estimate; l1 = 1, so theta3 = theta5 = b4.
  const std::pair<int, int> estimates[] = {{0, 3}, {2, 0}, {5, 1}, {3, 4}, {3, 2}};
  double worst = 0, worst_estimate = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (int k = 0; k < kCompared; ++k)
      worst = std::max(worst, std::abs(a[i][k] - c[i][k]) / std::max(1.0, std::abs(c[i][k])));
    for (const auto& [jb, jt] : estimates)
      worst_estimate = std::max(worst_estimate, std::abs(a[i][kThetaHat + jb] - c[i][kThetaHat + jt]) /
                                                    std::max(1.0, std::abs(c[i][kThetaHat + jt])));
    for (int jb : {1, 4, 6}) EXPECT_EQ(a[i][kThetaHat + jb], 0.0) << "a frozen zero parameter moved";
  }
  EXPECT_LT(worst, kSameClosedLoopOtherSteps);
  EXPECT_LT(worst_estimate, kSameClosedLoopOtherSteps);
}

// With Gamma = 0.1 on every parameter the two are different adaptive laws: on (theta3, theta5)
// the chain's gain A Gamma A^T has eigenvalues 0.2 (along theta3 + theta5, l1 = 1) and 0 (the
// chain keeps theta3 = l1 theta5, the closed form does not), and the chain also adapts the three
// zero parameters within their boundary layer (delta = 0.1). The shoulder's peak error (at
// 0.4-0.5 s) is insensitive to this: the same size within 20 %. The elbow's is not: +38 % on the
// chain (0.716 against 0.520 rad); with MX2 frozen in the chain it is 0.107 rad and with theta3,
// theta5 frozen in the closed form 0.152, so the difference is that one coupled parameter. 50 %
// bounds that difference; it is a regression bound for this run, not a property of the law.
constexpr double kShoulderSameSize = 0.2;
constexpr double kElbowCoupledParameter = 0.5;
constexpr double kLayerEdgeOvershoot = 1e-4;  // [theta units]; see the loop below

TEST(TwoLinkUrdf, AdaptiveMracTracksLikeTheClosedForm) {
  const Design chain_design = parse(paper_mrac(urdf_robot()), "urdf.json");
  std::vector<std::vector<double>> log;
  const SimulationResult chain = simulate(chain_design, [&](const std::vector<double>& row) { log.push_back(row); });
  const SimulationResult closed = simulate(parse(paper_mrac(nullptr), "mrac.json"));
  ASSERT_FALSE(chain.diverged) << chain.divergence_reason;
  ASSERT_FALSE(closed.diverged) << closed.divergence_reason;
  EXPECT_DOUBLE_EQ(chain.end_time, 10.0);
  ASSERT_EQ(chain.joints.size(), 2u);
  const double tolerance[2] = {kShoulderSameSize, kElbowCoupledParameter};
  for (int i = 0; i < 2; ++i) {
    const double a = chain.joints[i].max_abs_error, b = closed.joints[i].max_abs_error;
    std::printf("joint %d: max |e| URDF chain %.4f rad, closed form %.4f rad (%+.1f %%)\n", i + 1, a, b,
                100 * (a - b) / b);
    EXPECT_LE(std::abs(a - b), tolerance[i] * b) << "joint " << i + 1;
  }
  // The projection keeps every estimate within [s0 theta - delta, s1 theta + delta] at all
  // times (none of these theta is negative, so no sign flip of the bounds), up to the
  // integrator's overshoot where the projected rate falls to 0 at the layer's edge (b6 = ZZ2R
  // rests there: 2.2e-5 above it in this run, against rtol 1e-6 per step).
  const Eigen::VectorXd& theta = chain_design.robot.theta;
  ASSERT_EQ(log.back().size(), static_cast<std::size_t>(kThetaHat + theta.size()));
  for (const auto& row : log)
    for (int j = 0; j < theta.size(); ++j) {
      ASSERT_GE(row[kThetaHat + j], 0.5 * theta[j] - 0.1 - kLayerEdgeOvershoot) << "b" << j + 1 << " at t = " << row[0];
      ASSERT_LE(row[kThetaHat + j], 1.5 * theta[j] + 0.1 + kLayerEdgeOvershoot) << "b" << j + 1 << " at t = " << row[0];
    }
}

}  // namespace
}  // namespace mrac
