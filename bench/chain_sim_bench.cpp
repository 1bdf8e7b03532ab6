// Whole-stage timings on serial chains (issue 10): a 10 s continuous-time MRAC simulation of the
// 6-joint arm data/examples/arms/ur5_mrac.json (dopri5, rtol 1e-6), and the identification of a
// 10^5-sample log of that arm (base parameters + viscous and Coulomb friction, then the
// physically consistent fit). The log is synthesized once into a temporary folder: tau = Y_b
// theta_b + friction + noise along sums of sines.
#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>
#include <string>
#include <unistd.h>

#include "bench_dir.h"
#include "config/design.h"
#include "identify/identify.h"
#include "io/csv.h"
#include "robot/chain_model.h"
#include "sim/simulator.h"

namespace {

const std::string kArm = std::string(MRAC_SOURCE_DIR) + "/data/examples/arms/ur5_mrac.json";

// The design as shipped (estimates kept physically consistent by the projection after each
// step), and the paper's law alone beside it.
void BM_chain_mrac_ur5_10s(benchmark::State& state) {
  mrac::Design design = mrac::load_design(kArm);
  design.controller.mrac.projection.physically_consistent = state.range(0) != 0;
  for (auto _ : state) {
    const mrac::SimulationResult r = mrac::simulate(design);
    state.counters["rhs_calls"] = static_cast<double>(r.rhs_evaluations);
    state.counters["diverged"] = r.diverged;
  }
}

void write_log(const mrac::Design& design, const std::string& path, long samples) {
  const auto model = mrac::make_robot_model(design.robot);
  const int n = model->dof();
  std::vector<std::string> header{"time"};
  for (int j = 1; j <= n; ++j) header.push_back("pos" + std::to_string(j));
  for (int j = 1; j <= n; ++j) header.push_back("tau" + std::to_string(j));
  mrac::CsvWriter out(path, header);
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0, 1);
  Eigen::VectorXd q(n), qd(n), qdd(n);
  Eigen::MatrixXd Y(n, model->num_parameters());
  std::vector<double> row(static_cast<std::size_t>(1 + 2 * n));
  for (long i = 0; i < samples; ++i) {
    const double t = 0.002 * static_cast<double>(i);
    for (int j = 0; j < n; ++j) {
      q[j] = qd[j] = qdd[j] = 0;
      for (int k = 0; k < 3; ++k) {
        const double a = 0.8 / (k + 1), w = 2 * std::numbers::pi * (0.11 + 0.03 * j) * (1 + 2.7 * k);
        q[j] += a * std::sin(w * t + k + j);
        qd[j] += a * w * std::cos(w * t + k + j);
        qdd[j] -= a * w * w * std::sin(w * t + k + j);
      }
    }
    model->regressor(q, qd, qdd, Y);
    const Eigen::VectorXd tau = Y * design.robot.theta;
    row[0] = t;
    for (int j = 0; j < n; ++j) {
      row[1 + j] = q[j] + 1e-4 * noise(rng);
      row[1 + n + j] = tau[j] + design.robot.viscous[j] * qd[j] +
                       design.robot.coulomb[j] * std::tanh(qd[j] / 0.05) + 0.05 * noise(rng);
    }
    out.row(row.data(), row.size());
  }
  out.close();
}

void BM_chain_identify_1e5(benchmark::State& state) {
  static const mrac::bench::BenchDir dir("mrac_chain_bench");
  const std::string robot = R"({"urdf": {"file": ")" + std::string(MRAC_SOURCE_DIR) +
                            R"(/data/examples/arms/ur5_like.urdf", "base_link": "world_mount", "tip_link": "tool0"},
      "armature": [0.4, 0.4, 0.2, 0.08, 0.08, 0.08]})";
  const std::string pos = R"(["pos1", "pos2", "pos3", "pos4", "pos5", "pos6"])";
  const std::string tau = R"(["tau1", "tau2", "tau3", "tau4", "tau5", "tau6"])";
  const std::string text = R"({"robot": )" + robot + R"(, "identify": {
      "log": {"file": "log_1e5.csv", "columns": {"t": "time", "q": )" + pos + R"(, "tau": )" + tau + R"(}},
      "preprocess": {"filter": {"order": 4, "cutoff": 5}, "trim": 0.25},
      "friction": {"viscous": true, "coulomb": true, "smooth_sign": "tanh", "velocity_scale": 0.05},
      "initial": "ols", "plots": false}})";
  const mrac::Design design = mrac::parse_design(text, "bench.json", dir.path.string());
  const auto log = dir.path / "log_1e5.csv";
  if (!std::filesystem::exists(log)) write_log(design, log.string(), 100000);
  const auto spec = mrac::identify::read_identify_spec(design);
  for (auto _ : state) {
    auto result = mrac::identify::identify(design, spec);
    benchmark::DoNotOptimize(result.estimate.phi.data());
    state.counters["solver_s"] = result.estimate.time_seconds;
    state.counters["covariance_s"] = result.estimate.covariance_seconds;
    state.counters["preprocess_s"] = result.preprocessing_seconds;
    state.counters["physical_s"] = result.physical ? result.physical->time_seconds : 0.0;
    state.counters["relative_error"] = result.identification_stacked.relative_error;
  }
}

}  // namespace

BENCHMARK(BM_chain_mrac_ur5_10s)->Name("chain_mrac_6joint_10s")->ArgName("physical")->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_chain_identify_1e5)->Name("chain_identify_6joint_1e5")->Unit(benchmark::kMillisecond)->Iterations(1);
