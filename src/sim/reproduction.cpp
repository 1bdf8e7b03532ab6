#include "sim/reproduction.h"

#include <cstdio>
#include <fstream>
#include <sstream>

#include "common/error.h"
#include "config/design.h"
#include "io/output_dir.h"
#include "io/plot.h"
#include "sim/simulation_outputs.h"

namespace mrac {

namespace {

struct Experiment {
  const char* name;     // folder and design file stem
  const char* label;
  double paper_error[2];  // max |e| the paper reports [rad]
  const char* error_figure;
  const char* theta_figure;
};

const Experiment kExperiments[] = {
    {"mrac", "MRAC (section 3)", {0.32, 0.5}, "figure1", "figure2"},
    {"hajjir_schwartz", "Hajjir and Schwartz (section 2)", {0.05, 0.26}, "figure3", "figure4"},
};

std::string fmt(double x, const char* f = "%.4g") {
  char b[64];
  std::snprintf(b, sizeof b, f, x);
  return b;
}

std::string vector_text(const Eigen::VectorXd& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + fmt(v[i]);
  return s + "]";
}

}  // namespace

ReproductionSummary reproduce_paper(const std::filesystem::path& data_dir, const std::filesystem::path& out) {
  ReproductionSummary summary;
  StagedDirectory staged(out);
  std::ostringstream table, estimates;
  table << "| experiment | joint | paper max abs(e) [rad] | reproduced max abs(e) [rad] | relative difference | "
           "settling time (abs(e) < 0.02 rad) [s] | final abs(e) [rad] |\n|---|---|---|---|---|---|---|\n";
  int index = 0;
  for (const Experiment& ex : kExperiments) {
    const Design design = load_design((data_dir / (std::string(ex.name) + ".json")).string());
    const auto dir = staged.staging() / ex.name;
    std::filesystem::create_directories(dir);
    const SimulationResult r = simulate_into(design, dir);
    if (r.diverged) fail(design.source, "the paper experiment diverged at t = " + fmt(r.diverged_at) + " s: " + r.divergence_reason);
    for (int j = 0; j < 2; ++j) {
      const JointMetrics& m = r.joints[static_cast<std::size_t>(j)];
      (index == 0 ? summary.mrac_max_error : summary.baseline_max_error)[j] = m.max_abs_error;
      table << "| " << ex.label << " | " << j + 1 << " | " << fmt(ex.paper_error[j]) << " | " << fmt(m.max_abs_error)
            << " | " << fmt(100 * (m.max_abs_error - ex.paper_error[j]) / ex.paper_error[j], "%+.1f") << " % | "
            << fmt(m.settling_time) << " | " << fmt(std::abs(m.final_error)) << " |\n";
    }
    estimates << "| " << ex.label << " | " << vector_text(r.final_theta_hat) << " | " << vector_text(design.robot.theta)
              << " |\n";
    PlotSpec err{ex.error_figure, std::string("Tracking error, ") + ex.label, "t [s]", "e [rad]", {}};
    // The estimates beside the true values (dashed, same colour), in their units; the bounds
    // and the torques are in the experiment's own folder (simulate's plots).
    PlotSpec th{ex.theta_figure,
                std::string("Parameter estimates, ") + ex.label + "\nprojection bounds and torques: " + ex.name +
                    "/theta_hat.png, " + ex.name + "/torque_<i>.png",
                "t [s]", "theta [kg m^2: theta1..theta3; kg m: theta4, theta5]", {}};
    for (int i = 1; i <= 2; ++i)
      err.series.push_back({std::string(ex.name) + "/log.csv", "t", "e" + std::to_string(i), "joint " + std::to_string(i)});
    std::vector<bool> adapted(5, design.controller.type != "hajjir_schwartz");
    for (int j : design.controller.hajjir_schwartz.adapted)
      if (design.controller.type == "hajjir_schwartz" && j >= 0 && j < 5) adapted[static_cast<std::size_t>(j)] = true;
    for (int j = 1; j <= 5; ++j) {
      th.series.push_back({std::string(ex.name) + "/log.csv", "t", "theta_hat" + std::to_string(j),
                           "theta" + std::to_string(j) + (j <= 3 ? " [kg m^2]" : " [kg m]") +
                               (adapted[static_cast<std::size_t>(j - 1)] ? "" : ", not adapted"),
                           j});
      th.hlines.push_back({design.robot.theta[j - 1], "", j, Dash::dashed});
    }
    th.key_entries.push_back({"dashed: true value", 0, Dash::dashed});
    summary.plots = render_plot(staged.staging(), err) && render_plot(staged.staging(), th);
    ++index;
  }
  std::ofstream report(staged.staging() / "report.md");
  report << "# Reproduction of Schwartz, *An MRAC output feedback controller for robot manipulators*, section 4\n\n"
         << "Produced by `mrac reproduce`. Each experiment's folder holds its log, metrics and effective design "
            "(config.json). Discussion: docs/reproduction.md.\n\n## Maximum tracking error\n\n"
         << table.str()
         << "\nThe paper states that the MRAC errors \"converge to zero after two seconds\" and that the baseline's tend "
            "\"to a very small neighborhood of the origin\"; it gives no convergence time in numbers.\n\n"
         << "## Final parameter estimates (t = 10 s)\n\n| experiment | theta_hat | true theta |\n|---|---|---|\n"
         << estimates.str()
         << "\n## Figures\n\nFigure 1 `figure1.png` (MRAC tracking error), Figure 2 `figure2.png` (MRAC estimates), "
            "Figure 3 `figure3.png` (baseline tracking error), Figure 4 `figure4.png` (baseline estimates); SVG beside "
            "each.\n\n## Interpretation choices (docs/theory.md gives the reasons)\n\n"
            "- Adaptation law (37) implemented as theta_hat' = Proj(-Gamma zeta e_v), Gamma = 0.1 I: the printed law has "
            "no gain and, with its sign, climbs the error gradient.\n"
            "- Projection (16): bounds a_i = 0.5 theta_i, b_i = 1.5 theta_i, delta = 0.1 (not given in the paper).\n"
            "- Reference input r = 1 rad step at t = 0 on both joints; W_m = 25/(s^2 + 10 s + 25).\n"
            "- All states start at zero (plant at rest at q = 0, filters, observers, zeta filters, identifier); "
            "theta_hat(0) = 0.75 theta.\n"
            "- theta from the physical values (8.3333, 1.6667, 2.5, 10, 2.5), not the rounded printed ones.\n"
            "- Baseline: eq. (11) read with C_hat(q_bar, q_bar') q_bar' (regressor form, eq. 12); Gamma L = [G L1; G^2 L2] "
            "= [200; 10^4]; saturation bounds 1 rad (e) and 10 rad/s (e'), not given in the paper; D_hat fixed at "
            "D(q, theta_hat(0)); identifier in the reduced form of eq. (15a); only theta3..theta5 adapt.\n"
            "- Integration: Dormand-Prince 5(4), rtol 1e-6, atol 1e-8; errors read on a 1 ms output grid.\n";
  report.close();
  staged.commit();
  return summary;
}

}  // namespace mrac
