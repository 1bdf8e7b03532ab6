// Closing the loop on the real two-link arm (docs/excitation.md, scripts/excitation_study.sh):
// the designed excitation and trajectory_02's own motion, both played under computed torque on
// the arm's identified model with its logs' noise, both identified with the real arm's
// pre-processing. Needs the double-pendulum logs (skipped without them, like real_arm_test).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "test_util.h"

namespace mrac::testing {
namespace {

using nlohmann::json;

std::string data_dir() {
  if (const char* env = std::getenv("MRAC_DOUBLE_PENDULUM_DIR"); env && *env) return env;
  return source_path("../shared/data/double_pendulum");
}

json load(const std::string& path) { return json::parse(read_text(path)); }

TEST(ExciteClosingLoop, DesignedMotionSeparatesFrictionWhereTrajectory02DoesNot) {
  if (!std::filesystem::exists(std::filesystem::path(data_dir()) / "trajectory_02.csv"))
    GTEST_SKIP() << "double-pendulum logs not found in " << data_dir();
  const std::string runs = temp_dir("excite_closing_loop");
  ::setenv("MRAC_RUNS", runs.c_str(), 1);
  ::setenv("MRAC_DOUBLE_PENDULUM_DIR", std::filesystem::absolute(data_dir()).string().c_str(), 1);
  const std::string E = source_path("data/examples/excitation/");
  for (const std::string& step : {"excite " + E + "excite_double_pendulum.json --out " + runs + "/excite_dp",
                                 "simulate " + E + "play_designed.json --out " + runs + "/play_designed",
                                 "simulate " + E + "play_trajectory_02.json --out " + runs + "/play_trajectory_02",
                                 "identify " + E + "identify_designed.json --out " + runs + "/id_designed",
                                 "identify " + E + "identify_trajectory_02.json --out " + runs + "/id_trajectory_02",
                                 "identify " + E + "excite_double_pendulum.json --out " + runs + "/id_real"}) {
    const CommandResult r = run_mrac(step);
    ASSERT_EQ(r.status, 0) << step << "\n" << r.err;
  }
  const json ex = load(runs + "/excite_dp/excitation.json");
  const json real = load(runs + "/id_real/identified.json");
  // trajectory_02 evaluated by mrac excite is the log mrac identify fits, computed the same way
  // (the same pre-processing, regression and SVD): equal to rounding.
  const double log_condition = ex["logs"][0]["information"]["condition_number"].get<double>();
  EXPECT_NEAR(log_condition / real["condition_number"].get<double>(), 1, 1e-12);
  // The target: at least 3x lower (measured 2.09 against 11.2).
  EXPECT_LT(ex["designed"]["condition_number"].get<double>(), log_condition / 3);
  EXPECT_TRUE(ex["limits"]["feasible"].get<bool>());
  // The other target, every friction std 3x below trajectory_02's, is out of reach for
  // viscous friction: no motion within these velocity limits and this many samples predicts less
  // than the floor (Excite.NoTrajectoryGoesBelowTheViscousStdFloorAndTwoSpeedsReachIt), and
  // trajectory_02's std is only 2.35 / 2.02 times the floor (docs/excitation.md).
  for (int j = 0; j < 2; ++j) {
    const std::string name = "viscous[" + std::to_string(j) + "]";
    const double floor = ex["viscous_std_floor"][j].get<double>();
    EXPECT_GE(ex["designed"]["predicted_std"][name].get<double>(), floor) << name;
    EXPECT_LT(ex["logs"][0]["information"]["predicted_std"][name].get<double>(), 3 * floor) << name;
  }

  // Achieved errors against the plant's true parameters (the design's robot section).
  const json design = load(E + "excite_double_pendulum.json");
  const json& fr = design["robot"]["friction"];
  const json designed = load(runs + "/id_designed/identified.json");
  const json played = load(runs + "/id_trajectory_02/identified.json");
  for (const char* kind : {"viscous", "coulomb"})
    for (int j = 0; j < 2; ++j) {
      const double truth = fr[kind][j].get<double>();
      const double e_designed = std::abs(designed["friction"][kind][j].get<double>() / truth - 1);
      const double e_played = std::abs(played["friction"][kind][j].get<double>() / truth - 1);
      // Measured: viscous 1.8 / 7.2 % against 23.6 / 37.6 %, Coulomb 2.4 / 1.7 % against
      // 36.0 / 35.1 %: a 3x separation leaves room for other noise seeds and platforms.
      EXPECT_LT(e_designed, e_played / 3) << kind << "[" << j << "]: designed " << e_designed << ", trajectory_02 "
                                          << e_played;
      EXPECT_LT(e_designed, 0.1) << kind << "[" << j << "]";
    }
  ::unsetenv("MRAC_RUNS");
}

}  // namespace
}  // namespace mrac::testing
