// simulate -> identify: a log written by `mrac simulate` (paper arm with plant friction under
// computed torque on a sum of sines, noisy q_meas/u_meas columns) identifies the arm it came
// from. The oracle is the plant's own parameters.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "test_util.h"

namespace mrac {
namespace {

using Json = nlohmann::json;

TEST(Pipeline, SimulatedLogIdentifiesThePlant) {
  const std::string dir = testing::temp_dir("pipeline");
  auto r = testing::run_mrac("simulate " + testing::source_path("data/examples/excitation/simulate_sines.json") +
                             " --out " + dir + "/sim");
  ASSERT_EQ(r.status, 0) << r.err;
  Json id = Json::parse(testing::read_text(testing::source_path("data/examples/excitation/identify_simulated.json")));
  id["identify"]["log"]["file"] = dir + "/sim/log.csv";
  testing::write_text(dir + "/identify.json", id.dump());
  r = testing::run_mrac("identify " + dir + "/identify.json --out " + dir + "/id");
  ASSERT_EQ(r.status, 0) << r.err;
  const Json out = Json::parse(testing::read_text(dir + "/id/identified.json"));
  const std::vector<double> theta{25.0 / 3, 5.0 / 3, 2.5, 10, 2.5};
  // Noise 1e-4 rad / 0.05 N m on 4000 samples gives std ~5e-4 on theta; the 5 Hz zero-phase
  // filter's bias on a trajectory up to 1.2 Hz adds a few 1e-4 (measured: 1.9e-4 relative at
  // most). 1e-3 relative leaves room without hiding a wrong model (a missing friction term
  // moves theta by several per cent).
  for (int j = 0; j < 5; ++j) EXPECT_NEAR(out["theta"][j].get<double>(), theta[j], 1e-3 * theta[j]) << "theta" << j + 1;
  // Friction is a small share of the torque: measured 1.6 % (viscous) and 6.5 % (Coulomb, whose
  // smooth sign at 0.01 rad/s is where the filtered velocity is least accurate).
  const std::vector<double> viscous{0.5, 0.3}, coulomb{0.2, 0.1};
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(out["friction"]["viscous"][i].get<double>(), viscous[i], 0.05 * viscous[i]);
    EXPECT_NEAR(out["friction"]["coulomb"][i].get<double>(), coulomb[i], 0.10 * coulomb[i]);
  }
}

}  // namespace
}  // namespace mrac
