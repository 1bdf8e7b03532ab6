// The sine and cosine of one angle, as the two-link model takes them (std::sin and std::cos of
// the same argument, which GCC fuses into one call of glibc's sincos): the largest single cost of
// a sampled run (docs/runtime.md, "Not done yet"). Once with independent calls, once with each
// call's angle made from the last result, as RK4's stages make theirs.
// Run: build/release/bench/mrac_bench --benchmark_filter=libm
#include <benchmark/benchmark.h>

#include <cmath>

namespace {

void libm_sincos_independent(benchmark::State& state) {
  double x = 0.1, sum = 0;
  for (auto _ : state) {
    sum += std::sin(x) + std::cos(x);
    x += 1e-7;
    benchmark::DoNotOptimize(sum);
  }
}

void libm_sincos_dependent(benchmark::State& state) {
  double x = 0.1;
  for (auto _ : state) {
    x = 0.5 + 0.1 * std::sin(x) * std::cos(x);
    benchmark::DoNotOptimize(x);
  }
}

}  // namespace

BENCHMARK(libm_sincos_independent);
BENCHMARK(libm_sincos_dependent);
