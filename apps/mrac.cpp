// The `mrac` command line: synth, simulate, reproduce, tune, identify, excite, export, model. See docs/cli.md.
// Exit status: 0 success, 2 bad input (message on stderr, nothing written), 1 internal error.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>
#include <iostream>

#include "common/error.h"
#include "config/design.h"
#include "config/json_reader.h"
#include "excite/excite_command.h"
#include "export/export_command.h"
#include "identify/identify_command.h"
#include "inspect/model_command.h"
#include "io/output_dir.h"
#include "sim/reproduction.h"
#include "sim/simulation_outputs.h"
#include "synth/design_synthesis.h"
#include "synth/synthesis_json.h"
#include "tune/tune_command.h"

namespace {

int run_synth(const std::string& design_path, const std::string& out) {
  const mrac::Design design = mrac::load_design(design_path);
  const std::string text = mrac::synthesis_to_json(mrac::synthesize_design(design));
  if (out.empty()) {
    std::cout << text;
    return 0;
  }
  // Like the commands that write folders: missing parent folders are created.
  const std::filesystem::path parent = std::filesystem::path(out).parent_path();
  std::error_code ec;
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  if (ec) mrac::fail("--out", "cannot create the folder \"" + parent.string() + "\": " + ec.message());
  mrac::write_file_atomically(out, text);
  return 0;
}

// A mistyped command or option, named with the nearest valid one (CLI11 only says "not expected").
std::string usage_hint(const CLI::App& app, int argc, char** argv) {
  std::vector<std::string> commands;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) commands.push_back(sub->get_name());
  if (argc < 2) return "";
  const std::string first = argv[1];
  if (first.empty() || first[0] == '-') return "";
  const auto known = std::find(commands.begin(), commands.end(), first);
  if (known == commands.end()) {
    const std::string guess = mrac::config::nearest(first, commands);
    std::string all;
    for (const auto& c : commands) all += (all.empty() ? "" : ", ") + c;
    return "unknown command \"" + first + "\"" + (guess.empty() ? "" : " (did you mean \"" + guess + "\"?)") +
           "; commands: " + all;
  }
  const CLI::App* sub = app.get_subcommand(first);
  std::vector<std::string> options{"--help"};
  for (const CLI::Option* o : sub->get_options())
    for (const std::string& name : o->get_lnames()) options.push_back("--" + name);
  for (int i = 2; i < argc; ++i) {
    std::string token = argv[i];
    if (token.rfind("--", 0) != 0) continue;
    token = token.substr(0, token.find('='));
    if (std::find(options.begin(), options.end(), token) != options.end()) continue;
    const std::string guess = mrac::config::nearest(token, options);
    return "unknown option \"" + token + "\" for " + first + (guess.empty() ? "" : " (did you mean \"" + guess + "\"?)");
  }
  return "";
}

int run_simulate(const std::string& design_path, const std::string& out) {
  const mrac::Design design = mrac::load_design(design_path);
  mrac::StagedDirectory dir(out);
  const mrac::SimulationResult r = mrac::simulate_into(design, dir.staging());
  dir.commit();
  for (std::size_t i = 0; i < r.joints.size(); ++i) {
    const std::string unit = mrac::position_unit(design, static_cast<int>(i));
    std::cerr << "joint " << i + 1 << ": max |e| = " << r.joints[i].max_abs_error << " " << unit
              << ", rms = " << r.joints[i].rms_error << " " << unit << "\n";
  }
  if (r.diverged) {
    std::cerr << "mrac: simulation diverged at t = " << r.diverged_at << " s: " << r.divergence_reason
              << " (results up to then in " << out << ")\n";
    return 3;
  }
  return 0;
}

int run_reproduce(const std::string& data_dir, const std::string& out) {
  const mrac::ReproductionSummary s = mrac::reproduce_paper(data_dir, out);
  std::cerr << "MRAC max |e|: " << s.mrac_max_error[0] << " / " << s.mrac_max_error[1]
            << " rad (paper 0.32 / 0.5); baseline: " << s.baseline_max_error[0] << " / " << s.baseline_max_error[1]
            << " rad (paper 0.05 / 0.26). Report: " << out << "/report.md\n";
  if (!s.plots) std::cerr << "mrac: note: gnuplot not found; figures skipped (data in the logs)\n";
  return 0;
}

int run_tune(const std::string& design_path, const std::string& out, bool quiet) {
  const mrac::TuneSummary s = mrac::run_tune_command(design_path, out, quiet);
  std::cerr << "tuned in " << s.evaluations << " evaluations, " << s.wall_time << " s: cost " << s.initial_cost << " -> "
            << s.final_cost << " (tuning set), " << s.initial_held_out << " -> " << s.final_held_out
            << " (held out). Results in " << out << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"mrac: design, simulate, tune and identify output-feedback MRAC for robot arms"};
  app.set_version_flag("--version", std::string("mrac ") + MRAC_VERSION);
  app.require_subcommand(1);

  std::string design_path, out;
  auto* synth = app.add_subcommand("synth", "Compute the MRAC gains d0, d1, d2, k, l by polynomial matching");
  synth->add_option("design", design_path, "Design file (JSON): reference_model, controller, robot")->required();
  synth->add_option("--out", out, "Write the gains to this JSON file instead of stdout");
  synth->footer(
      "Prints {\"joints\": [{lambda, d0, d1, d2, k, l, W, W_eta, W_phi, poles, ...}], "
      "\"max_matching_error\"}.\nExit status 2 on a bad design (the message names the field).");

  std::string sim_design, sim_out;
  auto* simulate = app.add_subcommand("simulate", "Simulate the closed loop of a design's scenario");
  simulate->add_option("design", sim_design, "Design file (JSON) with robot, reference_model, controller, scenario")
      ->required();
  simulate->add_option("--out", sim_out, "Output folder (replaced atomically at the end)")->required();
  simulate->footer(
      "Writes log.csv, metrics.json, config.json (effective design), tracking_error.{png,svg}, "
      "theta_hat.{png,svg}.\nExit status 3 when the simulation diverged (reported in metrics.json).");

  std::string repro_out, repro_data = std::string(MRAC_DATA_DIR) + "/paper";
  auto* reproduce = app.add_subcommand("reproduce", "Run the paper's two experiments (section 4): Figures 1-4, report.md");
  reproduce->add_option("--out", repro_out, "Output folder (replaced atomically at the end)")->required();
  reproduce->add_option("--data", repro_data, "Folder with mrac.json and hajjir_schwartz.json")->capture_default_str();

  std::string tune_design, tune_out;
  bool tune_quiet = false;
  auto* tune = app.add_subcommand("tune", "Tune observer, adaptation and projection gains against simulated cost (NLopt)");
  tune->add_option("design", tune_design, "Design file with a tune section")->required();
  tune->add_option("--out", tune_out, "Output folder (replaced atomically at the end)")->required();
  tune->add_flag("--quiet", tune_quiet, "No progress on stderr");
  tune->footer("Writes tuned.json (the design with the tuned values), report.json, cost_history.csv,\n"
               "before.csv/after.csv and plots. Schema of the tune section: docs/tuning.md.");

  std::string id_design, id_out;
  auto* identify = app.add_subcommand("identify", "Identify the robot's parameters from logged data (Ceres)");
  identify->add_option("design", id_design, "Design file with robot and identify sections")->required();
  identify->add_option("--out", id_out, "Output folder (replaced atomically at the end)")->required();
  identify->footer("Writes identified.json (theta, theta_std, friction, armature, torque errors, condition\n"
                   "number, solver summary), report.md, fit.csv and plots. Schema: docs/identification.md.");

  std::string ex_design, ex_out;
  auto* excite = app.add_subcommand("excite", "Design an optimal excitation trajectory for identification (NLopt)");
  excite->add_option("design", ex_design, "Design file with robot, excite and (usually) identify sections")->required();
  excite->add_option("--out", ex_out, "Output folder (replaced atomically at the end)")->required();
  excite->footer("Writes trajectory.csv (t, q, qdot, qddot, tau per joint: what scenario.trajectory plays),\n"
                 "excitation.json (coefficients, criterion, predicted std, margins), report.md, config.json,\n"
                 "log_<k>_<name>.csv for each identify log, and plots. Schema: docs/excitation.md.");

  std::string exp_design, exp_out;
  auto* exporter = app.add_subcommand("export", "Write what the embeddable runtime needs to run the design's MRAC");
  exporter->add_option("design", exp_design, "Design file (or tuned.json) with robot, controller and a sampled scenario")
      ->required();
  exporter->add_option("--out", exp_out, "Output folder (replaced atomically at the end)")->required();
  exporter->footer("Writes runtime.txt (read by mrac::read_runtime_parameters, the runtime's loader) and\n"
                   "config.json. Format and example program: docs/runtime.md.");

  std::string model_design, model_states, model_out;
  auto* model = app.add_subcommand("model", "Print a design's robot model; evaluate its dynamics on a CSV of states");
  model->add_option("design", model_design, "Design file with a robot section")->required();
  model->add_option("--states", model_states, "CSV with columns q1..qn, qd1..qdn (or qdot1..), qdd1..qddn (or qddot1..) (SI units)");
  model->add_option("--out", model_out, "With --states: write tau1..n, g1..n, D1_1..Dn_n to this CSV");
  model->footer("Read-only. Without --states, prints the joints, limits, standard and base parameters\n"
                "(with what each base parameter combines) as Markdown on stdout.");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    const std::string hint = usage_hint(app, argc, argv);
    std::cerr << "mrac: error: " << (hint.empty() ? std::string(e.what()) : hint) << " (run with --help for usage)\n";
    return 2;
  }
  try {
    for (const auto& [cmd, folder] : {std::pair{simulate, &sim_out}, {reproduce, &repro_out}, {tune, &tune_out}, {identify, &id_out}, {excite, &ex_out}, {exporter, &exp_out}})
      if (*cmd) mrac::check_output_folder(*folder);
    if (*synth && !out.empty() && std::filesystem::is_directory(out))
      mrac::fail("--out", "\"" + out + "\" is a folder; synth writes one JSON file");
    if (*synth) return run_synth(design_path, out);
    if (*simulate) return run_simulate(sim_design, sim_out);
    if (*reproduce) return run_reproduce(repro_data, repro_out);
    if (*tune) return run_tune(tune_design, tune_out, tune_quiet);
    if (*identify) return mrac::run_identify_command(id_design, id_out);
    if (*excite) return mrac::run_excite_command(ex_design, ex_out);
    if (*exporter) return mrac::run_export_command(exp_design, exp_out);
    if (*model) {
      if (model_states.empty() != model_out.empty()) mrac::fail("--states", "give --states and --out together");
      if (model_states.empty()) std::cout << mrac::model_summary(model_design);
      else mrac::evaluate_model(model_design, model_states, model_out);
      return 0;
    }
  } catch (const mrac::InputError& e) {
    std::cerr << "mrac: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "mrac: internal error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
