#include "excite/excite_command.h"

#include <cmath>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/error.h"
#include "config/design.h"
#include "excite/excite.h"
#include "io/csv.h"
#include "io/output_dir.h"
#include "io/plot.h"

namespace mrac {

namespace {

using Json = nlohmann::json;
using excite::ExcitationResult;
using excite::ExciteSpec;

// JSON has no infinity: null stands for it (and for NaN).
Json number(double x) { return std::isfinite(x) ? Json(x) : Json(nullptr); }
Json vec(const Eigen::VectorXd& v) {
  Json a = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(number(v[i]));
  return a;
}

// t, q1..qn, qdot1..qdotn, qddot1..qddotn, tau1..taun: the form scenario.trajectory reads.
void write_trajectory_csv(const std::filesystem::path& path, const excite::SampledTrajectory& s,
                          const Eigen::MatrixXd& tau) {
  const Eigen::Index n = s.q.cols();
  std::vector<std::string> header{"t"};
  for (const char* name : {"q", "qdot", "qddot", "tau"})
    for (Eigen::Index j = 1; j <= n; ++j) header.push_back(name + std::to_string(j));
  CsvWriter out(path.string(), header);
  std::vector<double> row(header.size());
  for (Eigen::Index i = 0; i < s.t.size(); ++i) {
    std::size_t c = 0;
    row[c++] = s.t[i];
    for (const Eigen::MatrixXd* m : {&s.q, &s.qd, &s.qdd, &tau})
      for (Eigen::Index j = 0; j < n; ++j) row[c++] = (*m)(i, j);
    out.row(row.data(), row.size());
  }
  out.close();
}

Json limits_json(const excite::LimitReport& r) {
  return {{"q_min", vec(r.q_min)}, {"q_max", vec(r.q_max)}, {"qdot", vec(r.qdot)}, {"qddot", vec(r.qddot)},
          {"torque", vec(r.torque)}, {"margin_q_min", vec(r.margin_q_min)}, {"margin_q_max", vec(r.margin_q_max)},
          {"margin_qdot", vec(r.margin_qdot)}, {"margin_qddot", vec(r.margin_qddot)},
          {"margin_torque", vec(r.margin_torque)}, {"feasible", r.feasible}};
}

Json information_json(const excite::Information& i, const std::vector<std::string>& names) {
  Json std_by_name = Json::object();
  for (std::size_t k = 0; k < names.size(); ++k) std_by_name[names[k]] = number(i.predicted_std[static_cast<Eigen::Index>(k)]);
  return {{"condition_number", number(i.condition_number)}, {"log_det_information", number(i.log_det)},
          {"samples", i.samples}, {"predicted_std", std_by_name}};
}

std::string result_json(const Design& design, const ExciteSpec& spec, const excite::ExcitationProblem& p,
                        const ExcitationResult& r) {
  const int N = spec.harmonics;
  Json joints = Json::array();
  for (int j = 0; j < p.joints(); ++j)
    joints.push_back({{"q0", spec.q0[j]}, {"a", vec(r.coefficients.col(j).head(N))}, {"b", vec(r.coefficients.col(j).tail(N))}});
  Json stages = Json::array();
  for (const auto& s : r.optimization.stages)
    stages.push_back({{"stage", s.stage}, {"algorithm", s.algorithm}, {"termination", s.termination},
                      {"evaluations", s.evaluations}, {"best_objective", s.best_cost}, {"seconds", s.wall_time}});
  Json logs = Json::array();
  for (const auto& l : r.logs)
    logs.push_back({{"name", l.name}, {"file", l.file}, {"information", information_json(l.information, p.layout().names)},
                    {"reached", limits_json(l.reached)}});
  Json out = {
      {"design", design.source},
      {"form", "q_j(t) = q0_j + sum_k [a_jk sin(w k t) + b_jk (1 - cos(w k t))] / (w k), w = 2 pi / period"},
      {"period", spec.period},
      {"periods", spec.periods},
      {"harmonics", N},
      {"criterion", spec.criterion},
      {"parameters", p.layout().names},
      {"joints", joints},
      {"designed", information_json(r.designed, p.layout().names)},
      {"viscous_std_floor", vec(r.viscous_std_floor)},
      {"start", information_json(r.start, p.layout().names)},
      {"random", {{"candidates", r.random.candidates}, {"best_condition_number", number(r.random.best_condition)},
                  {"median_condition_number", number(r.random.median_condition)}}},
      {"limits", limits_json(r.limits)},
      {"torque_noise", vec(spec.torque_noise)},
      {"sample_rate", spec.sample_rate},
      {"optimizer", {{"seed", spec.seed}, {"evaluations", r.optimization.evaluations}, {"stages", stages},
                     {"objective_start", r.optimization.start_cost}, {"objective_best", r.optimization.best_cost}}},
      {"logs", logs},
      {"notes", r.notes},
      {"warnings", design.warnings},  // what reading the design warned (as metrics.json's)
      {"seconds", r.seconds}};
  return out.dump(2) + "\n";
}

std::string fmt(double x, int digits = 4) {
  if (!std::isfinite(x)) return x > 0 ? "inf" : "n/a";
  std::ostringstream os;
  os << std::setprecision(digits) << x;
  return os.str();
}

// What no trajectory within the velocity limits can beat, so that a user asks for a longer run
// (or a faster one) instead of more optimization.
void viscous_floor(std::ostringstream& md, const excite::ExcitationProblem& p, const ExcitationResult& r) {
  const std::vector<int>& column = p.layout().viscous;
  if (r.viscous_std_floor.array().isNaN().all()) return;  // no viscous friction identified
  md << "\nFloor: with " << fmt(r.designed.samples, 6) << " samples within the qdot limits, no trajectory can "
        "predict a smaller viscous std than";
  const char* separator = "";
  for (int j = 0; j < p.joints(); ++j) {
    if (column[static_cast<std::size_t>(j)] < 0) continue;
    const Eigen::Index k = column[static_cast<std::size_t>(j)];
    md << separator << " viscous[" << j << "] " << fmt(r.viscous_std_floor[j], 3) << " (designed "
       << fmt(r.designed.predicted_std[k] / r.viscous_std_floor[j], 3) << "x it";
    for (const auto& l : r.logs) {
      const double times = l.information.predicted_std[k] / r.viscous_std_floor[j];
      md << ", log " << l.name << " " << (std::isfinite(times) ? fmt(times, 3) + "x" : std::string("not identifiable"));
    }
    md << ")";
    separator = ";";
  }
  md << ". Whatever the motion, the viscous column's part that the other columns cannot explain is at most "
        "qdot_max per sample, and about qdot_max / 2 when Coulomb friction is identified too (docs/theory.md, "
        "\"A floor under the viscous friction's std\"): below the floor only more samples help.\n";
}

std::string report(const Design& design, const ExciteSpec& spec, const excite::ExcitationProblem& p,
                   const ExcitationResult& r) {
  std::ostringstream md;
  const int n = p.joints();
  md << "# Excitation trajectory for " << design.source << "\n\n"
     << "A finite Fourier series per joint, " << spec.harmonics << " harmonics of 1/" << fmt(spec.period) << " s, "
     << spec.periods << " period(s), at rest at q0 at start and end. Criterion: " << spec.criterion
     << ". Identified parameter set (" << p.parameters() << "): ";
  for (std::size_t k = 0; k < p.layout().names.size(); ++k) md << (k ? ", " : "") << p.layout().names[k];
  md << ".\n\n## Criterion\n\n| trajectory | condition number | log det information | samples |\n|---|---|---|---|\n";
  // A log whose regressor is singular (it holds still, or moves too little) identifies nothing.
  const auto condition = [](double c) { return std::isfinite(c) ? fmt(c) : std::string("singular: not exciting"); };
  for (const auto& l : r.logs)
    md << "| log " << l.name << " | " << condition(l.information.condition_number) << " | " << fmt(l.information.log_det)
       << " | " << fmt(l.information.samples, 6) << " |\n";
  md << "| best of " << r.random.candidates << " random (optimizer start) | " << fmt(r.start.condition_number) << " | "
     << fmt(r.start.log_det) << " | " << fmt(r.start.samples, 6) << " |\n"
     << "| **designed** | **" << fmt(r.designed.condition_number) << "** | " << fmt(r.designed.log_det) << " | "
     << fmt(r.designed.samples, 6) << " |\n\n"
     << "Condition number: of the regressor with unit-norm columns, as `mrac identify` reports it. Median over the "
     << r.random.candidates << " random feasible trajectories: " << fmt(r.random.median_condition) << ".\n\n";
  md << "## Predicted standard deviation of each parameter\n\nFor torque noise std ";
  for (int j = 0; j < n; ++j) md << (j ? " / " : "") << fmt(spec.torque_noise[j]) << " N m";
  md << " per joint, independent between samples, at the sample counts above (filtered logs have correlated "
        "residuals: the achieved std is larger by about the square root of identify's correlation factor).\n\n"
     << "| parameter |";
  for (const auto& l : r.logs) md << " log " << l.name << " |";
  md << " designed | ratio |\n|---|";
  for (std::size_t k = 0; k < r.logs.size(); ++k) md << "---|";
  md << "---|---|\n";
  for (int k = 0; k < p.parameters(); ++k) {
    md << "| " << p.layout().names[static_cast<std::size_t>(k)] << " |";
    const auto deviation = [](double v) { return std::isfinite(v) ? fmt(v, 3) : std::string("not identifiable"); };
    for (const auto& l : r.logs) md << " " << deviation(l.information.predicted_std[k]) << " |";
    const double ref = r.logs.empty() ? r.start.predicted_std[k] : r.logs.front().information.predicted_std[k];
    const double ratio = ref / r.designed.predicted_std[k];
    md << " " << deviation(r.designed.predicted_std[k]) << " | " << (std::isfinite(ratio) ? fmt(ratio, 3) : "-") << " |\n";
  }
  md << "\nratio: " << (r.logs.empty() ? "best random" : "first log") << " / designed.\n";
  viscous_floor(md, p, r);
  md << "\n## Limits and margins\n\n"
     << "| joint | q range [rad] | limits | max abs(qdot) / limit | max abs(qddot) / limit | max abs(tau) / limit [N m] |\n"
     << "|---|---|---|---|---|---|\n";
  const auto& L = spec.limits;
  for (int j = 0; j < n; ++j)
    md << "| " << j + 1 << " | " << fmt(r.limits.q_min[j]) << " .. " << fmt(r.limits.q_max[j]) << " | " << fmt(L.q_min[j])
       << " .. " << fmt(L.q_max[j]) << " | " << fmt(r.limits.qdot[j]) << " / " << fmt(L.qdot[j]) << " | "
       << fmt(r.limits.qddot[j]) << " / " << fmt(L.qddot[j]) << " | " << fmt(r.limits.torque[j]) << " / "
       << fmt(L.torque[j]) << " |\n";
  md << "\nTorque: the design's robot model with its friction (robot.theta, robot.friction); limits from "
     << L.torque_source << ". Checked at every row of trajectory.csv (" << r.trajectory.t.size() << " rows): "
     << (r.limits.feasible ? "feasible" : "NOT feasible") << ".\n";
  for (const auto& l : r.logs) {
    md << "\nReached by log " << l.name << ":";
    for (int j = 0; j < n; ++j)
      md << " joint " << j + 1 << " q " << fmt(l.reached.q_min[j]) << " .. " << fmt(l.reached.q_max[j]) << ", qdot "
         << fmt(l.reached.qdot[j]) << ", qddot " << fmt(l.reached.qddot[j]) << ", tau " << fmt(l.reached.torque[j])
         << (j + 1 < n ? ";" : ".\n");
  }
  md << "\n## Optimizer\n\nSeed " << spec.seed << "; " << r.optimization.evaluations << " evaluations after "
     << r.random.candidates << " random candidates; objective " << fmt(r.optimization.start_cost) << " -> "
     << fmt(r.optimization.best_cost) << " (criterion + torque penalty); " << fmt(r.seconds, 3) << " s wall time.\n\n";
  for (const auto& s : r.optimization.stages)
    md << "- " << s.stage << ": " << s.algorithm << ", " << s.evaluations << " evaluations, " << s.termination << ", "
       << fmt(s.wall_time, 3) << " s\n";
  if (!r.notes.empty()) {
    md << "\n## Notes\n\n";
    for (const auto& note : r.notes) md << "- " << note << "\n";
  }
  return md.str();
}

// Limits per joint as text for a plot title ("limits: +-5 / +-5").
std::string limits_text(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  std::string t = "limits";
  for (Eigen::Index j = 0; j < hi.size(); ++j) {
    t += (j ? " / " : ": ");
    t += lo.size() ? fmt(lo[j], 3) + " .. " + fmt(hi[j], 3) : "+-" + fmt(hi[j], 3);
  }
  return t;
}

void write_plots(const std::filesystem::path& dir, const ExciteSpec& spec, int n) {
  const auto& L = spec.limits;
  const Eigen::VectorXd none;
  const Eigen::VectorXd minus_qdot = -L.qdot, minus_qddot = -L.qddot, minus_torque = -L.torque;
  const struct {
    const char* column;
    const char* name;
    const char* label;
    std::string limits;
    const Eigen::VectorXd *lo, *hi;  // drawn as lines, joint j's in its colour
  } quantities[] = {{"q", "trajectory_q", "q [rad]", limits_text(L.q_min, L.q_max), &L.q_min, &L.q_max},
                    {"qdot", "trajectory_qdot", "qdot [rad/s]", limits_text(none, L.qdot), &minus_qdot, &L.qdot},
                    {"qddot", "trajectory_qddot", "qddot [rad/s^2]", limits_text(none, L.qddot), &minus_qddot, &L.qddot},
                    {"tau", "trajectory_torque", "predicted torque [N m]", limits_text(none, L.torque), &minus_torque,
                     &L.torque}};
  for (const auto& q : quantities) {
    PlotSpec plot{q.name, std::string("Excitation trajectory: ") + q.label + "\n" + q.limits, "t [s]", q.label, {}};
    for (int j = 1; j <= n; ++j)
      plot.series.push_back({"trajectory.csv", "t", q.column + std::to_string(j), "joint " + std::to_string(j), j});
    // The limits as dashed lines in the joint's colour; one grey pair when every joint shares them.
    bool shared = n > 1, any = false;
    for (int j = 0; j < n; ++j) {
      shared = shared && (*q.lo)[j] == (*q.lo)[0] && (*q.hi)[j] == (*q.hi)[0];
      any = any || std::isfinite((*q.hi)[j]);
    }
    for (int j = 0; j < (shared ? 1 : n); ++j)
      for (const Eigen::VectorXd* v : {q.lo, q.hi})
        if (std::isfinite((*v)[j]))
          plot.hlines.push_back({(*v)[j], shared && v == q.hi ? "limit, every joint" : "", shared ? 0 : j + 1});
    if (any && !shared) plot.key_entries.push_back({"dashed: limits", 0, Dash::dashed});
    if (!render_plot(dir, plot)) {
      std::cerr << "mrac excite: note: gnuplot is not available or failed; no plots (the data are in trajectory.csv)\n";
      return;
    }
  }
}

}  // namespace

int run_excite_command(const std::string& design_path, const std::string& out_dir) {
  check_output_folder(out_dir);
  const Design design = load_design(design_path);
  const ExciteSpec spec = excite::read_excite_spec(design);
  identify::IdentifySpec id;
  if (!design.identify_json.empty()) {
    id = identify::read_identify_spec(design, /*logs_required=*/false);
  } else {
    id.friction.viscous.assign(static_cast<std::size_t>(design.robot.joints), false);
    id.friction.coulomb = id.friction.viscous;
    id.armature = id.friction.viscous;
    id.offset = id.friction.viscous;
  }
  const excite::ExcitationProblem problem(design, spec, id);
  auto progress = [](const std::string& stage, int evaluation, double best, double seconds) {
    std::cerr << "mrac excite: " << stage << " " << evaluation << ": best objective " << fmt(best, 6) << " ("
              << fmt(seconds, 3) << " s)\n";
  };
  const ExcitationResult result = excite::design_excitation(problem, progress);
  if (design.identify_json.empty())
    std::cerr << "mrac excite: note: no identify section: exciting robot.theta only (no friction, armature or offset)\n";
  StagedDirectory out(out_dir);
  write_trajectory_csv(out.file("trajectory.csv"), result.trajectory, result.torque);
  for (std::size_t k = 0; k < result.logs.size(); ++k)
    write_trajectory_csv(out.file("log_" + std::to_string(k) + "_" + result.logs[k].name + ".csv"),
                         result.logs[k].trajectory, result.logs[k].torque);
  write_file_atomically(out.file("excitation.json"), result_json(design, spec, problem, result));
  write_file_atomically(out.file("report.md"), report(design, spec, problem, result));
  write_file_atomically(out.file("config.json"), spec.effective_design + "\n");
  if (spec.plots) write_plots(out.staging(), spec, design.robot.joints);
  out.commit();
  for (const auto& note : result.notes) std::cerr << "mrac excite: note: " << note << "\n";
  std::cerr << "mrac excite: condition number " << fmt(result.designed.condition_number) << " (best of "
            << result.random.candidates << " random: " << fmt(result.start.condition_number) << ")";
  for (const auto& l : result.logs)
    std::cerr << ", log " << l.name << ": "
              << (std::isfinite(l.information.condition_number) ? fmt(l.information.condition_number) : "singular");
  std::cerr << "; " << fmt(result.seconds, 3) << " s. Results in " << out_dir << "\n";
  return 0;
}

}  // namespace mrac
