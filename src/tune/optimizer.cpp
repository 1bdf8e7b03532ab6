#include "tune/optimizer.h"

#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <nlopt.hpp>
#include <stdexcept>

namespace mrac {

namespace {

// Constraint violations at or below this count as feasible (NLopt's own tolerance).
constexpr double kConstraintTolerance = 1e-9;

nlopt::algorithm algorithm_by_name(const std::string& name) {
  static const std::pair<const char*, nlopt::algorithm> table[] = {
      {"GN_DIRECT", nlopt::GN_DIRECT},       {"GN_DIRECT_L", nlopt::GN_DIRECT_L}, {"GN_CRS2_LM", nlopt::GN_CRS2_LM},
      {"GN_ISRES", nlopt::GN_ISRES},         {"GN_ESCH", nlopt::GN_ESCH},         {"GN_MLSL", nlopt::GN_MLSL},
      {"GN_MLSL_LDS", nlopt::GN_MLSL_LDS},    {"LN_BOBYQA", nlopt::LN_BOBYQA},     {"LN_SBPLX", nlopt::LN_SBPLX},
      {"LN_NELDERMEAD", nlopt::LN_NELDERMEAD}, {"LN_COBYLA", nlopt::LN_COBYLA},   {"LN_PRAXIS", nlopt::LN_PRAXIS}};
  for (const auto& [n, a] : table)
    if (name == n) return a;
  throw std::invalid_argument("unknown NLopt algorithm " + name);
}

std::string termination_name(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS: return "success";
    case nlopt::STOPVAL_REACHED: return "stopval_reached";
    case nlopt::FTOL_REACHED: return "ftol_reached";
    case nlopt::XTOL_REACHED: return "xtol_reached";
    case nlopt::MAXEVAL_REACHED: return "maxeval_reached";
    case nlopt::MAXTIME_REACHED: return "maxtime_reached";
    default: return "nlopt_code_" + std::to_string(static_cast<int>(r));
  }
}

struct Run {
  Run(const OptimizationProblem& p, const ProgressFn& f) : problem(p), progress(f) {}
  const OptimizationProblem& problem;
  const ProgressFn& progress;
  OptimizationResult result;
  std::string stage;
  std::exception_ptr error;
  nlopt::opt* current = nullptr;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  // Last evaluation, so that the objective and the constraint callbacks share one simulation.
  std::vector<double> last_u;
  double last_cost = 0;
  std::vector<double> last_constraints;
  double best_violation = std::numeric_limits<double>::infinity();

  void evaluate(const std::vector<double>& u) {
    if (u == last_u && !last_u.empty()) return;
    last_constraints.assign(static_cast<std::size_t>(problem.num_constraints), 0.0);
    last_cost = problem.objective(u, last_constraints.data());
    last_u = u;
    double violation = 0;
    for (double c : last_constraints) violation = std::max(violation, c);
    const bool feasible = violation <= kConstraintTolerance;
    ++result.evaluations;
    // Best: the cheapest feasible point; while none is feasible, the least violating one.
    const bool better = feasible ? (!result.feasible || result.best_u.empty() || last_cost < result.best_cost)
                                 : (!result.feasible || result.best_u.empty()) && violation < best_violation;
    if (result.best_u.empty() || better) {
      result.best_u = u;
      result.best_cost = last_cost;
      result.feasible = feasible;
      if (!feasible) best_violation = violation;
    }
    HistoryEntry h{result.evaluations, stage, last_cost, result.best_cost, feasible};
    result.history.push_back(h);
    if (progress)
      progress(h, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }

  template <typename F>
  void guarded(F&& f) {
    try {
      f();
    } catch (...) {
      error = std::current_exception();
      if (current) current->force_stop();
    }
  }
};

double objective_cb(unsigned n, const double* x, double*, void* data) {
  Run& run = *static_cast<Run*>(data);
  run.guarded([&] { run.evaluate(std::vector<double>(x, x + n)); });
  return run.error ? HUGE_VAL : run.last_cost;
}

void constraints_cb(unsigned m, double* out, unsigned n, const double* x, double*, void* data) {
  Run& run = *static_cast<Run*>(data);
  run.guarded([&] { run.evaluate(std::vector<double>(x, x + n)); });
  for (unsigned i = 0; i < m; ++i) out[i] = run.error ? HUGE_VAL : run.last_constraints[i];
}

void run_stage(Run& run, const std::string& stage, const StageSpec& spec, std::vector<double> x0, unsigned seed) {
  if (spec.algorithm.empty()) return;
  const unsigned n = static_cast<unsigned>(run.problem.dimension);
  nlopt::opt opt(algorithm_by_name(spec.algorithm), n);
  nlopt::srand(seed);  // NLopt's global generator: same seed, same sequence
  opt.set_lower_bounds(std::vector<double>(n, 0.0));
  opt.set_upper_bounds(std::vector<double>(n, 1.0));
  opt.set_min_objective(objective_cb, &run);
  if (run.problem.num_constraints > 0)
    opt.add_inequality_mconstraint(constraints_cb, &run,
                                   std::vector<double>(static_cast<std::size_t>(run.problem.num_constraints), kConstraintTolerance));
  opt.set_maxeval(spec.max_evaluations);
  if (spec.max_time > 0) opt.set_maxtime(spec.max_time);
  opt.set_xtol_rel(spec.xtol_rel);
  opt.set_ftol_rel(spec.ftol_rel);
  nlopt::opt local_opt;
  if (!spec.local_algorithm.empty()) {
    local_opt = nlopt::opt(algorithm_by_name(spec.local_algorithm), n);
    local_opt.set_xtol_rel(spec.xtol_rel);
    local_opt.set_ftol_rel(spec.ftol_rel);
    opt.set_local_optimizer(local_opt);
  }
  if (stage == "local") opt.set_initial_step(0.1);  // a tenth of each (normalized) range
  run.stage = stage;
  run.current = &opt;
  const int evals_before = run.result.evaluations;
  const auto t0 = std::chrono::steady_clock::now();
  StageResult sr{stage, spec.algorithm, "", 0, 0, 0};
  double value = 0;
  try {
    sr.termination = termination_name(opt.optimize(x0, value));
  } catch (const nlopt::roundoff_limited&) {
    sr.termination = "roundoff_limited";  // the best point so far is still valid
  } catch (const nlopt::forced_stop&) {
    if (!run.error) throw std::runtime_error("NLopt stage " + stage + " was stopped without a reason");
  } catch (const std::bad_alloc&) {
    throw std::runtime_error("NLopt ran out of memory in the " + stage + " stage");
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error("NLopt rejected the " + stage + " stage's settings: " + std::string(e.what()));
  } catch (const std::runtime_error& e) {
    if (!run.error) throw std::runtime_error("NLopt failed in the " + stage + " stage (" + spec.algorithm + "): " + e.what());
  }
  run.current = nullptr;
  if (run.error) std::rethrow_exception(run.error);
  sr.evaluations = run.result.evaluations - evals_before;
  sr.best_cost = run.result.best_cost;
  sr.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run.result.stages.push_back(sr);
}

}  // namespace

OptimizationResult optimize(const OptimizationProblem& problem, const StageSpec& global, const StageSpec& local,
                            unsigned seed, const ProgressFn& progress) {
  Run run(problem, progress);
  run.stage = "start";
  run.guarded([&] { run.evaluate(problem.start); });
  if (run.error) std::rethrow_exception(run.error);
  run.result.start_cost = run.last_cost;
  run_stage(run, "global", global, problem.start, seed);
  run_stage(run, "local", local, run.result.best_u, seed + 1);
  return run.result;
}

}  // namespace mrac
