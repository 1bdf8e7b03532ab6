// The discrete-time MRAC (issue 11): the discretizations against closed forms, convergence to
// the continuous controller as the sample period goes to zero (with the measured order), and
// the projection holding at every sample.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "config/design.h"
#include "control/discretization.h"
#include "sim/simulator.h"
#include "test_util.h"

namespace mrac::testing {
namespace {

using Json = nlohmann::json;

// Closed forms of a handful of exponentials and products of O(1) numbers.
constexpr double kClosedForm = 1e-13;

TEST(Discretization, ZohOfAFirstOrderLagAndADoubleIntegratorAreTheClosedForms) {
  const double lambda = 10, l = 2, T = 1e-3;
  DiscreteLinear d = discretize(Eigen::MatrixXd::Constant(1, 1, -lambda), Eigen::MatrixXd::Constant(1, 1, l), T,
                                Discretization::zoh);
  EXPECT_NEAR(d.Phi(0, 0), std::exp(-lambda * T), kClosedForm);
  EXPECT_NEAR(d.Gamma(0, 0), l * (1 - std::exp(-lambda * T)) / lambda, kClosedForm);
  Eigen::Matrix2d A;
  A << 0, 1, 0, 0;
  const Eigen::Vector2d B(0, 1);
  d = discretize(A, B, 0.1, Discretization::zoh);
  Eigen::Matrix2d Phi;
  Phi << 1, 0.1, 0, 1;
  EXPECT_TRUE(matrices_near(d.Phi, Phi, kClosedForm));
  EXPECT_TRUE(matrices_near(d.Gamma, Eigen::Vector2d(0.005, 0.1), kClosedForm));
}

TEST(Discretization, TustinOfAFirstOrderLagIsTheBilinearMap) {
  const double lambda = 10, l = 2, T = 1e-2;
  const DiscreteLinear d = discretize(Eigen::MatrixXd::Constant(1, 1, -lambda), Eigen::MatrixXd::Constant(1, 1, l), T,
                                      Discretization::tustin);
  EXPECT_NEAR(d.Phi(0, 0), (1 - lambda * T / 2) / (1 + lambda * T / 2), kClosedForm);
  EXPECT_NEAR(d.Gamma(0, 0), l * T / (1 + lambda * T / 2), kClosedForm);
}

// The paper's run sampled at T with the discrete controller, against the continuous
// controller: the largest difference of q over the run (output grid 10 ms).
double distance_to_continuous(double T, const std::string& method, std::vector<std::vector<double>>& continuous,
                              const std::string& design = "data/paper/mrac.json") {
  Json j = Json::parse(read_text(source_path(design)));
  j["scenario"]["output_interval"] = 0.01;
  if (continuous.empty()) {
    simulate(parse_design(j.dump(), "continuous.json"), [&](const std::vector<double>& row) { continuous.push_back(row); });
  }
  j["scenario"]["sampling_period"] = T;
  j["scenario"]["discretization"] = method;
  std::vector<std::vector<double>> sampled;
  const SimulationResult r =
      simulate(parse_design(j.dump(), "discrete.json"), [&](const std::vector<double>& row) { sampled.push_back(row); });
  EXPECT_FALSE(r.diverged);
  EXPECT_EQ(sampled.size(), continuous.size());
  double worst = 0;
  for (std::size_t k = 0; k < std::min(sampled.size(), continuous.size()); ++k)
    for (int c : {3, 4})  // q1, q2 (after t, r1, r2)
      worst = std::max(worst, std::abs(sampled[k][static_cast<std::size_t>(c)] - continuous[k][static_cast<std::size_t>(c)]));
  return worst;
}

constexpr double kErrorConstant = 15;  // [rad/s]: distance / T at the finest period, measured 11.3

// Inputs held over a period and one Euler step of the adaptation per sample: an O(T) method.
// Each halving of T must roughly halve the distance: the measured order within [0.8, 1.3].
// Returns the distance at the finest period.
double expect_first_order(const std::string& design, const char* method, const std::string& label) {
  std::vector<std::vector<double>> continuous;
  const double periods[] = {4e-3, 2e-3, 1e-3, 5e-4};
  double previous = 0;
  for (double T : periods) {
    const double d = distance_to_continuous(T, method, continuous, design);
    std::printf("%s%s T = %.1e s: max |q - q_continuous| = %.3e rad", label.c_str(), method, T, d);
    if (previous > 0) {
      const double order = std::log2(previous / d);
      std::printf(", order %.2f", order);
      EXPECT_GT(order, 0.8) << label << method << " T = " << T;
      EXPECT_LT(order, 1.3) << label << method << " T = " << T;
    }
    std::printf("\n");
    previous = d;
  }
  return previous / periods[3];
}

TEST(DiscreteMrac, ConvergesToTheContinuousControllerAtFirstOrder) {
  for (const char* method : {"zoh", "tustin"}) {
    // The error constant: max |q - q_continuous| / T measured 11-13 rad/s (ZOH) and 11 (Tustin).
    EXPECT_LT(expect_first_order("data/paper/mrac.json", method, ""), kErrorConstant) << method;
  }
}

TEST(DiscreteMrac, EstimatesStayInsideTheProjectionAtEverySample) {
  // The paper's arm with a large gain and narrow bounds, so that the box binds, and the
  // physical projection on: every logged sample (output grid = sampling period) must lie in
  // [a - delta, b + delta] exactly and keep theta1 theta2 - theta3^2 >= inertia_det_min.
  Json j = Json::parse(read_text(source_path("data/paper/mrac.json")));
  j["controller"]["gamma"] = 5;
  j["controller"]["projection"] = {{"bounds_scale", {0.8, 1.2}}, {"delta", 0.05}};
  j["scenario"]["sampling_period"] = 2e-3;
  j["scenario"]["output_interval"] = 2e-3;
  j["scenario"]["discretization"] = "zoh";
  const Design d = parse_design(j.dump(), "narrow.json");
  const ProjectionSpec& pr = d.controller.mrac.projection;
  ASSERT_TRUE(pr.positive_definite_inertia);
  const std::size_t first = log_columns(d).size() - 5;
  int at_edge = 0;
  double worst_det = INFINITY;
  simulate(d, [&](const std::vector<double>& row) {
    for (int i = 0; i < 5; ++i) {
      const double th = row[first + static_cast<std::size_t>(i)];
      EXPECT_GE(th, pr.lower[i] - pr.delta[i]);
      EXPECT_LE(th, pr.upper[i] + pr.delta[i]);
      at_edge += th == pr.lower[i] - pr.delta[i] || th == pr.upper[i] + pr.delta[i];
    }
    const double* t = &row[first];
    worst_det = std::min(worst_det, t[0] * t[1] - t[2] * t[2]);
  });
  EXPECT_GT(at_edge, 0) << "the bounds must bind for this test to mean anything";
  EXPECT_GE(worst_det, pr.inertia_det_min);
}

// The baseline of Hajjir and Schwartz as a discrete-time program (its observer, filter eta and
// reference model held-input discretized, one Euler step of the identifier): first order too.
TEST(DiscreteHajjirSchwartz, ConvergesToTheContinuousBaselineAtFirstOrder) {
  // max |q - q_continuous| / T measured 0.47-0.48 rad/s at 0.5 ms.
  for (const char* method : {"zoh", "tustin"})
    EXPECT_LT(expect_first_order("data/paper/hajjir_schwartz.json", method, "hajjir_schwartz "), 1.0) << method;
}

// The identifier's bounds bind (a large c1, narrow bounds): every logged sample of the adapted
// parameters lies in [a - delta, b + delta] exactly, the others stay at theta_hat0.
TEST(DiscreteHajjirSchwartz, EstimatesStayInsideTheProjectionAtEverySample) {
  Json j = Json::parse(read_text(source_path("data/paper/hajjir_schwartz.json")));
  j["controller"]["c1"] = 50;
  j["controller"]["projection"] = {{"bounds_scale", {0.8, 1.2}}, {"delta", 0.05}};
  j["scenario"]["sampling_period"] = 2e-3;
  j["scenario"]["output_interval"] = 2e-3;
  j["scenario"]["discretization"] = "zoh";
  const Design d = parse_design(j.dump(), "narrow_hs.json");
  const ProjectionSpec& pr = d.controller.hajjir_schwartz.projection;
  const std::size_t first = log_columns(d).size() - 5;
  int at_edge = 0;
  const SimulationResult r = simulate(d, [&](const std::vector<double>& row) {
    for (int i = 0; i < 5; ++i) {
      const double th = row[first + static_cast<std::size_t>(i)];
      if (i < 2) {
        EXPECT_EQ(th, d.scenario.theta_hat0[i]) << "theta" << i + 1 << " is not adapted";
        continue;
      }
      EXPECT_GE(th, pr.lower[i] - pr.delta[i]);
      EXPECT_LE(th, pr.upper[i] + pr.delta[i]);
      at_edge += th == pr.lower[i] - pr.delta[i] || th == pr.upper[i] + pr.delta[i];
    }
  });
  EXPECT_FALSE(r.diverged) << r.divergence_reason;
  EXPECT_GT(at_edge, 0) << "the bounds must bind for this test to mean anything";
}

// data/paper/tune.json integrates the plant with one classic RK4 step per sample (the torque is
// held, the arm moves a few mrad per 1 ms sample: docs/tuning.md). Against dopri5 at rtol 1e-10,
// on the tuning scenario with its noise, the logs agree to well under the quantum of the encoder
// it models (quantization itself is off here: a 1e-12 rad difference can flip a quantum, and the
// runs then part by one quantum's torque for reasons unrelated to the integrator).
TEST(SampledPlant, OneRk4StepPerSampleIsAsAccurateAsDopri5OnTheTuningScenario) {
  // RK4's local error ~ h^5 |x^(5)| / 120 with h = 1 ms and |x^(5)| <~ 1e4 rad/s^5: 1e-13 rad per
  // sample, 1e-9 rad after 10^4 samples if every one added up.
  constexpr double kRk4PerSample = 1e-9;  // [rad]
  Json j = Json::parse(read_text(source_path("data/paper/tune.json")));
  ASSERT_EQ(j["scenario"]["integrator"]["method"], "rk4");
  ASSERT_EQ(j["scenario"]["integrator"]["dt"], j["scenario"]["sampling_period"]);
  j["scenario"].erase("quantization");
  j.erase("tune");
  std::vector<std::vector<double>> rk4, dopri5;
  const Design d = parse_design(j.dump(), "rk4.json");
  const SimulationResult a = simulate(d, [&](const std::vector<double>& row) { rk4.push_back(row); });
  j["scenario"]["integrator"] = {{"method", "dopri5"}, {"rtol", 1e-10}, {"atol", 1e-12}};
  const SimulationResult b = simulate(parse_design(j.dump(), "dopri5.json"), [&](const std::vector<double>& row) { dopri5.push_back(row); });
  ASSERT_FALSE(a.diverged || b.diverged);
  ASSERT_EQ(rk4.size(), dopri5.size());
  EXPECT_EQ(a.rhs_evaluations, 4 * static_cast<long>(std::lround(d.scenario.duration / d.scenario.sampling_period)));
  const std::vector<std::string> columns = log_columns(d);
  double worst = 0;
  for (std::size_t k = 0; k < rk4.size(); ++k)
    for (std::size_t c = 0; c < columns.size(); ++c)
      if (columns[c] == "q1" || columns[c] == "q2") worst = std::max(worst, std::abs(rk4[k][c] - dopri5[k][c]));
  EXPECT_LT(worst, kRk4PerSample);
  EXPECT_GT(b.rhs_evaluations, a.rhs_evaluations) << "the reference must be the more careful integration";
  std::cout << "max |q_rk4 - q_dopri5| = " << worst << " rad; rhs " << a.rhs_evaluations << " / " << b.rhs_evaluations << "\n";
}

}  // namespace
}  // namespace mrac::testing
