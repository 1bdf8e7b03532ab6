// Issue 13's guardrails on the adaptive loop: the two-link arm's physical projection (det M of
// theta_hat kept above inertia_det_min), the search for an indefinite inertia in a box of
// estimates against brute-force enumeration, the adaptation remedies under torque saturation on
// the shipped case, and the flags of mrac tune.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>

#include "config/design.h"
#include "control/projection.h"
#include "robot/inertia_check.h"
#include "robot/serial_chain.h"
#include "robot/robot_model.h"
#include "sim/simulator.h"
#include "test_util.h"
#include "tune/tune_command.h"

namespace mrac::testing {
namespace {

using Json = nlohmann::json;

// theta1 theta2 - theta3^2: positive (with theta2 > 0) iff D_hat(q) is positive definite for all q.
double inertia_det(const double* t) { return t[0] * t[1] - t[2] * t[2]; }

// ---- the projection, as a function -------------------------------------------------------

// The operations are a few products and one division of O(1) numbers.
constexpr double kRounding = 1e-12;

TEST(InertiaProjection, RemovesTheDecreaseOfTheDeterminantAtTheInnerEdge) {
  const double th[5] = {2.0, 1.0, 1.3, 0, 0};  // m = 2 - 1.69 = 0.31
  const double gamma[5] = {0.1, 0.2, 0.3, 0.1, 0.1};
  double dth[5] = {-1.0, -0.5, 2.0, 0.7, -0.4};  // lowers m: dm = 1(-1) + 2(-0.5) - 2.6(2) < 0
  project_two_link_inertia(th, gamma, 0.31, 0.62, dth);
  const double rate = th[1] * dth[0] + th[0] * dth[1] - 2 * th[2] * dth[2];
  EXPECT_NEAR(rate, 0.0, kRounding) << "at m = inertia_det_min the determinant must not decrease";
  EXPECT_EQ(dth[3], 0.7);  // gravity parameters are not touched
  EXPECT_EQ(dth[4], -0.4);
}

TEST(InertiaProjection, ScalesTheDecreaseLinearlyInTheLayerAndLeavesTheRestAlone) {
  const double gamma[5] = {1, 1, 1, 1, 1};
  const double th[5] = {2.0, 1.0, 1.2, 0, 0};  // m = 2 - 1.44 = 0.56, in (0.4, 0.8): c = 0.6
  double dth[5] = {-1.0, 0, 0, 0, 0};
  const double before = th[1] * dth[0];
  project_two_link_inertia(th, gamma, 0.4, 0.8, dth);
  const double after = th[1] * dth[0] + th[0] * dth[1] - 2 * th[2] * dth[2];
  EXPECT_NEAR(after, (1 - 0.6) * before, kRounding);
  double inward[5] = {1.0, 0.5, -0.2, 0, 0};  // raises m: untouched
  const double copy[5] = {1.0, 0.5, -0.2, 0, 0};
  project_two_link_inertia(th, gamma, 0.4, 0.8, inward);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(inward[i], copy[i]);
  const double far[5] = {4.0, 1.0, 1.2, 0, 0};  // m = 2.56 >= m_start
  double outward[5] = {-1.0, -1.0, 1.0, 0, 0};
  project_two_link_inertia(far, gamma, 0.4, 0.8, outward);
  EXPECT_EQ(outward[0], -1.0);
}

// ---- the projection, in the paper's closed loop ----------------------------------------------

// dopri5 at rtol 1e-6 integrates m' >= 0 at the edge; between output rows the estimate can
// overshoot the edge by the step's local error only. A thousandth of inertia_det_min bounds it.
constexpr double kEdgeOvershoot = 1e-3;

std::vector<std::vector<double>> theta_hat_log(const Design& d, int p) {
  std::vector<std::vector<double>> out;
  const int first = static_cast<int>(log_columns(d).size()) - p;
  simulate(d, [&](const std::vector<double>& row) { out.emplace_back(row.begin() + first, row.end()); });
  return out;
}

TEST(InertiaProjection, KeepsThePaperRunsEstimatePhysicalWhereTheReproductionsBoundsDoNot) {
  Json j = Json::parse(read_text(source_path("data/paper/mrac.json")));
  j["scenario"]["output_interval"] = 0.001;
  const Design off = parse_design(j.dump(), "paper_off.json");
  ASSERT_FALSE(off.controller.mrac.projection.positive_definite_inertia) << "the reproduction keeps the paper's law";
  double worst_off = INFINITY;
  for (const auto& th : theta_hat_log(off, 5)) worst_off = std::min(worst_off, inertia_det(th.data()));
  // The printed law with the reproduction's bounds drives theta_hat where D_hat is indefinite.
  EXPECT_LT(worst_off, 0.0);

  j["controller"]["projection"].erase("positive_definite_inertia");  // the default: on
  const Design on = parse_design(j.dump(), "paper_on.json");
  ASSERT_TRUE(on.controller.mrac.projection.positive_definite_inertia);
  const double m_min = on.controller.mrac.projection.inertia_det_min;
  EXPECT_NEAR(m_min, 0.1 * inertia_det(on.robot.theta.data()), kRounding);
  double worst_on = INFINITY;
  for (const auto& th : theta_hat_log(on, 5)) {
    worst_on = std::min(worst_on, inertia_det(th.data()));
    EXPECT_GT(th[1], 0.0);
  }
  EXPECT_GE(worst_on, m_min * (1 - kEdgeOvershoot));
  std::printf("min theta1 theta2 - theta3^2: %.4f without, %.4f with the projection (inertia_det_min %.4f)\n",
              worst_off, worst_on, m_min);
}

// ---- the search for an indefinite inertia --------------------------------------------------------

// Brute force for the two-link arm: D(q) is positive definite for all q iff M = [[t1, t3], [t3, t2]]
// is (docs/theory.md), lambda_min(M) is concave in theta, so the box holds an indefinite point iff
// one of the 8 vertices in (t1, t2, t3) does.
bool box_has_indefinite_inertia(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  for (int v = 0; v < 8; ++v) {
    const double t1 = v & 1 ? hi[0] : lo[0], t2 = v & 2 ? hi[1] : lo[1], t3 = v & 4 ? hi[2] : lo[2];
    if (t2 <= 0 || t1 * t2 - t3 * t3 <= 0) return true;
  }
  return false;
}

TEST(InertiaCheck, AgreesWithVertexEnumerationOnTheTwoLinkArm) {
  const TwoLinkPlanar model;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0, 1);
  const Eigen::VectorXd q_min = Eigen::VectorXd::Constant(2, -INFINITY), q_max = -q_min;
  int indefinite = 0, disagreements = 0;
  for (int k = 0; k < 300; ++k) {
    Eigen::VectorXd theta(5);
    theta << 1 + 9 * unit(rng), 0.2 + 2 * unit(rng), 0, 1 + 9 * unit(rng), 0.2 + 2 * unit(rng);
    theta[2] = std::sqrt(theta[0] * theta[1]) * (0.3 + 0.6 * unit(rng));  // physical centre
    const double half = 0.05 + 0.6 * unit(rng);
    const Eigen::VectorXd lo = theta * (1 - half), hi = theta * (1 + half);
    const bool truth = box_has_indefinite_inertia(lo, hi);
    const auto found = find_indefinite_inertia(model, lo, hi, q_min, q_max);
    indefinite += truth;
    if (found) {  // a result must be a true counterexample, inside the box
      Eigen::Matrix2d D;
      model.mass_matrix(found->theta, found->q, D);
      EXPECT_LE(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(D).eigenvalues()[0], 0.0);
      EXPECT_TRUE(((found->theta - lo).array() >= 0).all() && ((hi - found->theta).array() >= 0).all());
    }
    disagreements += truth != found.has_value();
  }
  EXPECT_GT(indefinite, 30) << "the sample must hold both kinds of box";
  EXPECT_LT(indefinite, 270);
  EXPECT_EQ(disagreements, 0);
}

TEST(InertiaCheck, ChainDefaultBoundsAreNarrowedUntilNoIndefiniteInertiaIsFound) {
  Json j = Json::parse(read_text(source_path("data/examples/arms/ur5_mrac.json")));
  // Without the physically consistent projection (on by default, which needs no narrowing).
  j["controller"]["projection"] = {{"physically_consistent", false}};
  j["robot"]["urdf"]["file"] = source_path("data/examples/arms/ur5_like.urdf");
  const Design d = parse_design(j.dump(), "ur5_default_bounds.json");
  const ProjectionSpec& pr = d.controller.mrac.projection;
  const Json effective = Json::parse(d.effective_json);
  const auto scale = effective["controller"]["projection"];
  ASSERT_TRUE(scale.contains("lower")) << effective["controller"].dump();
  const auto model = make_robot_model(d.robot);
  Eigen::VectorXd q_min(6), q_max(6);
  for (int i = 0; i < 6; ++i) {
    q_min[i] = d.robot.chain->description().joints[static_cast<std::size_t>(i)].position_min;
    q_max[i] = d.robot.chain->description().joints[static_cast<std::size_t>(i)].position_max;
  }
  // The shipped [0.5, 1.5] admits an indefinite inertia (so narrowing was needed) ...
  Eigen::VectorXd wide_lo = (d.robot.theta.array() >= 0).select(0.5 * d.robot.theta, 1.5 * d.robot.theta);
  Eigen::VectorXd wide_hi = (d.robot.theta.array() >= 0).select(1.5 * d.robot.theta, 0.5 * d.robot.theta);
  EXPECT_TRUE(find_indefinite_inertia(*model, wide_lo, wide_hi, q_min, q_max).has_value());
  // ... the default is narrower, and a search with ten times the samples finds nothing in it.
  EXPECT_LT((pr.upper - pr.lower).cwiseAbs().maxCoeff(), (wide_hi - wide_lo).cwiseAbs().maxCoeff());
  EXPECT_FALSE(find_indefinite_inertia(*model, pr.lower - pr.delta, pr.upper + pr.delta, q_min, q_max, 640));
  std::printf("UR5-like default bounds: theta x [%.3f, %.3f]\n", (pr.lower.array() / d.robot.theta.array()).minCoeff(),
              (pr.upper.array() / d.robot.theta.array()).maxCoeff());
}

// ---- adaptation under saturation: issue 13's case ------------------------------------------

const char* const kCase = "data/examples/saturation/arm_4kg_step.json";

// An estimate "wound up": within 1 % of the projection's reach [a - delta, b + delta] from one of
// its ends while the true value lies inside the bounds.
int wound_up(const Design& d, const std::vector<double>& th, const Eigen::VectorXd& truth) {
  const ProjectionSpec& pr = d.controller.mrac.projection;
  int count = 0;
  for (int i = 0; i < 5; ++i) {
    const double lo = pr.lower[i] - pr.delta[i], hi = pr.upper[i] + pr.delta[i], margin = 0.01 * (hi - lo);
    const bool truth_inside = truth[i] > lo + margin && truth[i] < hi - margin;
    if (truth_inside && (th[i] < lo + margin || th[i] > hi - margin)) ++count;
  }
  return count;
}

struct SaturatedRun {
  int wound_before_payload = 0, wound_at_end = 0;
  double worst_relative_before = 0;  // over theta1, theta3, theta4, theta5 at t = 5 s-
};

SaturatedRun run_case(const std::string& remedy) {
  Json j = Json::parse(read_text(source_path(kCase)));
  j["controller"]["saturation_adaptation"] = remedy;
  j["scenario"]["output_interval"] = 0.01;
  const Design d = parse_design(j.dump(), "case_" + remedy + ".json");
  const auto log = theta_hat_log(d, 5);
  const std::vector<double>& before = log[499];  // t = 4.99 s, the last row before the payload
  const Eigen::VectorXd after_payload = d.robot.theta + d.scenario.payload_delta_theta;
  SaturatedRun r;
  r.wound_before_payload = wound_up(d, before, d.robot.theta);
  r.wound_at_end = wound_up(d, log.back(), after_payload);
  for (int i : {0, 2, 3, 4})
    r.worst_relative_before = std::max(r.worst_relative_before, std::abs(before[i] / d.robot.theta[i] - 1));
  return r;
}

TEST(SaturationAdaptation, ThePapersLawWindsUpAndBothRemediesDoNot) {
  const SaturatedRun computed = run_case("computed"), stop = run_case("stop"), applied = run_case("applied");
  std::printf("wound up before / after the payload: computed %d / %d, stop %d / %d, applied %d / %d; worst relative "
              "error at 5 s (theta1, 3, 4, 5): computed %.2f, stop %.2f, applied %.2f\n",
              computed.wound_before_payload, computed.wound_at_end, stop.wound_before_payload, stop.wound_at_end,
              applied.wound_before_payload, applied.wound_at_end, computed.worst_relative_before,
              stop.worst_relative_before, applied.worst_relative_before);
  EXPECT_GE(computed.wound_before_payload, 2);
  EXPECT_EQ(stop.wound_before_payload, 0);
  EXPECT_EQ(stop.wound_at_end, 0);
  EXPECT_EQ(applied.wound_before_payload, 0);
  EXPECT_EQ(applied.wound_at_end, 0);
  // Adapting on the applied torque also keeps the estimates informative: the error equation it
  // adapts on vanishes at theta_hat = theta during saturation (docs/theory.md). A fifth of the
  // computed law's worst error bounds it (measured: 0.06 against 0.57).
  EXPECT_LT(applied.worst_relative_before, 0.2 * computed.worst_relative_before);
}

// The remedies change nothing while no joint reaches its limit: the same ODE (the applied
// remedy's extra filters have zero input and stay at rest).
constexpr double kSameOde = 1e-12;

TEST(SaturationAdaptation, RemediesAreThePapersLawWhenNothingSaturates) {
  Json j = Json::parse(read_text(source_path("data/paper/mrac.json")));
  j["scenario"]["torque_limit"] = 1e4;  // far above the run's peaks (about 450 and 130 N m)
  const SimulationResult reference = simulate(parse_design(j.dump(), "paper.json"));
  for (const char* remedy : {"stop", "applied"}) {
    j["controller"]["saturation_adaptation"] = remedy;
    const SimulationResult r = simulate(parse_design(j.dump(), "paper.json"));
    for (int i = 0; i < 2; ++i) {
      EXPECT_NEAR(r.joints[i].max_abs_error, reference.joints[i].max_abs_error, kSameOde) << remedy;
      EXPECT_EQ(r.joints[i].saturated_fraction, 0.0);
    }
    EXPECT_TRUE(matrices_near(r.final_theta_hat, reference.final_theta_hat, kSameOde)) << remedy;
  }
}

// ---- mrac tune's flags ---------------------------------------------------------------------

TEST(TuneFlags, ReportsThatTheBestDesignSaturatesAndAVariableOnItsBound) {
  const std::string dir = temp_dir("tune_flags");
  Json j = Json::parse(read_text(source_path("data/examples/saturation/arm_4kg_tune.json")));
  // gamma limited to [0.01, 0.02]: the tuned gain wants more (0.19 in [0.01, 1]), so it ends on
  // the upper bound.
  j["tune"]["variables"][0]["upper"] = 0.02;
  j["controller"]["gamma"] = 0.015;
  write_text(dir + "/design.json", j.dump(2));
  const CommandResult r = run_mrac("tune " + dir + "/design.json --out " + dir + "/out");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("warning: tune: with the tuned design, joint 1 is at its torque limit"), std::string::npos) << r.err;
  const Json report = Json::parse(read_text(dir + "/out/report.json"));
  bool saturation = false, bound = false;
  for (const auto& f : report["flags"]) {
    saturation = saturation || f.get<std::string>().find("joint 1 is at its torque limit") != std::string::npos;
    bound = bound || f.get<std::string>().find("controller.gamma) ended on its upper bound") != std::string::npos;
  }
  EXPECT_TRUE(saturation) << report["flags"].dump(1);
  EXPECT_TRUE(bound) << report["flags"].dump(1);
  EXPECT_EQ(report["variables"][0]["on_bound"], "upper");
  EXPECT_TRUE(report["variables"][1]["on_bound"].is_null()) << report["variables"][1].dump();
  const double share = report["tuning_scenarios"]["after"][0]["joints"][0]["saturated_fraction"].get<double>();
  EXPECT_GT(share, 0.5);
}

// A tuning design of a 2-link arm with q1_offset -pi/2 + 4 pi: hanging down as ever, with the
// design's warning (beyond one turn: degrees?), which report.json lists as metrics.json does.
// `rest`: the scenario's and tune's sections after "scenario": {.
std::string tune_design(const std::string& rest) {
  return R"({"robot": {"model": "two_link_planar", "physical": {"masses": [3, 2], "lengths": [0.5, 0.4]},
      "q1_offset": 10.995574287564276},
    "reference_model": {"natural_frequency": 6, "damping": 1},
    "controller": {"type": "mrac", "lambda": 10, "observer": {"bandwidth": 150, "damping": 1}, "gamma": 0.01,
      "projection": {"bounds_scale": [0.5, 1.5], "delta": 0.05}},
    "scenario": {)" + rest;
}

// A constraint no design meets, and a tuning scenario the tuned design diverges in, are
// flagged: the cost (a penalty) alone hid both, and the run said only "cost x -> x".
TEST(TuneFlags, ReportsABrokenConstraintAndADivergedScenario) {
  const std::string dir = temp_dir("tune_flags_constraint");
  const std::string spec = tune_design(R"("duration": 1, "reference": {"type": "step", "amplitude": 0.5, "time": 0.2}, "theta_hat0_scale": 0.8,
      "sampling_period": 0.001, "discretization": "zoh", "integrator": {"method": "rk4", "dt": 0.001}},
    "tune": {"variables": [{"name": "gamma", "path": "controller.gamma", "lower": 0.001, "upper": 0.01, "log": true}],
      "cost": {"ise": 1, "divergence_penalty": 1000},
      "scenarios": [{"name": "nominal"}, {"name": "tight", "patch": {"divergence_bound": 0.01}}],
      "global": {"algorithm": "GN_ISRES", "max_evaluations": 6}, "local": {"algorithm": "LN_COBYLA", "max_evaluations": 6},
      "seed": 1, "constraints": [{"metric": "max_abs_torque", "max": 1}]}})");
  write_text(dir + "/design.json", spec);
  const CommandResult r = run_mrac("tune " + dir + "/design.json --out " + dir + "/out");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("tune: the tuned design breaks constraint 0 (max_abs_torque <= 1)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("tune: with the tuned design, tuning scenario \"tight\" diverges at t = "), std::string::npos) << r.err;
  const Json report = Json::parse(read_text(dir + "/out/report.json"));
  EXPECT_FALSE(report["feasible"].get<bool>());
  int flagged = 0;
  for (const auto& f : report["flags"])
    flagged += f.get<std::string>().find("breaks constraint 0") != std::string::npos ||
               f.get<std::string>().find("\"tight\" diverges") != std::string::npos;
  EXPECT_EQ(flagged, 2) << report["flags"].dump(1);
  ASSERT_EQ(report.at("warnings").size(), 1u);
  EXPECT_NE(report["warnings"][0].get<std::string>().find("robot.q1_offset"), std::string::npos) << report["warnings"];
}

// What checking the scenarios warns goes to report.json too, after the design's own: here a
// patch that sets what a variable tunes, and a patched scenario whose design warns (a reference
// amplitude of 12 rad: degrees?), each once although every evaluation parses the scenario again.
TEST(TuneFlags, ReportsTheWarningsOfItsScenariosBesideTheDesigns) {
  const std::string dir = temp_dir("tune_scenario_warnings");
  const std::string spec = tune_design(R"("duration": 0.3, "reference": {"type": "step", "amplitude": 0.5, "time": 0.1}, "theta_hat0_scale": 0.8},
    "tune": {"variables": [{"name": "scale", "path": "scenario.theta_hat0_scale", "lower": 0.7, "upper": 0.9}],
      "cost": {"ise": 1},
      "scenarios": [{"name": "nominal"}, {"name": "fixed", "patch": {"theta_hat0_scale": 0.75}},
                    {"name": "large", "patch": {"reference": {"amplitude": 12}}}],
      "global": {"algorithm": "GN_ISRES", "max_evaluations": 3}, "local": {"algorithm": "LN_COBYLA", "max_evaluations": 3},
      "seed": 1}})");
  write_text(dir + "/design.json", spec);
  const CommandResult r = run_mrac("tune " + dir + "/design.json --out " + dir + "/out");
  ASSERT_EQ(r.status, 0) << r.err;
  const Json report = Json::parse(read_text(dir + "/out/report.json"));
  const Json& w = report.at("warnings");
  ASSERT_EQ(w.size(), 3u) << w.dump(1);
  EXPECT_NE(w[0].get<std::string>().find("robot.q1_offset"), std::string::npos) << w.dump(1);
  EXPECT_NE(w[1].get<std::string>().find("tune scenario \"fixed\": its patch sets scenario.theta_hat0_scale"),
            std::string::npos)
      << w.dump(1);
  EXPECT_NE(w[2].get<std::string>().find("scenario.reference = 12 rad"), std::string::npos) << w.dump(1);
  for (const auto& text : w) {  // each printed once too
    const std::string line = "mrac: warning: " + text.get<std::string>();
    const std::size_t first = r.err.find(line);
    EXPECT_NE(first, std::string::npos) << line << "\n" << r.err;
    EXPECT_EQ(r.err.find(line, first + 1), std::string::npos) << line << "\n" << r.err;
  }
}

// A URDF's warning (here a placeholder inertia on a massless frame) names the file as the design
// does, relatively; the tuner reads its scenarios from the effective design, which names it
// absolutely. report.json lists the warning once all the same: a scenario adds only what its
// patch warns beyond the design.
TEST(TuneFlags, ReportsAUrdfsWarningOnceWhicheverWayTheFileIsNamed) {
  const std::string dir = temp_dir("tune_urdf_warning");
  std::string urdf = read_text(source_path("data/examples/arms/two_link_paper.urdf"));
  urdf.replace(urdf.find(R"(<link name="tool0"/>)"), 20,
               R"(<link name="tool0"><inertial><mass value="0"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>)");
  write_text(dir + "/arm.urdf", urdf);
  Json j = Json::parse(paper_run_on_chain(false, false, 0.2, 0.01));
  j["robot"]["urdf"]["file"] = "arm.urdf";
  j["tune"] = {{"variables", Json::array({{{"path", "controller.lambda"}, {"lower", 5}, {"upper", 20}}})},
               {"scenarios", Json::array({{{"name", "nominal"}}, {{"name", "half"}, {"patch", {{"theta_hat0_scale", 0.5}}}}})},
               {"global", {{"algorithm", "GN_ISRES"}, {"max_evaluations", 2}}},
               {"local", {{"algorithm", "LN_COBYLA"}, {"max_evaluations", 2}}},
               {"seed", 1}};
  write_text(dir + "/design.json", j.dump(1));
  const std::string relative = std::filesystem::relative(dir + "/design.json").string();
  ASSERT_EQ(relative.front(), '.') << relative;  // the design named relatively, as users do
  run_tune_command(relative, dir + "/out", /*quiet=*/true);
  const Json report = Json::parse(read_text(dir + "/out/report.json"));
  int named = 0;
  for (const auto& w : report.at("warnings"))
    named += w.get<std::string>().find("link 'tool0': mass 0 with a non-zero inertia") != std::string::npos;
  EXPECT_EQ(named, 1) << report["warnings"].dump(1);
}

// A URDF of kinematics only (no <inertial>, accepted with allow_nonphysical_inertia: enough to
// identify the arm from logs) has joints that move no inertia: D(q) is singular, so simulating it
// is refused with status 2 and the joint, not run as a success with the arm motionless. The
// model's table, which needs no plant, still comes out.
TEST(PlantInertia, AnArmThatMovesNoInertiaIsNotSimulated) {
  const std::string dir = temp_dir("massless_arm");
  write_text(dir + "/arm.urdf", R"(<robot name="kinematics_only"><link name="base"/>
    <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/><axis xyz="0 0 1"/>
      <limit lower="-3" upper="3" effort="10" velocity="1"/></joint><link name="upper"/>
    <joint name="elbow" type="revolute"><parent link="upper"/><child link="fore"/><origin xyz="0.4 0 0"/><axis xyz="0 0 1"/>
      <limit lower="-3" upper="3" effort="10" velocity="1"/></joint><link name="fore"/></robot>)");
  Json j = Json::parse(paper_run_on_chain(false, false, 0.2, 0.01));
  j["robot"]["urdf"] = {{"file", "arm.urdf"}, {"base_link", "base"}, {"tip_link", "fore"}, {"allow_nonphysical_inertia", true}};
  write_text(dir + "/design.json", j.dump(1));
  const CommandResult r = run_mrac("simulate " + dir + "/design.json --out " + dir + "/out");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("design.json: robot: the plant's mass matrix D(q) is not positive definite at q0 = [0, 0] (smallest "
                       "eigenvalue 0, mostly along joint "),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("a motion that moves no inertia has no defined acceleration"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/out/metrics.json"));
  EXPECT_EQ(run_mrac("model " + dir + "/design.json").status, 0);
  // With an armature the joints have inertia: the run goes ahead.
  j["robot"]["armature"] = {0.1, 0.1};
  write_text(dir + "/design.json", j.dump(1));
  EXPECT_EQ(run_mrac("simulate " + dir + "/design.json --out " + dir + "/out").status, 0);
}

// ---- the design file ------------------------------------------------------------------------

TEST(TorqueLimit, NullMeansNoLimitForThatJointAndTheEffectiveDesignReloads) {
  Json j = Json::parse(read_text(source_path(kCase)));
  j["scenario"]["torque_limit"] = {12, nullptr};
  const Design d = parse_design(j.dump(), "null_limit.json");
  EXPECT_EQ(d.scenario.torque_limit[0], 12.0);
  EXPECT_EQ(d.scenario.torque_limit[1], 0.0);  // internal spelling of "none"
  const Design again = parse_design(d.effective_json, "effective.json");
  EXPECT_TRUE(matrices_near(again.scenario.torque_limit, d.scenario.torque_limit, 0.0));
  j["scenario"].erase("torque_limit");
  const Json effective = Json::parse(parse_design(j.dump(), "no_limit.json").effective_json);
  EXPECT_EQ(effective["scenario"]["torque_limit"], Json::array({nullptr, nullptr}));
}

}  // namespace
}  // namespace mrac::testing
