// The sine and cosine of one angle, as the two-link model took them until stop 27 (std::sin and
// std::cos of the same argument, which GCC fuses into one call of glibc's sincos): then the
// largest single cost of a sampled run (docs/runtime.md, "Speed"). Once with independent calls, once with each
// call's angle made from the last result, as RK4's stages make theirs.
// Then two angles at a time, as the arm's stages need them: glibc's scalar calls against its
// vector functions (libmvec, two lanes), which could serve both angles in one call each.
// Then two creeping angles, glibc against AnchoredSinCos.
// Run: build/release/bench/mrac_bench --benchmark_filter='libm|anchored'
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>

#include "common/anchored_sincos.h"
#if defined(MRAC_BENCH_LIBMVEC)
#include <emmintrin.h>
// glibc's two-lane SSE sine and cosine (the vector ABI's names; declared by no header).
extern "C" __m128d _ZGVbN2v_sin(__m128d);
extern "C" __m128d _ZGVbN2v_cos(__m128d);
#endif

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

// Each step's two angles made from the last step's sines and cosines.
void libm_two_angles_dependent(benchmark::State& state) {
  double a = 0.1, b = 0.2;
  for (auto _ : state) {
    const double s1 = std::sin(a), c1 = std::cos(a), s2 = std::sin(b), c2 = std::cos(b);
    a = 0.5 + 0.1 * s1 * c2;
    b = 0.3 + 0.1 * s2 * c1;
    benchmark::DoNotOptimize(a);
    benchmark::DoNotOptimize(b);
  }
}

#if defined(MRAC_BENCH_LIBMVEC)
// The same recurrence with both angles in one call of the vector sine and one of the cosine.
void libm_two_angles_dependent_libmvec(benchmark::State& state) {
  __m128d x = _mm_set_pd(0.2, 0.1);  // lanes: a, b
  const __m128d offset = _mm_set_pd(0.3, 0.5), scale = _mm_set1_pd(0.1);
  for (auto _ : state) {
    const __m128d s = _ZGVbN2v_sin(x), c = _ZGVbN2v_cos(x);
    x = _mm_add_pd(offset, _mm_mul_pd(scale, _mm_mul_pd(s, _mm_shuffle_pd(c, c, 1))));
    benchmark::DoNotOptimize(x);
  }
}

// How far the vector sine is from the scalar one, in units in the last place, over [-4, 4] rad
// (counters: the largest distance and the fraction of arguments where the bits differ).
void libm_libmvec_sine_ulps(benchmark::State& state) {
  double worst = 0, differ = 0;
  const int n = 100000;
  for (auto _ : state) {
    worst = 0;
    differ = 0;
    for (int i = 0; i < n; ++i) {
      const double x = -4 + 8.0 * i / n, scalar = std::sin(x);
      double lanes[2];
      _mm_storeu_pd(lanes, _ZGVbN2v_sin(_mm_set1_pd(x)));
      if (lanes[0] == scalar) continue;
      differ += 1;
      worst = std::max(worst, std::abs(lanes[0] - scalar) / std::abs(std::nextafter(scalar, 2.0 * scalar) - scalar));
    }
  }
  state.counters["max_ulp"] = worst;
  state.counters["differ"] = differ / n;
}
#endif

// Two angles that creep, as a joint's do from one RK4 stage to the next (steps below 1e-3
// rad), each step's made from the last step's values: glibc's calls against AnchoredSinCos
// (src/common/anchored_sincos.h), which calls glibc only when an angle changes anchor.
template <class SinCos2>
void two_angles_creeping(benchmark::State& state, SinCos2 sincos2) {
  double a = 0.1, b = 0.2;
  for (auto _ : state) {
    double s1, c1, s2, c2;
    sincos2(1 + a, 1.3 + b, s1, c1, s2, c2);  // the paper's arm's angles are of order 1 rad
    a += 2e-3 * s2 * c1;  // a map under which a and b stay within [-2.9, 0.6] rad: no drift to
    b -= 2e-3 * s1 * c2;  // the large arguments where glibc is slower
    benchmark::DoNotOptimize(a);
    benchmark::DoNotOptimize(b);
  }
}

void libm_two_angles_creeping(benchmark::State& state) {
  two_angles_creeping(state, [](double a, double b, double& s1, double& c1, double& s2, double& c2) {
    s1 = std::sin(a);
    c1 = std::cos(a);
    s2 = std::sin(b);
    c2 = std::cos(b);
  });
}

void anchored_two_angles_creeping(benchmark::State& state) {
  mrac::AnchoredSinCos f1, f2;
  two_angles_creeping(state, [&](double a, double b, double& s1, double& c1, double& s2, double& c2) {
    f1.at(a, s1, c1);
    f2.at(b, s2, c2);
  });
}

}  // namespace

BENCHMARK(libm_sincos_independent);
BENCHMARK(libm_sincos_dependent);
BENCHMARK(libm_two_angles_dependent);
BENCHMARK(libm_two_angles_creeping);
BENCHMARK(anchored_two_angles_creeping);
#if defined(MRAC_BENCH_LIBMVEC)
BENCHMARK(libm_two_angles_dependent_libmvec);
BENCHMARK(libm_libmvec_sine_ulps)->Iterations(1);
#endif
