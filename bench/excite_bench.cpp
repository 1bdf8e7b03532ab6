// One evaluation of mrac excite's objective (criterion and torque limits on the optimization
// grid), on the shipped designs: the 7-joint arm (10 harmonics, 2000 grid points, 126 free
// coefficients, torque scaling on) and the real two-link arm.
// Run: build/release/bench/mrac_bench --benchmark_filter=excite
// Each iteration evaluates the next of 16 random candidates; threads: 1 or 2 (arg).
#include <benchmark/benchmark.h>

#include <random>
#include <string>
#include <vector>

#include "config/design.h"
#include "excite/excitation_problem.h"

namespace {

void evaluate(benchmark::State& state, const std::string& file, bool torque_scaling) {
  const mrac::Design design = mrac::load_design(std::string(MRAC_SOURCE_DIR) + file);
  mrac::excite::ExciteSpec spec = mrac::excite::read_excite_spec(design);
  spec.threads = static_cast<int>(state.range(0));
  spec.torque_scaling = torque_scaling;
  const mrac::identify::IdentifySpec id = mrac::identify::read_identify_spec(design, false);
  const mrac::excite::ExcitationProblem problem(design, spec, id);
  mrac::excite::ExcitationWorkspace ws(problem);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Eigen::VectorXd> candidates;
  for (int k = 0; k < 16; ++k) {
    Eigen::VectorXd z(problem.dimension());
    for (auto& x : z) x = u(rng);
    candidates.push_back(z);
  }
  std::size_t k = 0;
  double sink = 0;
  for (auto _ : state) {
    sink += problem.evaluate(candidates[k++ % candidates.size()], ws).objective;
    benchmark::DoNotOptimize(sink);
  }
  state.counters["grid_points"] = static_cast<double>(problem.grid().size());
  state.counters["variables"] = problem.dimension();
  state.counters["parameters"] = problem.parameters();
}

void excite_iiwa7(benchmark::State& s) { evaluate(s, "/data/examples/excitation/excite_iiwa7.json", true); }
void excite_iiwa7_penalty(benchmark::State& s) { evaluate(s, "/data/examples/excitation/excite_iiwa7.json", false); }
void excite_double_pendulum(benchmark::State& s) {
  evaluate(s, "/data/examples/excitation/excite_double_pendulum.json", true);
}

}  // namespace

BENCHMARK(excite_iiwa7)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(excite_iiwa7_penalty)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(excite_double_pendulum)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
