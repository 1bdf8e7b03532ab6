// The right-hand side and the output path allocate nothing: the number of heap allocations of
// a simulation must not grow with its length. The counters below replace, for this test binary,
// every form of the global operator new and, on glibc without AddressSanitizer, malloc and its relatives too
// (forwarding to glibc's own __libc_* functions): Eigen's dynamic-size matrices allocate with
// malloc, not with operator new, so counting operator new alone would miss them. They only count.
#include <gtest/gtest.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <new>

#include "config/design.h"
#include "sim/simulator.h"
#include "test_util.h"

namespace {
std::atomic<long> g_allocations{0};  // constant-initialized: safe in a malloc called before main
}

#if defined(__SANITIZE_ADDRESS__)
#define MRAC_TEST_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define MRAC_TEST_UNDER_ASAN 1
#endif
#endif

// AddressSanitizer brings its own malloc: there only operator new is counted.
#if defined(__GLIBC__) && !defined(MRAC_TEST_UNDER_ASAN)
#define MRAC_TEST_COUNTS_MALLOC 1
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
void* malloc(std::size_t size) noexcept {
  ++g_allocations;
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) noexcept {
  ++g_allocations;
  return __libc_calloc(count, size);
}
void* realloc(void* p, std::size_t size) noexcept {
  ++g_allocations;
  return __libc_realloc(p, size);
}
void free(void* p) noexcept { __libc_free(p); }
void* aligned_alloc(std::size_t alignment, std::size_t size) noexcept {
  ++g_allocations;
  return __libc_memalign(alignment, size);
}
void* memalign(std::size_t alignment, std::size_t size) noexcept {
  ++g_allocations;
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) noexcept {
  ++g_allocations;
  void* p = __libc_memalign(alignment, size);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
}
#endif

void* operator new(std::size_t size) {
#if !defined(MRAC_TEST_COUNTS_MALLOC)
  ++g_allocations;  // else the malloc below counts it
#endif
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
// The other forms, so that each one is counted and every pair meets: under AddressSanitizer, whose
// runtime defines all of them, a nothrow new left to it (std::inplace_merge's temporary buffer)
// would be freed by the operator delete above (alloc-dealloc-mismatch).
void* operator new[](std::size_t size) { return ::operator new(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return ::operator new(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t size, const std::nothrow_t& tag) noexcept { return ::operator new(size, tag); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }

namespace mrac {
namespace {

// The counter sees what the tests below must rule out: an allocation by operator new in each of
// its forms (a temporary buffer of the standard library takes the nothrow one), and (where malloc
// is counted) one by an Eigen dynamic-size vector. Without this, a counter that missed them would
// pass every test here.
TEST(SimAllocation, TheCounterSeesOperatorNewAndEigensMalloc) {
  long before = g_allocations.load();
  auto* boxed = new double(1.0);
  EXPECT_GT(g_allocations.load(), before);
  delete boxed;
  before = g_allocations.load();
  auto* array = new double[4]();
  EXPECT_GT(g_allocations.load(), before);
  delete[] array;
  before = g_allocations.load();
  auto* quiet = new (std::nothrow) double(2.0);
  EXPECT_GT(g_allocations.load(), before);
  delete quiet;
  before = g_allocations.load();
  auto* quiet_array = new (std::nothrow) double[4]();
  EXPECT_GT(g_allocations.load(), before);
  delete[] quiet_array;
#if defined(MRAC_TEST_COUNTS_MALLOC)
  before = g_allocations.load();
  Eigen::VectorXd v(100);
  v.setOnes();
  EXPECT_GT(g_allocations.load(), before) << v.sum();
#else
  GTEST_SKIP() << "AddressSanitizer's malloc: only operator new is counted in this build";
#endif
}

long allocations_for(double duration, const std::string& file) {
  Design d = load_design(testing::source_path("data/paper/" + file));
  d.scenario.duration = duration;
  d.scenario.output_interval = 0.01;
  const long before = g_allocations.load();
  const SimulationResult r = simulate(d);
  EXPECT_FALSE(r.diverged);
  EXPECT_GT(r.rhs_evaluations, 1000);
  return g_allocations.load() - before;
}

TEST(SimAllocation, CountDoesNotGrowWithTheNumberOfSteps) {
  for (const char* file : {"mrac.json", "hajjir_schwartz.json"}) {
    const long short_run = allocations_for(2.0, file), long_run = allocations_for(10.0, file);
    // Set-up allocates (model, controller, synthesis, stepper buffers); the thousands of
    // right-hand-side calls and 800 extra output rows of the longer run must add nothing.
    EXPECT_EQ(long_run, short_run) << file;
  }
}

}  // namespace
}  // namespace mrac

namespace mrac {
namespace {

TEST(SimAllocation, SampledRunsDoNotAllocatePerSample) {
  auto count = [](double duration) {
    Design d = load_design(testing::source_path("data/paper/mrac.json"));
    d.scenario.duration = duration;
    d.scenario.output_interval = 0.01;
    d.scenario.sampling_period = 1e-3;
    const long before = g_allocations.load();
    simulate(d);
    return g_allocations.load() - before;
  };
  // 2000 vs 4000 segments: any per-segment allocation would show as a difference of thousands.
  EXPECT_EQ(count(4.0), count(2.0));
}

}  // namespace
}  // namespace mrac

namespace mrac {
namespace {

TEST(SimAllocation, ChainRunsDoNotAllocatePerStep) {
  // The 7-joint URDF arm: RNEA, CRBA, the Coriolis matrix and the regressor run in the workspace
  // built with the model, for the plant and for both controllers that use them.
  for (const char* type : {"mrac", "computed_torque"}) {
    auto count = [&](double duration) {
      Design d = load_design(testing::source_path("data/examples/arms/iiwa7_mrac.json"));
      if (std::string(type) == "computed_torque") {
        d.controller.type = type;
        d.controller.computed_torque.KP = Eigen::VectorXd::Constant(7, 100);
        d.controller.computed_torque.KD = Eigen::VectorXd::Constant(7, 20);
      }
      d.scenario.duration = duration;
      const long before = g_allocations.load();
      const SimulationResult r = simulate(d);
      EXPECT_FALSE(r.diverged) << type;
      return g_allocations.load() - before;
    };
    EXPECT_EQ(count(0.4), count(0.2)) << type;
  }
}

}  // namespace
}  // namespace mrac

namespace mrac {
namespace {

TEST(SimAllocation, PhysicalProjectionDoesNotAllocatePerStep) {
  // The paper's run on the paper's arm as a URDF chain, where the physically consistent
  // projection acts from the first second (tests/control/physical_projection_test.cpp), with the
  // continuous and the discrete-time MRAC.
  for (const bool discrete : {false, true}) {
    auto run = [&](double duration, bool physical, long* allocations) {
      const Design d = parse_design(testing::paper_run_on_chain(physical, discrete, duration), "paper_on_chain.json");
      const long before = g_allocations.load();
      const SimulationResult r = simulate(d);
      if (allocations) *allocations = g_allocations.load() - before;
      return r.final_theta_hat;
    };
    long short_run = 0, long_run = 0;
    run(2.0, true, &short_run);
    const Eigen::VectorXd kept = run(4.0, true, &long_run), free = run(4.0, false, nullptr);
    EXPECT_GT((kept - free).norm(), 1e-3) << "the projection must act in the counted run";
    EXPECT_EQ(long_run, short_run) << (discrete ? "discrete" : "continuous");
  }
}

TEST(SimAllocation, DiscreteBaselineDoesNotAllocatePerSample) {
  // The Hajjir-Schwartz baseline as a discrete-time program (ZOH, 1 kHz): 2000 against 4000 samples.
  auto count = [&](double duration) {
    Design d = load_design(testing::source_path("data/paper/hajjir_schwartz.json"));
    d.scenario.duration = duration;
    d.scenario.output_interval = 0.01;
    d.scenario.sampling_period = 1e-3;
    d.scenario.discretization = Discretization::zoh;
    const long before = g_allocations.load();
    simulate(d);
    return g_allocations.load() - before;
  };
  EXPECT_EQ(count(4.0), count(2.0));
}

TEST(SimAllocation, DiscreteControllerDoesNotAllocatePerSample) {
  // The discrete-time MRAC (update once per sample, with the saturation remedy that solves with
  // D_hat) on issue 13's case: 2000 against 4000 samples.
  for (const char* remedy : {"computed", "applied"}) {
    auto count = [&](double duration) {
      Design d = load_design(testing::source_path("data/examples/saturation/arm_4kg_step.json"));
      d.scenario.duration = duration;
      d.scenario.payload_time = -1;
      d.scenario.output_interval = 0.01;
      d.scenario.discretization = Discretization::zoh;
      d.controller.mrac.saturation = std::string(remedy) == "applied" ? SaturationAdaptation::applied
                                                                        : SaturationAdaptation::computed;
      const long before = g_allocations.load();
      simulate(d);
      return g_allocations.load() - before;
    };
    EXPECT_EQ(count(4.0), count(2.0)) << remedy;
  }
}

}  // namespace
}  // namespace mrac

#include "export/export_command.h"
#include "runtime/runtime.h"

namespace mrac {
namespace {

TEST(RuntimeAllocation, StepAllocatesNothing) {
  // After construction the runtime's step() allocates nothing (its scratch is sized once), with
  // the saturation remedy that solves with D_hat.
  Design d = load_design(testing::source_path("data/examples/saturation/arm_4kg_step_applied.json"));
  d.scenario.discretization = Discretization::zoh;
  MracRuntime runtime(runtime_parameters(d));
  const double r[2] = {0.5, 0};
  double u[2];
  const long before = g_allocations.load();
  for (int k = 0; k < 5000; ++k) {
    const double q[2] = {0.5 * (1 - std::exp(-0.001 * k)), 0.01 * std::sin(0.01 * k)};
    runtime.step(q, r, u);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(std::abs(u[0]) > 0);
}

TEST(RuntimeAllocation, AChainsStepAllocatesNothingWhileItsEstimateIsProjected) {
  // The paper's run on the paper's arm as a URDF chain, discrete at 1 kHz, where the physically
  // consistent projection acts (tests/control/physical_projection_test.cpp): the runtime driven
  // by that run's measurements, counted from the first step to the last.
  Design d = parse_design(testing::paper_run_on_chain(true, false, 4.0), "paper_on_chain.json");
  d.scenario.sampling_period = 1e-3;
  d.scenario.output_interval = 1e-3;
  d.scenario.discretization = Discretization::zoh;
  std::vector<std::vector<double>> rows;
  simulate(d, [&](const std::vector<double>& row) { rows.push_back(row); });
  MracRuntime runtime(runtime_parameters(d));
  ASSERT_EQ(runtime.dof(), 2);
  double u[2], sum = 0;
  const long before = g_allocations.load();
  for (const std::vector<double>& row : rows) {
    runtime.step(&row[3], &row[1], u);  // columns t, r1, r2, q1, q2, ...
    sum += runtime.theta_hat()[0];
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(std::isfinite(sum));
}

}  // namespace
}  // namespace mrac
