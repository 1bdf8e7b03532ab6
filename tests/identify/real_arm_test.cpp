// Issue 7: the real two-link arm (DFKI double pendulum, design C.0). The logs live outside the
// repository, in ../shared/data/double_pendulum beside the clone or wherever
// MRAC_DOUBLE_PENDULUM_DIR points; without them these tests are skipped (with a message).
//
// Oracles: (1) the publisher's parameter set, evaluated through our pre-processing, must give the
// torque errors the data README lists for an independent implementation of the same protocol
// (21.5 / 30.5 / 21.9 / 13.0 %) to 0.5 percentage points and the per-joint RMS to 0.003 N m
// (the README rounds to 0.1 pt and 0.001 N m; the rest allows for the free choices of filter edge
// handling). (2) Our 10-parameter least-squares fit on 02 must reproduce the README's OLS theta.
// (3) Regression guard: our validation errors may not exceed what this implementation achieved
// (docs/real_arm.md) by more than 0.5 pt. The computation is deterministic (same data, same
// linear algebra: reruns agree to 1e-12); 0.5 pt is 2-4 % of each figure, above the drift that a
// harmless change of filter edge handling causes (odd-extension padding 15 -> 150 samples moves
// the figures by up to 0.3 pt) and well below the differences between modelling choices (no
// armature: +1.3 to +2.2 pt; 4 Hz cutoff: up to +9.4 pt).
#include <gtest/gtest.h>

#include <cstdlib>
#include <iostream>
#include <filesystem>

#include "config/design.h"
#include "identify/identify.h"
#include "test_util.h"

namespace mrac::testing {
namespace {

std::string data_dir() {
  if (const char* env = std::getenv("MRAC_DOUBLE_PENDULUM_DIR"); env && *env) return env;
  return source_path("../shared/data/double_pendulum");
}

bool have_data() { return std::filesystem::exists(std::filesystem::path(data_dir()) / "trajectory_02.csv"); }

#define REQUIRE_ARM_DATA()                                                                                   \
  if (!have_data())                                                                                          \
  GTEST_SKIP() << "double-pendulum logs not found in " << data_dir()                                         \
               << " (set MRAC_DOUBLE_PENDULUM_DIR to the folder holding trajectory_01/02/12/13.csv)"

identify::IdentificationResult run_design(const std::string& name) {
  const Design design = load_design(source_path("data/examples/" + name));
  return identify::identify(design, identify::read_identify_spec(design));
}

double pct(double x) { return 100 * x; }

constexpr double kGuard = 0.5;  // percentage points, see the header comment

TEST(IdentifyRealArm, PublisherModelReproducesTheReadmeErrors) {
  REQUIRE_ARM_DATA();
  const auto r = run_design("identify_double_pendulum.json");
  ASSERT_EQ(r.comparisons.size(), 3u);  // model_3.0, model_3.1, README OLS
  const auto& pub = r.comparisons[0];
  // README table, "publisher model_3.0": per log (02, 01, 12, 13) RMS joint 1, joint 2, relative.
  const double expected[4][3] = {{0.102, 0.082, 21.5}, {0.128, 0.073, 30.5}, {0.117, 0.131, 21.9}, {0.109, 0.090, 13.0}};
  std::vector<const identify::Metrics*> got{&pub.identification[0]};
  for (const auto& m : pub.validation) got.push_back(&m);
  ASSERT_EQ(got.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(got[k]->torque_rms[0], expected[k][0], 0.003) << "log " << k;
    EXPECT_NEAR(got[k]->torque_rms[1], expected[k][1], 0.003) << "log " << k;
    EXPECT_NEAR(pct(got[k]->relative_error), expected[k][2], 0.5) << "log " << k;
  }
  // model_3.1 (theta only): 44.5, 50.6, 35.4, 23.4 %.
  const auto& bare = r.comparisons[1];
  const double bare_expected[4] = {44.5, 50.6, 35.4, 23.4};
  EXPECT_NEAR(pct(bare.identification[0].relative_error), bare_expected[0], 0.5);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(pct(bare.validation[k].relative_error), bare_expected[k + 1], 0.5);
}

TEST(IdentifyRealArm, FitOnTrajectory02) {
  REQUIRE_ARM_DATA();
  const auto r = run_design("identify_double_pendulum.json");
  // README: "OLS on 02: same plus Ia2 (10 parameters)" gave theta (0.05211, 0.05109, 0.03298,
  // 0.22327, 0.16855), fv (0.0241, 0.0110), fc (0.0528, 0.0753), Ia2 0.00146. Theta agrees to its
  // last printed digit (5e-6); fv2 comes out 0.01095 here, so the bound is one unit of the
  // README's 4th decimal (1e-4) for all.
  Eigen::VectorXd readme(10);
  readme << 0.05211, 0.05109, 0.03298, 0.22327, 0.16855, 0.0241, 0.0110, 0.0528, 0.0753, 0.00146;
  EXPECT_TRUE(matrices_near(r.estimate.phi, readme, 1e-4));
  EXPECT_TRUE(matrices_near(r.estimate.phi.head(5), readme.head(5), 5e-6));
  EXPECT_EQ(r.excitation.rank, 10);
  // The only warnings are the log checks' findings of what the data README states: the encoders'
  // resolution (3.815e-4 rad) and the logger's overrun cycles (gaps in the time stamps); the fit
  // itself raises none.
  for (const std::string& w : r.warnings)
    EXPECT_TRUE(w.find("is quantized to 0.000381 rad") != std::string::npos ||
                w.find("gaps in the time stamps") != std::string::npos)
        << w;
  EXPECT_EQ(r.identification.front().log.diagnostics.q_quantum.size(), 2u);
  for (double quantum : r.identification.front().log.diagnostics.q_quantum) EXPECT_NEAR(quantum, 3.815e-4, 1e-7);
  // Achieved (docs/real_arm.md): 02 17.5 %, 01 28.8 %, 12 24.2 %, 13 17.8 %; guard +0.5 pt.
  EXPECT_LE(pct(r.identification_stacked.relative_error), 17.5 + kGuard);
  ASSERT_EQ(r.validation.size(), 3u);
  EXPECT_LE(pct(r.validation[0].metrics.relative_error), 28.8 + kGuard);
  EXPECT_LE(pct(r.validation[1].metrics.relative_error), 24.2 + kGuard);
  EXPECT_LE(pct(r.validation[2].metrics.relative_error), 17.8 + kGuard);
  // The README's OLS parameters (as printed, rounded) give our fit's errors to 0.1 pt.
  ASSERT_EQ(r.comparisons.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k)
    EXPECT_NEAR(pct(r.comparisons[2].validation[k].relative_error), pct(r.validation[k].metrics.relative_error), 0.1);
  // It beats the publisher's model on 01 (30.5 %).
  EXPECT_LT(r.validation[0].metrics.relative_error, r.comparisons[0].validation[0].relative_error);
}

TEST(IdentifyRealArm, FitOn02And12MatchesOrBeatsThePublisherOnHeldOutLogs) {
  REQUIRE_ARM_DATA();
  const auto r = run_design("identify_double_pendulum_02_12.json");
  ASSERT_EQ(r.validation.size(), 2u);  // 01, 13
  // Achieved: 01 27.3 %, 13 13.0 % (publisher 30.5 %, 13.0 %); guard +0.5 pt.
  EXPECT_LE(pct(r.validation[0].metrics.relative_error), 27.3 + kGuard);
  EXPECT_LE(pct(r.validation[1].metrics.relative_error), 13.0 + kGuard);
  EXPECT_LE(pct(r.identification[0].metrics.relative_error), 18.6 + kGuard);
  EXPECT_LE(pct(r.identification[1].metrics.relative_error), 21.3 + kGuard);
  EXPECT_LT(r.validation[0].metrics.relative_error, r.comparisons[0].validation[0].relative_error);
}

// The README: joint 1's armature has the same regressor column as theta1. Asking for it must be
// reported, not silently fitted.
TEST(IdentifyRealArm, ArmatureOfJointOneIsFlaggedOnRealData) {
  REQUIRE_ARM_DATA();
  const Design design = load_design(source_path("data/examples/identify_double_pendulum.json"));
  identify::IdentifySpec spec = identify::read_identify_spec(design);
  spec.armature = {true, true};
  spec.validation.clear();
  spec.compare.clear();
  const auto r = identify::identify(design, spec);
  EXPECT_EQ(r.excitation.rank, 10);
  EXPECT_EQ(r.layout.size, 11);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings.front().find("armature[0]"), std::string::npos) << r.warnings.front();
  EXPECT_TRUE(std::isnan(r.estimate.phi_std[9]));  // armature[0]
}

// Issue 13 on the real arm: "cutoff": "auto" on both shipped designs, against their documented
// 5 Hz. No figure is pinned (the logs decide); the oracle is independent of this code: the data
// README's advice, from the publisher's model swept over cutoffs, to keep the cutoff "around 4 to
// 6 Hz". Measured (docs/identification.md): 02 alone chooses 4 Hz (held-out error 16.5 % vs 19.0 %
// at 5 Hz), 02 + 12 chooses 5 Hz (23.5 % vs 23.6 % at 4 Hz).
TEST(IdentifyRealArm, AutomaticCutoffChoosesWithinTheReadmesBand) {
  REQUIRE_ARM_DATA();
  for (const char* name : {"identify_double_pendulum.json", "identify_double_pendulum_02_12.json"}) {
    const Design design = load_design(source_path(std::string("data/examples/") + name));
    identify::IdentifySpec spec = identify::read_identify_spec(design);
    ASSERT_DOUBLE_EQ(spec.preprocess.filter.cutoff, 5);  // the documented cutoff
    spec.preprocess.filter.cutoff = 0;
    spec.preprocess.filter.automatic = true;
    spec.preprocess.filter.candidates = identify::kAutoCutoffs;
    const auto r = identify::identify(design, spec);
    ASSERT_TRUE(r.cutoff_selection.has_value());
    const auto& s = *r.cutoff_selection;
    std::cout << name << ": chosen " << s.chosen << " Hz (documented 5 Hz); held-out errors:";
    for (const auto& c : s.results) std::cout << " " << c.cutoff << " Hz " << pct(c.validation_error) << " %";
    std::cout << "\n  at the chosen cutoff: fitted " << pct(r.identification_stacked.relative_error) << " %, validation";
    for (const auto& f : r.validation) std::cout << " " << f.log.name << " " << pct(f.metrics.relative_error) << " %";
    std::cout << "\n  filter sensitivity " << r.filter_sensitivity.cutoff << " -> " << r.filter_sensitivity.second_cutoff
              << " Hz, flagged:";
    for (const auto& f : r.filter_sensitivity.flagged) std::cout << " " << f;
    std::cout << "\n";
    EXPECT_GE(s.chosen, 4) << name;
    EXPECT_LE(s.chosen, 6) << name;
    EXPECT_TRUE(r.filter_sensitivity.computed);
  }
}

}  // namespace
}  // namespace mrac::testing
