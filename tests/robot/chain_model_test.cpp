// A chain as the rest of the toolkit sees it: ChainRobotModel (base parameters), chain designs
// (URDF, DH), and the paper's two-link arm written as a DH table, which must simulate as the
// closed-form two_link_planar model does.
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <nlohmann/json.hpp>
#include <random>

#include "common/error.h"
#include "config/design.h"
#include "io/csv.h"
#include "robot/chain_model.h"
#include "robot/chain_test_util.h"
#include "sim/simulation_outputs.h"
#include "sim/simulator.h"
#include "robot/same_dynamics.h"
#include "test_util.h"

namespace mrac {
namespace {

using testing::matrices_near;

// Exact identities between algorithms (values O(1-100)): rounding only.
constexpr double kExact = 1e-9;

TEST(ChainRobotModel, BaseRegressorReproducesTheFullModelAndHasFullColumnRank) {
  auto chain = std::make_shared<SerialChain>(testing::random_chain(5, 6));
  auto base = std::make_shared<BaseParameters>(base_parameters(*chain));
  const ChainRobotModel model(chain, base);
  const int n = 6, r = model.num_parameters();
  ASSERT_LT(r, chain->num_standard_parameters());
  const Eigen::VectorXd pi = chain->standard_parameters(), theta = base->K * pi;
  ChainData data(*chain);
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd Yb(n, r), stacked(30 * n, r), D(n, n), C(n, n);
  Eigen::VectorXd tau(n), grav(n), q(n), qd(n), qdd(n);
  for (int s = 0; s < 30; ++s) {
    for (int i = 0; i < n; ++i) q[i] = g(rng), qd[i] = g(rng), qdd[i] = g(rng);
    model.regressor(q, qd, qdd, Yb);
    rnea(*chain, data, pi, q, qd, qdd, tau);
    EXPECT_TRUE(matrices_near(Yb * theta, tau, kExact));
    model.mass_matrix(theta, q, D);
    model.coriolis(theta, q, qd, C);
    model.gravity(theta, q, grav);
    EXPECT_TRUE(matrices_near(D * qdd + C * qd + grav, tau, kExact));
    stacked.middleRows(s * n, n) = Yb;
  }
  // Full column rank at states other than those the reduction used.
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(stacked);
  EXPECT_EQ(qr.rank(), r);
  EXPECT_TRUE(matrices_near(base->K * base->E, Eigen::MatrixXd::Identity(r, r), 1e-15));
}

TEST(ChainRobotModel, PlanarTwoLinkHasTheKnownBaseParameters) {
  // A planar 2R arm in a vertical plane: ZZ1R, MX1R, MY1R, ZZ2R, MX2, MY2 (Khalil & Dombre,
  // 14.5), armature 1 regrouped into ZZ1R and armature 2 on its own: 7.
  ChainDescription c = testing::random_chain(11, 2, false);
  for (ChainJoint& j : c.joints) {
    j.axis = Eigen::Vector3d::UnitZ();
    j.origin_R.setIdentity();
  }
  c.joints[0].origin_p.setZero();
  c.joints[1].origin_p = Eigen::Vector3d(0.7, 0, 0);
  c.gravity = Eigen::Vector3d(0, -9.81, 0);
  const SerialChain chain(c);
  const BaseParameters b = base_parameters(chain);
  EXPECT_EQ(b.rank, 7);
  // mz, Ixx, Iyy, Ixy, Ixz, Iyz of both links and m of link 1 do not act at all.
  EXPECT_EQ(b.unidentifiable.size(), 13u);
}

std::string two_link_dh_design(const std::string& controller) {
  // The paper's arm (m = 10, 5 kg; l = 1 m; com at mid-link; I = m l^2 / 12) as a standard DH
  // table: DH frame i sits at the end of link i, so the com is at x = -l/2. q1 is measured from
  // the horizontal x axis and gravity points along -y, as in the paper's g(q).
  return R"({
    "robot": {"dh": {"convention": "standard", "links": [
      {"a": 1, "mass": 10, "com": [-0.5, 0, 0], "inertia": [0.001, 0.8333333333333334, 0.8333333333333334, 0, 0, 0]},
      {"a": 1, "mass": 5, "com": [-0.5, 0, 0], "inertia": [0.001, 0.4166666666666667, 0.4166666666666667, 0, 0, 0]}]},
      "gravity": [0, -9.81, 0]},
    "reference_model": {"num": [25], "den": [1, 10, 25]},
    "controller": )" + controller + R"(,
    "scenario": {"duration": 3, "reference": {"type": "step", "amplitude": 1}, "theta_hat0_scale": 0.75,
                 "output_interval": 0.01}
  })";
}

std::string two_link_closed_form_design(const std::string& controller) {
  return R"({
    "robot": {"model": "two_link_planar", "physical": {"masses": [10, 5], "lengths": [1, 1]}},
    "reference_model": {"num": [25], "den": [1, 10, 25]},
    "controller": )" + controller + R"(,
    "scenario": {"duration": 3, "reference": {"type": "step", "amplitude": 1}, "theta_hat0_scale": 0.75,
                 "output_interval": 0.01}
  })";
}

std::vector<std::vector<double>> run(const Design& d) {
  std::vector<std::vector<double>> rows;
  const SimulationResult r = simulate(d, [&](const std::vector<double>& row) { rows.push_back(row); });
  EXPECT_FALSE(r.diverged);
  return rows;
}

// Columns t, r, q, qdot, q_ref, e, u for 2 joints: the first 1 + 6 * 2 columns.
constexpr int kCompared = 13;
// Both integrate the same closed loop with dopri5 at rtol 1e-6. Under computed torque the states
// are the same and the right-hand sides differ by rounding only: the adaptive steps agree and the
// logs match (relative to max(1, |value|)) to far better than rtol. The MRAC's regressor filters
// have one state per parameter (5 closed-form, 7 base parameters of the chain), so the step-size
// control sees different states and the runs agree to the integration tolerance only.
constexpr double kSameSimulation = 1e-7;
constexpr double kSameClosedLoopOtherSteps = 1e-5;

TEST(ChainDesign, PaperArmAsDhTableGivesTheClosedFormDynamics) {
  const Design chain = parse_design(two_link_dh_design(R"({"type": "computed_torque"})"), "dh.json");
  const Design closed = parse_design(two_link_closed_form_design(R"({"type": "computed_torque"})"), "cf.json");
  testing::expect_same_dynamics(chain, closed, 1, kExact);
}

TEST(ChainDesign, PaperArmAsDhTableSimulatesAsTheClosedForm) {
  // Computed torque and the MRAC without adaptation (gamma = 0) use theta_hat0 = 0.75 theta in
  // either parametrization, and D, C, g are linear in theta: the same closed loop.
  const std::pair<const char*, double> cases[] = {
      {R"({"type": "computed_torque"})", kSameSimulation},
      {R"({"type": "mrac", "lambda": 10, "observer": {"L1": 200, "L2": 10000}, "gamma": 0,
            "projection": {"bounds_scale": [0.5, 1.5], "delta": 0.1}})", kSameClosedLoopOtherSteps}};
  for (const auto& [controller, tolerance] : cases) {
    const auto a = run(parse_design(two_link_dh_design(controller), "dh.json"));
    const auto b = run(parse_design(two_link_closed_form_design(controller), "cf.json"));
    ASSERT_EQ(a.size(), b.size()) << controller;
    const auto [worst, worst_column] = testing::worst_log_difference(a, b, kCompared);
    EXPECT_LT(worst, tolerance) << controller << ", column " << worst_column;
  }
}

TEST(ChainDesign, NonPhysicalTableNeedsTheExplicitOption) {
  std::string text = two_link_dh_design(R"({"type": "computed_torque"})");
  const std::string rod = R"("mass": 5, "com")";
  text.replace(text.find(rod), rod.size(), R"("mass": 0, "com")");
  try {
    parse_design(text, "dh.json");
    FAIL() << "a zero mass was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("link 'link2'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("allow_nonphysical_inertia"), std::string::npos) << e.what();
  }
  const testing::WarningCapture capture;
  const std::vector<std::string>& warnings = capture.all();
  text.replace(text.find(R"("convention")"), 12, R"("allow_nonphysical_inertia": true, "convention")");
  EXPECT_NO_THROW(parse_design(text, "dh.json"));
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("link 'link2'"), std::string::npos) << warnings[0];
}

}  // namespace
}  // namespace mrac

namespace mrac {
namespace {

TEST(ChainDesign, ShippedSevenJointExampleRunsAndComputedTorqueIsExact) {
  Design d = load_design(testing::source_path("data/examples/arms/iiwa7_mrac.json"));
  ASSERT_EQ(d.robot.joints, 7);
  d.scenario.duration = 1.0;
  const SimulationResult mrac_run = simulate(d);
  EXPECT_FALSE(mrac_run.diverged) << mrac_run.divergence_reason;
  // Computed torque with the true parameters cancels the chain's dynamics exactly: the error is
  // the integrator's (rtol 1e-6 on states of O(1)).
  d.controller.type = "computed_torque";
  d.controller.computed_torque.KP = Eigen::VectorXd::Constant(7, 100);
  d.controller.computed_torque.KD = Eigen::VectorXd::Constant(7, 20);
  d.scenario.theta_hat0 = d.robot.theta;
  const SimulationResult ct = simulate(d);
  ASSERT_FALSE(ct.diverged);
  for (const JointMetrics& j : ct.joints) EXPECT_LT(j.max_abs_error, 1e-5);
}

}  // namespace
}  // namespace mrac

namespace mrac {
namespace {

TEST(ModelCommand, EvaluatesTheDynamicsOfAChainOnACsvOfStates) {
  const std::string dir = testing::temp_dir("model_command");
  std::string csv = "q1,q2,q3,q4,q5,q6,q7,qd1,qd2,qd3,qd4,qd5,qd6,qd7,qdd1,qdd2,qdd3,qdd4,qdd5,qdd6,qdd7\n";
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Eigen::VectorXd> states;
  for (int r = 0; r < 3; ++r) {
    Eigen::VectorXd s(21);
    for (int k = 0; k < 21; ++k) s[k] = u(rng);
    states.push_back(s);
    for (int k = 0; k < 21; ++k) {
      if (k) csv += ',';
      csv += format_number(s[k]);
    }
    csv += "\n";
  }
  testing::write_text(dir + "/states.csv", csv);
  const std::string design = testing::source_path("data/examples/arms/iiwa7_mrac.json");
  const auto r = testing::run_mrac("model '" + design + "' --states '" + dir + "/states.csv' --out '" + dir + "/dyn.csv'");
  ASSERT_EQ(r.status, 0) << r.err;
  const CsvTable out = read_csv(dir + "/dyn.csv");
  ASSERT_EQ(out.rows(), 3u);
  // The oracle: RNEA on the chain the design describes (the command goes through D, C, g).
  const Design d = load_design(design);
  ChainData data(*d.robot.chain);
  Eigen::VectorXd tau(7);
  for (std::size_t row = 0; row < 3; ++row) {
    const Eigen::VectorXd& s = states[row];
    rnea(*d.robot.chain, data, d.robot.chain->standard_parameters(), s.head(7), s.segment(7, 7), s.tail(7), tau);
    for (int i = 0; i < 7; ++i) EXPECT_NEAR(out.column("tau" + std::to_string(i + 1))[row], tau[i], 1e-9);
  }
  const auto summary = testing::run_mrac("model '" + design + "'");
  ASSERT_EQ(summary.status, 0) << summary.err;
  EXPECT_NE(summary.out.find("Base parameters: " + std::to_string(d.robot.chain_base->rank) + " of 77"), std::string::npos);
  EXPECT_NE(summary.out.find("| a4 |"), std::string::npos) << summary.out.substr(0, 2000);
}

}  // namespace
}  // namespace mrac

namespace mrac {
namespace {

TEST(ChainDesign, TheBaselineRunsOnASixJointChain) {
  // The Hajjir-Schwartz baseline adapts the base parameters outside the inertia-only set. Its
  // identifier gain c1 = 1 (the paper's, for the two-link arm) makes the 6-joint adaptation stiff
  // enough to stall the integrator (docs/theory.md, "Serial chains"); 1e-3 runs.
  nlohmann::json doc = nlohmann::json::parse(testing::read_text(testing::source_path("data/examples/arms/ur5_mrac.json")));
  doc["controller"] = {{"type", "hajjir_schwartz"}, {"G", 10}, {"L1", 20}, {"L2", 100}, {"KP", 900}, {"KD", 60},
                       {"c0", 2}, {"c1", 0.001}, {"projection", {{"bounds_scale", {0.5, 1.5}}}}};
  const std::string patched = doc.dump();
  Design b = parse_design(patched, "ur5_baseline.json", testing::source_path("data/examples/arms"));
  b.scenario.duration = 0.5;
  const SimulationResult r = simulate(b);
  EXPECT_FALSE(r.diverged) << r.divergence_reason;
  EXPECT_EQ(b.controller.hajjir_schwartz.adapted.size(), 32u);
  for (const JointMetrics& j : r.joints) EXPECT_LT(j.max_abs_error, 0.05);
}

}  // namespace
}  // namespace mrac

namespace mrac {
namespace {

TEST(ChainDesign, TheEffectiveDesignReproducesTheRun) {
  // config.json of every output folder: the chain's theta, delta, frozen gammas, torque limits
  // and the URDF's absolute path are stated, so that it loads anywhere and runs the same.
  Design a = load_design(testing::source_path("data/examples/arms/ur5_mrac.json"));
  Design b = parse_design(a.effective_json, "/elsewhere/config.json", "/elsewhere");
  EXPECT_EQ(b.robot.theta, a.robot.theta);
  EXPECT_EQ(b.controller.mrac.gamma, a.controller.mrac.gamma);
  EXPECT_EQ(b.controller.mrac.projection.delta, a.controller.mrac.projection.delta);
  EXPECT_EQ(b.scenario.torque_limit, a.scenario.torque_limit);
  a.scenario.duration = b.scenario.duration = 0.5;
  std::vector<std::vector<double>> rows_a, rows_b;
  simulate(a, [&](const std::vector<double>& r) { rows_a.push_back(r); });
  simulate(b, [&](const std::vector<double>& r) { rows_b.push_back(r); });
  EXPECT_EQ(rows_a, rows_b);
}

// robot.urdf.locked_joints in a design: the slide held at 0.05 m leaves the turret and the
// wrist, the joints' units follow them, and the effective design keeps the lock (it reloads to
// the same chain: the same base parameters).
TEST(ChainDesign, ALockedJointLeavesTheChainAndTheEffectiveDesignKeepsIt) {
  const std::string urdf = testing::source_path("tests/data/urdf/prismatic_fixed.urdf");
  const Design d = parse_design(R"({"robot": {"urdf": {"file": ")" + urdf + R"(", "base_link": "base_link",
      "tip_link": "tool_tip", "locked_joints": {"slide": 0.05}}}})", "locked.json");
  ASSERT_EQ(d.robot.joints, 2);
  const auto& joints = d.robot.chain->description().joints;
  EXPECT_EQ(joints[0].name, "turret");
  EXPECT_EQ(joints[1].name, "wrist");
  EXPECT_EQ(position_unit(d, 1), "rad");
  const auto effective = nlohmann::json::parse(d.effective_json);
  EXPECT_EQ(effective["robot"]["urdf"]["locked_joints"], nlohmann::json({{"slide", 0.05}}));
  const Design again = parse_design(d.effective_json, "/elsewhere/config.json", "/elsewhere");
  EXPECT_TRUE(matrices_near(again.robot.theta, d.robot.theta, 0.0));
  // Held elsewhere, the slide moves the wrist's bodies: other base parameters.
  const Design other = parse_design(R"({"robot": {"urdf": {"file": ")" + urdf + R"(", "base_link": "base_link",
      "tip_link": "tool_tip", "locked_joints": {"slide": 0.15}}}})", "locked.json");
  EXPECT_GT((other.robot.theta - d.robot.theta).norm(), 1e-3);
}

// A prismatic joint's position is in m: metrics.json says so per joint (joint_units), and its
// units line no longer claims rad for every joint; an all-revolute arm's metrics are unchanged.
TEST(ChainOutputs, PrismaticJointsAreReportedInMetres) {
  const std::string urdf = testing::source_path("tests/data/urdf/prismatic_fixed.urdf");
  const Design d = parse_design(R"({"robot": {"urdf": {"file": ")" + urdf + R"(", "base_link": "base_link",
      "tip_link": "tool_tip"}}})", "prismatic.json");
  EXPECT_EQ(position_unit(d, 0), "rad");
  EXPECT_EQ(position_unit(d, 1), "m");
  EXPECT_EQ(position_unit(d, 2), "rad");
  SimulationResult r;
  r.joints.resize(3);
  const auto metrics = nlohmann::json::parse(metrics_to_json(d, r));
  EXPECT_EQ(metrics.at("joint_units"), nlohmann::json({"rad", "m", "rad"}));
  EXPECT_NE(metrics.at("units").get<std::string>().find("rad or m"), std::string::npos);
  const Design paper = load_design(testing::source_path("data/paper/mrac.json"));
  SimulationResult two;
  two.joints.resize(2);
  const auto plain = nlohmann::json::parse(metrics_to_json(paper, two));
  EXPECT_EQ(plain.at("units"), "rad, rad/s, N m, s");
  EXPECT_FALSE(plain.contains("joint_units"));
}

// A reference past a joint's limits (a step of 0.2 rad on a joint limited to [-1, 0.1] rad) is
// warned with the joint, its limits and the level reached; one within them is not.
TEST(ChainOutputs, AReferencePastAJointLimitIsWarned) {
  const std::string urdf = testing::source_path("tests/data/urdf/prismatic_fixed.urdf");
  const auto design = [&](double amplitude) {
    return R"({"robot": {"urdf": {"file": ")" + urdf + R"(", "base_link": "base_link", "tip_link": "tool_tip"}},
      "scenario": {"duration": 1, "reference": {"type": "step", "amplitude": )" + format_number(amplitude) + "}}}";
  };
  const Design d = parse_design(design(0.01), "limits.json");
  const auto& joints = d.robot.chain->description().joints;
  double smallest = HUGE_VAL;
  for (const auto& j : joints) smallest = std::min(smallest, j.position_max);
  ASSERT_TRUE(std::isfinite(smallest)) << "the test URDF needs a finite upper limit";
  {
    testing::WarningCapture warnings;
    parse_design(design(smallest + 0.1), "limits.json");
    bool warned = false;
    for (const auto& w : warnings.all()) warned |= w.find("outside joint '") != std::string::npos && w.find("limits [") != std::string::npos;
    EXPECT_TRUE(warned);
  }
  testing::WarningCapture warnings;
  parse_design(design(0.0), "limits.json");
  for (const auto& w : warnings.all()) EXPECT_EQ(w.find("outside joint"), std::string::npos) << w;
}

}  // namespace
}  // namespace mrac
