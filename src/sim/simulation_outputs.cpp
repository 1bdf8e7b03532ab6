#include "sim/simulation_outputs.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "common/error.h"
#include "config/json_reader.h"

#include "io/csv.h"
#include "io/plot.h"
#include "robot/serial_chain.h"

namespace mrac {

namespace {
nlohmann::json vec(const Eigen::VectorXd& v) { return config::to_json(v); }
}  // namespace

namespace {
nlohmann::json metrics_json(const Design& design, const SimulationResult& r) {
  nlohmann::json joints = nlohmann::json::array();
  for (const auto& j : r.joints)
    joints.push_back({{"max_abs_error", j.max_abs_error},
                      {"rms_error", j.rms_error},
                      {"settling_time", j.settling_time},
                      {"final_error", j.final_error},
                      {"max_abs_torque", j.max_abs_torque},
                      {"rms_torque", j.rms_torque},
                      {"rms_torque_rate", j.rms_torque_rate},
                      {"saturated_fraction", j.saturated_fraction},
                      {"ise", j.ise},
                      {"itae", j.itae},
                      {"effort", j.effort}});
  nlohmann::json out = {{"controller", r.controller},
                        {"joints", joints},
                        {"final_theta_hat", vec(r.final_theta_hat)},
                        {"true_theta", vec(design.robot.theta)},
                        {"diverged", r.diverged},
                        {"diverged_at", r.diverged ? nlohmann::json(r.diverged_at) : nlohmann::json(nullptr)},
                        {"end_time", r.end_time},
                        {"rhs_evaluations", r.rhs_evaluations},
                        {"output_rows", r.output_rows},
                        {"units", "rad, rad/s, N m, s"}};
  // With a prismatic joint, its position is in m, its velocity in m/s and its force in N.
  std::vector<std::string> units;
  for (int i = 0; i < static_cast<int>(r.joints.size()); ++i) units.push_back(position_unit(design, i));
  if (std::find(units.begin(), units.end(), "m") != units.end()) {
    out["units"] = "per joint_units: positions in rad or m, velocities in rad/s or m/s, torques in N m or forces in N; s";
    out["joint_units"] = units;
  }
  // With a payload the plant's theta steps at its time: true_theta is the value before it.
  const ScenarioSpec& s = design.scenario;
  if (s.payload_time >= 0 && s.payload_delta_theta.size() == design.robot.theta.size())
    out["payload"] = {{"time", s.payload_time},
                      {"true_theta_before", vec(design.robot.theta)},
                      {"true_theta_after", vec(design.robot.theta + s.payload_delta_theta)}};
  else
    out["payload"] = nullptr;
  if (r.diverged) {
    out["divergence_reason"] = r.divergence_reason;
    out["diverged_state"] = vec(r.diverged_state);
  }
  if (r.projection) {
    const ProjectionWork& w = *r.projection;
    const double per = w.projections > 0 ? 1.0 / static_cast<double>(w.projections) : 0.0;
    out["physical_projection"] = {{"projections", w.projections},
                                  {"rounds_per_projection", static_cast<double>(w.rounds) * per},
                                  {"most_rounds", w.most_rounds},
                                  {"qp_solves_per_projection", static_cast<double>(w.solves) * per},
                                  {"fallbacks", w.fallbacks}};
  } else {
    out["physical_projection"] = nullptr;
  }
  out["warnings"] = r.warnings;
  return out;
}
}  // namespace

std::string metrics_to_json(const Design& design, const SimulationResult& r) { return metrics_json(design, r).dump(2) + "\n"; }

namespace {


std::string format_fixed(double x, int digits) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(digits) << x;
  return os.str();
}

// Before the run: joints whose nominal torque demand exceeds their limit (warned at once).
std::vector<std::string> demand_warnings(const Design& design, const TorqueDemand& d) {
  std::vector<std::string> out;
  const Eigen::VectorXd& limit = design.scenario.torque_limit;
  for (Eigen::Index j = 0; j < d.max_abs.size(); ++j) {
    if (limit.size() <= j || limit[j] <= 0 || d.max_abs[j] <= limit[j]) continue;
    out.push_back("joint " + std::to_string(j + 1) + ": following the reference with the nominal model needs up to " +
                  format_fixed(d.max_abs[j], 2) + " N m (at t = " + format_fixed(d.max_time[j], 2) + " s; " +
                  format_fixed(d.hold[j], 2) + " N m to hold the final set-point), beyond its torque limit " +
                  format_fixed(limit[j], 2) + " N m: the specification cannot be met; expect saturation "
                  "(raise the limit, or ask for less: a smaller or slower reference)");
    warn(out.back());
  }
  return out;
}

}  // namespace

namespace {

// --- Plots (docs/cli.md, "mrac simulate") ---

// At most this many parameter curves in one plot (the palette's size): more are unreadable.
constexpr std::size_t kMaxCurves = 8;

std::string g(double x) {
  std::ostringstream os;
  os << std::setprecision(4) << x;
  return os.str();
}

bool payload_in_run(const Design& d, const SimulationResult& r) {
  return d.scenario.payload_time >= 0 && d.scenario.payload_time <= r.end_time &&
         d.scenario.payload_delta_theta.size() == d.robot.theta.size();
}

void add_payload_line(PlotSpec& p, const Design& d, const SimulationResult& r) {
  if (d.scenario.payload_time >= 0 && d.scenario.payload_time <= r.end_time)
    p.vlines.push_back({d.scenario.payload_time, "payload at t = " + g(d.scenario.payload_time) + " s", 0, Dash::solid});
}

// Which estimates the controller moves: MRAC those with a non-zero gain, Hajjir-Schwartz its
// `adapted` list.
std::vector<bool> adapted_parameters(const Design& d) {
  const auto p = static_cast<std::size_t>(d.robot.theta.size());
  std::vector<bool> a(p, true);
  if (d.controller.type == "mrac" && static_cast<std::size_t>(d.controller.mrac.gamma.size()) == p) {
    for (std::size_t j = 0; j < p; ++j) a[j] = d.controller.mrac.gamma[static_cast<Eigen::Index>(j)] != 0;
  } else if (d.controller.type == "hajjir_schwartz") {
    a.assign(p, false);
    for (int j : d.controller.hajjir_schwartz.adapted)
      if (j >= 0 && static_cast<std::size_t>(j) < p) a[static_cast<std::size_t>(j)] = true;
  }
  return a;
}

const ProjectionSpec* projection_of(const Design& d) {
  const ProjectionSpec* p = nullptr;
  if (d.controller.type == "mrac") p = &d.controller.mrac.projection;
  if (d.controller.type == "hajjir_schwartz") p = &d.controller.hajjir_schwartz.projection;
  if (p && (p->lower.size() != d.robot.theta.size() || p->upper.size() != d.robot.theta.size())) p = nullptr;
  return p;
}

// One horizontal line per curve k (colour k + 1), or one grey line for all when the values
// coincide. Returns whether the lines are per curve (their meaning then goes into the key).
bool add_lines(PlotSpec& p, const std::vector<double>& values, Dash dash, const std::string& shared_label) {
  if (values.empty()) return false;
  bool same = true;
  for (double v : values) same = same && std::abs(v - values[0]) <= 1e-9 * std::max(1.0, std::abs(values[0]));
  if (same && values.size() > 1) {
    p.hlines.push_back({values[0], shared_label + " " + g(values[0]), 0, dash});
    return false;
  }
  for (std::size_t k = 0; k < values.size(); ++k)
    if (!std::isnan(values[k])) p.hlines.push_back({values[k], "", static_cast<int>(k) + 1, dash});
  return true;
}

// The units of theta_j in the key and the y label.
std::string theta_unit(const Design& d, std::size_t j) {
  if (d.robot.model == "two_link_planar") return j < 3 ? "kg m^2" : "kg m";
  return "";
}

std::string theta_ylabel(const Design& d) {
  if (d.robot.model == "two_link_planar") return "theta [kg m^2: theta1..theta3; kg m: theta4, theta5]";
  if (d.robot.chain) return "base parameters (mixed units: kg, kg m, kg m^2)";
  return "theta (units as in robot.theta)";
}

// One plot of the parameters `which` (0-based), each drawn as scale[j] * theta_hat_j: the
// estimate (solid), the true value (dashed, a step at the payload), and for adapted parameters
// the projection bounds (dotted), paired by colour.
PlotSpec theta_plot(const Design& d, const SimulationResult& r, const std::vector<std::size_t>& which,
                    const std::vector<double>& scale, const std::vector<std::string>& titles, const std::string& name,
                    const std::string& title, const std::string& ylabel) {
  PlotSpec p{name, title, "t [s]", ylabel, {}};
  const ScenarioSpec& s = d.scenario;
  const bool step = payload_in_run(d, r);
  const std::vector<bool> adapted = adapted_parameters(d);
  const ProjectionSpec* proj = projection_of(d);
  std::vector<double> truth, lower, upper;  // per curve, as drawn (NaN: no bound)
  for (std::size_t k = 0; k < which.size(); ++k) {
    const std::size_t j = which[k];
    const auto je = static_cast<Eigen::Index>(j);
    const int c = static_cast<int>(k) + 1;
    PlotSeries est{"log.csv", "t", "theta_hat" + std::to_string(j + 1), titles[k], c};
    est.y_scale = scale[k];
    p.series.push_back(est);
    const double before = scale[k] * d.robot.theta[je];
    truth.push_back(before);
    if (adapted[j] && proj) {
      const double a = scale[k] * proj->lower[je], b = scale[k] * proj->upper[je];
      lower.push_back(std::min(a, b));
      upper.push_back(std::max(a, b));
    } else {
      lower.push_back(std::nan(""));
      upper.push_back(std::nan(""));
    }
  }
  if (step) {
    for (std::size_t k = 0; k < which.size(); ++k) {
      const auto j = static_cast<Eigen::Index>(which[k]);
      const double before = truth[k], after = scale[k] * (d.robot.theta[j] + s.payload_delta_theta[j]);
      PlotSeries t{"", "", "", "", static_cast<int>(k) + 1, Dash::dashed};
      t.x = {0, s.payload_time, s.payload_time, r.end_time};
      t.y = {before, before, after, after};
      p.series.push_back(t);
    }
    p.key_entries.push_back({"dashed: true value (steps at the payload)", 0, Dash::dashed});
  } else if (add_lines(p, truth, Dash::dashed, "true value")) {
    p.key_entries.push_back({"dashed: true value", 0, Dash::dashed});
  }
  // Bounds where the parameter is adapted; one grey pair when every curve's coincide.
  if (std::any_of(lower.begin(), lower.end(), [](double v) { return !std::isnan(v); })) {
    const bool a = add_lines(p, lower, Dash::dotted, "projection bound a =");
    const bool b = add_lines(p, upper, Dash::dotted, "projection bound b =");
    if (a || b) p.key_entries.push_back({"dotted: projection bounds a, b", 0, Dash::dotted});
    // The projection (16) lets an estimate pass a bound by up to delta: say so, or the plot
    // looks like a broken projection.
    std::vector<double> delta;  // as drawn
    for (std::size_t k = 0; k < which.size(); ++k)
      if (!std::isnan(lower[k])) delta.push_back(std::abs(scale[k]) * proj->delta[static_cast<Eigen::Index>(which[k])]);
    const bool one = std::all_of(delta.begin(), delta.end(),
                                 [&](double x) { return std::abs(x - delta[0]) <= 1e-9 * std::abs(delta[0]); });
    p.title += "\nThe projection lets an estimate pass a dotted bound by up to " +
               (one ? "delta = " + g(delta[0]) : std::string("its delta (config.json)"));
  }
  add_payload_line(p, d, r);
  return p;
}

void write_theta_plots(const Design& d, const SimulationResult& r, const std::filesystem::path& dir) {
  // Computed torque keeps theta_hat at its initial value: nothing to plot.
  if (d.controller.type == "computed_torque" || d.robot.theta.size() == 0) return;
  const auto P = static_cast<std::size_t>(d.robot.theta.size());
  if (P <= kMaxCurves) {
    // Few parameters: all in one plot, in their units.
    const std::vector<bool> adapted = adapted_parameters(d);
    std::vector<std::size_t> which;
    std::vector<double> scale(P, 1.0);
    std::vector<std::string> titles;
    for (std::size_t j = 0; j < P; ++j) {
      which.push_back(j);
      const std::string u = theta_unit(d, j);
      titles.push_back("theta" + std::to_string(j + 1) + (u.empty() ? "" : " [" + u + "]") +
                       (adapted[j] ? "" : ", not adapted"));
    }
    render_plot(dir, theta_plot(d, r, which, scale, titles, "theta_hat",
                                "Parameter estimates theta_hat (" + r.controller + ")", theta_ylabel(d)));
    return;
  }
  // Many parameters (chains): each adapted estimate divided by its true value, so that every
  // curve tends to 1 whatever its unit, at most kMaxCurves per plot, theta_hat_1, theta_hat_2, ...
  // Parameters the controller does not move, and those numerically zero (no ratio), are left out.
  const std::vector<bool> adapted = adapted_parameters(d);
  const double zero = 1e-6 * std::max(1.0, d.robot.theta.cwiseAbs().maxCoeff());
  std::vector<std::size_t> drawn;
  std::size_t fixed = 0, tiny = 0;
  for (std::size_t j = 0; j < P; ++j) {
    if (!adapted[j]) ++fixed;
    else if (std::abs(d.robot.theta[static_cast<Eigen::Index>(j)]) < zero) ++tiny;
    else drawn.push_back(j);
  }
  const std::size_t files = (drawn.size() + kMaxCurves - 1) / kMaxCurves;
  std::string left_out;
  if (fixed) left_out += std::to_string(fixed) + " not adapted";
  if (tiny) left_out += std::string(fixed ? " and " : "") + std::to_string(tiny) + " with |theta| < " + g(zero) + " (no ratio)";
  if (!left_out.empty()) left_out = "\nNot drawn: " + left_out;
  for (std::size_t f = 0; f < files; ++f) {
    std::vector<std::size_t> which(drawn.begin() + static_cast<std::ptrdiff_t>(f * kMaxCurves),
                                   drawn.begin() + static_cast<std::ptrdiff_t>(std::min(drawn.size(), (f + 1) * kMaxCurves)));
    std::vector<double> scale;
    std::vector<std::string> titles;
    for (std::size_t j : which) {
      const double th = d.robot.theta[static_cast<Eigen::Index>(j)];
      scale.push_back(1.0 / th);
      titles.push_back("theta" + std::to_string(j + 1) + " / " + g(th));
    }
    const std::string title = "Parameter estimates / true values (" + r.controller + "), plot " + std::to_string(f + 1) +
                              " of " + std::to_string(files) + ": " + std::to_string(drawn.size()) + " of " +
                              std::to_string(P) + " base parameters, at most " + std::to_string(kMaxCurves) +
                              " per plot" + left_out;
    const std::string ylabel =
        "theta_hat_j / theta_j (1: true value" + std::string(payload_in_run(d, r) ? " before the payload)" : ")");
    const PlotSpec p = theta_plot(d, r, which, scale, titles, "theta_hat_" + std::to_string(f + 1), title, ylabel);
    render_plot(dir, p);
  }
}

void write_torque_plots(const Design& d, const SimulationResult& r, const TorqueDemand& demand,
                        const std::filesystem::path& dir) {
  const Eigen::VectorXd& limit = d.scenario.torque_limit;
  for (int i = 0; i < d.robot.joints; ++i) {
    const std::string J = std::to_string(i + 1);
    const bool limited = limit.size() > i && limit[i] > 0 && std::isfinite(limit[i]);  // 0: none
    std::string title = "Joint " + J + " applied torque u" + J + " (" + r.controller + ")";
    if (static_cast<std::size_t>(i) < r.joints.size())
      title += ": max |u" + J + "| = " + g(r.joints[static_cast<std::size_t>(i)].max_abs_torque) + " N m";
    if (demand.max_abs.size() > i) title += "; the nominal model needs up to " + g(demand.max_abs[i]) + " N m";
    title += "\n";
    if (limited) {
      title += "Limit +-" + g(limit[i]) + " N m";
      if (static_cast<std::size_t>(i) < r.joints.size())
        title += ", at the limit " + format_fixed(100 * r.joints[static_cast<std::size_t>(i)].saturated_fraction, 1) +
                 " % of the run";
    } else {
      title += "No torque limit";
    }
    PlotSpec p{"torque_" + J, title, "t [s]", "u" + J + " [N m]", {{"log.csv", "t", "u" + J, "u" + J + " applied", 1}}};
    if (limited) {
      p.hlines.push_back({limit[i], "torque limit +-" + g(limit[i]) + " N m", 2, Dash::dashed});
      p.hlines.push_back({-limit[i], "", 2, Dash::dashed});
    }
    add_payload_line(p, d, r);
    render_plot(dir, p);
  }
}

void write_plots(const Design& d, const SimulationResult& r, const TorqueDemand& demand, const std::filesystem::path& dir) {
  PlotSpec err{"tracking_error", "Tracking error e = q - q_d (" + r.controller + ")", "t [s]", "e [rad]", {}};
  for (int i = 1; i <= d.robot.joints; ++i)
    err.series.push_back({"log.csv", "t", "e" + std::to_string(i), "joint " + std::to_string(i)});
  add_payload_line(err, d, r);
  render_plot(dir, err);
  write_torque_plots(d, r, demand, dir);
  write_theta_plots(d, r, dir);
}

}  // namespace

SimulationResult simulate_into(const Design& design, const std::filesystem::path& dir) {
  const auto columns = log_columns(design);
  const TorqueDemand demand = torque_demand(design);
  std::vector<std::string> warnings = demand_warnings(design, demand);
  CsvWriter log((dir / "log.csv").string(), columns);
  SimulationResult result = simulate(design, [&](const std::vector<double>& row) { log.row(row.data(), row.size()); });
  log.close();
  for (std::size_t j = 0; j < result.joints.size(); ++j)
    if (result.joints[j].saturated_fraction > kSaturatedShareReported) {
      warnings.push_back("joint " + std::to_string(j + 1) + " was at its torque limit " +
                         format_fixed(100 * result.joints[j].saturated_fraction, 0) +
                         " % of the run (saturated_fraction in metrics.json): the tracking and adaptation figures "
                         "describe a saturated loop, not the designed one" +
                         std::string(design.controller.type == "mrac" &&
                                             design.controller.mrac.saturation == SaturationAdaptation::computed
                                         ? "; the paper's adaptation law can wind up under saturation: see "
                                           "controller.saturation_adaptation"
                                         : ""));
      warn(warnings.back());
    }
  // The design's warnings first, then the run's (the only warn() calls of a run are here), each once.
  result.warnings = design.warnings;
  for (const std::string& w : warnings)
    if (std::find(result.warnings.begin(), result.warnings.end(), w) == result.warnings.end()) result.warnings.push_back(w);
  nlohmann::json metrics = metrics_json(design, result);
  metrics["torque_demand"] = {{"max_abs", vec(demand.max_abs)}, {"hold", vec(demand.hold)}, {"max_time", vec(demand.max_time)},
                              {"note", "nominal model (robot.theta, payload, friction) along q_d, before the run [N m, s]"}};
  std::ofstream(dir / "metrics.json") << metrics.dump(2) << "\n";
  std::ofstream(dir / "config.json") << design.effective_json << "\n";
  if (!gnuplot_available()) {
    std::cerr << "mrac: note: gnuplot not found; plots skipped (data in log.csv)\n";
    return result;
  }
  write_plots(design, result, demand, dir);
  return result;
}

std::string position_unit(const Design& design, int joint) {
  if (!design.robot.chain) return "rad";
  const auto& joints = design.robot.chain->description().joints;
  return joint >= 0 && joint < static_cast<int>(joints.size()) ? joints[static_cast<std::size_t>(joint)].position_unit()
                                                               : "rad";
}

}  // namespace mrac
