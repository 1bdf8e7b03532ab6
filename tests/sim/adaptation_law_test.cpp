// The sign of eq. (37): as printed it climbs the error gradient (docs/theory.md). The printed
// law drives every estimate to the edge of the projection set and the error does not settle;
// the corrected law converges. Regression guard for the figures quoted in theory.md.
#include <gtest/gtest.h>

#include "config/design.h"
#include "sim/simulator.h"
#include "test_util.h"

namespace mrac {
namespace {

SimulationResult run_with(double sign) {
  Design d = load_design(testing::source_path("data/paper/mrac.json"));
  d.controller.mrac.adaptation_sign = sign;
  d.scenario.output_interval = 0.01;
  return simulate(d);
}

TEST(SimAdaptationLaw, AsPrintedRunsToTheProjectionEdgeAndDoesNotConverge) {
  const SimulationResult printed = run_with(-1.0), corrected = run_with(1.0);
  const Design d = load_design(testing::source_path("data/paper/mrac.json"));
  const auto& pr = d.controller.mrac.projection;
  for (int j = 0; j < 5; ++j) {
    const double th = printed.final_theta_hat[j];
    // At a - delta or b + delta up to the integration tolerance (the factor of eq. 16 is zero there).
    const double edge = std::min(std::abs(th - (pr.lower[j] - pr.delta[j])), std::abs(th - (pr.upper[j] + pr.delta[j])));
    EXPECT_LT(edge, 1e-3) << "theta_hat" << j + 1 << " = " << th;
  }
  // theory.md: max |e| 1.06 / 1.14 rad, RMS 0.94 / 0.65 as printed; 0.305 / 0.520 corrected.
  EXPECT_GT(printed.joints[0].max_abs_error, 1.0);
  EXPECT_GT(printed.joints[1].max_abs_error, 1.0);
  EXPECT_GT(printed.joints[0].rms_error, 10 * corrected.joints[0].rms_error);
  EXPECT_LT(std::abs(corrected.joints[0].final_error), 1e-2);
  EXPECT_GT(std::abs(printed.joints[0].final_error), 0.1);
}

}  // namespace
}  // namespace mrac
