// The optimizer on analytic problems with known minima (no simulation involved).
#include "tune/optimizer.h"

#include <gtest/gtest.h>

#include <cmath>

namespace mrac {
namespace {

// BOBYQA converges quadratically on a quadratic; with xtol_rel 1e-8 the point is within 1e-6.
constexpr double kLocalTol = 1e-6;

StageSpec stage(const std::string& algorithm, int evals) {
  StageSpec s;
  s.algorithm = algorithm;
  s.max_evaluations = evals;
  s.xtol_rel = 1e-8;
  s.ftol_rel = 1e-12;
  return s;
}

TEST(TuneOptimizer, FindsTheMinimumOfAnIllScaledQuadratic) {
  OptimizationProblem p;
  p.dimension = 2;
  p.start = {0.9, 0.1};
  p.objective = [](const std::vector<double>& u, double*) {
    return (u[0] - 0.3) * (u[0] - 0.3) + 10 * (u[1] - 0.7) * (u[1] - 0.7);
  };
  const OptimizationResult r = optimize(p, stage("GN_DIRECT_L", 100), stage("LN_BOBYQA", 200), 1);
  EXPECT_NEAR(r.best_u[0], 0.3, kLocalTol);
  EXPECT_NEAR(r.best_u[1], 0.7, kLocalTol);
  EXPECT_NEAR(r.start_cost, 0.36 + 3.6, 1e-12);
  ASSERT_EQ(r.stages.size(), 2u);
  EXPECT_EQ(r.stages[0].termination, "maxeval_reached");  // DIRECT stops on its budget
  EXPECT_LE(r.stages[0].evaluations, 101);                // the budget is honoured
  EXPECT_EQ(r.evaluations, static_cast<int>(r.history.size()));
  for (std::size_t i = 1; i < r.history.size(); ++i) EXPECT_LE(r.history[i].best_cost, r.history[i - 1].best_cost);
}

TEST(TuneOptimizer, GlobalStageEscapesALocalMinimum) {
  // Two wells; the start sits in the shallow one at u = 0.2, the deep one is at u = 0.8.
  OptimizationProblem p;
  p.dimension = 1;
  p.start = {0.2};
  p.objective = [](const std::vector<double>& u, double*) {
    const double a = u[0] - 0.2, b = u[0] - 0.8;
    return std::min(a * a + 0.1, 2 * b * b);
  };
  const OptimizationResult local_only = optimize(p, stage("", 0), stage("LN_BOBYQA", 100), 1);
  EXPECT_NEAR(local_only.best_u[0], 0.2, 1e-3);
  const OptimizationResult both = optimize(p, stage("GN_DIRECT_L", 60), stage("LN_BOBYQA", 100), 1);
  EXPECT_NEAR(both.best_u[0], 0.8, kLocalTol * 100);
  EXPECT_LT(both.best_cost, 1e-8);
}

TEST(TuneOptimizer, HonoursInequalityConstraints) {
  // min (u0 - 0.8)^2 + (u1 - 0.8)^2 subject to u0 + u1 <= 1: optimum (0.5, 0.5) on the line.
  OptimizationProblem p;
  p.dimension = 2;
  p.start = {0.1, 0.1};
  p.num_constraints = 1;
  p.objective = [](const std::vector<double>& u, double* c) {
    c[0] = u[0] + u[1] - 1.0;
    return (u[0] - 0.8) * (u[0] - 0.8) + (u[1] - 0.8) * (u[1] - 0.8);
  };
  const OptimizationResult r = optimize(p, stage("", 0), stage("LN_COBYLA", 500), 1);
  EXPECT_TRUE(r.feasible);
  EXPECT_NEAR(r.best_u[0], 0.5, 1e-4);  // COBYLA's linear models: ~1e-5 at this budget
  EXPECT_NEAR(r.best_u[1], 0.5, 1e-4);
}

TEST(TuneOptimizer, SameSeedSameResult) {
  OptimizationProblem p;
  p.dimension = 3;
  p.start = {0.5, 0.5, 0.5};
  p.objective = [](const std::vector<double>& u, double*) {
    return std::sin(7 * u[0]) + std::cos(5 * u[1]) * u[2] + u[2] * u[2];
  };
  const auto a = optimize(p, stage("GN_CRS2_LM", 80), stage("LN_SBPLX", 40), 7);
  const auto b = optimize(p, stage("GN_CRS2_LM", 80), stage("LN_SBPLX", 40), 7);
  EXPECT_EQ(a.best_u, b.best_u);
  EXPECT_EQ(a.evaluations, b.evaluations);
}

TEST(TuneOptimizer, ObjectiveExceptionsPropagateUnchanged) {
  OptimizationProblem p;
  p.dimension = 1;
  p.start = {0.5};
  int calls = 0;
  p.objective = [&](const std::vector<double>&, double*) -> double {
    if (++calls == 3) throw std::logic_error("boom");
    return 1.0;
  };
  EXPECT_THROW(optimize(p, stage("GN_DIRECT_L", 20), stage("", 0), 1), std::logic_error);
}

}  // namespace
}  // namespace mrac
