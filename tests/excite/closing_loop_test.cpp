// Closing the loop on the real two-link arm (docs/excitation.md, scripts/excitation_study.sh):
// the designed excitation and trajectory_02's own motion, both played under computed torque on
// the arm's identified model with its logs' noise, both identified with the real arm's
// pre-processing. Needs the double-pendulum logs (skipped without them, like real_arm_test).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <map>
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
  // MRAC_RUNS is unset however the test ends (an ASSERT returns from inside the seeds' loop).
  struct RunsVariable {
    ~RunsVariable() { ::unsetenv("MRAC_RUNS"); }
  } runs_variable;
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
  // The target: at least 3x lower (measured 2.07 against 11.2; 2.09 before stop 27).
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

  // Achieved errors against the plant's true parameters (the design's robot section), over the
  // noise seeds 1 to 6, each play and fit in its own folder: one realization's errors are not
  // the design's (docs/excitation.md, "Separation").
  const json design = load(E + "excite_double_pendulum.json");
  const json& fr = design["robot"]["friction"];
  constexpr int kSeeds = 6;
  struct Errors {
    double sum = 0, lowest = 1e300, highest = 0;  // [relative]
  };
  std::map<std::string, Errors> designed_errors, played_errors;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const std::string S = runs + "/excite_seeds/s" + std::to_string(seed);
    std::filesystem::create_directories(S + "/excite_dp");
    for (const char* f : {"trajectory.csv", "log_0_trajectory_02.csv"})
      std::filesystem::copy_file(runs + "/excite_dp/" + f, S + "/excite_dp/" + f);
    ::setenv("MRAC_RUNS", S.c_str(), 1);
    for (const std::string motion : {"designed", "trajectory_02"}) {
      json play = load(E + "play_" + motion + ".json");
      play["scenario"]["log_noise"]["seed"] = seed;
      const std::string file = S + "/play_" + motion + ".json";
      write_text(file, play.dump(2));
      for (const std::string& step : {"simulate " + file + " --out " + S + "/play_" + motion,
                                     "identify " + E + "identify_" + motion + ".json --out " + S + "/id_" + motion}) {
        const CommandResult r = run_mrac(step);
        ASSERT_EQ(r.status, 0) << step << "\n" << r.err;
      }
      const json id = load(S + "/id_" + motion + "/identified.json");
      for (const char* kind : {"viscous", "coulomb"})
        for (int j = 0; j < 2; ++j) {
          const double e = std::abs(id["friction"][kind][j].get<double>() / fr[kind][j].get<double>() - 1);
          Errors& acc = (motion == "designed" ? designed_errors : played_errors)[std::string(kind) + "[" + std::to_string(j) + "]"];
          acc.sum += e;
          acc.lowest = std::min(acc.lowest, e);
          acc.highest = std::max(acc.highest, e);
        }
    }
  }
  // Measured over these seeds with three designs (condition numbers 2.09, 2.17 and 2.07: the
  // design moves with the arithmetic's last bits, docs/excitation.md), mean errors designed /
  // trajectory_02: viscous 6.5, 11.7, 7.4 / 23.1 %, 7.6, 15.8, 13.1 / 37.6 %; Coulomb 3.5, 5.6,
  // 4.0 / 35.8 %, 1.3, 3.2, 2.6 / 36.1 %. The bounds sit below the worst design's separation
  // (2.0x viscous, 6.4x Coulomb) and above its errors (15.8 %, 5.6 %).
  for (const auto& [name, played] : played_errors) {
    const Errors& designed = designed_errors.at(name);
    const bool viscous = name.rfind("viscous", 0) == 0;
    const double mean_designed = designed.sum / kSeeds, mean_played = played.sum / kSeeds;
    EXPECT_LT(mean_designed, mean_played / (viscous ? 1.5 : 4)) << name << ": designed " << mean_designed
                                                                 << ", trajectory_02 " << mean_played;
    EXPECT_LT(mean_designed, viscous ? 0.2 : 0.1) << name;
    // trajectory_02's errors are bias: the same in every realization, to a fifth of their size
    // (measured: spreads 1.6 to 3.4 points on means of 23 to 38 %).
    EXPECT_LT(played.highest - played.lowest, mean_played / 5) << name;
  }
}

}  // namespace
}  // namespace mrac::testing
