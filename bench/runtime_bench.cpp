// One step() of the embeddable runtime: the paper's MRAC (data/paper/mrac.json at 1 kHz, ZOH)
// and issue 13's arm with the saturation remedy, which solves with D_hat while saturated.
// Run: build/release/bench/mrac_bench --benchmark_filter=runtime
#include <benchmark/benchmark.h>

#include <cmath>

#include "config/design.h"
#include "export/export_command.h"
#include "runtime/runtime.h"

namespace {

void step(benchmark::State& state, const char* file) {
  mrac::Design d = mrac::load_design(std::string(MRAC_SOURCE_DIR) + "/data/" + file);
  d.scenario.sampling_period = 1e-3;
  mrac::MracRuntime runtime(mrac::runtime_parameters(d));
  const double r[2] = {1, 1};
  double u[2];
  long k = 0;
  for (auto _ : state) {
    const double q[2] = {1 - std::exp(-1e-3 * static_cast<double>(k)), 0.1 * std::sin(1e-3 * static_cast<double>(k))};
    runtime.step(q, r, u);
    benchmark::DoNotOptimize(u[0]);
    ++k;
  }
}

void runtime_step_paper_mrac(benchmark::State& state) { step(state, "paper/mrac.json"); }
void runtime_step_saturated_applied(benchmark::State& state) {
  step(state, "examples/saturation/arm_4kg_step_applied.json");
}

}  // namespace

BENCHMARK(runtime_step_paper_mrac)->Unit(benchmark::kNanosecond);
BENCHMARK(runtime_step_saturated_applied)->Unit(benchmark::kNanosecond);
