#include "sim/simulation_outputs.h"

#include <fstream>
#include <iomanip>
#include <sstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "common/error.h"
#include "config/json_reader.h"

#include "io/csv.h"
#include "io/plot.h"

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
  if (r.diverged) {
    out["divergence_reason"] = r.divergence_reason;
    out["diverged_state"] = vec(r.diverged_state);
  }
  out["warnings"] = r.warnings;
  return out;
}
}  // namespace

std::string metrics_to_json(const Design& design, const SimulationResult& r) { return metrics_json(design, r).dump(2) + "\n"; }

namespace {

// Above this share of the run at a torque limit a joint is reported: the controller's design
// (and the adaptation law, which assumes the computed torque is applied) no longer holds.
constexpr double kSaturationWarning = 0.05;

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

SimulationResult simulate_into(const Design& design, const std::filesystem::path& dir) {
  const auto columns = log_columns(design);
  const TorqueDemand demand = torque_demand(design);
  std::vector<std::string> warnings = demand_warnings(design, demand);
  CsvWriter log((dir / "log.csv").string(), columns);
  SimulationResult result = simulate(design, [&](const std::vector<double>& row) { log.row(row.data(), row.size()); });
  log.close();
  for (std::size_t j = 0; j < result.joints.size(); ++j)
    if (result.joints[j].saturated_fraction > kSaturationWarning) {
      warnings.push_back("joint " + std::to_string(j + 1) + " was at its torque limit " +
                         format_fixed(100 * result.joints[j].saturated_fraction, 0) +
                         " % of the run (saturated_fraction in metrics.json): the tracking and adaptation figures "
                         "describe a saturated loop, not the designed one");
      warn(warnings.back());
    }
  result.warnings = warnings;
  nlohmann::json metrics = metrics_json(design, result);
  metrics["torque_demand"] = {{"max_abs", vec(demand.max_abs)}, {"hold", vec(demand.hold)}, {"max_time", vec(demand.max_time)},
                              {"note", "nominal model (robot.theta, payload, friction) along q_d, before the run [N m, s]"}};
  std::ofstream(dir / "metrics.json") << metrics.dump(2) << "\n";
  std::ofstream(dir / "config.json") << design.effective_json << "\n";
  if (!gnuplot_available()) {
    std::cerr << "mrac: note: gnuplot not found; plots skipped (data in log.csv)\n";
    return result;
  }
  PlotSpec err{"tracking_error", "Tracking error e = q - q_d (" + result.controller + ")", "t [s]", "e [rad]", {}};
  for (int i = 1; i <= design.robot.joints; ++i)
    err.series.push_back({"log.csv", "t", "e" + std::to_string(i), "joint " + std::to_string(i)});
  render_plot(dir, err);
  PlotSpec th{"theta_hat", "Parameter estimates (" + result.controller + ")", "t [s]", "theta_hat", {}};
  for (Eigen::Index j = 1; j <= design.robot.theta.size(); ++j)
    th.series.push_back({"log.csv", "t", "theta_hat" + std::to_string(j), "theta" + std::to_string(j)});
  render_plot(dir, th);
  return result;
}

}  // namespace mrac
