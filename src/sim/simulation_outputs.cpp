#include "sim/simulation_outputs.h"

#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "config/json_reader.h"

#include "io/csv.h"
#include "io/plot.h"

namespace mrac {

namespace {
nlohmann::json vec(const Eigen::VectorXd& v) { return config::to_json(v); }
}  // namespace

std::string metrics_to_json(const Design& design, const SimulationResult& r) {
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
  return out.dump(2) + "\n";
}

SimulationResult simulate_into(const Design& design, const std::filesystem::path& dir) {
  const auto columns = log_columns(design);
  CsvWriter log((dir / "log.csv").string(), columns);
  const SimulationResult result = simulate(design, [&](const std::vector<double>& row) { log.row(row.data(), row.size()); });
  log.close();
  std::ofstream(dir / "metrics.json") << metrics_to_json(design, result);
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
