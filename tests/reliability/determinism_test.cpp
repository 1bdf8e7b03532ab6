// Determinism: the same inputs and seed give byte-identical outputs.
//  - simulate with position noise: log.csv, metrics.json and config.json;
//  - tune with a tiny budget, scenarios evaluated on 2 threads: tuned.json and cost_history.csv
//    byte for byte. report.json holds wall_time fields (measured wall-clock time, different on
//    every run by nature), so it is compared after removing exactly those fields.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "reliability/reliability_util.h"
#include "test_util.h"

namespace mrac {
namespace {

using reliability::run_shell;
using reliability::shell_quote;

const char* kNoisyDesign = R"({
  "robot": {"model": "two_link_planar", "physical": {"masses": [10, 5], "lengths": [1, 1]},
            "friction": {"viscous": [0.5, 0.3], "coulomb": [0.2, 0.1]}},
  "reference_model": {"num": [25], "den": [1, 10, 25]},
  "controller": {"type": "mrac", "lambda": 10, "observer": {"bandwidth": 100, "damping": 1}, "gamma": 0.1},
  "scenario": {"duration": SECONDS, "reference": {"type": "sine", "amplitude": 0.5, "frequency": 0.5},
               "theta_hat0_scale": 0.75, "sampling_period": 0.001, "quantization": 0.000767,
               "position_noise": {"std": 0.0005, "seed": SEED}}TUNE
})";

std::string design(const std::string& seconds, const std::string& seed, const std::string& tune = "") {
  std::string text = kNoisyDesign;
  text.replace(text.find("SECONDS"), 7, seconds);
  text.replace(text.find("SEED"), 4, seed);
  text.replace(text.find("TUNE"), 4, tune);
  return text;
}

reliability::ShellResult mrac(const std::string& args) {
  return run_shell(shell_quote(reliability::mrac_binary()) + " " + args);
}

TEST(ReliabilityDeterminism, SimulateWithNoiseIsByteIdentical) {
  const std::string dir = testing::temp_dir("determinism_sim");
  testing::write_text(dir + "/seed7.json", design("2", "7"));
  testing::write_text(dir + "/seed8.json", design("2", "8"));
  for (const char* run : {"a", "b"}) {
    const auto r = mrac("simulate " + shell_quote(dir + "/seed7.json") + " --out " + shell_quote(dir + "/" + run));
    ASSERT_EQ(r.status, 0) << r.err;
  }
  const auto r = mrac("simulate " + shell_quote(dir + "/seed8.json") + " --out " + shell_quote(dir + "/c"));
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* file : {"log.csv", "metrics.json", "config.json"}) {
    const std::string a = testing::read_text(dir + "/a/" + file);
    ASSERT_FALSE(a.empty()) << file;
    EXPECT_TRUE(a == testing::read_text(dir + "/b/" + file)) << file << " differs between two identical runs";
  }
  // Not vacuous: another seed gives another log.
  EXPECT_FALSE(testing::read_text(dir + "/a/log.csv") == testing::read_text(dir + "/c/log.csv"))
      << "the noise seed has no effect on the log";
}

void erase_wall_times(nlohmann::json& j) {
  if (j.is_object()) {
    j.erase("wall_time");
    for (auto& [key, value] : j.items()) erase_wall_times(value);
  } else if (j.is_array()) {
    for (auto& value : j) erase_wall_times(value);
  }
}

TEST(ReliabilityDeterminism, TuneWithATinyBudgetIsByteIdentical) {
  const std::string dir = testing::temp_dir("determinism_tune");
  // Two noisy scenarios on two threads; a 4 + 4 evaluation budget (global, then local).
  const std::string tune = R"(,
  "tune": {"variables": [{"path": "controller.gamma", "lower": 0.01, "upper": 1, "log": true},
                         {"path": "controller.observer.bandwidth", "lower": 50, "upper": 200, "log": true}],
           "scenarios": [{"name": "seed 1", "patch": {"position_noise": {"seed": 1}}},
                         {"name": "seed 2", "patch": {"position_noise": {"seed": 2}}}],
           "global": {"algorithm": "GN_DIRECT_L", "max_evaluations": 4},
           "local": {"algorithm": "LN_BOBYQA", "max_evaluations": 4},
           "seed": 3, "threads": 2})";
  testing::write_text(dir + "/tune.json", design("0.5", "1", tune));
  for (const char* run : {"a", "b"}) {
    const auto r = mrac("tune --quiet " + shell_quote(dir + "/tune.json") + " --out " + shell_quote(dir + "/" + run));
    ASSERT_EQ(r.status, 0) << r.err;
  }
  for (const char* file : {"tuned.json", "cost_history.csv", "before.csv", "after.csv"}) {
    const std::string a = testing::read_text(dir + "/a/" + file);
    ASSERT_FALSE(a.empty()) << file;
    EXPECT_TRUE(a == testing::read_text(dir + "/b/" + file)) << file << " differs between two identical runs";
  }
  auto ra = nlohmann::json::parse(testing::read_text(dir + "/a/report.json"));
  auto rb = nlohmann::json::parse(testing::read_text(dir + "/b/report.json"));
  erase_wall_times(ra);
  erase_wall_times(rb);
  EXPECT_EQ(ra.dump(), rb.dump()) << "report.json differs beyond its wall_time fields";
}

}  // namespace
}  // namespace mrac
