#include "tune/tune_command.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>

#include "common/error.h"
#include "config/design.h"
#include "io/csv.h"
#include "io/output_dir.h"
#include "io/plot.h"
#include "sim/simulation_outputs.h"
#include "tune/optimizer.h"
#include "tune/tune_problem.h"

namespace mrac {

namespace {

using Json = nlohmann::json;

Json metrics_json(const Evaluation& ev) {
  Json out = Json::array();
  for (const auto& s : ev.scenarios) {
    Json joints = Json::array();
    for (const auto& j : s.result.joints)
      joints.push_back({{"max_abs_error", j.max_abs_error}, {"rms_error", j.rms_error}, {"ise", j.ise},
                        {"max_abs_torque", j.max_abs_torque}, {"rms_torque_rate", j.rms_torque_rate},
                        {"saturated_fraction", j.saturated_fraction}});
    out.push_back({{"name", s.name}, {"weight", s.weight}, {"cost", s.cost}, {"diverged", s.result.diverged},
                   {"joints", joints}});
  }
  return out;
}

// A tuned variable within this share of its search range (in the search's own scale, log or
// linear) from a bound counts as on it.
constexpr double kOnBoundShare = 0.01;

// The tuned design's scenarios whose joints sit at a torque limit much of the time: the cost
// then rates a saturated loop, and a lower cost may come from saturating differently.
template <class Flag>
void saturation_flags(const Evaluation& ev, const std::string& set, const Flag& flag) {
  for (const auto& s : ev.scenarios)
    for (std::size_t j = 0; j < s.result.joints.size(); ++j)
      if (s.result.joints[j].saturated_fraction > kSaturatedShareReported)
        flag("with the tuned design, joint " + std::to_string(j + 1) + " is at its torque limit " +
             std::to_string(static_cast<int>(std::lround(100 * s.result.joints[j].saturated_fraction))) +
             " % of " + set + " scenario \"" + s.name +
             "\": the cost rates a saturated loop (raise the limit, ask for less, or see "
             "controller.saturation_adaptation)");
}

// Every evaluation's cost (dots) and the best so far, a vertical line at the evaluation where
// the global stage ended (the local one starts after it); log scale when the costs span more
// than a decade (a divergence penalty is orders of magnitude above the rest).
PlotSpec cost_history_plot(const OptimizationResult& opt) {
  PlotSpec p{"cost_history", "", "evaluation", "cost",
             {{"cost_history.csv", "evaluation", "cost", "cost of the evaluation", 1},
              {"cost_history.csv", "evaluation", "best_cost", "best so far", 2}}};
  p.series[0].points = true;
  p.key = KeyPlacement::below;
  double lo = std::numeric_limits<double>::infinity(), hi = 0;
  int first[2] = {0, 0}, last[2] = {0, 0};  // global, local
  for (const HistoryEntry& h : opt.history) {
    lo = std::min({lo, h.cost, h.best_cost});
    hi = std::max({hi, h.cost, h.best_cost});
    for (int k = 0; k < 2; ++k)
      if (h.stage == (k ? "local" : "global")) {
        if (!first[k]) first[k] = h.evaluation;
        last[k] = h.evaluation;
      }
  }
  p.log_y = lo > 0 && hi > 30 * lo;
  p.title = "Tuning cost per evaluation: 1 the start";
  for (int k = 0; k < 2; ++k)
    for (const StageResult& s : opt.stages)
      if (s.stage == (k ? "local" : "global") && first[k])
        p.title += std::string(", ") + (k ? "local " : "global ") + s.algorithm + " " + std::to_string(first[k]) + "-" +
                   std::to_string(last[k]);
  if (p.log_y) p.title += " (log scale)";
  if (last[0] > 0) p.vlines.push_back({static_cast<double>(last[0]), "end of the global stage", 0, Dash::dashed});
  return p;
}

// The design's warnings first (as metrics.json's), then what its scenarios' patches add (which
// TuneProblem keeps apart from the design's own already).
Json report_warnings(const std::vector<std::string>& design, const std::vector<std::string>& scenarios) {
  std::vector<std::string> all = design;
  all.insert(all.end(), scenarios.begin(), scenarios.end());
  return all;
}

void write_error_log(const Design& d, const std::filesystem::path& file) {
  CsvWriter w(file.string(), log_columns(d));
  simulate(d, [&](const std::vector<double>& row) { w.row(row.data(), row.size()); });
  w.close();
}

}  // namespace

TuneSummary run_tune_command(const std::string& design_path, const std::string& out_dir, bool quiet) {
  const Design design = load_design(design_path);
  const TuneProblem problem(design, parse_tune_spec(design.tune_json, design.source));
  const TuneSpec& spec = problem.spec();
  const auto t0 = std::chrono::steady_clock::now();

  OptimizationProblem op;
  op.dimension = problem.dimension();
  op.start = problem.to_unit(problem.initial());
  op.num_constraints = static_cast<int>(spec.constraints.size());
  op.objective = [&](const std::vector<double>& u, double* c) {
    const Evaluation ev = problem.evaluate(problem.from_unit(u), spec.scenarios, spec.threads);
    for (std::size_t i = 0; i < ev.constraints.size(); ++i) c[i] = ev.constraints[i];
    return ev.cost;
  };
  double last_report = -1;
  auto progress = [&](const HistoryEntry& h, double elapsed) {
    if (quiet || (elapsed - last_report < 1.0 && h.cost > h.best_cost)) return;
    last_report = elapsed;
    std::fprintf(stderr, "tune [%s] evaluation %d  cost %.6g  best %.6g  %.1f s\n", h.stage.c_str(), h.evaluation,
                 h.cost, h.best_cost, elapsed);
  };
  const OptimizationResult opt = optimize(op, spec.global, spec.local, spec.seed, progress);
  const std::vector<double> x0 = problem.initial(), x1 = problem.from_unit(opt.best_u);
  const Evaluation before = problem.evaluate(x0, spec.scenarios, spec.threads);
  const Evaluation after = problem.evaluate(x1, spec.scenarios, spec.threads);
  const Evaluation held_before = problem.evaluate(x0, spec.held_out, spec.threads);
  const Evaluation held_after = problem.evaluate(x1, spec.held_out, spec.threads);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const std::vector<double> u1 = problem.to_unit(x1);
  Json flags = Json::array();
  const auto flag = [&](const std::string& text) {
    flags.push_back(text);
    warn("tune: " + text);
  };

  StagedDirectory dir(out_dir);
  const std::string tuned_text = problem.design_text(x1);
  std::ofstream(dir.file("tuned.json")) << tuned_text << "\n";
  std::ofstream(dir.file("config.json")) << design.effective_json << "\n";
  Json vars = Json::array();
  for (std::size_t i = 0; i < x1.size(); ++i) {
    const TuneVariable& v = spec.variables[i];
    const char* bound = u1[i] <= kOnBoundShare ? "lower" : u1[i] >= 1 - kOnBoundShare ? "upper" : nullptr;
    vars.push_back({{"name", v.name}, {"path", v.path}, {"lower", v.lower}, {"upper", v.upper}, {"log", v.log},
                    {"initial", x0[i]}, {"tuned", x1[i]}, {"on_bound", bound ? Json(bound) : Json(nullptr)}});
    if (bound)
      flag(v.name + " (" + v.path + ") ended on its " + bound + " bound (" +
           format_number(std::string(bound) == "lower" ? v.lower : v.upper) +
           "): the optimum may lie beyond it; widen the bound and tune again");
  }
  saturation_flags(after, "tuning", flag);
  saturation_flags(held_after, "held-out", flag);
  // A constraint the tuned design breaks, and a scenario it diverges in: the cost alone (a
  // penalty) hides both.
  for (std::size_t c = 0; c < spec.constraints.size() && c < after.constraints.size(); ++c)
    if (after.constraints[c] > 0)
      flag("the tuned design breaks constraint " + std::to_string(c) + " (" + spec.constraints[c].metric + " <= " +
           format_number(spec.constraints[c].max) + "): it reaches " +
           format_number(spec.constraints[c].max + after.constraints[c]) +
           " over the tuning scenarios; no design the search found meets it");
  for (const auto* ev : {&after, &held_after})
    for (const auto& sc : ev->scenarios)
      if (sc.result.diverged)
        flag("with the tuned design, " + std::string(ev == &after ? "tuning" : "held-out") + " scenario \"" + sc.name +
             "\" diverges at t = " + format_number(sc.result.diverged_at) + " s (" + sc.result.divergence_reason + ")");
  Json stages = Json::array();
  for (const auto& s : opt.stages)
    stages.push_back({{"stage", s.stage}, {"algorithm", s.algorithm}, {"termination", s.termination},
                      {"evaluations", s.evaluations}, {"best_cost", s.best_cost}, {"wall_time", s.wall_time}});
  Json report = {{"stages", stages},
                 {"evaluations", opt.evaluations},
                 {"wall_time", wall},
                 {"seed", spec.seed},
                 {"feasible", opt.feasible},
                 {"initial_cost", before.cost},
                 {"final_cost", after.cost},
                 {"held_out_initial_cost", held_before.cost},
                 {"held_out_final_cost", held_after.cost},
                 {"variables", vars},
                 {"flags", flags},
                 {"warnings", report_warnings(design.warnings, problem.scenario_warnings())},
                 {"tuning_scenarios", {{"before", metrics_json(before)}, {"after", metrics_json(after)}}},
                 {"held_out_scenarios", {{"before", metrics_json(held_before)}, {"after", metrics_json(held_after)}}}};
  std::ofstream(dir.file("report.json")) << report.dump(2) << "\n";
  {
    CsvWriter hist(dir.file("cost_history.csv").string(), {"evaluation", "cost", "best_cost"});
    for (const auto& h : opt.history) {
      const double row[3] = {static_cast<double>(h.evaluation), h.cost, h.best_cost};
      hist.row(row, 3);
    }
    hist.close();
  }
  // Tracking errors before and after on the design's own scenario.
  const Design d_before = parse_design(problem.design_text(x0), design.source, design.directory);
  const Design d_after = parse_design(tuned_text, design.source, design.directory);
  write_error_log(d_before, dir.file("before.csv"));
  write_error_log(d_after, dir.file("after.csv"));
  if (gnuplot_available()) {
    render_plot(dir.staging(), cost_history_plot(opt));
    // Per joint one colour: before dashed, after solid.
    PlotSpec err{"tracking_error", "Tracking error before (dashed) and after (solid) tuning, design scenario", "t [s]",
                 "e [rad]", {}};
    for (int i = 1; i <= design.robot.joints; ++i) {
      err.series.push_back({"before.csv", "t", "e" + std::to_string(i), "before, joint " + std::to_string(i), i, Dash::dashed});
      err.series.push_back({"after.csv", "t", "e" + std::to_string(i), "after, joint " + std::to_string(i), i});
    }
    render_plot(dir.staging(), err);
  } else if (!quiet) {
    std::cerr << "mrac: note: gnuplot not found; plots skipped\n";
  }
  dir.commit();
  return {before.cost, after.cost, held_before.cost, held_after.cost, opt.evaluations, wall};
}

}  // namespace mrac
