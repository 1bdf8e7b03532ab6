// TuneProblem: variables map to and from the design exactly, bounds and log scaling, the
// divergence penalty, strict tune sections, and the tuner against a brute-force grid.
#include "tune/tune_problem.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "common/error.h"
#include "test_util.h"
#include "tune/optimizer.h"

namespace mrac {
namespace {

using Json = nlohmann::json;

// A 1 s version of the paper's MRAC run: fast enough to evaluate dozens of times.
Json short_paper_design() {
  Json d = Json::parse(testing::read_text(testing::source_path("data/paper/mrac.json")));
  d["scenario"]["duration"] = 1.0;
  d["scenario"]["output_interval"] = 0.01;
  d["tune"] = {{"variables", Json::array({{{"path", "controller.gamma"}, {"lower", 0.01}, {"upper", 10}, {"log", true}}})},
               {"scenarios", Json::array({{{"name", "nominal"}}})},
               {"global", {{"algorithm", "GN_DIRECT_L"}, {"max_evaluations", 20}}},
               {"local", {{"algorithm", "LN_BOBYQA"}, {"max_evaluations", 30}}}};
  return d;
}

TuneProblem problem_from(const Json& d) {
  const Design design = parse_design(d.dump(), "t.json", testing::source_path("data/paper"));
  return TuneProblem(design, parse_tune_spec(design.tune_json, design.source));
}

std::string refusal(const Json& d) {
  try {
    problem_from(d);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(TuneProblem, VariablesRoundTripThroughTheDesignExactly) {
  Json d = short_paper_design();
  d["controller"]["observer"] = {{"L1", {200, 200}}, {"L2", 1e4}};
  d["tune"]["variables"] = Json::array({{{"path", "controller.gamma"}, {"lower", 0.01}, {"upper", 10}, {"log", true}},
                                        {{"path", "controller.observer.L1[1]"}, {"lower", 10}, {"upper", 1000}},
                                        {{"path", "controller.observer.L2"}, {"lower", 100}, {"upper", 1e6}, {"log", true}},
                                        {{"path", "controller.lambda"}, {"lower", 1}, {"upper", 50}}});
  const TuneProblem p = problem_from(d);
  EXPECT_EQ(p.initial(), (std::vector<double>{0.1, 200, 1e4, 10}));
  const std::vector<double> x{0.123456789012345, 321.5, 54321.0, 7.25};
  const Design tuned = parse_design(p.design_text(x), "t.json", ".");
  EXPECT_TRUE(testing::matrices_near(tuned.controller.mrac.gamma, Eigen::VectorXd::Constant(5, x[0]), 0.0));
  EXPECT_EQ(tuned.controller.mrac.L1[0], 200);  // untouched element
  EXPECT_EQ(tuned.controller.mrac.L1[1], x[1]);
  EXPECT_TRUE(testing::matrices_near(tuned.controller.mrac.L2, Eigen::Vector2d(x[2], x[2]), 0.0));
  EXPECT_EQ(*tuned.controller.mrac.lambda, x[3]);
  // The unit mapping inverts exactly up to rounding of log/exp (a few ulps).
  const std::vector<double> back = p.from_unit(p.to_unit(x));
  for (std::size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(back[i], x[i], 1e-13 * x[i]);
}

TEST(TuneProblem, BoundsAndLogScalingAreHonoured) {
  const TuneProblem p = problem_from(short_paper_design());
  EXPECT_EQ(p.from_unit({0.0})[0], 0.01);
  EXPECT_EQ(p.from_unit({1.0})[0], 10.0);
  EXPECT_NEAR(p.from_unit({0.5})[0], std::sqrt(0.01 * 10), 1e-14);  // geometric midpoint
  EXPECT_EQ(p.from_unit({-0.3})[0], 0.01);                          // clamped, never outside
  EXPECT_EQ(p.from_unit({1.7})[0], 10.0);
}

TEST(TuneProblem, ADivergingCandidateGetsTheFinitePenalty) {
  Json d = short_paper_design();
  d["controller"]["gamma"] = 0;
  // theta_hat0 = -theta makes D_hat = -D: the loop is unstable (diverges well within 1 s).
  d["tune"]["variables"] = Json::array({{{"path", "scenario.theta_hat0_scale"}, {"lower", -1}, {"upper", 1.5}}});
  d["tune"]["cost"] = {{"divergence_penalty", 1e3}};
  const TuneProblem p = problem_from(d);
  const Evaluation bad = p.evaluate({-1.0}, p.spec().scenarios, 1);
  ASSERT_TRUE(bad.scenarios[0].result.diverged);
  EXPECT_TRUE(std::isfinite(bad.cost));
  EXPECT_GE(bad.cost, 1e3);   // penalty * (2 - t_div / T) lies in [P, 2P]
  EXPECT_LE(bad.cost, 2e3);
  const Evaluation good = p.evaluate({0.75}, p.spec().scenarios, 1);
  EXPECT_FALSE(good.scenarios[0].result.diverged);
  EXPECT_LT(good.cost, 1.0);
}

TEST(TuneProblem, TunerBeatsOrMatchesABruteForceGrid) {
  const TuneProblem p = problem_from(short_paper_design());
  double grid_best = HUGE_VAL;
  for (int i = 0; i <= 24; ++i) grid_best = std::min(grid_best, p.evaluate(p.from_unit({i / 24.0}), p.spec().scenarios, 1).cost);
  OptimizationProblem op;
  op.dimension = 1;
  op.start = p.to_unit(p.initial());
  op.objective = [&](const std::vector<double>& u, double*) { return p.evaluate(p.from_unit(u), p.spec().scenarios, 1).cost; };
  const OptimizationResult r = optimize(op, p.spec().global, p.spec().local, 1);
  // The local stage refines between grid points, so it can only be better, up to the
  // optimizer's ftol (1e-6 relative).
  EXPECT_LE(r.best_cost, grid_best * (1 + 1e-6));
  EXPECT_LT(r.best_cost, r.start_cost);
}

TEST(TuneProblem, ParallelAndSerialEvaluationsAgreeBitwise) {
  Json d = short_paper_design();
  d["tune"]["scenarios"] = Json::array({{{"name", "a"}}, {{"name", "b"}, {"patch", {{"theta_hat0_scale", 0.6}}}},
                                        {{"name", "c"}, {"weight", 2}, {"patch", {{"reference", {{"amplitude", 0.5}}}}}}});
  const TuneProblem p = problem_from(d);
  const Evaluation serial = p.evaluate({0.3}, p.spec().scenarios, 1);
  const Evaluation parallel = p.evaluate({0.3}, p.spec().scenarios, 3);
  EXPECT_EQ(serial.cost, parallel.cost);
  EXPECT_EQ(serial.scenarios[1].cost, parallel.scenarios[1].cost);
  EXPECT_NE(serial.scenarios[0].cost, serial.scenarios[1].cost);  // the patch took effect
  EXPECT_DOUBLE_EQ(serial.cost, serial.scenarios[0].cost + serial.scenarios[1].cost + 2 * serial.scenarios[2].cost);
}

void expect_refusal(Json d, const std::string& fragment) {
  const std::string m = refusal(d);
  EXPECT_NE(m.find(fragment), std::string::npos) << "message: " << m << "\nexpected: " << fragment;
}

std::vector<std::string> warnings_of(const Json& d) {  // this check's warnings, not the design's
  const testing::WarningCapture capture;
  problem_from(d);
  return capture.containing(": tune scenario \"");
}

// A scenario patch that sets what a variable tunes wins there (variables first, then the patch),
// so the variable does nothing in that scenario: a warning names the scenario, the variable and
// what the patch sets. A patch that merges beside the variable (another key of the same object)
// or sets another section's path is not warned.
TEST(TuneProblem, AScenarioPatchThatOverridesAVariableIsWarned) {
  Json d = short_paper_design();
  d["tune"]["variables"] = Json::array({{{"path", "controller.gamma"}, {"lower", 0.01}, {"upper", 10}, {"log", true}},
                                        {{"path", "scenario.reference.amplitude"}, {"lower", 0.1}, {"upper", 2}},
                                        {{"path", "scenario.theta_hat0_scale"}, {"lower", 0.5}, {"upper", 1.5}}});
  d["scenario"]["theta_hat0_scale"] = 1.0;
  d["tune"]["scenarios"] = Json::array({{{"name", "nominal"}},
                                        {{"name", "merges beside"}, {"patch", {{"reference", {{"time", 0.1}}}}}},
                                        {{"name", "sets the leaf"}, {"patch", {{"theta_hat0_scale", 0.6}}}},
                                        {{"name", "replaces the parent"},
                                         {"patch", {{"reference", {{"type", "sine"}, {"time", nullptr}, {"amplitude", 0.4}, {"frequency", 0.2}}}}}}});
  const std::vector<std::string> w = warnings_of(d);
  ASSERT_EQ(w.size(), 2u) << (w.empty() ? "" : w[0]);
  EXPECT_NE(w[0].find("tune scenario \"sets the leaf\": its patch sets scenario.theta_hat0_scale, which holds "
                      "tune.variables[2] (scenario.theta_hat0_scale)"),
            std::string::npos)
      << w[0];
  EXPECT_NE(w[1].find("tune scenario \"replaces the parent\": its patch sets scenario.reference.amplitude"),
            std::string::npos)
      << w[1];
  EXPECT_NE(w[1].find("no effect in this scenario"), std::string::npos) << w[1];

  // The patch wins, as the warning says: the scenario's design holds the patch's value.
  d["tune"]["scenarios"] = Json::array({{{"name", "sets the leaf"}, {"patch", {{"theta_hat0_scale", 0.6}}}}});
  EXPECT_EQ(warnings_of(d).size(), 1u);
  const TuneProblem p = problem_from(d);
  const Json patched = Json::parse(p.design_text({0.1, 1.0, 1.3}, R"({"theta_hat0_scale": 0.6})"));
  EXPECT_EQ(patched["scenario"]["theta_hat0_scale"].get<double>(), 0.6);
  EXPECT_EQ(patched["scenario"]["reference"]["amplitude"].get<double>(), 1.0);
  d["tune"]["scenarios"] = Json::array({{{"name", "nominal"}}});
  EXPECT_TRUE(warnings_of(d).empty());
}

TEST(TuneProblem, RefusesBadTuneSections) {
  Json d = short_paper_design();
  d["tune"]["varaibles"] = d["tune"]["variables"];
  expect_refusal(d, "tune.varaibles: unknown key (did you mean \"variables\"?)");
  d = short_paper_design();
  d["tune"]["variables"][0]["lower"] = 20;
  expect_refusal(d, "tune.variables[0]: lower must be < upper");
  d = short_paper_design();
  d["tune"]["variables"][0]["lower"] = 0;
  expect_refusal(d, "tune.variables[0].lower: must be > 0 for a log-scaled variable");
  d = short_paper_design();
  d["tune"]["global"]["algorithm"] = "GN_MAGIC";
  expect_refusal(d, "tune.global.algorithm: unknown or unsuitable algorithm \"GN_MAGIC\"");
  d = short_paper_design();
  d["tune"]["local"]["algorithm"] = "GN_DIRECT_L";
  expect_refusal(d, "tune.local.algorithm: unknown or unsuitable");
  d = short_paper_design();
  d["tune"]["constraints"] = Json::array({{{"metric", "max_abs_torque"}, {"max", 100}}});
  expect_refusal(d, "tune.constraints: need algorithms that support inequality constraints");
  d = short_paper_design();
  d["tune"]["constraints"] = Json::array({{{"metric", "torque"}, {"max", 100}}});
  expect_refusal(d, "tune.constraints[0].metric: unknown metric");
  d = short_paper_design();
  d["tune"]["variables"][0]["path"] = "controller.observer.L3";
  expect_refusal(d, "tune.variables[0].path: the design has no number there");
  d = short_paper_design();
  d["tune"]["variables"][0]["lower"] = 0.5;
  expect_refusal(d, "lies outside [lower, upper]");
  d = short_paper_design();
  d["tune"]["variables"] = Json::array({{{"path", "controller.lambda"}, {"lower", -5}, {"upper", 20}}});
  expect_refusal(d, "at its bound -5 the design is invalid");
  // Two scenarios of one name: report.json lists them by it, so one would hide the other.
  d = short_paper_design();
  d["tune"]["scenarios"] = Json::array({{{"name", "step"}}, {{"name", "step"}, {"patch", {{"duration", 1}}}}});
  expect_refusal(d, "tune.scenarios[1].name: \"step\" names another scenario already");
  d = short_paper_design();
  d["tune"]["scenarios"] = Json::array({{{"name", "step"}}});
  d["tune"]["held_out"] = Json::array({{{"name", "step"}, {"patch", {{"duration", 1}}}}});
  expect_refusal(d, "tune.held_out[0].name: \"step\" names another scenario already");
  d = short_paper_design();  // an unnamed scenario whose default name is taken: its own path
  d["tune"]["scenarios"] = Json::array({{{"name", "scenario 2"}}, {{"patch", {{"duration", 1}}}}});
  expect_refusal(d, "tune.scenarios[1]: its default name \"scenario 2\" is another scenario's");
  d = short_paper_design();
  d["tune"]["scenarios"] = Json::array({{{"name", "x"}, {"patch", {{"duraton", 3}}}}});
  expect_refusal(d, "tune scenario \"x\": its patched scenario is invalid");
  d = short_paper_design();
  d["tune"].erase("scenarios");
  expect_refusal(d, "tune.scenarios: is required");
}

}  // namespace
}  // namespace mrac
