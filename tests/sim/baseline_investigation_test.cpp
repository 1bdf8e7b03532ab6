// The figures docs/reproduction.md quotes from its investigation of the baseline's gap to the
// paper (0.05 / 0.26 rad printed, 0.019 / 0.015 reproduced): regression guards, so the page
// cannot drift from the code.
#include <gtest/gtest.h>

#include "config/design.h"
#include "sim/simulator.h"
#include "test_util.h"

namespace mrac {
namespace {

// The quoted figures have three significant digits: 1 % covers their rounding.
constexpr double kQuoted = 0.01;

Design baseline() {
  Design d = load_design(testing::source_path("data/paper/hajjir_schwartz.json"));
  d.scenario.output_interval = 0.001;
  return d;
}

void expect_errors(const SimulationResult& r, double e1, double e2) {
  ASSERT_FALSE(r.diverged);
  EXPECT_NEAR(r.joints[0].max_abs_error, e1, kQuoted * e1);
  EXPECT_NEAR(r.joints[1].max_abs_error, e2, kQuoted * e2);
}

TEST(SimBaselineInvestigation, SaturationBoundsNeverAct) {
  const SimulationResult nominal = simulate(baseline());
  for (double a : {0.1, 0.05}) {
    Design d = baseline();
    d.controller.hajjir_schwartz.sat_e.setConstant(a);
    d.controller.hajjir_schwartz.sat_edot.setConstant(10 * a);
    const SimulationResult r = simulate(d);
    EXPECT_EQ(r.joints[0].max_abs_error, nominal.joints[0].max_abs_error) << a;  // bitwise: inactive
    EXPECT_EQ(r.joints[1].max_abs_error, nominal.joints[1].max_abs_error) << a;
  }
}

TEST(SimBaselineInvestigation, ObserverWithoutGammaScalingAndLargerIdentifierGain) {
  Design unscaled = baseline();
  unscaled.controller.hajjir_schwartz.G = 1;  // Gamma L = L = [20; 100]
  expect_errors(simulate(unscaled), 0.111, 0.247);
  Design c1 = baseline();
  c1.controller.hajjir_schwartz.c1 = 10;
  expect_errors(simulate(c1), 0.0194, 0.0492);
}

}  // namespace
}  // namespace mrac
