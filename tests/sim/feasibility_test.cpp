// The torque a scenario asks for (torque_demand) against closed forms, and the warnings of
// mrac simulate on the shipped example of a specification the actuators cannot meet.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "config/design.h"
#include "robot/robot_model.h"
#include "sim/simulator.h"
#include "test_util.h"

namespace mrac::testing {
namespace {

const char* const kExample = "data/examples/saturation/arm_4kg_step.json";

TEST(TorqueDemand, HoldIsGravityAtTheSetPointAndThePeakIsTheInitialAcceleration) {
  const Design d = load_design(source_path(kExample));
  const TorqueDemand demand = torque_demand(d);
  const auto model = make_robot_model(d.robot);
  // At the end (t = 10 s, poles at -5: the reference model has settled to e^-50) the arm holds
  // q = (0.5, 0) at rest with the payload: |g(q, theta + delta)|. Friction is zero at rest.
  Eigen::Vector2d g;
  const Eigen::VectorXd theta_end = d.robot.theta + d.scenario.payload_delta_theta;
  model->gravity(theta_end, Eigen::Vector2d(0.5, 0), g);
  EXPECT_NEAR(demand.hold[0], std::abs(g[0]), 1e-9);
  EXPECT_NEAR(demand.hold[1], std::abs(g[1]), 1e-9);
  // At t = 0 the step enters q_d'' at once: q_d'' = 25 x 0.5 rad/s^2 on joint 1, at q = 0, qdot = 0,
  // before the payload. D(0) q_d'' + g(0) is the peak (the reference model only decelerates).
  Eigen::Matrix2d D;
  model->mass_matrix(d.robot.theta, Eigen::Vector2d::Zero(), D);
  model->gravity(d.robot.theta, Eigen::Vector2d::Zero(), g);
  const Eigen::Vector2d tau0 = D * Eigen::Vector2d(12.5, 0) + g;
  EXPECT_NEAR(demand.max_abs[0], std::abs(tau0[0]), 1e-9);
  EXPECT_NEAR(demand.max_abs[1], std::abs(tau0[1]), 1e-9);
  EXPECT_EQ(demand.max_time[0], 0.0);
}

TEST(TorqueDemand, SimulateWarnsBeforeAndAfterTheRunAndSaysSoInMetrics) {
  const std::string dir = temp_dir("feasibility_warnings");
  const CommandResult r = run_mrac("simulate " + source_path(kExample) + " --out " + dir + "/out");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto before = r.err.find("joint 1: following the reference with the nominal model needs up to");
  const auto after = r.err.find("joint 1 was at its torque limit");
  EXPECT_NE(before, std::string::npos) << r.err;
  EXPECT_NE(after, std::string::npos) << r.err;
  EXPECT_LT(before, after);
  const auto m = nlohmann::json::parse(read_text(dir + "/out/metrics.json"));
  EXPECT_GE(m["warnings"].size(), 2u);
  EXPECT_GT(m["joints"][0]["saturated_fraction"].get<double>(), 0.5);
  EXPECT_GT(m["torque_demand"]["hold"][0].get<double>(), 12.0);
}

TEST(TorqueDemand, NoTorqueWarningForThePaperExample) {
  // The paper's arm has no torque limits: nothing to warn about there. Its one warning is that
  // the reproduction's projection bounds admit a non-physical inertia (docs/reproduction.md).
  const std::string dir = temp_dir("feasibility_paper");
  const CommandResult r = run_mrac("simulate " + source_path("data/paper/mrac.json") + " --out " + dir + "/out");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.find("torque limit"), std::string::npos) << r.err;
  const auto first = r.err.find("warning");
  ASSERT_NE(first, std::string::npos) << r.err;
  EXPECT_NE(r.err.find("D(q) is not positive definite"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("warning", first + 1), std::string::npos) << r.err;
}

}  // namespace
}  // namespace mrac::testing
