// scenario.computation_delay (issue 11): the torque computed from the sample at t_k acts from
// t_k + delay. The oracle is the definition itself, read off the log: the applied torque u at
// time t is the torque computed from the latest sample at or before t - delay (the log's
// u_computed column at t - delay), and 0 before the first one arrives; bit for bit, since the
// simulator only moves the vector. A delay of 0 is the undelayed run, bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "config/design.h"
#include "sim/simulator.h"
#include "test_util.h"

namespace mrac::testing {
namespace {

using Json = nlohmann::json;

// The paper's MRAC, discrete at 100 Hz (ZOH) over 1 s, logged four times per sample.
constexpr double kPeriod = 0.01;
constexpr double kRow = kPeriod / 4;

Json sampled_paper(double delay, bool with_key = true) {
  Json j = Json::parse(read_text(source_path("data/paper/mrac.json")));
  j["scenario"]["duration"] = 1.0;
  j["scenario"]["sampling_period"] = kPeriod;
  j["scenario"]["discretization"] = "zoh";
  j["scenario"]["output_interval"] = kRow;
  if (with_key) j["scenario"]["computation_delay"] = delay;
  return j;
}

struct Logged {
  std::vector<std::vector<double>> applied, computed;
  SimulationResult result;
};

Logged run(const Json& j) {
  const Design d = parse_design(j.dump(), "delay.json");
  const std::vector<std::string> columns = log_columns(d);
  const auto at = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(columns.begin(), columns.end(), name) - columns.begin());
  };
  Logged out;
  const bool delayed = d.scenario.computation_delay > 0;
  out.result = simulate(d, [&](const std::vector<double>& row) {
    out.applied.push_back({row[at("u1")], row[at("u2")]});
    if (delayed) out.computed.push_back({row[at("u_computed1")], row[at("u_computed2")]});
  });
  return out;
}

TEST(ComputationDelay, AppliesEachTorqueTheDelayAfterItsSample) {
  for (const int rows : {2, 4, 6}) {  // half a period, one period, one and a half (two pending)
    const Logged log = run(sampled_paper(rows * kRow));
    ASSERT_FALSE(log.result.diverged) << log.result.divergence_reason;
    ASSERT_EQ(log.applied.size(), 401u);
    for (std::size_t i = 0; i < log.applied.size(); ++i) {
      // A row at a boundary logs the segment starting there, except the last, which ends the run
      // (the left limit): when t - delay is a sample there, the torque is the one before it.
      const bool last = i + 1 == log.applied.size(), on_sample = rows % 4 == 0;
      const std::size_t back = static_cast<std::size_t>(rows) + (last && on_sample ? 1 : 0);
      const std::vector<double> expected = i < back ? std::vector<double>{0.0, 0.0} : log.computed[i - back];
      EXPECT_EQ(log.applied[i], expected) << "delay " << rows << " x " << kRow << " s, row " << i;
    }
    EXPECT_NE(log.computed[200], log.computed[196]) << "the torque must change from sample to sample";
  }
}

TEST(ComputationDelay, ZeroIsTheUndelayedRun) {
  const Logged zero = run(sampled_paper(0)), none = run(sampled_paper(0, false));
  EXPECT_EQ(zero.applied, none.applied);
  EXPECT_EQ(zero.result.final_theta_hat, none.result.final_theta_hat);
  EXPECT_TRUE(zero.computed.empty()) << "no u_computed columns without a delay";
}

// What a delay costs, as a sanity check beside the oracle above: one period at 100 Hz raises the
// paper's tracking error (the loop's phase lag grows by omega x delay).
TEST(ComputationDelay, OnePeriodLateTracksWorse) {
  const Logged on_time = run(sampled_paper(0)), late = run(sampled_paper(kPeriod));
  EXPECT_GT(late.result.joints[0].max_abs_error, on_time.result.joints[0].max_abs_error);
}

}  // namespace
}  // namespace mrac::testing
