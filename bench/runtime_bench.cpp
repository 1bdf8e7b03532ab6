// One step() of the embeddable runtime: the paper's MRAC (data/paper/mrac.json at 1 kHz, ZOH)
// and issue 13's arm with the saturation remedy, which solves with D_hat while saturated; serial
// chains against an open-loop ramp and in a design's own closed loop; then the worst step of a
// run, which the mean hides.
// Run: build/release/bench/mrac_bench --benchmark_filter=runtime
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <vector>

#include "config/design.h"
#include "export/export_command.h"
#include "runtime/runtime.h"
#include "sim/simulator.h"

namespace {

// A chain's physically consistent projection over the timed steps: its rounds and QP solves per
// step, and the steps that fell back to bisection (the runtime's counters; none for the two-link
// arm).
void count_projection(benchmark::State& state, const mrac::MracRuntime& runtime) {
  const mrac::ProjectionWork w = runtime.projection_work();
  if (w.projections == 0) return;
  const double steps = static_cast<double>(state.iterations());
  state.counters["rounds_per_step"] = static_cast<double>(w.rounds) / steps;
  state.counters["qp_solves_per_step"] = static_cast<double>(w.solves) / steps;
  state.counters["fallbacks"] = static_cast<double>(w.fallbacks);
}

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
  count_projection(state, runtime);
}

void runtime_step_paper_mrac(benchmark::State& state) { step(state, "paper/mrac.json"); }
void runtime_step_saturated_applied(benchmark::State& state) {
  step(state, "examples/saturation/arm_4kg_step_applied.json");
}
// Serial chains (48 base parameters for the 7-joint arm, 40 for the 6-joint one), estimates kept
// physically consistent (the default). 5000 steps, 5 s of the trajectory, always: the
// projection's work depends on where the estimate is, so the mean over a number of steps the
// library chooses would depend on the machine's speed.
void runtime_step_chain_7joint(benchmark::State& state) { step(state, "examples/arms/iiwa7_mrac.json"); }
void runtime_step_chain_6joint(benchmark::State& state) { step(state, "examples/arms/ur5_mrac.json"); }

// In the design's own closed loop, as on the robot: the measurements of its 10 s scenario
// simulated at 1 kHz (ZOH; `mrac simulate` in sampled mode) fed to the runtime, one step per
// iteration over the whole run. In the open-loop steps above nothing converges and the estimate
// is pushed against its bounds harder at every sample.
void closed_loop_step(benchmark::State& state, const char* file) {
  mrac::Design d = mrac::load_design(std::string(MRAC_SOURCE_DIR) + "/data/" + file);
  d.scenario.sampling_period = 1e-3;
  d.scenario.output_interval = 1e-3;
  d.scenario.discretization = mrac::Discretization::zoh;
  std::vector<std::vector<double>> rows;
  if (mrac::simulate(d, [&](const std::vector<double>& row) { rows.push_back(row); }).diverged || rows.size() < 2) {
    state.SkipWithError("the scenario diverged");
    return;
  }
  mrac::MracRuntime runtime(mrac::runtime_parameters(d));
  const auto n = static_cast<std::size_t>(runtime.dof());
  std::vector<double> u(n);
  std::size_t k = 0;
  for (auto _ : state) {  // row k: t, r, q, ...; the run's last row has no step after it
    runtime.step(&rows[k][1 + n], &rows[k][1], u.data());
    benchmark::DoNotOptimize(u[0]);
    if (++k + 1 == rows.size()) k = 0, runtime.reset();
  }
  count_projection(state, runtime);
}
void runtime_step_chain_7joint_closed_loop(benchmark::State& state) {
  closed_loop_step(state, "examples/arms/iiwa7_mrac.json");
}

// The worst step, not the mean: 600 samples of a slow ramp of every joint, q = 0.3 (1 - e^{-k/200})
// rad with r = 0.3, each step timed in the thread's CPU time. With a chain's physically consistent
// estimate the projection's cutting-plane rounds vary per sample (docs/runtime.md, "The physical
// projection's worst step"); counters: the largest step [us] and the steps above 100 us.
void worst_step(benchmark::State& state, const char* file) {
  mrac::Design d = mrac::load_design(std::string(MRAC_SOURCE_DIR) + "/data/" + file);
  d.scenario.sampling_period = 1e-3;
  const mrac::RuntimeParameters parameters = mrac::runtime_parameters(d);
  double worst = 0, slow = 0;
  for (auto _ : state) {
    mrac::MracRuntime runtime(parameters);
    const auto n = static_cast<std::size_t>(runtime.dof());
    std::vector<double> q(n), r(n, 0.3), u(n);
    worst = 0, slow = 0;
    for (int k = 0; k < 600; ++k) {
      for (auto& x : q) x = 0.3 * (1 - std::exp(-0.005 * k));
      timespec a{}, b{};
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &a);
      runtime.step(q.data(), r.data(), u.data());
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &b);
      const double us = 1e6 * static_cast<double>(b.tv_sec - a.tv_sec) + 1e-3 * static_cast<double>(b.tv_nsec - a.tv_nsec);
      if (k > 0) worst = std::max(worst, us);  // the first step touches cold memory
      slow += us > 100;
    }
    benchmark::DoNotOptimize(u[0]);
  }
  state.counters["max_step_us"] = worst;
  state.counters["steps_over_100us"] = slow;
}
void runtime_worst_step_chain_6joint(benchmark::State& state) { worst_step(state, "examples/arms/ur5_mrac.json"); }
void runtime_worst_step_paper_mrac(benchmark::State& state) { worst_step(state, "paper/mrac.json"); }

}  // namespace

BENCHMARK(runtime_step_paper_mrac)->Unit(benchmark::kNanosecond);
BENCHMARK(runtime_step_saturated_applied)->Unit(benchmark::kNanosecond);
BENCHMARK(runtime_step_chain_6joint)->Unit(benchmark::kMicrosecond)->Iterations(5000);
BENCHMARK(runtime_step_chain_7joint)->Unit(benchmark::kMicrosecond)->Iterations(5000);
BENCHMARK(runtime_step_chain_7joint_closed_loop)->Unit(benchmark::kMicrosecond)->Iterations(10000);
BENCHMARK(runtime_worst_step_paper_mrac)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(runtime_worst_step_chain_6joint)->Unit(benchmark::kMillisecond)->Iterations(1);
