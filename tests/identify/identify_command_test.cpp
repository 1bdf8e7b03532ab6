// run_identify_command: the files it writes, atomically, and its refusal of bad input.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "common/error.h"
#include "config/design.h"
#include "identify/identify.h"
#include "identify/identify_command.h"
#include "identify/synthetic_log.h"
#include "io/csv.h"
#include "test_util.h"

namespace mrac::testing {
namespace {

namespace fs = std::filesystem;

std::string body(bool plots) {
  return std::string(R"("log": {"file": "arm.csv", "columns": {"t": "time", "q": ["pos1", "pos2"], "tau": ["tau1", "tau2"]}},
    "validation": [{"file": "val.csv", "columns": {"t": "time", "q": ["pos1", "pos2"], "tau": ["tau1", "tau2"]}}],
    "preprocess": {"filter": {"order": 4, "cutoff": 5}, "trim": 0.25},
    "friction": {"viscous": true, "coulomb": true, "smooth_sign": "tanh", "velocity_scale": 0.05},
    "compare": [{"name": "truth", "theta": [8.3333, 1.6667, 2.5, 10.0, 2.5], "viscous": [0.8, 0.4], "coulomb": [0.5, 0.3]}],
    "plots": )") + (plots ? "true" : "false");
}

TEST(IdentifyCommand, WritesIdentifiedJsonReportFitAndPlots) {
  const std::string dir = temp_dir("identify_command");
  SyntheticArm arm;
  arm.viscous << 0.8, 0.4;
  arm.coulomb << 0.5, 0.3;
  SyntheticOptions o;
  o.dt = 0.005;
  o.duration = 6;
  o.derivatives = false;
  o.tau_noise = 0.02;
  write_synthetic_log(dir + "/arm.csv", arm, o);
  o.seed = 2;
  write_synthetic_log(dir + "/val.csv", arm, o);
  // q1_offset 4 pi: the same arm, with the design's warning (beyond one turn: degrees?), which
  // identified.json's warnings list first, as metrics.json does.
  std::string design = synthetic_design(arm.theta, body(true));
  design.replace(design.find(R"("gravity": 9.81)"), 15, R"("gravity": 9.81, "q1_offset": 12.566370614359172)");
  write_text(dir + "/design.json", design);
  const std::string out = dir + "/out";
  ASSERT_EQ(run_identify_command(dir + "/design.json", out), 0);

  const auto j = nlohmann::json::parse(read_text(out + "/identified.json"));
  ASSERT_GE(j.at("warnings").size(), 1u);
  EXPECT_NE(j["warnings"][0].get<std::string>().find("robot.q1_offset"), std::string::npos) << j["warnings"];
  for (const char* key : {"theta", "theta_std", "friction", "armature", "torque_rms", "relative_torque_error",
                          "validation", "condition_number", "rank", "warnings", "solver", "comparisons"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["theta"].size(), 5u);
  EXPECT_EQ(j["friction"]["viscous"].size(), 2u);
  EXPECT_EQ(j["friction"]["coulomb_std"].size(), 2u);
  EXPECT_EQ(j["rank"], 9);
  EXPECT_EQ(j["validation"].size(), 1u);
  EXPECT_LT(j["validation"][0]["relative_torque_error"].get<double>(), 0.05);
  EXPECT_EQ(j["solver"]["termination"], "CONVERGENCE");
  for (const char* key : {"termination", "iterations", "initial_cost", "final_cost", "time_seconds"})
    EXPECT_TRUE(j["solver"].contains(key)) << key;

  const CsvTable fit = read_csv(out + "/fit.csv");
  EXPECT_EQ(fit.header, (std::vector<std::string>{"log", "t", "tau_measured1", "tau_predicted1", "residual1",
                                                  "tau_measured2", "tau_predicted2", "residual2"}));
  // Both logs, 6 s at 5 ms minus 0.25 s at each end: 1101 samples each.
  EXPECT_EQ(fit.rows(), 2u * 1101u);
  EXPECT_NEAR(fit.columns[2][10] - fit.columns[3][10], fit.columns[4][10], 1e-12);
  EXPECT_NE(read_text(out + "/report.md").find("| arm | identification |"), std::string::npos);
  // The checks a fit's error cannot make, in identified.json and report.md: the held-out quarter
  // (the synthetic arm's fit carries over: within 2x of the full fit there, not warned) and the
  // torques' factor against the design's robot (its own theta: 1 to the noise's and the
  // differentiation's 1e-2).
  const double held = j["holdout"]["relative_torque_error"].get<double>(),
               in_fit = j["holdout"]["in_fit_relative_torque_error"].get<double>();
  EXPECT_LT(held, 2 * in_fit) << held << " " << in_fit;
  EXPECT_NEAR(j["identification"]["logs"][0]["design_torque_scale"].get<double>(), 1.0, 1e-2);
  const std::string report = read_text(out + "/report.md");
  EXPECT_NE(report.find("Held out: the last quarter of each identification log, fitted without it (OLS), has a torque error of "),
            std::string::npos);
  EXPECT_NE(report.find("Logged torques against the design's robot (least-squares factor, 1 for the right unit): arm "),
            std::string::npos);
  if (std::system("command -v gnuplot >/dev/null 2>&1") == 0) {
    // The curves are data blocks in the script (each log's envelope), not reads of fit.csv.
    const std::string script = read_text(out + "/plots.gp");
    for (const char* block : {"$log0_joint1_measured << EOD", "$log0_joint2_predicted << EOD", "$log1_joint2_residual << EOD"})
      EXPECT_NE(script.find(block), std::string::npos) << block;
    EXPECT_EQ(script.find("every ::1"), std::string::npos);
    for (const char* f : {"fit_0_arm.png", "fit_0_arm.svg", "residual_0_arm.png", "residual_0_arm.svg", "fit_1_val.png",
                          "residual_1_val.svg"}) {
      EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
      if (fs::exists(out + "/" + f)) {
        EXPECT_GT(fs::file_size(out + "/" + f), 1000u) << f;
      }
    }
  }
}

// 4 s of the default synthetic arm, without derivatives, as DIR/arm.csv and DIR/val.csv.
SyntheticArm write_short_logs(const std::string& dir) {
  SyntheticArm arm;
  SyntheticOptions o;
  o.duration = 4;
  o.derivatives = false;
  write_synthetic_log(dir + "/arm.csv", arm, o);
  write_synthetic_log(dir + "/val.csv", arm, o);
  return arm;
}

// Without gnuplot on PATH: a note on stderr, the data still written, no plots.
TEST(IdentifyCommand, WithoutGnuplotWritesTheDataAndSaysSo) {
  const std::string dir = temp_dir("identify_command_nognuplot");
  const SyntheticArm arm = write_short_logs(dir);
  write_text(dir + "/design.json", synthetic_design(arm.theta, body(true)));
  const std::string saved = std::getenv("PATH") ? std::getenv("PATH") : "";
  ::setenv("PATH", (dir + "/no-such-bin").c_str(), 1);
  ::testing::internal::CaptureStderr();
  const int status = run_identify_command(dir + "/design.json", dir + "/out");
  const std::string err = ::testing::internal::GetCapturedStderr();
  ::setenv("PATH", saved.c_str(), 1);
  EXPECT_EQ(status, 0);
  EXPECT_NE(err.find("gnuplot is not on PATH"), std::string::npos) << err;
  EXPECT_TRUE(fs::exists(dir + "/out/identified.json"));
  EXPECT_TRUE(fs::exists(dir + "/out/fit.csv"));
  EXPECT_FALSE(fs::exists(dir + "/out/fit_0_arm.png"));
}

// stderr: the design's warnings as it was read ("mrac: warning:"), then identify's own, each
// once, with the command's prefix; identified.json lists both, the design's first. Here the
// model has no friction while the comparison gives some: one warning per joint.
TEST(IdentifyCommand, PrintsItsOwnWarningsOnceAfterTheDesigns) {
  const std::string dir = temp_dir("identify_command_warnings");
  const SyntheticArm arm = write_short_logs(dir);
  std::string b = body(false);
  b.replace(b.find(R"("friction")"), b.find(R"("compare")") - b.find(R"("friction")"), "");
  std::string design = synthetic_design(arm.theta, b);
  design.replace(design.find(R"("gravity": 9.81)"), 15, R"("gravity": 9.81, "q1_offset": 12.566370614359172)");
  write_text(dir + "/design.json", design);
  const CommandResult r = run_mrac("identify " + dir + "/design.json --out " + dir + "/out");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto count = [&](const std::string& text) {
    int found = 0;
    for (std::size_t at = r.err.find(text); at != std::string::npos; at = r.err.find(text, at + 1)) ++found;
    return found;
  };
  EXPECT_EQ(count("mrac: warning: robot.q1_offset"), 1) << r.err;
  EXPECT_EQ(count("robot.q1_offset"), 1) << r.err;  // not again as identify's
  for (const char* joint : {"1", "2"})
    EXPECT_EQ(count(std::string("mrac identify: warning: comparison \"truth\": a friction or armature value of joint ") +
                    joint + " is ignored"),
              1)
        << r.err;
  const auto j = nlohmann::json::parse(read_text(dir + "/out/identified.json"));
  ASSERT_GE(j.at("warnings").size(), 3u) << j["warnings"];
  EXPECT_NE(j["warnings"][0].get<std::string>().find("robot.q1_offset"), std::string::npos) << j["warnings"];
  int listed = 0;
  for (const auto& w : j["warnings"]) listed += w.get<std::string>().find("comparison \"truth\"") != std::string::npos;
  EXPECT_EQ(listed, 2) << j["warnings"];
}

// A bad design leaves the previous result untouched and no staging folder behind.
TEST(IdentifyCommand, BadInputWritesNothing) {
  const std::string dir = temp_dir("identify_command_bad");
  const std::string out = dir + "/out";
  fs::create_directories(out);
  write_text(out + "/identified.json", "previous");
  SyntheticArm arm;
  write_text(dir + "/design.json", synthetic_design(arm.theta, body(false)));  // arm.csv absent
  EXPECT_THROW(run_identify_command(dir + "/design.json", out), InputError);
  EXPECT_EQ(read_text(out + "/identified.json"), "previous");
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 2);  // design.json and out
}

}  // namespace
}  // namespace mrac::testing

namespace mrac::testing {
namespace {

// The shipped example (data/examples/identify_paper_arm.json): the paper's arm, noise 1e-4 rad on
// q and 0.05 N m on tau, q filtered at 5 Hz and differentiated. Noise on q reaches qdd, an
// errors-in-variables bias the std does not cover; measured: theta within 0.1 %, friction within
// 10 % (Coulomb of joint 2, the smallest term, is the worst). Stated tolerances 0.3 % and 15 %,
// validation error below 0.5 % (measured 0.2 %).
TEST(IdentifyExample, PaperArmIsRecoveredFromItsNoisyLog) {
  const Design design = load_design(source_path("data/examples/identify_paper_arm.json"));
  const auto r = identify::identify(design, identify::read_identify_spec(design));
  Eigen::VectorXd truth(9);
  truth << 25.0 / 3, 5.0 / 3, 2.5, 10, 2.5, 0.5, 0.3, 0.2, 0.1;
  const Eigen::VectorXd rel = (r.estimate.phi - truth).cwiseAbs().cwiseQuotient(truth);
  EXPECT_LT(rel.head(5).maxCoeff(), 3e-3) << r.estimate.phi.transpose();
  EXPECT_LT(rel.tail(4).maxCoeff(), 0.15) << r.estimate.phi.transpose();
  ASSERT_EQ(r.validation.size(), 1u);
  EXPECT_LT(r.validation[0].metrics.relative_error, 5e-3);
  EXPECT_TRUE(r.warnings.empty());
}

}  // namespace
}  // namespace mrac::testing
