// Minimization over the unit box [0, 1]^k in two stages (global, then local from the best point
// found) with NLopt. Generic: tune_command builds the objective from a TuneProblem; tests use
// analytic functions with known minima. NLopt stays inside optimizer.cpp.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "tune/tune_spec.h"

namespace mrac {

struct OptimizationProblem {
  int dimension = 0;
  std::vector<double> start;  // in [0, 1]^k
  int num_constraints = 0;
  // Cost at u; writes num_constraints values c_i(u) (feasible when all <= 0).
  std::function<double(const std::vector<double>& u, double* constraints)> objective;
};

struct StageResult {
  std::string stage;        // "global" or "local"
  std::string algorithm;
  std::string termination;  // "maxeval_reached", "xtol_reached", "ftol_reached", "maxtime_reached",
                            // "success", "stopval_reached", "roundoff_limited"
  int evaluations = 0;
  double best_cost = 0;
  double wall_time = 0;     // [s]
};

struct HistoryEntry {
  int evaluation;
  std::string stage;
  double cost, best_cost;
  bool feasible;
};

struct OptimizationResult {
  std::vector<double> best_u;
  double best_cost = 0;
  bool feasible = true;
  double start_cost = 0;
  int evaluations = 0;
  std::vector<StageResult> stages;
  std::vector<HistoryEntry> history;
};

// Called after every evaluation (for progress reports).
using ProgressFn = std::function<void(const HistoryEntry&, double elapsed_seconds)>;

// Runs the stages whose algorithm is non-empty. A budget reached is a result; an NLopt failure
// (invalid arguments, out of memory, generic failure) is thrown as std::runtime_error; an
// exception thrown by the objective is rethrown unchanged. Deterministic for a given seed
// unless a stage has a wall-time budget.
OptimizationResult optimize(const OptimizationProblem& problem, const StageSpec& global, const StageSpec& local,
                            unsigned seed, const ProgressFn& progress = {});

}  // namespace mrac
