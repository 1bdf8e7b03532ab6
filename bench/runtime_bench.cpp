// One step() of the embeddable runtime: the paper's MRAC (data/paper/mrac.json at 1 kHz, ZOH)
// and issue 13's arm with the saturation remedy, which solves with D_hat while saturated.
// Run: build/release/bench/mrac_bench --benchmark_filter=runtime
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "config/design.h"
#include "export/export_command.h"
#include "runtime/runtime.h"

namespace {

void step(benchmark::State& state, const char* file) {
  mrac::Design d = mrac::load_design(std::string(MRAC_SOURCE_DIR) + "/data/" + file);
  d.scenario.sampling_period = 1e-3;
  mrac::MracRuntime runtime(mrac::runtime_parameters(d));
  const auto n = static_cast<std::size_t>(runtime.dof());
  std::vector<double> q(n), r(n, 1.0), u(n);
  long k = 0;
  for (auto _ : state) {
    const double t = 1e-3 * static_cast<double>(k);
    for (std::size_t i = 0; i < n; ++i) q[i] = (i % 2 ? 0.1 * std::sin(t) : 1 - std::exp(-t)) / static_cast<double>(i + 1);
    runtime.step(q.data(), r.data(), u.data());
    benchmark::DoNotOptimize(u[0]);
    ++k;
  }
}

void runtime_step_paper_mrac(benchmark::State& state) { step(state, "paper/mrac.json"); }
void runtime_step_saturated_applied(benchmark::State& state) {
  step(state, "examples/saturation/arm_4kg_step_applied.json");
}
// Serial chains (48 base parameters for the 7-joint arm, 40 for the 6-joint one), estimates kept
// physically consistent (the default).
void runtime_step_chain_7joint(benchmark::State& state) { step(state, "examples/arms/iiwa7_mrac.json"); }
void runtime_step_chain_6joint(benchmark::State& state) { step(state, "examples/arms/ur5_mrac.json"); }

}  // namespace

BENCHMARK(runtime_step_paper_mrac)->Unit(benchmark::kNanosecond);
BENCHMARK(runtime_step_saturated_applied)->Unit(benchmark::kNanosecond);
BENCHMARK(runtime_step_chain_6joint)->Unit(benchmark::kMicrosecond);
BENCHMARK(runtime_step_chain_7joint)->Unit(benchmark::kMicrosecond);
