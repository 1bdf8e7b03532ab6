// Strict loading of design files: each rule is broken once and the message must name the path.
#include "config/design.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "test_util.h"

namespace mrac {
namespace {

const char* kMinimal = R"({
  "robot": {"model": "two_link_planar", "physical": {"masses": [10, 5], "lengths": [1, 1]}},
  "reference_model": {"num": [25], "den": [1, 10, 25]},
  "controller": {"type": "mrac", "lambda": 10, "observer": {"L1": 200, "L2": 10000}}
})";

std::string refusal(const std::string& text) {
  try {
    parse_design(text, "d.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

void expect_refusal(const std::string& text, const std::string& fragment) {
  const std::string message = refusal(text);
  EXPECT_NE(message.find(fragment), std::string::npos) << "message: " << message;
}

// A payload given as delta_theta must leave an arm (theta1, theta2 > 0, theta1 theta2 >
// theta3^2), as robot.theta must be: one that zeroed theta1 ran and diverged at its time.
TEST(Design, APayloadThatLeavesNoArmIsRefused) {
  const std::string base = std::string(kMinimal).substr(0, std::string(kMinimal).rfind('}'));
  const auto with = [&](const std::string& delta) {
    return base + R"(, "scenario": {"duration": 2, "reference": {"type": "step", "amplitude": 1},
      "payload": {"time": 1, "delta_theta": )" + delta + "}}}";
  };
  parse_design(with("[0.5, 0, 0, 0.5, 0.1]"), "d.json");
  expect_refusal(with("[-9, 0, 0, 0.5, 0.1]"),
                 "scenario.payload.delta_theta (robot.theta + delta_theta): theta1 and theta2 must be > 0");
}

TEST(Design, LoadsThePaperDesignWithItsTheta) {
  const Design d = load_design(testing::source_path("data/paper/mrac.json"));
  ASSERT_EQ(d.robot.joints, 2);
  // theta from the physical values (paper, section 4): printed rounded to 8.33, 1.67, 2.5, 10, 2.5.
  Eigen::VectorXd expected(5);
  expected << 10 * 0.25 + 10.0 / 12 + 5, 5.0 / 12 + 5 * 0.25, 2.5, 10, 2.5;
  EXPECT_TRUE(testing::matrices_near(d.robot.theta, expected, 1e-12));
  EXPECT_NEAR(d.robot.theta[0], 8.33, 0.005);
  EXPECT_NEAR(d.robot.theta[1], 1.67, 0.005);
  EXPECT_EQ(d.controller.type, "mrac");
  EXPECT_EQ(*d.controller.mrac.lambda, 10);
  EXPECT_TRUE(testing::matrices_near(d.controller.mrac.L2, Eigen::Vector2d(1e4, 1e4), 0));
  EXPECT_TRUE(testing::matrices_near(d.scenario.theta_hat0, 0.75 * expected, 1e-12));
  EXPECT_TRUE(testing::matrices_near(d.controller.mrac.projection.lower, 0.5 * expected, 1e-12));
}

TEST(Design, ReferenceModelForms) {
  auto load_rm = [](const std::string& rm) {
    return parse_design(R"({"robot": {"joints": 2}, "reference_model": )" + rm + "}", "d.json");
  };
  const Design a = load_rm(R"({"poles": [-5, -5], "dc_gain": 1})");
  EXPECT_TRUE(testing::matrices_near(a.reference_models[0].den, Eigen::Vector3d(1, 10, 25), 1e-12));
  EXPECT_NEAR(a.reference_models[0].num[0], 25, 1e-12);
  const Design b = load_rm(R"({"natural_frequency": 5, "damping": 1})");
  EXPECT_TRUE(testing::matrices_near(b.reference_models[1].den, Eigen::Vector3d(1, 10, 25), 1e-12));
  const Design c = load_rm(R"({"poles": [[-3, 4]], "dc_gain": 2})");
  EXPECT_TRUE(testing::matrices_near(c.reference_models[0].den, Eigen::Vector3d(1, 6, 25), 1e-12));
  EXPECT_NEAR(c.reference_models[0].num[0], 50, 1e-12);
  const Design d = load_rm(R"([{"num": [25], "den": [1, 10, 25]}, {"num": [2, 20], "den": [1, 3, 3, 1]}])");
  EXPECT_EQ(d.reference_models[1].den.size(), 4);
  EXPECT_EQ(d.reference_model_paths[1], "reference_model[1]");
}

TEST(Design, RefusesUnknownKeysAndSuggestsTheNearest) {
  std::string t = kMinimal;
  t.replace(t.find("\"lambda\""), 8, "\"lamda\"");
  const std::string m = refusal(t);
  EXPECT_NE(m.find("controller.lamda: unknown key"), std::string::npos) << m;
  EXPECT_NE(m.find("did you mean \"lambda\""), std::string::npos) << m;
  EXPECT_NE(m.find("d.json"), std::string::npos) << m;
  expect_refusal(R"({"robot": {"joints": 2}, "reference_modle": {}})", "did you mean \"reference_model\"");
}

TEST(Design, RefusesWrongTypesAndNonFiniteNumbers) {
  std::string t = kMinimal;
  t.replace(t.find("10, \"observer\""), 2, "\"NaN\"");
  expect_refusal(t, "controller.lambda: must be a number (got string \"NaN\")");
  expect_refusal(R"({"robot": {"joints": 2}, "reference_model": {"num": ["Infinity"], "den": [1, 1, 1]}})",
                 "reference_model.num[0]: must be a number");
  expect_refusal(R"({"robot": {"joints": 2}, "reference_model": {"num": [1e999], "den": [1, 1, 1]}})",
                 "number overflow");
  expect_refusal(R"({"robot": {"joints": "two"}})", "robot.joints: must be a number");
  expect_refusal(R"({"robot": {"joints": 2.5}})", "robot.joints: must be a whole number");
  expect_refusal(R"([1, 2])", "must be a JSON object");
}

TEST(Design, RefusesMissingValuesAndWrongLengths) {
  expect_refusal(R"({"reference_model": {}})", "robot: is required but missing");
  expect_refusal(R"({"robot": {"joints": 2}, "reference_model": [{"num": [1], "den": [1, 1, 1]}]})",
                 "reference_model: must have one model per joint (2 joints, got 1)");
  expect_refusal(R"({"robot": {"model": "two_link_planar", "theta": [1, 2, 3]}})",
                 "robot.theta: must have 5 elements");
  std::string t = kMinimal;
  t.replace(t.find("\"L1\": 200"), 9, "\"L1\": [200]");
  expect_refusal(t, "controller.observer.L1: must have 2 elements");
  expect_refusal(R"({"robot": {"joints": 2}, "reference_model": {"num": [1]}})",
                 "reference_model.den: is required but missing");
}

TEST(Design, RefusesSyntaxErrorsWithLineAndColumn) {
  expect_refusal("{\n  \"robot\": {\"joints\": 2,}\n}", "d.json:2:");
  expect_refusal("", "invalid JSON");
  expect_refusal("{\"robot\": {\"joints\": 2}", "invalid JSON");
}

TEST(Design, RefusesPhysicallyMeaninglessValues) {
  expect_refusal(R"({"robot": {"model": "two_link_planar", "physical": {"masses": [-1, 5], "lengths": [1, 1]}}})",
                 "robot.physical.masses[0]: must be > 0");
  expect_refusal(R"({"robot": {"model": "two_link_planar", "theta": [1, 1, 2, 1, 1]}})", "positive definite");
  expect_refusal(R"({"robot": {"model": "scara"}})", "unknown robot model");
  std::string t = kMinimal;
  t.replace(t.find("\"type\": \"mrac\""), 14, "\"type\": \"pid\"");
  expect_refusal(t, "unknown controller type");
}

TEST(Design, EffectiveDesignMakesDefaultsExplicit) {
  const Design d = parse_design(kMinimal, "d.json");
  EXPECT_NE(d.effective_json.find("\"l\": 1.0"), std::string::npos) << d.effective_json;
  EXPECT_NE(d.effective_json.find("\"gravity\": 9.81"), std::string::npos);
  EXPECT_NE(d.effective_json.find("\"theta\""), std::string::npos);
  // Reloading the effective design gives the same design (no derived key is refused).
  const Design again = parse_design(d.effective_json, "effective.json");
  EXPECT_TRUE(testing::matrices_near(again.robot.theta, d.robot.theta, 0));
}

}  // namespace
}  // namespace mrac

namespace mrac {
namespace {

TEST(Design, EstimateAndBoundsFromAnIdentifiedJson) {
  const std::string dir = testing::temp_dir("identified");
  testing::write_text(dir + "/identified.json", R"({"theta": [8, 2, 2.4, 9.5, 2.6],
    "theta_std": [0.1, 0.01, 0.02, 0.05, 0.01], "theta_std_correlated": [0.2, 0.02, 0.04, 0.1, 0.02]})");
  const std::string text = R"({
    "robot": {"model": "two_link_planar", "physical": {"masses": [10, 5], "lengths": [1, 1]}},
    "reference_model": {"num": [25], "den": [1, 10, 25]},
    "controller": {"type": "mrac", "lambda": 10, "observer": {"L1": 200, "L2": 10000},
                   "projection": {"identified": "identified.json", "std_multiple": 2}},
    "scenario": {"duration": 1, "reference": {"type": "step"}, "theta_hat0": {"identified": "identified.json"}}})";
  const Design d = parse_design(text, dir + "/d.json", dir);
  Eigen::VectorXd theta(5), sd(5);
  theta << 8, 2, 2.4, 9.5, 2.6;
  sd << 0.2, 0.02, 0.04, 0.1, 0.02;  // the correlated std is the default
  EXPECT_TRUE(testing::matrices_near(d.scenario.theta_hat0, theta, 0));
  EXPECT_TRUE(testing::matrices_near(d.controller.mrac.projection.lower, theta - 2 * sd, 1e-15));
  EXPECT_TRUE(testing::matrices_near(d.controller.mrac.projection.upper, theta + 2 * sd, 1e-15));
  // The effective design states the numbers, so it reloads without the identified.json.
  const Design again = parse_design(d.effective_json, "effective.json", "/nonexistent");
  EXPECT_TRUE(testing::matrices_near(again.controller.mrac.projection.lower, theta - 2 * sd, 0));
  EXPECT_TRUE(testing::matrices_near(again.scenario.theta_hat0, theta, 0));
  // A file without the std, or a missing file, is refused naming it.
  testing::write_text(dir + "/partial.json", R"({"theta": [8, 2, 2.4, 9.5, 2.6]})");
  std::string bad = text;
  const std::string whole = "\"identified.json\", \"std_multiple\"";
  bad.replace(bad.find(whole), whole.size(), "\"partial.json\", \"std_multiple\"");
  try {
    parse_design(bad, dir + "/d.json", dir);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("partial.json: theta_std_correlated: is missing"), std::string::npos) << e.what();
  }
  std::string missing = text;
  const std::string from = "\"theta_hat0\": {\"identified\": \"identified.json\"}";
  missing.replace(missing.find(from), from.size(), "\"theta_hat0\": {\"identified\": \"nope.json\"}");
  try {
    parse_design(missing, dir + "/d.json", dir);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nope.json: cannot open"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mrac

namespace mrac {
namespace {

// JSON leaves duplicate keys undefined and nlohmann keeps the last: a design with a key twice is
// refused at the second one, in any object, at any depth; equal keys in different objects and
// keys that only look alike inside strings are fine.
TEST(DesignDuplicateKeys, RefusedWithTheLineAndColumnOfTheSecond) {
  const std::string base = R"({"robot": {"model": "two_link_planar", "theta": [2, 1, 0.5, 1, 1]},)";
  try {
    parse_design(base + "\n \"description\": \"a\", \"description\": \"b\"}", "d.json");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("d.json:2:22: duplicate key \"description\"", 0), 0u) << e.what();
  }
  EXPECT_THROW(parse_design(R"({"robot": {"model": "two_link_planar", "model": "two_link_planar", "theta": [2, 1, 0.5, 1, 1]}})", "d.json"),
               InputError);
  EXPECT_NO_THROW(parse_design(R"({"robot": {"model": "two_link_planar", "theta": [2, 1, 0.5, 1, 1],
      "friction": {"viscous": [0, 0]}}, "description": "\"robot\": {\"model\": 1}, ,\"robot\""})", "d.json"));
}

}  // namespace
}  // namespace mrac

namespace mrac {
namespace {

// An arm to be identified has no theta yet: identify with an OLS start runs without one; the
// stages that need the plant's parameters say so.
TEST(DesignWithoutTheta, IdentifyFromOlsRunsAndSimulateAsksForTheta) {
  const std::string dir = testing::temp_dir("design_without_theta");
  testing::write_text(dir + "/id.json", R"({"robot": {"model": "two_link_planar"},
    "identify": {"log": {"file": ")" + testing::source_path("data/examples/paper_arm_sines.csv") + R"(",
                         "columns": {"t": "time", "q": ["pos1", "pos2"], "tau": ["tau1", "tau2"]}},
                 "initial": "ols"}})");
  const Design d = load_design(dir + "/id.json");
  EXPECT_EQ(d.robot.theta.size(), 0);
  auto r = testing::run_mrac("identify " + dir + "/id.json --out " + dir + "/out");
  EXPECT_EQ(r.status, 0) << r.err;
  testing::write_text(dir + "/sim.json", R"({"robot": {"model": "two_link_planar"},
    "reference_model": {"num": [25], "den": [1, 10, 25]}, "controller": {"type": "computed_torque"},
    "scenario": {"duration": 1, "reference": {"type": "step"}}})");
  r = testing::run_mrac("simulate " + dir + "/sim.json --out " + dir + "/sim");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("robot: needs \"physical\" or \"theta\" for simulation"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace mrac

namespace mrac {
namespace {

std::vector<std::string> warnings_of(const std::string& text) {
  const testing::WarningCapture capture;
  parse_design(text, "w.json");
  return capture.all();
}

// An initial estimate outside eq. (16)'s reach: the continuous law would draw it in slowly and a
// discrete controller clip it at its first sample. A warning names the parameter and the reach;
// inside the reach, and for parameters the baseline does not adapt, there is none.
TEST(DesignPlausibility, AnInitialEstimateOutsideTheProjectionIsWarned) {
  const std::string head = R"({"robot": {"model": "two_link_planar", "physical": {"masses": [10, 5], "lengths": [1, 1]}},
    "reference_model": {"num": [25], "den": [1, 10, 25]},)";
  const std::string mrac = R"("controller": {"type": "mrac", "lambda": 10, "l": 1, "observer": {"L1": 200, "L2": 10000},
    "gamma": 0.1, "projection": {"bounds_scale": [0.8, 1.2], "delta": 0.05}},)";
  auto w = warnings_of(head + mrac + R"("scenario": {"duration": 1, "reference": {"type": "step", "amplitude": 1}, "theta_hat0_scale": 0.6}})");
  ASSERT_EQ(w.size(), 1u) << ::testing::PrintToString(w);
  EXPECT_NE(w[0].find("scenario.theta_hat0_scale: theta_hat0[0] = "), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("outside the projection's reach"), std::string::npos) << w[0];
  EXPECT_TRUE(warnings_of(head + mrac + R"("scenario": {"duration": 1, "reference": {"type": "step", "amplitude": 1}, "theta_hat0_scale": 0.85}})").empty());
  // The baseline adapts theta3..theta5 only: theta1 and theta2 far outside are held, not warned.
  nlohmann::json hs = nlohmann::json::parse(testing::read_text(testing::source_path("data/paper/hajjir_schwartz.json")));
  hs["controller"]["projection"] = {{"bounds_scale", {0.8, 1.2}}, {"delta", 0.05}};
  hs["scenario"].erase("theta_hat0_scale");
  hs["scenario"]["theta_hat0"] = {1, 1, 2.5, 10, 2.5};
  EXPECT_TRUE(warnings_of(hs.dump()).empty());
  hs["scenario"]["theta_hat0"] = {1, 1, 1.0, 10, 2.5};
  w = warnings_of(hs.dump());
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("theta_hat0[2] = 1"), std::string::npos) << w[0];
}

// Valid numbers in the wrong unit: a warning names the field and the likely mistake.
TEST(DesignPlausibility, WrongUnitsAreWarnedWithTheFieldAndTheLikelyMistake) {
  const std::string arm = R"("robot": {"model": "two_link_planar", "physical": {"masses": [4, 2.5], "lengths": [0.6, 0.45]})";
  auto w = warnings_of(R"({"robot": {"model": "two_link_planar", "physical": {"masses": [4, 2.5], "lengths": [0.6, 0.45]},
                          "q1_offset": -90}})");
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("robot.q1_offset = -90 rad is beyond 6.28"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("degrees?"), std::string::npos) << w[0];
  w = warnings_of(R"({"robot": {"model": "two_link_planar", "physical": {"masses": [4, 2.5], "lengths": [600, 450]}}})");
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("robot.physical.lengths[0] = 600 m"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("millimetres?"), std::string::npos) << w[0];
  w = warnings_of("{" + arm + R"(}, "reference_model": {"num": [25], "den": [1, 10, 25]},
      "controller": {"type": "computed_torque"},
      "scenario": {"duration": 1, "reference": {"type": "step", "amplitude": 30}, "quantization": 13}})");
  ASSERT_EQ(w.size(), 2u);
  EXPECT_NE(w[0].find("scenario.reference = 30 rad"), std::string::npos) << w[0];
  EXPECT_NE(w[1].find("scenario.quantization[0] = 13 rad is beyond 0.1 rad: bits or encoder counts?"), std::string::npos) << w[1];
  // SI values give none.
  EXPECT_TRUE(warnings_of("{" + arm + R"(, "q1_offset": -1.5707963267948966}})").empty());
}

}  // namespace
}  // namespace mrac
