// The paper's 10 s MRAC run (data/paper/mrac.json), without writing a log: the cost of one
// closed-loop simulation as the tuner sees it. Run: build/release/bench/mrac_bench
#include <benchmark/benchmark.h>

#include <optional>

#include "config/design.h"
#include "sim/simulator.h"

namespace {

void run(benchmark::State& state, const char* file, double rtol, double sampling_period = 0,
         std::optional<mrac::Discretization> discretization = std::nullopt, double rk4_dt = 0) {
  mrac::Design design = mrac::load_design(std::string(MRAC_SOURCE_DIR) + "/data/paper/" + file);
  design.scenario.rtol = rtol;
  if (rk4_dt > 0) {
    design.scenario.integrator = "rk4";
    design.scenario.dt = rk4_dt;
  }
  design.scenario.sampling_period = sampling_period;
  design.scenario.discretization = discretization;
  design.scenario.output_interval = 0.01;
  long rhs = 0;
  for (auto _ : state) {
    const mrac::SimulationResult r = mrac::simulate(design);
    rhs = r.rhs_evaluations;
    benchmark::DoNotOptimize(r.joints[0].max_abs_error);
  }
  state.counters["rhs_calls"] = static_cast<double>(rhs);
}

void paper_mrac_10s_rtol1e6(benchmark::State& state) { run(state, "mrac.json", 1e-6); }
void paper_hajjir_schwartz_10s_rtol1e6(benchmark::State& state) { run(state, "hajjir_schwartz.json", 1e-6); }
// Sampled at 1 kHz: the continuous controller integrated between samples (hybrid), against the
// discrete-time controller (one update per sample, only the plant integrated).
void paper_mrac_10s_1kHz_hybrid(benchmark::State& state) { run(state, "mrac.json", 1e-6, 1e-3); }
void paper_mrac_10s_1kHz_discrete_zoh(benchmark::State& state) {
  run(state, "mrac.json", 1e-6, 1e-3, mrac::Discretization::zoh);
}

// The same with one classic RK4 step per sample for the plant (scenario.integrator rk4, dt = T).
void paper_mrac_10s_1kHz_discrete_zoh_rk4(benchmark::State& state) {
  run(state, "mrac.json", 1e-6, 1e-3, mrac::Discretization::zoh, 1e-3);
}

}  // namespace

BENCHMARK(paper_mrac_10s_rtol1e6)->Unit(benchmark::kMillisecond);
BENCHMARK(paper_hajjir_schwartz_10s_rtol1e6)->Unit(benchmark::kMillisecond);
BENCHMARK(paper_mrac_10s_1kHz_hybrid)->Unit(benchmark::kMillisecond);
BENCHMARK(paper_mrac_10s_1kHz_discrete_zoh)->Unit(benchmark::kMillisecond);
BENCHMARK(paper_mrac_10s_1kHz_discrete_zoh_rk4)->Unit(benchmark::kMillisecond);
