// Tuner cost evaluations on the paper's scenario set (data/paper/tune.json: 8 sampled, noisy
// 10 s scenarios per evaluation), on 1 thread and on all cores: evaluations per second and the
// parallel speed-up (compare the two lines' evaluations_per_second).
#include <benchmark/benchmark.h>

#include <thread>

#include "config/design.h"
#include "tune/tune_problem.h"

namespace {

void tune_evaluation(benchmark::State& state) {
  const mrac::Design design = mrac::load_design(std::string(MRAC_SOURCE_DIR) + "/data/paper/tune.json");
  const mrac::TuneProblem problem(design, mrac::parse_tune_spec(design.tune_json, design.source));
  const int threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    const mrac::Evaluation ev = problem.evaluate(problem.initial(), problem.spec().scenarios, threads);
    benchmark::DoNotOptimize(ev.cost);
  }
  state.counters["evaluations_per_second"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["threads"] = threads;
}

}  // namespace

BENCHMARK(tune_evaluation)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();
