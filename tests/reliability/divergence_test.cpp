// A diverging simulation ends cleanly: exit status 3 (docs/cli.md), its outputs written,
// metrics.json says diverged with when and why, and no NaN or infinity anywhere in log.csv or
// metrics.json. The three ways the simulator detects divergence are each exercised.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include "io/csv.h"
#include "reliability/reliability_util.h"
#include "test_util.h"

namespace mrac {
namespace {

using reliability::run_shell;
using reliability::shell_quote;

struct DivergingCase {
  std::string name, integrator, divergence_bound, reason;
};

// The printed sign of eq. (37) with a large Gamma and projection bounds that do not bind
// (docs/theory.md): the estimates run away within a fraction of a second. The physical projection
// is off: it keeps D_hat positive definite, which alone stops this run from diverging.
std::string diverging_design(const DivergingCase& c) {
  return R"({
  "robot": {"model": "two_link_planar", "physical": {"masses": [10, 5], "lengths": [1, 1]}},
  "reference_model": {"num": [25], "den": [1, 10, 25]},
  "controller": {"type": "mrac", "lambda": 10, "l": 1, "observer": {"L1": 200, "L2": 10000},
                 "gamma": 5, "adaptation_law": "as_printed",
                 "projection": {"lower": [-1e6, -1e6, -1e6, -1e6, -1e6], "upper": [1e6, 1e6, 1e6, 1e6, 1e6],
                                "delta": 0.1, "positive_definite_inertia": false}},
  "scenario": {"duration": 20, "reference": {"type": "step", "amplitude": 1}, "theta_hat0_scale": 0.75,
               "integrator": )" + c.integrator + R"(, "output_interval": 0.001,
               "divergence_bound": )" + c.divergence_bound + "}\n}\n";
}

// Every number of a JSON value is finite (nlohmann writes NaN and infinity as null: a null in a
// numeric array is a NaN that was written out).
void expect_finite_numbers(const nlohmann::json& j, const std::string& path) {
  if (j.is_number()) {
    EXPECT_TRUE(std::isfinite(j.get<double>())) << path;
  }
  if (j.is_array())
    for (std::size_t i = 0; i < j.size(); ++i) {
      EXPECT_FALSE(j[i].is_null()) << path << "[" << i << "] is null (a NaN?)";
      expect_finite_numbers(j[i], path + "[" + std::to_string(i) + "]");
    }
  if (j.is_object())
    for (auto it = j.begin(); it != j.end(); ++it) expect_finite_numbers(it.value(), path + "." + it.key());
}

void PrintTo(const DivergingCase& c, std::ostream* os) { *os << c.name; }

class ReliabilityDivergence : public ::testing::TestWithParam<DivergingCase> {};

TEST_P(ReliabilityDivergence, EndsWithStatus3AndAFiniteReport) {
  const DivergingCase& c = GetParam();
  const std::string dir = testing::temp_dir("diverge_" + c.name);
  testing::write_text(dir + "/design.json", diverging_design(c));
  const auto r = run_shell(shell_quote(reliability::mrac_binary()) + " simulate " + shell_quote(dir + "/design.json") +
                           " --out " + shell_quote(dir + "/out"));
  ASSERT_EQ(r.status, 3) << r.err;
  EXPECT_NE(r.err.find("mrac: simulation diverged at t = "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(c.reason), std::string::npos) << r.err;

  const auto metrics = nlohmann::json::parse(testing::read_text(dir + "/out/metrics.json"));
  EXPECT_EQ(metrics["diverged"], true);
  ASSERT_TRUE(metrics["diverged_at"].is_number());
  const double t_div = metrics["diverged_at"].get<double>();
  EXPECT_GT(t_div, 0.0);
  EXPECT_LT(t_div, 20.0);
  EXPECT_EQ(metrics["divergence_reason"].get<std::string>().find(c.reason), 0u) << metrics["divergence_reason"];
  EXPECT_EQ(metrics["diverged_state"].size(), 4u);
  nlohmann::json numeric = metrics;
  numeric.erase("controller");
  numeric.erase("units");
  numeric.erase("divergence_reason");
  expect_finite_numbers(numeric, "metrics");

  // read_csv refuses any non-finite field; the text check catches "nan"/"inf" spelled any way.
  const std::string text = testing::read_text(dir + "/out/log.csv");
  for (const char* bad : {"nan", "NaN", "inf", "Inf"}) EXPECT_EQ(text.find(bad), std::string::npos) << bad;
  const CsvTable log = read_csv(dir + "/out/log.csv");
  EXPECT_EQ(log.rows(), metrics["output_rows"].get<std::size_t>());
  EXPECT_GT(log.rows(), 0u);
  EXPECT_LE(log.column("t").back(), t_div);
  EXPECT_TRUE(std::filesystem::exists(dir + "/out/config.json"));
}

// Bound 1000 rad: the |q| check. Bound 1e300: the state overflows first, caught by the finite
// step check (rk4: a step whose state overflowed) or by the step-size collapse budget (dopri5).
INSTANTIATE_TEST_SUITE_P(
    ReliabilityPaths, ReliabilityDivergence,
    ::testing::Values(DivergingCase{"bound", R"({"method": "dopri5"})", "1000", "|q| or |qdot| beyond"},
                      DivergingCase{"stall", R"({"method": "dopri5"})", "1e300", "integration stalled"},
                      DivergingCase{"nonfinite", R"({"method": "rk4", "dt": 0.001})", "1e300", "non-finite state in the step"}),
    [](const auto& info) { return info.param.name; });

}  // namespace
}  // namespace mrac
