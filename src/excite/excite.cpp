#include "excite/excite.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <random>

#include "common/error.h"
#include "config/design.h"
#include "identify/log_data.h"

namespace mrac::excite {

namespace {

// z from a point of the unit box: each joint's free coefficients span +-qdot_max, so that any
// single coefficient can reach the velocity limit and larger ones are scaled back to it.
Eigen::VectorXd box_to_z(const ExcitationProblem& p, const std::vector<double>& u) {
  const int F = p.series().free_variables();
  Eigen::VectorXd z(p.dimension());
  for (int i = 0; i < p.dimension(); ++i) z[i] = p.spec().limits.qdot[i / F] * (2 * u[static_cast<std::size_t>(i)] - 1);
  return z;
}

Eigen::VectorXd times_of_period(const ExciteSpec& s) {
  const auto rows = static_cast<Eigen::Index>(std::llround(s.sample_rate * s.period));
  Eigen::VectorXd t(rows);
  for (Eigen::Index i = 0; i < rows; ++i) t[i] = static_cast<double>(i) / s.sample_rate;
  return t;
}

RandomBaseline random_baseline(const ExcitationProblem& p, ExcitationWorkspace& ws, std::mt19937_64& rng) {
  RandomBaseline b;
  b.candidates = std::max(1, p.spec().random_candidates);  // at least one: the optimizer's start
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<double> conditions;
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < b.candidates; ++k) {
    std::vector<double> u(static_cast<std::size_t>(p.dimension()));
    for (double& x : u) x = uniform(rng);
    Eigen::MatrixXd C = p.kinematic_scaled(p.coefficients(box_to_z(p, u)), p.grid());
    CandidateValue v = p.evaluate_coefficients(C, ws);
    if (!v.feasible) {
      C = p.finalize(C, p.grid());
      v = p.evaluate_coefficients(C, ws);
    }
    conditions.push_back(v.condition_number);
    if (v.objective < best) {
      best = v.objective;
      b.best_criterion = v.criterion;
      b.best_coefficients = C;
    }
  }
  std::sort(conditions.begin(), conditions.end());  // never NaN: inf when singular
  b.best_condition = conditions.front();
  b.median_condition = conditions[conditions.size() / 2];
  return b;
}

// The box point whose z gives these coefficients (the null-space basis is orthonormal), clamped.
std::vector<double> z_to_box(const ExcitationProblem& p, const Eigen::MatrixXd& C) {
  const int F = p.series().free_variables();
  std::vector<double> u(static_cast<std::size_t>(p.dimension()));
  for (int j = 0; j < p.joints(); ++j) {
    const Eigen::VectorXd z = p.series().null_basis().transpose() * C.col(j);
    for (int i = 0; i < F; ++i)
      u[static_cast<std::size_t>(j * F + i)] = std::clamp(0.5 * (z[i] / p.spec().limits.qdot[j] + 1), 0.0, 1.0);
  }
  return u;
}

void evaluate_logs(const Design& design, const identify::IdentifySpec& identify, const ExcitationProblem& p,
                   ExcitationResult& result) {
  const int n = p.joints();
  for (const identify::LogSpec& spec : identify.logs) {
    if (!std::filesystem::exists(spec.file)) {
      result.notes.push_back("identify log " + spec.file + " (" + spec.json_path + ") does not exist yet: not compared");
      continue;
    }
    identify::ProcessedLog log;
    try {
      log = identify::load_log(spec, identify.preprocess, n, std::max(10, p.parameters()));
    } catch (const InputError& e) {
      throw InputError(e.where(), e.rule() + " (log of " + design.source + ": " + spec.json_path + ")");
    }
    LogEvaluation ev;
    ev.name = log.name;
    ev.file = spec.file;
    ev.trajectory.t = log.t.array() - log.t[0];
    ev.trajectory.q = log.q;
    ev.trajectory.qd = log.qd;
    ev.trajectory.qdd = log.qdd;
    ev.torque = log.tau;
    ev.information = p.information(ev.trajectory, static_cast<double>(log.t.size()));
    if (!std::isfinite(ev.information.condition_number))
      result.notes.push_back("log " + log.name + " (" + spec.file + "): its regressor is singular, so it identifies "
                             "none of the parameters on its own (it holds still, or moves too little)");
    ev.reached = p.limits(ev.trajectory, ev.torque);
    result.logs.push_back(std::move(ev));
  }
}

}  // namespace

ExcitationResult design_excitation(const Design& design, const ExciteSpec& spec, const identify::IdentifySpec& identify,
                                   const ExciteProgress& progress) {
  return design_excitation(ExcitationProblem(design, spec, identify), progress);
}

ExcitationResult design_excitation(const ExcitationProblem& problem, const ExciteProgress& progress) {
  const Design& design = problem.design();
  const ExciteSpec& spec = problem.spec();
  const identify::IdentifySpec& identify = problem.identify_spec();
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  ExcitationWorkspace ws(problem);
  ExcitationResult result;
  if (spec.limits.torque_source == "none")
    result.notes.push_back("no torque limits (excite.limits.torque or scenario.torque_limit): torque not constrained");
  evaluate_logs(design, identify, problem, result);

  std::mt19937_64 rng(spec.seed);
  result.random = random_baseline(problem, ws, rng);
  if (progress) progress("random", result.random.candidates, result.random.best_criterion, elapsed());

  OptimizationProblem op;
  op.dimension = problem.dimension();
  op.start = z_to_box(problem, result.random.best_coefficients);
  op.objective = [&](const std::vector<double>& u, double*) { return problem.evaluate(box_to_z(problem, u), ws).objective; };
  ProgressFn report;
  if (progress)
    report = [&](const HistoryEntry& h, double) {
      if (h.evaluation % 100 == 0) progress(h.stage, h.evaluation, h.best_cost, elapsed());
    };
  result.optimization = optimize(op, spec.global, spec.local, spec.seed, report);
  // Restarts of the local stage from its own result: a fresh simplex (a tenth of each range)
  // leaves the small steps a converged SBPLX ends with, which in 100+ dimensions often stops on
  // a ridge of the max/min eigenvalue ratio rather than at a minimum.
  for (int k = 0; k < spec.local_restarts && !spec.local.algorithm.empty(); ++k) {
    op.start = result.optimization.best_u;
    StageSpec none;
    none.algorithm.clear();
    const OptimizationResult more = optimize(op, none, spec.local, spec.seed + 2 + static_cast<unsigned>(k), report);
    OptimizationResult& r = result.optimization;
    for (auto st : more.stages) {
      st.stage = "local restart " + std::to_string(k + 1);
      r.stages.push_back(st);
    }
    for (auto h : more.history) {
      h.evaluation += r.evaluations;
      r.history.push_back(h);
    }
    r.evaluations += more.evaluations;
    if (more.best_cost < r.best_cost) {
      r.best_cost = more.best_cost;
      r.best_u = more.best_u;
    }
  }

  const Eigen::VectorXd period_times = times_of_period(spec);
  const Eigen::MatrixXd best = problem.coefficients(box_to_z(problem, result.optimization.best_u));
  // The random start stays the answer if the optimizer found nothing better (objective-wise).
  const CandidateValue best_value = problem.evaluate_coefficients(best, ws);
  const CandidateValue start_value = problem.evaluate_coefficients(result.random.best_coefficients, ws);
  const Eigen::MatrixXd& chosen = best_value.objective <= start_value.objective ? best : result.random.best_coefficients;
  result.coefficients = problem.finalize(chosen, period_times);
  result.designed_value = problem.evaluate_coefficients(result.coefficients, ws);

  const double samples = spec.sample_rate * spec.period * spec.periods;
  result.designed = problem.information(sample(problem.series(), spec.q0, result.coefficients, period_times), samples);
  result.viscous_std_floor = problem.viscous_std_floor(samples);
  const Eigen::MatrixXd start_final = problem.finalize(result.random.best_coefficients, period_times);
  result.start = problem.information(sample(problem.series(), spec.q0, start_final, period_times), samples);

  const auto rows = static_cast<Eigen::Index>(std::llround(samples)) + 1;  // ends at t = periods x period, at rest
  Eigen::VectorXd all(rows);
  for (Eigen::Index i = 0; i < rows; ++i) all[i] = static_cast<double>(i) / spec.sample_rate;
  result.trajectory = sample(problem.series(), spec.q0, result.coefficients, all);
  result.torque = problem.torque(result.trajectory);
  result.limits = problem.limits(result.trajectory, result.torque);
  result.seconds = elapsed();
  return result;
}

}  // namespace mrac::excite
