#include "identify/identify_command.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/error.h"
#include "config/design.h"
#include "identify/identify.h"
#include "io/csv.h"
#include "io/output_dir.h"
#include "io/plot.h"

namespace mrac {

namespace {

using identify::IdentificationResult;
using identify::LogFit;

void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out.flush()) throw std::runtime_error("cannot write " + path.string());
}

// fit.csv: one row per sample of every log (identification logs first, then validation logs);
// `log` is the 0-based position in that order.
void write_fit_csv(const std::filesystem::path& path, const IdentificationResult& r) {
  const int n = r.layout.joints;
  std::vector<std::string> header{"log", "t"};
  for (int j = 1; j <= n; ++j) {
    header.push_back("tau_measured" + std::to_string(j));
    header.push_back("tau_predicted" + std::to_string(j));
    header.push_back("residual" + std::to_string(j));
  }
  CsvWriter out(path.string(), header);
  std::vector<double> row(header.size());
  int index = 0;
  auto emit = [&](const LogFit& f) {
    const Eigen::VectorXd predicted = f.regression.W * r.estimate.phi;
    for (Eigen::Index i = 0; i < f.log.t.size(); ++i) {
      row[0] = index;
      row[1] = f.log.t[i];
      for (int j = 0; j < n; ++j) {
        const double m = f.regression.y[i * n + j], p = predicted[i * n + j];
        row[2 + 3 * j] = m;
        row[3 + 3 * j] = p;
        row[4 + 3 * j] = m - p;
      }
      out.row(row.data(), row.size());
    }
    ++index;
  };
  for (const auto& f : r.identification) emit(f);
  for (const auto& f : r.validation) emit(f);
  out.close();
}

// The effective design, with the cutoff that was used in place of "auto" or a list of candidates,
// so that rerunning config.json repeats this fit (the candidates and their scores are in
// identified.json, cutoff_selection).
std::string effective_design(const Design& design, const IdentificationResult& r) {
  if (!r.cutoff_selection) return design.effective_json;
  nlohmann::json j = nlohmann::json::parse(design.effective_json);
  j["identify"]["preprocess"]["filter"]["cutoff"] = r.preprocess.filter.cutoff;
  return j.dump(2);
}

// Per log: fit_<k>_<name>.{png,svg} (measured vs predicted per joint) and
// residual_<k>_<name>.{png,svg}. The curves are data blocks in plots.gp, each the envelope of its
// samples over 1000 runs (a 1200 pixel wide plot): gnuplot read the whole of fit.csv once per
// curve, joint, kind and format before (minutes for a 10 min log at 1 kHz).
void write_plots(const std::filesystem::path& dir, const IdentificationResult& r) {
  constexpr std::size_t kBins = 1000;
  const int n = r.layout.joints;
  std::ostringstream gp;
  gp << "# Rendered by mrac identify; run `gnuplot plots.gp` in this folder to redraw. The curves are the\n"
        "# envelope of fit.csv's samples (each run of samples keeps its lowest and highest).\n"
        "set datafile separator ','\nset key outside right top\nset grid\n";  // the key beside the curves
  std::vector<const LogFit*> fits;
  std::vector<std::string> roles;
  for (const auto& f : r.identification) fits.push_back(&f), roles.push_back("identification");
  for (const auto& f : r.validation) fits.push_back(&f), roles.push_back("validation");
  const char* const names[3] = {"measured", "predicted", "residual"};
  for (std::size_t k = 0; k < fits.size(); ++k) {
    const LogFit& f = *fits[k];
    const Eigen::VectorXd predicted = f.regression.W * r.estimate.phi;
    const auto samples = static_cast<std::size_t>(f.log.t.size());
    std::vector<double> y(samples);
    for (int j = 0; j < n; ++j)
      for (int c = 0; c < 3; ++c) {
        for (std::size_t i = 0; i < samples; ++i) {
          const double m = f.regression.y[static_cast<Eigen::Index>(i) * n + j], p = predicted[static_cast<Eigen::Index>(i) * n + j];
          y[i] = c == 0 ? m : c == 1 ? p : m - p;
        }
        gp << "$log" << k << "_joint" << j + 1 << "_" << names[c] << " << EOD\n";
        for (std::size_t i : envelope(y.data(), samples, kBins))
          if (std::isfinite(f.log.t[static_cast<Eigen::Index>(i)])) gp << format_number(f.log.t[static_cast<Eigen::Index>(i)]) << "," << format_number(y[i]) << "\n";
        gp << "EOD\n";
      }
  }
  for (std::size_t k = 0; k < fits.size(); ++k) {
    const std::string name = fits[k]->log.name, stem = std::to_string(k) + "_" + name;
    for (const std::string kind : {"fit", "residual"}) {
      for (const std::string format : {"png", "svg"}) {
        if (format == "png") gp << "set terminal pngcairo size 1200," << 300 * n << "\n";
        else gp << "set terminal svg size 1200," << 300 * n << "\n";
        gp << "set output '" << kind << "_" << stem << "." << format << "'\n";  // in the folder: redraws there
        gp << "set multiplot layout " << n << ",1 title '" << name << " (" << roles[k] << "): "
           << (kind == "fit" ? "measured vs predicted torque" : "torque residual") << "' noenhanced\n";
        for (int j = 1; j <= n; ++j) {
          const std::string block = "$log" + std::to_string(k) + "_joint" + std::to_string(j) + "_";
          gp << "set xlabel 't [s]'\nset ylabel 'joint " << j << " [N m]'\n";
          if (kind == "fit")
            gp << "plot " << block << "measured using 1:2 with lines lw 1 title 'measured', " << block
               << "predicted using 1:2 with lines lw 1 title 'predicted'\n";
          else
            gp << "plot " << block << "residual using 1:2 with lines lw 1 title 'residual'\n";
        }
        gp << "unset multiplot\nset output\n";
      }
    }
  }
  const auto script = dir / "plots.gp";
  write_text(script, gp.str());
  std::string quoted = "'";  // the folder as one shell word
  for (char c : dir.string()) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  quoted += "'";
  const std::string cmd = "cd " + quoted + " && gnuplot plots.gp >/dev/null 2>gnuplot.log";
  if (std::system(cmd.c_str()) != 0)
    std::cerr << "mrac identify: note: gnuplot failed (see gnuplot.log); the data are in fit.csv\n";
  else
    std::filesystem::remove(dir / "gnuplot.log");
}

}  // namespace

int run_identify_command(const std::string& design_path, const std::string& out_dir) {
  const Design design = load_design(design_path);
  const identify::IdentifySpec spec = identify::read_identify_spec(design);
  const IdentificationResult result = identify::identify(design, spec);
  StagedDirectory out(out_dir);
  write_text(out.file("identified.json"), identify::result_to_json(design, spec, result));
  write_text(out.file("report.md"), identify::result_report(design, spec, result));
  write_fit_csv(out.file("fit.csv"), result);
  write_text(out.file("config.json"), effective_design(design, result) + "\n");  // the design that produced it
  if (spec.plots) {
    if (gnuplot_available()) write_plots(out.staging(), result);
    else std::cerr << "mrac identify: note: gnuplot is not on PATH; no plots written (the data are in fit.csv)\n";
  }
  out.commit();
  // The design's own warnings head the list and were printed as it was read.
  for (std::size_t k = design.warnings.size(); k < result.warnings.size(); ++k)
    std::cerr << "mrac identify: warning: " << result.warnings[k] << "\n";
  std::cerr << "mrac identify: " << result.layout.size << " parameters from " << result.identification.size()
            << " log(s); relative torque error " << 100 * result.identification_stacked.relative_error << " %";
  for (const auto& f : result.validation)
    std::cerr << ", " << f.log.name << " " << 100 * f.metrics.relative_error << " %";
  if (std::isfinite(result.holdout.error))
    std::cerr << "; held-out quarter " << 100 * result.holdout.error << " % (the full fit there "
              << 100 * result.holdout.in_fit << " %)";
  std::cerr << ". Results in " << out_dir << "\n";
  return 0;
}

}  // namespace mrac
