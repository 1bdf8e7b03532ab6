// Issue 13: identification that checks its own low-pass filter. Oracles: synthetic logs of the
// two-link arm with a known phi (theta, friction, armature) and known noise (synthetic_log.h),
// so that the bias a cutoff causes, and the estimate error of every candidate cutoff, are known.
//
// The logs: 20 s at 2 ms, q(t) a sum of sines up to 1.3 Hz, only q logged (qd, qdd by central
// differences of the filtered q), Gaussian noise on q and 0.05 N m on tau, the torque left
// unfiltered ("torque": false, as in the shipped example: filtering it smears the Coulomb steps
// and biases the Coulomb estimate at every cutoff, docs/identification.md), trim 1.5 s (the
// filter's start-up transient, decaying as exp(-2 pi fc sin(pi/8) t), is then below 1e-9 at 5 Hz;
// with 0.5 s it is not, and the report flags what it leaves).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "common/error.h"
#include "config/design.h"
#include "identify/filter_choice.h"
#include "identify/identify.h"
#include "identify/identify_command.h"
#include "identify/synthetic_log.h"
#include "test_util.h"

namespace mrac::testing {
namespace {

using identify::IdentificationResult;

const char* kPositionColumns = R"("columns": {"t": "time", "q": ["pos1", "pos2"], "tau": ["tau1", "tau2"]})";
const char* kFullModel =
    R"("friction": {"viscous": true, "coulomb": true, "smooth_sign": "tanh", "velocity_scale": 0.05},
       "armature": [false, true], "initial": "ols", "plots": false)";


void write_log(const std::string& path, double q_noise, unsigned seed) {
  SyntheticOptions o;
  o.dt = 2e-3;
  o.duration = 20;
  o.derivatives = false;
  o.q_noise = q_noise;
  o.tau_noise = 0.05;
  o.seed = seed;
  write_synthetic_log(path, arm_with_friction(), o);
}

std::string body(const std::string& cutoff, double trim = 1.5) {
  return std::string(R"("log": {"file": "arm.csv", )") + kPositionColumns +
         R"(}, "preprocess": {"filter": {"order": 4, "cutoff": )" + cutoff + R"(, "torque": false}, "trim": )" +
         std::to_string(trim) + "}, " + kFullModel;
}

IdentificationResult run(const std::string& dir, const std::string& identify_body) {
  const Design design = parse_design(synthetic_design(arm_with_friction().theta, identify_body), dir + "/design.json", dir);
  return identify::identify(design, identify::read_identify_spec(design));
}

double max_relative_error(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return ((a - b).cwiseAbs().array() / b.cwiseAbs().array()).maxCoeff();
}

bool contains(const std::vector<std::string>& v, const std::string& x) { return std::find(v.begin(), v.end(), x) != v.end(); }

// A cutoff of 2 Hz passes the motion's 1.3 Hz component at |H|^2 = 1 / (1 + (1.3/2)^8) = 0.97
// and distorts the nonlinear regressor columns: theta, friction and armature move by 1 to 30 %.
// The refit at 3 Hz (1.5 x) moves them back, by far more than their std: the report must flag an
// inertia parameter (theta1..theta3 or armature[1]) and a friction parameter, with one warn() line
// each naming the parameter. At 5 Hz (|H|^2 = 1 - 2e-5 at 1.3 Hz, and the noise the refit at
// 7.5 Hz adds to qdd is 1e-4 of its RMS) nothing may be flagged. Measured over seeds 1-3: at 2 Hz
// |shift| up to 66-72 std, every parameter flagged; at 5 Hz the largest |shift| is 0.51-0.84 std.
TEST(IdentifyFilterSensitivity, TooLowCutoffIsFlaggedAdequateCutoffIsNot) {
  const std::string dir = temp_dir("identify_filter_sensitivity");
  const Eigen::VectorXd truth = true_phi(arm_with_friction());
  for (unsigned seed = 1; seed <= 3; ++seed) {
    write_log(dir + "/arm.csv", 1e-4, seed);
    {
      const testing::WarningCapture sink;
      const std::vector<std::string>& warnings = sink.all();
      const auto low = run(dir, body("2"));
      const auto& f = low.filter_sensitivity;
      ASSERT_TRUE(f.computed) << f.note;
      EXPECT_DOUBLE_EQ(f.cutoff, 2);
      EXPECT_DOUBLE_EQ(f.second_cutoff, 3);  // 1.5 x, far below 0.9 x Nyquist (225 Hz)
      // The shift is real: the 3 Hz fit is closer to the truth than the 2 Hz fit.
      EXPECT_LT(max_relative_error(f.phi_second, truth), max_relative_error(f.phi, truth));
      const bool inertia = contains(f.flagged, "theta1") || contains(f.flagged, "theta2") ||
                           contains(f.flagged, "theta3") || contains(f.flagged, "armature[1]");
      bool friction = false;
      for (const char* name : {"viscous[0]", "viscous[1]", "coulomb[0]", "coulomb[1]"}) friction |= contains(f.flagged, name);
      EXPECT_TRUE(inertia) << "seed " << seed;
      EXPECT_TRUE(friction) << "seed " << seed;
      // One warn() line per flagged parameter, naming it, both values, the shift in std and a remedy.
      ASSERT_EQ(warnings.size(), f.flagged.size());
      for (std::size_t k = 0; k < f.flagged.size(); ++k) {
        const std::string& w = warnings[k];
        EXPECT_EQ(w.find('\n'), std::string::npos);
        EXPECT_NE(w.find(" " + f.flagged[k] + " = "), std::string::npos) << w;
        EXPECT_NE(w.find("at 3 Hz"), std::string::npos) << w;
        EXPECT_NE(w.find(" std (std "), std::string::npos) << w;
        EXPECT_NE(w.find("\"auto\""), std::string::npos) << w;
      }
      EXPECT_EQ(f.warnings, warnings);
      // Not among the fit's own warnings (those of an unchanged run stay as they were).
      for (const auto& w : low.warnings) EXPECT_EQ(w.find("filter cutoff"), std::string::npos) << w;
      for (int k = 0; k < 10; ++k) {
        EXPECT_LE(f.std[k], f.std_main[k]);
        EXPECT_LE(f.std[k], f.std_second[k]);
        EXPECT_EQ(contains(f.flagged, low.layout.names[static_cast<std::size_t>(k)]),
                  std::abs(f.shift[k]) > identify::kSensitivityThreshold * f.std[k]);
      }
    }
    {
      const testing::WarningCapture sink;
      const auto adequate = run(dir, body("5"));
      const auto& f = adequate.filter_sensitivity;
      ASSERT_TRUE(f.computed);
      EXPECT_DOUBLE_EQ(f.second_cutoff, 7.5);
      EXPECT_TRUE(f.flagged.empty()) << "seed " << seed << ": " << f.flagged.front();
      EXPECT_TRUE(sink.all().empty());
      std::cout << "seed " << seed << ": largest |shift| / std at 5 Hz " << f.shift_in_std.cwiseAbs().maxCoeff() << "\n";
    }
  }
}

// Without a filter there is nothing to check; a cutoff within 10 % of the Nyquist frequency has no
// higher cutoff to compare with (0.9 Nyquist is the cap). Both say so instead of a report.
TEST(IdentifyFilterSensitivity, NotComputedWithoutFilterOrWithoutRoomBelowNyquist) {
  const std::string dir = temp_dir("identify_filter_sensitivity_none");
  write_log(dir + "/arm.csv", 0, 1);
  const auto none = run(dir, std::string(R"("log": {"file": "arm.csv", )") + kPositionColumns + "}, " + kFullModel);
  EXPECT_FALSE(none.filter_sensitivity.computed);
  EXPECT_NE(none.filter_sensitivity.note.find("no filter"), std::string::npos);
  const auto top = run(dir, body("240"));  // Nyquist 250 Hz: 1.5 x 240 capped at 225 < 240
  EXPECT_FALSE(top.filter_sensitivity.computed);
  EXPECT_NE(top.filter_sensitivity.note.find("Nyquist"), std::string::npos) << top.filter_sensitivity.note;
  const auto capped = run(dir, body("200"));  // 1.5 x 200 = 300, capped at 225 Hz
  ASSERT_TRUE(capped.filter_sensitivity.computed);
  EXPECT_DOUBLE_EQ(capped.filter_sensitivity.second_cutoff, 0.9 * 250);
}

// The split: 8 equal blocks per log, blocks 4 and 8 held out (25 %), the same for any length.
TEST(IdentifyCutoffSelection, HeldOutSplitIsEveryFourthOfEightBlocks) {
  for (Eigen::Index n : {8, 80, 1001, 9251}) {
    Eigen::Index held = 0, first = -1;
    for (Eigen::Index i = 0; i < n; ++i)
      if (identify::held_out_sample(i, n)) {
        ++held;
        if (first < 0) first = i;
      }
    EXPECT_NEAR(static_cast<double>(held) / static_cast<double>(n), 0.25, 1.0 / static_cast<double>(n) + 1e-12) << n;
    EXPECT_EQ(first, (3 * n + 7) / 8) << n;  // the first sample of block 4
    EXPECT_TRUE(identify::held_out_sample(n - 1, n));  // block 8 ends the log
  }
}

// The automatic choice against the oracle. For every candidate the estimate error is known:
// max_k |theta_k - theta_true_k| / theta_true_k of the candidate's fit (on the training part, the
// same data for every candidate). Its expectation over noise is estimated by the mean over
// seeds 1-3, for two noise levels on q: 1e-4 rad (encoder-like: a wide plateau 4-15 Hz) and 1e-3
// rad (coarse: differentiated noise hurts above 10 Hz). The mean error at the chosen cutoffs must
// be within kFactor = 2 of the best candidate's mean. Why 2: it must be below the ratio at which
// a wrong choice starts, the nearest candidates outside the plateau (measured: 3 Hz and 20 Hz at
// 1e-4 rad 4.6x and 4.0x the best, 12 Hz at 1e-3 rad 3.2x; 1-2 Hz 7 to 3800x; the test checks
// that such candidates exist, so that it cannot pass vacuously), and above the spread inside the
// plateau, where candidates differ by noise only (measured 1.0-1.5x at 1e-4 rad, 1.0-1.7x at
// 1e-3 rad). Measured: 1e-4 rad chooses 4 Hz (1.48x the best candidate, 10 Hz), 1e-3 rad 3 Hz
// (the best).
TEST(IdentifyCutoffSelection, AutomaticChoiceIsWithinTwiceTheBestCandidatesEstimateError) {
  constexpr double kFactor = 2.0;
  const std::string dir = temp_dir("identify_cutoff_auto");
  const Eigen::VectorXd theta = arm_with_friction().theta;
  for (double q_noise : {1e-4, 1e-3}) {
    std::vector<double> mean_error(identify::kAutoCutoffs.size(), 0.0);
    double chosen_error = 0;
    constexpr int kSeeds = 3;
    for (unsigned seed = 1; seed <= kSeeds; ++seed) {
      write_log(dir + "/arm.csv", q_noise, seed);
      const auto r = run(dir, body("\"auto\"", 1.0));
      ASSERT_TRUE(r.cutoff_selection.has_value());
      const auto& s = *r.cutoff_selection;
      ASSERT_EQ(s.candidates, identify::kAutoCutoffs);  // all below the 250 Hz Nyquist frequency
      ASSERT_EQ(s.results.size(), s.candidates.size());
      EXPECT_DOUBLE_EQ(r.preprocess.filter.cutoff, s.chosen);
      EXPECT_DOUBLE_EQ(r.filter_sensitivity.cutoff, s.chosen);
      EXPECT_DOUBLE_EQ(s.reference_cutoff, 20);
      EXPECT_NEAR(static_cast<double>(s.held_out_samples) / static_cast<double>(s.held_out_samples + s.training_samples),
                  0.25, 1e-3);
      std::cout << "q noise " << q_noise << ", seed " << seed << ": chosen " << s.chosen << " Hz; errors";
      for (std::size_t k = 0; k < s.results.size(); ++k) {
        const auto& c = s.results[k];
        // The torque is not filtered: the reference torque is each candidate's own.
        EXPECT_DOUBLE_EQ(c.validation_error, c.validation_error_own);
        if (c.cutoff != s.chosen) {
          EXPECT_GE(c.validation_error, s.results[static_cast<std::size_t>(
                                            std::find(s.candidates.begin(), s.candidates.end(), s.chosen) - s.candidates.begin())]
                                            .validation_error);
        }
        const double e = max_relative_error(c.phi.head(5), theta);
        mean_error[k] += e / kSeeds;
        if (c.cutoff == s.chosen) chosen_error += e / kSeeds;
        std::cout << " " << c.cutoff << ": " << e;
      }
      std::cout << "\n";
    }
    const double best = *std::min_element(mean_error.begin(), mean_error.end());
    const double worst = *std::max_element(mean_error.begin(), mean_error.end());
    std::cout << "q noise " << q_noise << ": mean errors";
    for (std::size_t k = 0; k < mean_error.size(); ++k)
      std::cout << " " << identify::kAutoCutoffs[k] << ": " << mean_error[k] << " (" << mean_error[k] / best << "x)";
    std::cout << "\n  at the choices " << chosen_error << ", best candidate " << best << " (ratio " << chosen_error / best
              << ")\n";
    EXPECT_LE(chosen_error, kFactor * best) << "q noise " << q_noise;
    // Not vacuous: some candidates are more than kFactor off (too low and too high).
    EXPECT_GT(mean_error.front(), kFactor * best);
    EXPECT_GT(mean_error.back(), kFactor * best);
    EXPECT_GT(worst, 10 * best);
  }
}

// The same with the torque filtered too (the default, "torque": true): the limitation the docs
// state. Filtering the torque smears its Coulomb steps while the model evaluates s(qdot) on the
// smooth qdot, a bias of the fit that shrinks slowly as the cutoff rises, while the held-out
// prediction, made from the candidate's filtered states, gets noisier: the choice then serves
// torque prediction more than the parameters. Printed, asserted only not to cut into the motion
// (>= 3 Hz). Measured (seed 1, q noise 1e-4 rad): chosen 5 Hz, theta error 4.0e-3 against
// 1.6e-4 at 12 Hz, the best candidate (24x).
TEST(IdentifyCutoffSelection, FilteredTorqueChoiceIsReported) {
  const std::string dir = temp_dir("identify_cutoff_auto_torque");
  write_log(dir + "/arm.csv", 1e-4, 1);
  const auto r = run(dir, std::string(R"("log": {"file": "arm.csv", )") + kPositionColumns +
                              R"(}, "preprocess": {"filter": {"order": 4, "cutoff": "auto"}, "trim": 1}, )" + kFullModel);
  const auto& s = *r.cutoff_selection;
  const Eigen::VectorXd theta = arm_with_friction().theta;
  double best = 1e300, best_cutoff = 0, chosen = 0;
  for (const auto& c : s.results) {
    const double e = max_relative_error(c.phi.head(5), theta);
    if (e < best) best = e, best_cutoff = c.cutoff;
    if (c.cutoff == s.chosen) chosen = e;
  }
  std::cout << "torque filtered: chosen " << s.chosen << " Hz, theta error " << chosen << "; best candidate " << best_cutoff
            << " Hz, " << best << " (" << chosen / best << "x)\n";
  EXPECT_GE(s.chosen, 3);
}

// Why every candidate is scored against the same torque: with the torque filtered too, each
// candidate's own filtered torque is smoother the lower its cutoff, and scoring against it
// rewards low cutoffs. At 1 Hz (below the motion's 1.1 and 1.3 Hz components) the own-filter
// error is much lower than the error against the common reference (measured 0.127 vs 0.461); at
// the highest candidate, the reference itself, the two are equal. The choice is deterministic.
TEST(IdentifyCutoffSelection, CandidatesAreScoredOnTheSameTorque) {
  const std::string dir = temp_dir("identify_cutoff_basis");
  write_log(dir + "/arm.csv", 1e-4, 1);
  const std::string b = std::string(R"("log": {"file": "arm.csv", )") + kPositionColumns +
                        R"(}, "preprocess": {"filter": {"order": 4, "cutoff": [8, 1, 4, 2, 8]}, "trim": 1}, )" + kFullModel;
  const auto r = run(dir, b);
  ASSERT_TRUE(r.cutoff_selection.has_value());
  const auto& s = *r.cutoff_selection;
  EXPECT_FALSE(s.automatic);
  EXPECT_EQ(s.candidates, (std::vector<double>{1, 2, 4, 8}));  // sorted, duplicate dropped
  EXPECT_DOUBLE_EQ(s.reference_cutoff, 8);
  ASSERT_EQ(s.results.size(), 4u);
  EXPECT_LT(s.results[0].validation_error_own, 0.6 * s.results[0].validation_error);
  EXPECT_DOUBLE_EQ(s.results[3].validation_error, s.results[3].validation_error_own);
  EXPECT_GT(s.chosen, 2);  // 1 and 2 Hz cut into the motion
  for (const auto& c : s.results)
    std::cout << c.cutoff << " Hz: validation error " << c.validation_error << ", own filter " << c.validation_error_own
              << "\n";
  const auto again = run(dir, b);
  EXPECT_EQ(again.cutoff_selection->chosen, s.chosen);
  for (std::size_t k = 0; k < 4; ++k)
    EXPECT_EQ(again.cutoff_selection->results[k].validation_error, s.results[k].validation_error);
}

// Without the new options nothing changes: a fixed cutoff gives no selection and the same
// estimate as before (the sensitivity refit does not touch the main fit).
TEST(IdentifyCutoffSelection, FixedCutoffRunsNoSelection) {
  const std::string dir = temp_dir("identify_cutoff_fixed");
  write_log(dir + "/arm.csv", 1e-4, 1);
  const auto r = run(dir, body("5"));
  EXPECT_FALSE(r.cutoff_selection.has_value());
  EXPECT_DOUBLE_EQ(r.preprocess.filter.cutoff, 5);
  const auto listed = run(dir, body("[5]"));  // a list of one: the same fit at 5 Hz
  ASSERT_TRUE(listed.cutoff_selection.has_value());
  EXPECT_DOUBLE_EQ(listed.cutoff_selection->chosen, 5);
  EXPECT_TRUE(r.estimate.phi.isApprox(listed.estimate.phi, 1e-12));
}

// The command: identified.json has cutoff_selection (every candidate's errors, the chosen cutoff)
// and filter_sensitivity, report.md both sections, and config.json the cutoff that was used.
TEST(IdentifyCutoffSelection, CommandRecordsTheChoiceInEveryOutput) {
  const std::string dir = temp_dir("identify_cutoff_command");
  write_log(dir + "/arm.csv", 1e-4, 1);
  write_text(dir + "/design.json", synthetic_design(arm_with_friction().theta, body("[3, 5, 8]")));
  const std::string out = dir + "/out";
  ASSERT_EQ(run_identify_command(dir + "/design.json", out), 0);
  const auto j = nlohmann::json::parse(read_text(out + "/identified.json"));
  ASSERT_TRUE(j["cutoff_selection"].is_object());
  const double chosen = j["cutoff_selection"]["chosen"].get<double>();
  EXPECT_EQ(j["cutoff_selection"]["mode"], "list");
  EXPECT_EQ(j["cutoff_selection"]["results"].size(), 3u);
  for (const auto& c : j["cutoff_selection"]["results"])
    for (const char* key : {"cutoff", "validation_error", "validation_error_own_filter", "training_error", "phi"})
      EXPECT_TRUE(c.contains(key)) << key;
  EXPECT_EQ(j["filter_cutoff"].get<double>(), chosen);
  ASSERT_TRUE(j["filter_sensitivity"]["computed"].get<bool>());
  EXPECT_EQ(j["filter_sensitivity"]["cutoff"].get<double>(), chosen);
  EXPECT_EQ(j["filter_sensitivity"]["parameters"].size(), 10u);
  for (const char* key : {"name", "value", "value_second", "shift", "std", "shift_in_std", "flagged"})
    EXPECT_TRUE(j["filter_sensitivity"]["parameters"][0].contains(key)) << key;
  const auto config = nlohmann::json::parse(read_text(out + "/config.json"));
  EXPECT_EQ(config["identify"]["preprocess"]["filter"]["cutoff"].get<double>(), chosen);
  const std::string report = read_text(out + "/report.md");
  EXPECT_NE(report.find("## Cutoff selection"), std::string::npos);
  EXPECT_NE(report.find("## Filter sensitivity"), std::string::npos);
  EXPECT_NE(report.find("(chosen)"), std::string::npos);
  // The effective design reruns to the same fit (beside the log: its path is relative).
  write_text(dir + "/effective.json", read_text(out + "/config.json"));
  const std::string rerun = dir + "/rerun";
  ASSERT_EQ(run_identify_command(dir + "/effective.json", rerun), 0);
  const auto k = nlohmann::json::parse(read_text(rerun + "/identified.json"));
  EXPECT_TRUE(k["cutoff_selection"].is_null());
  EXPECT_EQ(k["phi"], j["phi"]);
}

}  // namespace
}  // namespace mrac::testing
