#include "identify/identify.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/error.h"
#include "config/design.h"
#include "config/json_reader.h"
#include "robot/chain_model.h"
#include "robot/robot_model.h"

namespace mrac::identify {

namespace {

// The two-link constraint's boundary, relative: the determinant to theta1 theta2, and theta1 and
// theta2 to their sum.
constexpr double kBoundary = 1e-6;

// A log's torques against what the design's robot predicts for its motion: beyond this factor
// either way, a unit (mN m is 1000, N cm 100, a motor current without its torque constant and
// gear ratio 10 or more) or a robot.theta far off; a CAD model's errors are a factor of 2 or so.
constexpr double kTorqueScaleWarning = 10;
// A joint's predicted and logged torques correlated beyond this (either sign): the prediction has
// the torque's shape, and its factor and sign can be judged.
constexpr double kTorqueShape = 0.5;

// The held-out check's warning: the quarter's error twice the full fit's there, and 2 points
// above it (a fit to 0.1 % may double to 0.2 % by noise). The real arm's four logs, one at a
// time with the shipped preprocessing, give 1.01-1.38 (scratch runs); trajectory_02's first 100
// rows (0.23 s, trim 0.05 s) 28 (docs/figures.tsv: dp_short).
constexpr double kHoldoutRatio = 2, kHoldoutExcess = 0.02;

}  // namespace

// The heads' QR folded from each log's rows in place (least_squares over parts): nothing of W is
// copied (a long log's W is the largest thing here).
HoldoutCheck holdout_check(const std::vector<LogFit>& fits, int n, const Eigen::VectorXd& phi_full) {
  HoldoutCheck h;
  const auto split = [&](const Regression& r) {
    const Eigen::Index samples = r.W.rows() / n;
    return n * (samples - static_cast<Eigen::Index>(std::ceil(h.fraction * static_cast<double>(samples))));
  };
  std::vector<const Regression*> parts;
  std::vector<Eigen::Index> heads;
  for (const LogFit& f : fits) parts.push_back(&f.regression), heads.push_back(split(f.regression));
  if (parts.empty()) return h;
  const Eigen::VectorXd phi_head = ordinary_least_squares(least_squares(parts, heads));
  double held = 0, in_fit = 0, measured = 0;
  for (std::size_t k = 0; k < fits.size(); ++k) {
    const LogFit& f = fits[k];
    const Eigen::Index tail = f.regression.W.rows() - heads[k];
    const auto W = f.regression.W.bottomRows(tail);
    const auto y = f.regression.y.tail(tail);
    held += (y - W * phi_head).squaredNorm();
    in_fit += (y - W * phi_full).squaredNorm();
    measured += y.squaredNorm();
  }
  if (!(measured > 0)) return h;
  h.error = std::sqrt(held / measured);
  h.in_fit = std::sqrt(in_fit / measured);
  h.warned = h.error > kHoldoutRatio * h.in_fit && h.error > h.in_fit + kHoldoutExcess;
  return h;
}

namespace {

// Four significant digits, for messages.
std::string short_number(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", x);
  return text;
}

// The factor s minimizing sum w (y - s p)^2 over the rows k = first, first + stride, ...: least
// squares, then three passes reweighted by Huber's rule at 3 robust std of the residuals, so
// that a glitch of 1e6 N m does not pass for a unit (RealLoggerFaults.AGlitchIsSaidAndDespikeMendsIt).
// Its correlation too (unweighted). false when p or y is 0 there.
bool torque_factor(const Eigen::VectorXd& p, const Eigen::VectorXd& y, Eigen::Index first, Eigen::Index stride,
                   double& s, double& correlation) {
  double pp = 0, yy = 0, py = 0;
  for (Eigen::Index k = first; k < y.size(); k += stride) pp += p[k] * p[k], yy += y[k] * y[k], py += p[k] * y[k];
  if (!(pp > 0 && yy > 0)) return false;
  s = py / pp;
  correlation = py / std::sqrt(pp * yy);
  std::vector<double> e;
  for (int pass = 0; pass < 3; ++pass) {
    e.clear();
    for (Eigen::Index k = first; k < y.size(); k += stride) e.push_back(std::abs(y[k] - s * p[k]));
    std::nth_element(e.begin(), e.begin() + static_cast<std::ptrdiff_t>(e.size() / 2), e.end());
    const double cut = 3 * 1.4826 * e[e.size() / 2];
    if (!(cut > 0)) break;
    double wpp = 0, wpy = 0;
    for (Eigen::Index k = first; k < y.size(); k += stride) {
      const double r = std::abs(y[k] - s * p[k]), w = r > cut ? cut / r : 1.0;
      wpp += w * p[k] * p[k], wpy += w * p[k] * y[k];
    }
    if (!(wpp > 0)) break;
    s = wpy / wpp;
  }
  return true;
}

// The factor s that fits the design's predicted torques W phi_nominal to the logged ones y, said
// when it is far from 1 (or negative): the fit would absorb it into every parameter and look as
// good as with the right unit.
void check_torque_scale(LogFit& f, const Eigen::VectorXd& phi_nominal, int n, std::vector<std::string>& warnings) {
  const Eigen::VectorXd p = f.regression.W * phi_nominal;
  const Eigen::VectorXd& y = f.regression.y;
  double s = 0, pooled_correlation = 0;
  if (y.size() != p.size() || !torque_factor(p, y, 0, 1, s, pooled_correlation)) return;
  f.design_torque_scale = s;
  // Per joint too: one joint's torque in another unit, or of the other sign, hides in the pooled
  // factor (a flipped joint 1 of the real arm pools to +0.2, no warning). Judged where the
  // prediction has the logged torque's shape (|correlation| above kTorqueShape): a wrist whose
  // torque is friction the model lacks says nothing either way. The remedy is per joint when the
  // joints' factors differ: one tau_scale for all would be wrong for each.
  const auto off = [](double x) { return std::abs(x) > kTorqueScaleWarning || std::abs(x) < 1 / kTorqueScaleWarning; };
  std::vector<std::string> against, scaled;
  std::vector<double> factor(static_cast<std::size_t>(n), 1.0);
  bool judged = true;
  for (int j = 0; j < n; ++j) {
    double sj = 0, c = 0;
    if (!torque_factor(p, y, j, n, sj, c) || std::abs(c) < kTorqueShape) {
      judged = false;
      continue;
    }
    factor[static_cast<std::size_t>(j)] = sj;
    const std::string joint = "joint " + std::to_string(j + 1) + " (correlation " + short_number(c) + ", factor " + short_number(sj) + ")";
    if (c < 0) against.push_back(joint);
    else if (off(sj)) scaled.push_back(joint);
  }
  const auto list = [](const std::vector<std::string>& v) {
    std::string out;
    for (std::size_t k = 0; k < v.size(); ++k) out += (k ? ", " : "") + v[k];
    return out;
  };
  // The tau_scale that undoes the factors: one number when every joint was judged and all agree
  // to a factor of 2, else per joint (1 where a joint is fine or not judged).
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (double x : factor) lo = std::min(lo, x), hi = std::max(hi, x);
  std::string undo;
  if (judged && lo > 0 && hi < 2 * lo) {
    undo = short_number(1 / s);
  } else {
    for (int j = 0; j < n; ++j) {
      const double x = factor[static_cast<std::size_t>(j)];
      undo += (j ? ", " : "[") + (x < 0 || off(x) ? short_number(1 / x) : std::string("1"));
    }
    undo += "]";
  }
  const std::string head = f.log.file + ": the logged torques ";
  const std::string unit = "a torque unit? (mN m is 1000: log.tau_scale 0.001; a motor current needs its torque constant "
                           "times the gear ratio), or a robot.theta far off? The fit absorbs such a factor into its parameters";
  if (!against.empty())
    warnings.push_back(head + "of " + list(against) + " run against what the design's robot predicts for this motion: "
                       "the torque's sign convention is the other of the joint's? A negative log.tau_scale flips the "
                       "torque alone (log.sign flips q and tau): log.tau_scale " + undo + " undoes the factors; or "
                       "robot.theta is far off");
  else if (s > 0 && off(s))
    warnings.push_back(head + "are " + short_number(s) + " times what the design's robot predicts for this motion (least "
                       "squares, robust; log.tau_scale " + undo + " would undo it" +
                       (scaled.empty() ? "" : "; " + list(scaled)) + "): " + unit);
  else if (!scaled.empty())
    warnings.push_back(head + "of " + list(scaled) + " are far from what the design's robot predicts for this motion "
                       "(log.tau_scale " + undo + " would undo it): " + unit);
  else if (s < 0)
    warnings.push_back(head + "are against what the design's robot predicts for this motion (the best factor between them "
                       "is " + short_number(s) + "): a sign convention (log.sign, or a negative log.tau_scale), or a "
                       "robot.theta far off?");
}

using Json = nlohmann::json;

Json vec(const Eigen::VectorXd& v) { return config::to_json(v); }  // NaN and inf dump as null

// Per joint: the value of an optional per-joint parameter (0 when off) and its std (null when off).
std::pair<Json, Json> per_joint(const std::vector<int>& index, const Eigen::VectorXd& phi, const Eigen::VectorXd& sd) {
  Json v = Json::array(), s = Json::array();
  for (int k : index) {
    v.push_back(k >= 0 ? phi[k] : 0.0);
    s.push_back(k >= 0 ? Json(sd[k]) : Json(nullptr));
  }
  return {v, s};
}

Json metrics_json(const Metrics& m, const std::string& file) {
  Json j;
  if (!file.empty()) j["file"] = file;
  j["samples"] = m.samples;
  j["torque_rms"] = vec(m.torque_rms);
  j["measured_torque_rms"] = vec(m.measured_rms);
  j["relative_torque_error"] = m.relative_error;
  return j;
}

std::string fixed(double x, int digits) {
  if (!std::isfinite(x)) return std::isnan(x) ? "-" : "inf";
  std::ostringstream os;
  os << std::setprecision(digits) << x;
  return os.str();
}

std::string percent(double x) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(1) << 100 * x << " %";
  return os.str();
}

std::string rms_cell(const Metrics& m) {
  std::string s;
  for (Eigen::Index j = 0; j < m.torque_rms.size(); ++j) {
    std::ostringstream os;
    os << std::fixed << std::setprecision(3) << m.torque_rms[j];
    s += (j ? " / " : "") + os.str();
  }
  return s + ", " + percent(m.relative_error);
}

Json selection_json(const CutoffSelection& c, const ParameterLayout& l, double seconds) {
  Json j;
  j["mode"] = c.automatic ? "auto" : "list";
  j["candidates"] = c.candidates;
  j["dropped_not_below_nyquist"] = c.dropped;
  j["chosen"] = c.chosen;
  j["criterion"] = "lowest validation_error";
  j["reference_cutoff"] = c.reference_filtered ? Json(c.reference_cutoff) : Json(nullptr);
  j["basis"] = c.reference_filtered
                   ? "held-out measured torque filtered at the reference cutoff (the highest candidate), the same for "
                     "every candidate; model on the candidate's filtered states"
                   : "held-out measured torque, unfiltered (filter.torque false), the same for every candidate; model "
                     "on the candidate's filtered states";
  j["split"] = {{"blocks", kValidationBlocks},
                {"held_out_blocks", [] {
                   Json b = Json::array();
                   for (int k = 0; k < kValidationBlocks; ++k)
                     if (k % kHeldOutEvery == kHeldOutEvery - 1) b.push_back(k + 1);
                   return b;
                 }()},
                {"training_samples", c.training_samples},
                {"held_out_samples", c.held_out_samples},
                {"per_log", true}};
  j["parameters"] = l.names;
  Json rows = Json::array();
  for (const auto& x : c.results)
    rows.push_back({{"cutoff", x.cutoff},
                    {"validation_error", x.validation_error},
                    {"validation_error_own_filter", x.validation_error_own},
                    {"training_error", x.training_error},
                    {"phi", vec(x.phi)}});
  j["results"] = rows;
  j["seconds"] = seconds;
  return j;
}

Json sensitivity_json(const FilterSensitivity& f, const ParameterLayout& l, double seconds) {
  Json j;
  j["computed"] = f.computed;
  if (!f.computed) {
    j["note"] = f.note;
    return j;
  }
  j["cutoff"] = f.cutoff;
  j["second_cutoff"] = f.second_cutoff;
  j["rule"] = "second_cutoff = min(" + format_number(kSensitivityFactor) + " cutoff, " +
              format_number(kSensitivityNyquistShare) + " Nyquist); flagged when |shift| > " +
              format_number(kSensitivityThreshold) + " std, std = min(std_main, std_second), each a fit's "
              "correlated std (phi_std_correlated)";
  Json params = Json::array();
  for (int k = 0; k < l.size; ++k) {
    const bool flagged = std::find(f.flagged.begin(), f.flagged.end(), l.names[static_cast<std::size_t>(k)]) != f.flagged.end();
    params.push_back({{"name", l.names[static_cast<std::size_t>(k)]},
                      {"value", f.phi[k]},
                      {"value_second", f.phi_second[k]},
                      {"shift", f.shift[k]},
                      {"std", std::isfinite(f.std[k]) ? Json(f.std[k]) : Json(nullptr)},
                      {"std_main", std::isfinite(f.std_main[k]) ? Json(f.std_main[k]) : Json(nullptr)},
                      {"std_second", std::isfinite(f.std_second[k]) ? Json(f.std_second[k]) : Json(nullptr)},
                      {"shift_in_std", std::isfinite(f.shift_in_std[k]) ? Json(f.shift_in_std[k]) : Json(nullptr)},
                      {"flagged", flagged}});
  }
  j["parameters"] = params;
  j["flagged"] = f.flagged;
  j["warnings"] = f.warnings;
  j["relative_torque_error"] = f.relative_error;
  j["relative_torque_error_second"] = f.relative_error_second;
  j["seconds"] = seconds;
  return j;
}

// report.md: the cutoff selection (when it ran) and the filter sensitivity.
void filter_report(std::ostringstream& os, const IdentificationResult& r) {
  const auto& l = r.layout;
  if (r.cutoff_selection) {
    const CutoffSelection& c = *r.cutoff_selection;
    os << "\n## Cutoff selection\n\n" << (c.automatic ? "`\"auto\"`" : "A list") << ": for each candidate, a fit on "
       << c.training_samples << " training samples and its torque prediction error ||residual|| / ||tau|| on "
       << c.held_out_samples << " held-out samples (every log in " << kValidationBlocks << " equal blocks, blocks ";
    for (int k = 0, first = 1; k < kValidationBlocks; ++k)
      if (k % kHeldOutEvery == kHeldOutEvery - 1) os << (first ? "" : " and ") << k + 1, first = 0;
    os << " held out). Every candidate is scored against the same held-out torque: "
       << (c.reference_filtered ? "filtered at the highest candidate, " + format_number(c.reference_cutoff) + " Hz"
                                : std::string("unfiltered (filter.torque is false)"))
       << "; the column \"own filter\" scores it against its own filtered torque instead, which favours low cutoffs "
          "and is not used.";
    if (!c.dropped.empty()) {
      os << " Not below the Nyquist frequency, not tried:";
      for (double x : c.dropped) os << " " << format_number(x);
      os << " Hz.";
    }
    os << "\n\n| cutoff [Hz] | validation error | own filter | training error |";
    for (const auto& name : l.names) os << " " << name << " |";
    os << "\n|---|---|---|---|";
    for (int k = 0; k < l.size; ++k) os << "---|";
    os << "\n";
    for (const auto& x : c.results) {
      const bool chosen = x.cutoff == c.chosen;
      os << "| " << (chosen ? "**" : "") << format_number(x.cutoff) << (chosen ? "** (chosen)" : "") << " | "
         << percent(x.validation_error) << " | " << percent(x.validation_error_own) << " | " << percent(x.training_error)
         << " |";
      for (int k = 0; k < l.size; ++k) os << " " << fixed(x.phi[k], 5) << " |";
      os << "\n";
    }
    os << "\nChosen: " << format_number(c.chosen) << " Hz (the lowest validation error; the estimate above is fitted on "
       << "the whole logs at this cutoff).\n";
  }
  const FilterSensitivity& f = r.filter_sensitivity;
  os << "\n## Filter sensitivity\n\n";
  if (!f.computed) {
    os << "Not computed: " << f.note << ".\n";
    return;
  }
  os << "The fit repeated with the cutoff " << format_number(f.second_cutoff) << " Hz instead of "
     << format_number(f.cutoff) << " Hz (" << format_number(kSensitivityFactor) << " times, at most "
     << format_number(kSensitivityNyquistShare) << " of the Nyquist frequency). A cutoff that removes part of the "
     << "motion biases the estimate, and the bias moves with the cutoff: a shift beyond "
     << format_number(kSensitivityThreshold) << " std is flagged, with the smaller of the two fits' std (corr.) (a "
     << "too-low cutoff inflates its own std by the model error it causes). Relative torque error on the identification "
     << "logs, each on its own filtering: " << percent(f.relative_error) << " / " << percent(f.relative_error_second)
     << ".\n\n| parameter | at " << format_number(f.cutoff) << " Hz | at " << format_number(f.second_cutoff)
     << " Hz | shift | std (corr.) at " << format_number(f.cutoff) << " / " << format_number(f.second_cutoff)
     << " Hz | shift / std |\n|---|---|---|---|---|---|\n";
  for (int k = 0; k < l.size; ++k) {
    const bool flagged = std::find(f.flagged.begin(), f.flagged.end(), l.names[static_cast<std::size_t>(k)]) != f.flagged.end();
    os << "| " << l.names[static_cast<std::size_t>(k)] << " | " << fixed(f.phi[k], 6) << " | " << fixed(f.phi_second[k], 6)
       << " | " << fixed(f.shift[k], 3) << " | " << fixed(f.std_main[k], 3) << " / " << fixed(f.std_second[k], 3)
       << " | " << (flagged ? "**" : "")
       << fixed(f.shift_in_std[k], 3) << (flagged ? "**" : "") << " |\n";
  }
  os << "\n" << (f.flagged.empty() ? std::string("No parameter moves by more than its std.")
                                     : std::to_string(f.flagged.size()) + " parameter(s) flagged (Warnings).")
     << "\n";
}

}  // namespace

IdentificationResult identify(const Design& design, const IdentifySpec& spec) {
  const auto start = std::chrono::steady_clock::now();
  IdentificationResult result;
  std::unique_ptr<RobotModel> model;
  try {
    model = make_robot_model(design.robot);
  } catch (const InputError& e) {
    throw InputError(design.source + ": " + e.where(), e.rule());
  }
  const int n = model->dof(), p = model->num_parameters();
  if (design.robot.chain)
    for (int j = 0; j < n; ++j)
      if (spec.armature[static_cast<std::size_t>(j)])
        fail(design.source + ": identify.armature",
             "a serial chain's armatures are among its base parameters already; leave identify.armature off");
  result.layout = make_layout(n, p, spec);
  result.friction = spec.friction;
  const ParameterLayout& layout = result.layout;
  const int min_samples = std::max(10, layout.size);
  // Log errors name the file (and line, column); say which design entry pointed at it.
  auto from_design = [&](const LogSpec& s, auto&& step) {
    try {
      return step();
    } catch (const InputError& e) {
      throw InputError(e.where(), e.rule() + " (log of " + design.source + ": " + s.json_path + ")");
    }
  };
  auto read = [&](const LogSpec& s) { return from_design(s, [&] { return read_log(s, spec.preprocess, n, min_samples); }); };
  result.preprocess = spec.preprocess;
  auto process = [&](const RawLog& raw, const LogSpec& s) {
    LogFit fit;
    fit.log = from_design(s, [&] { return process_log(raw, result.preprocess, min_samples); });
    fit.regression = build_regression(*model, layout, spec.friction, fit.log);
    return fit;
  };

  EstimationOptions options;
  options.loss = spec.loss;
  options.loss_scale = spec.loss_scale;
  options.constrain_two_link = spec.physical_constraints && design.robot.model == "two_link_planar";
  options.max_iterations = spec.max_iterations;
  RefitSetup setup;
  setup.model = model.get();
  setup.layout = layout;
  setup.friction = spec.friction;
  setup.options = options;
  setup.initial = spec.initial;
  setup.min_samples = min_samples;
  if (spec.initial == "design")
    setup.design_initial = make_phi(layout, design.robot.theta, design.robot.viscous, design.robot.coulomb, Eigen::VectorXd());

  std::vector<RawLog> raw_identification, raw_validation;
  const bool choose = spec.preprocess.filter.enabled && !spec.preprocess.filter.candidates.empty();
  if (!choose) {  // one log after the other, as always
    for (const auto& s : spec.logs) {
      raw_identification.push_back(read(s));
      result.identification.push_back(process(raw_identification.back(), s));
    }
    for (const auto& s : spec.validation) {
      raw_validation.push_back(read(s));
      result.validation.push_back(process(raw_validation.back(), s));
    }
  } else {
    for (const auto& s : spec.logs) raw_identification.push_back(read(s));
    for (const auto& s : spec.validation) raw_validation.push_back(read(s));
    std::vector<const RawLog*> all, fitted;
    for (const auto& r : raw_identification) all.push_back(&r), fitted.push_back(&r);
    for (const auto& r : raw_validation) all.push_back(&r);
    std::vector<double> dropped;
    const std::vector<double> candidates = usable_candidates(spec.preprocess.filter, all, design.source, &dropped);
    // Too few samples after trimming is the same for every cutoff: report it as the fixed cutoff would.
    PreprocessSpec unfiltered = spec.preprocess;
    unfiltered.filter.enabled = false;
    for (std::size_t k = 0; k < spec.logs.size(); ++k)
      from_design(spec.logs[k], [&] { return process_log(raw_identification[k], unfiltered, min_samples); });
    for (std::size_t k = 0; k < spec.validation.size(); ++k)
      from_design(spec.validation[k], [&] { return process_log(raw_validation[k], unfiltered, min_samples); });
    const auto selection_start = std::chrono::steady_clock::now();
    result.cutoff_selection = select_cutoff(fitted, spec.preprocess, candidates, setup);
    result.cutoff_selection->dropped = dropped;
    result.cutoff_selection_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - selection_start).count();
    result.preprocess.filter.cutoff = result.cutoff_selection->chosen;
    for (std::size_t k = 0; k < spec.logs.size(); ++k)
      result.identification.push_back(process(raw_identification[k], spec.logs[k]));
    for (std::size_t k = 0; k < spec.validation.size(); ++k)
      result.validation.push_back(process(raw_validation[k], spec.validation[k]));
  }
  result.preprocessing_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() - result.cutoff_selection_seconds;

  // The logs' regressions in place: a long log's W is the largest thing here (a 6-joint arm's
  // 10 minutes at 1 kHz: 1.5 GB), so it is not copied for one log.
  std::vector<const Regression*> parts;
  for (const auto& f : result.identification) parts.push_back(&f.regression);
  Regression joined;
  const Regression& stacked = identify::stacked(parts, joined);

  const LeastSquares least = least_squares(stacked);
  result.excitation = analyze_excitation(least, layout.names);
  result.warnings = design.warnings;  // what reading the design warned first, as metrics.json's
  result.warnings.insert(result.warnings.end(), result.excitation.warnings.begin(), result.excitation.warnings.end());
  for (const auto* group : {&result.identification, &result.validation})
    for (const LogFit& f : *group)
      for (const std::string& finding : f.log.diagnostics.findings) result.warnings.push_back(finding);
  if (design.robot.theta.size() > 0) {  // (an arm to be identified from OLS may have none)
    const Eigen::VectorXd nominal =
        make_phi(layout, design.robot.theta, design.robot.viscous, design.robot.coulomb, Eigen::VectorXd());
    for (auto* group : {&result.identification, &result.validation})
      for (LogFit& f : *group) check_torque_scale(f, nominal, n, result.warnings);
  }
  result.ols = ordinary_least_squares(least);
  result.holdout = holdout_check(result.identification, n, result.ols);
  if (result.holdout.warned) {
    char text[256];
    std::snprintf(text, sizeof text, "the last quarter of the identification logs, fitted without it, has a torque error of %.1f %%, "
                  "against %.1f %% in the fit of every sample", 100 * result.holdout.error, 100 * result.holdout.in_fit);
    result.warnings.push_back(std::string(text) +
                              ": the estimate fits these samples without predicting others. The logs may excite too "
                              "little (too short, or too little motion: a longer or richer one, mrac excite designs "
                              "one), or the filter's transients at a log's ends weigh in (preprocess.trim); check the "
                              "estimate on validation logs");
  }
  Eigen::VectorXd initial;
  if (spec.initial == "ols") {
    initial = result.ols;
    result.initial_source = "ols";
  } else {
    initial = make_phi(layout, design.robot.theta, design.robot.viscous, design.robot.coulomb, Eigen::VectorXd());
    result.initial_source = "design";
  }
  result.estimate = estimate_parameters(stacked, layout, initial, options, result.excitation.identifiable, least);
  const Estimate& est = result.estimate;
  if (est.initial_projected)
    result.warnings.push_back("the initial guess (" + result.initial_source +
                              ") violated theta1, theta2 > 0, theta1 theta2 > theta3^2 and was moved inside");
  if (!est.covariance_ok) result.warnings.push_back("the covariance could not be computed; theta_std is null");
  if (est.termination != "CONVERGENCE")
    result.warnings.push_back("the solver did not report convergence: " + est.termination + " (" + est.message + ")");
  for (int k = 0; k < layout.size; ++k) {
    const double v = est.phi[k], s = est.phi_std[k];
    if (std::isfinite(s) && s > 0.5 * std::abs(v))
      result.warnings.push_back("poorly determined: " + layout.names[static_cast<std::size_t>(k)] + " = " +
                                format_number(v) + " with std " + format_number(s) + " (more than 50 % of its value)");
  }
  if (options.constrain_two_link) {
    const double t1 = est.phi[0], t2 = est.phi[1], t3 = est.phi[2];
    const double margin = (t1 * t2 - t3 * t3) / (t1 * t2);
    // On the boundary: the determinant, or theta1 or theta2 itself, negligible (theta1 driven to
    // 0 by a fit that wants it negative ends at e^{2 u0} ~ 1e-91). There the change of variables'
    // Jacobian collapses, and the std it maps would claim a nearly exact estimate: made null.
    const double scale = std::abs(t1) + std::abs(t2);
    if (!(t1 > kBoundary * scale && t2 > kBoundary * scale && margin >= kBoundary)) {
      result.warnings.push_back("the estimate is on the boundary of the physical set (theta1 = " + format_number(t1) +
                                ", theta2 = " + format_number(t2) + ", theta1 theta2 - theta3^2 = " +
                                format_number(t1 * t2 - t3 * t3) +
                                "): the unconstrained fit is not physical; theta1..theta3's std are null (the "
                                "covariance is not defined on the boundary)");
      for (int k = 0; k < 3; ++k) result.estimate.phi_std[k] = std::numeric_limits<double>::quiet_NaN();
    }
  }
  for (const auto& group : {&layout.viscous, &layout.coulomb, &layout.armature})
    for (int k : *group)
      if (k >= 0 && est.phi[k] < 0)
        result.warnings.push_back("negative (unphysical) estimate: " + layout.names[static_cast<std::size_t>(k)] +
                                  " = " + format_number(est.phi[k]));

  result.correlation_factor = correlation_factor(parts, n, est.phi);
  result.phi_std_correlated = std::sqrt(result.correlation_factor) * est.phi_std;
  for (auto& f : result.identification) f.metrics = evaluate(f.regression, n, est.phi);
  for (auto& f : result.validation) f.metrics = evaluate(f.regression, n, est.phi);
  result.identification_stacked = evaluate(stacked, n, est.phi);

  {
    const auto sensitivity_start = std::chrono::steady_clock::now();
    std::vector<const RawLog*> fitted;
    for (const auto& r : raw_identification) fitted.push_back(&r);
    result.filter_sensitivity = filter_sensitivity(fitted, result.preprocess, setup, est.phi, result.phi_std_correlated,
                                                   result.identification_stacked.relative_error);
    for (const std::string& w : result.filter_sensitivity.warnings) warn(w);
    result.filter_sensitivity_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - sensitivity_start).count();
  }

  if (design.robot.chain && spec.physical_constraints) {
    result.physical = fit_physically_consistent(*design.robot.chain, *design.robot.chain_base, compress(least), layout,
                                                design.robot.chain->standard_parameters());
    const PhysicalFit& pf = *result.physical;
    for (const auto& f : result.identification) result.physical_identification.push_back(evaluate(f.regression, n, pf.phi));
    for (const auto& f : result.validation) result.physical_validation.push_back(evaluate(f.regression, n, pf.phi));
    result.physical_stacked = evaluate(stacked, n, pf.phi);
    if (pf.termination != "CONVERGENCE")
      result.warnings.push_back("the physically consistent fit did not report convergence: " + pf.termination);
  }

  for (const auto& c : spec.compare) {
    Comparison cmp;
    cmp.name = c.name;
    cmp.phi = make_phi(layout, c.theta, c.viscous, c.coulomb, c.armature);
    for (int j = 0; j < n; ++j) {
      const bool lost = (layout.viscous[j] < 0 && c.viscous[j] != 0) || (layout.coulomb[j] < 0 && c.coulomb[j] != 0) ||
                        (layout.armature[j] < 0 && c.armature[j] != 0);
      if (lost)
        result.warnings.push_back("comparison \"" + c.name + "\": a friction or armature value of joint " +
                                  std::to_string(j + 1) + " is ignored (that term is off in this model)");
    }
    for (const auto& f : result.identification) cmp.identification.push_back(evaluate(f.regression, n, cmp.phi));
    for (const auto& f : result.validation) cmp.validation.push_back(evaluate(f.regression, n, cmp.phi));
    cmp.identification_stacked = evaluate(stacked, n, cmp.phi);
    result.comparisons.push_back(cmp);
  }
  return result;
}

std::string result_to_json(const Design& design, const IdentifySpec& spec, const IdentificationResult& r) {
  const auto& l = r.layout;
  const auto& e = r.estimate;
  Json j;
  j["design"] = design.source;
  j["robot"] = {{"model", design.robot.model}, {"gravity", design.robot.gravity}, {"q1_offset", design.robot.q1_offset}};
  j["parameters"] = l.names;
  j["theta"] = vec(e.phi.head(l.theta_count));
  j["theta_std"] = vec(e.phi_std.head(l.theta_count));
  auto [fv, fv_std] = per_joint(l.viscous, e.phi, e.phi_std);
  auto [fc, fc_std] = per_joint(l.coulomb, e.phi, e.phi_std);
  auto [ia, ia_std] = per_joint(l.armature, e.phi, e.phi_std);
  j["friction"] = {{"viscous", fv},
                   {"viscous_std", fv_std},
                   {"coulomb", fc},
                   {"coulomb_std", fc_std},
                   {"smooth_sign", spec.friction.smooth_sign},
                   {"velocity_scale", spec.friction.velocity_scale}};
  j["armature"] = {{"inertia", ia}, {"inertia_std", ia_std}};
  auto [to, to_std] = per_joint(l.offset, e.phi, e.phi_std);
  j["offset"] = {{"torque", to}, {"torque_std", to_std}};
  j["theta_std_correlated"] = vec(r.phi_std_correlated.head(l.theta_count));
  j["residual_correlation_factor"] = r.correlation_factor;
  j["phi"] = vec(e.phi);
  j["phi_std"] = vec(e.phi_std);
  j["phi_std_correlated"] = vec(r.phi_std_correlated);
  j["covariance"] = Json::array();
  for (Eigen::Index i = 0; i < e.covariance.rows(); ++i) j["covariance"].push_back(vec(e.covariance.row(i).transpose()));
  j["residual_std"] = e.residual_sigma;
  j["torque_rms"] = vec(r.identification_stacked.torque_rms);
  j["relative_torque_error"] = r.identification_stacked.relative_error;
  const auto number = [](double x) { return std::isfinite(x) ? Json(x) : Json(nullptr); };
  j["holdout"] = {{"fraction", r.holdout.fraction}, {"relative_torque_error", number(r.holdout.error)},
                  {"in_fit_relative_torque_error", number(r.holdout.in_fit)}};
  Json logs = Json::array();
  const auto scale = [](const LogFit& f) { return std::isfinite(f.design_torque_scale) ? Json(f.design_torque_scale) : Json(nullptr); };
  for (const auto& f : r.identification) {
    logs.push_back(metrics_json(f.metrics, f.log.file));
    logs.back()["design_torque_scale"] = scale(f);
  }
  j["identification"] = {{"logs", logs}, {"stacked", metrics_json(r.identification_stacked, "")}};
  Json diagnostics = Json::array();
  for (const auto* group : {&r.identification, &r.validation})
    for (const LogFit& f : *group) {
      const LogDiagnostics& d = f.log.diagnostics;
      diagnostics.push_back({{"file", f.log.file}, {"median_dt", d.median_dt}, {"max_dt", d.max_dt},
                             {"dt_jitter", d.dt_jitter}, {"gaps", d.gaps}, {"stale_rows", d.stale_rows},
                             {"q_quantum", d.q_quantum}, {"qdot_lag", d.qdot_lag}, {"findings", d.findings}});
    }
  j["log_diagnostics"] = diagnostics;
  Json val = Json::array();
  for (const auto& f : r.validation) {
    val.push_back(metrics_json(f.metrics, f.log.file));
    val.back()["design_torque_scale"] = scale(f);
  }
  j["validation"] = val;
  j["condition_number"] = r.excitation.condition_number;  // null when rank deficient (infinite)
  j["rank"] = r.excitation.rank;
  j["singular_values"] = vec(r.excitation.singular_values);
  j["warnings"] = r.warnings;
  j["initial"] = {{"source", r.initial_source}, {"phi", vec(e.phi_initial)}};
  j["ols"] = vec(r.ols);
  j["solver"] = {{"termination", e.termination},
                 {"message", e.message},
                 {"iterations", e.iterations},
                 {"initial_cost", e.initial_cost},
                 {"final_cost", e.final_cost},
                 {"time_seconds", e.time_seconds},
                 {"covariance_seconds", e.covariance_seconds},
                 {"preprocessing_seconds", r.preprocessing_seconds},
                 {"loss", spec.loss},
                 {"loss_scale", spec.loss == "none" ? Json(nullptr) : Json(spec.loss_scale)},
                 {"physical_constraints", spec.physical_constraints}};
  Json cmps = Json::array();
  for (const auto& c : r.comparisons) {
    Json cj;
    cj["name"] = c.name;
    cj["phi"] = vec(c.phi);
    Json a = Json::array(), b = Json::array();
    for (std::size_t i = 0; i < c.identification.size(); ++i)
      a.push_back(metrics_json(c.identification[i], r.identification[i].log.file));
    for (std::size_t i = 0; i < c.validation.size(); ++i)
      b.push_back(metrics_json(c.validation[i], r.validation[i].log.file));
    cj["identification"] = a;
    cj["validation"] = b;
    cmps.push_back(cj);
  }
  j["comparisons"] = cmps;
  j["filter_cutoff"] = r.preprocess.filter.enabled ? Json(r.preprocess.filter.cutoff) : Json(nullptr);
  j["cutoff_selection"] = r.cutoff_selection ? selection_json(*r.cutoff_selection, l, r.cutoff_selection_seconds) : Json(nullptr);
  j["filter_sensitivity"] = sensitivity_json(r.filter_sensitivity, l, r.filter_sensitivity_seconds);
  if (r.physical) {
    const PhysicalFit& pf = *r.physical;
    Json links = Json::array();
    const auto& joints = design.robot.chain->description().joints;
    for (std::size_t i = 0; i < pf.bodies.size(); ++i) {
      const BodyInertia& b = pf.bodies[i];
      links.push_back({{"link", joints[i].link},
                       {"mass", b.mass},
                       {"com", vec(b.com)},
                       {"inertia", {b.inertia(0, 0), b.inertia(1, 1), b.inertia(2, 2), b.inertia(0, 1), b.inertia(0, 2), b.inertia(1, 2)}},
                       {"armature", pf.pi[static_cast<Eigen::Index>(10 * pf.bodies.size() + i)]}});
    }
    Json val2 = Json::array();
    for (std::size_t i = 0; i < r.physical_validation.size(); ++i)
      val2.push_back(metrics_json(r.physical_validation[i], r.validation[i].log.file));
    j["physically_consistent"] = {{"method", "log-Cholesky pseudo-inertia per body (Rucker and Wensing 2022), Ceres"},
                                  {"links", links},
                                  {"standard_parameters", vec(pf.pi)},
                                  {"standard_parameter_names", design.robot.chain->standard_parameter_names()},
                                  {"theta", vec(pf.phi.head(l.theta_count))},
                                  {"phi", vec(pf.phi)},
                                  {"relative_torque_error", r.physical_stacked.relative_error},
                                  {"torque_rms", vec(r.physical_stacked.torque_rms)},
                                  {"validation", val2},
                                  {"min_pseudo_inertia_eigenvalue_relative", pf.min_pseudo_inertia_eigenvalue},
                                  {"solver", {{"termination", pf.termination}, {"iterations", pf.iterations},
                                              {"initial_cost", pf.initial_cost}, {"final_cost", pf.final_cost},
                                              {"time_seconds", pf.time_seconds}}}};
    j["base_parameters"] = design.robot.chain_base->descriptions;
  }
  return j.dump(2) + "\n";
}

std::string result_report(const Design& design, const IdentifySpec& spec, const IdentificationResult& r) {
  const auto& l = r.layout;
  const auto& e = r.estimate;
  std::ostringstream os;
  os << "# Identification report\n\n";
  os << "Design: `" << design.source << "`. Model: " << design.robot.model << " (" << l.size << " parameters: "
     << l.theta_count << " rigid-body";
  int fv = 0, fc = 0, ia = 0;
  for (int j = 0; j < l.joints; ++j) fv += l.viscous[j] >= 0, fc += l.coulomb[j] >= 0, ia += l.armature[j] >= 0;
  os << ", " << fv << " viscous, " << fc << " Coulomb (" << spec.friction.smooth_sign << ", v0 = "
     << spec.friction.velocity_scale << " rad/s), " << ia << " armature). Loss: " << spec.loss;
  if (spec.loss != "none") os << " (scale " << spec.loss_scale << " N m)";
  os << ". Initial guess: " << r.initial_source << ".\n\n";
  const auto& pre = r.preprocess;
  os << "Pre-processing: ";
  os << (pre.resample_dt > 0 ? "resampled to " + format_number(pre.resample_dt) + " s" : std::string("as logged"));
  if (pre.filter.enabled)
    os << "; Butterworth order " << pre.filter.order << ", cutoff " << pre.filter.cutoff << " Hz, forward-backward on q"
       << (pre.filter.torque ? " and tau" : "")
       << (r.cutoff_selection ? std::string(" (cutoff chosen by held-out validation, below)") : std::string());
  bool logged_qdot = true, logged_qddot = true;
  for (const auto* group : {&spec.logs, &spec.validation})
    for (const auto& log : *group) logged_qdot &= !log.qdot.empty(), logged_qddot &= !log.qddot.empty();
  os << "; qdot " << (logged_qdot ? "logged" : "by central differences") << ", qddot "
     << (logged_qddot ? "logged" : "by central differences") << "; trim " << pre.trim << " s; decimate " << pre.decimate << ".\n\n";
  os << "## Logs as read\n\n| log | rows | median step [s] | jitter | gaps | stale rows | q quantum per joint | qdot lag per joint [s] |\n"
        "|---|---|---|---|---|---|---|---|\n";
  for (const auto* group : {&r.identification, &r.validation})
    for (const LogFit& f : *group) {
      const LogDiagnostics& d = f.log.diagnostics;
      auto list = [](const std::vector<double>& v) {
        std::string out;
        for (double x : v) out += (out.empty() ? "" : ", ") + fixed(x, 3);
        return out.empty() ? std::string("-") : out;
      };
      os << "| " << f.log.name << " | " << f.log.raw_rows << " | " << fixed(d.median_dt, 4) << " | " << fixed(d.dt_jitter, 3)
         << " | " << d.gaps << " | " << d.stale_rows << " | " << list(d.q_quantum) << " | " << list(d.qdot_lag) << " |\n";
    }
  os << "\nWhat these mean and what to do about them is under Warnings.\n\n";
  os << "## Parameters\n\nstd: from the Ceres covariance, white residuals assumed; std (corr.): times sqrt("
     << fixed(r.correlation_factor, 4) << "), the variance inflation for the residuals' measured autocorrelation.\n\n";
  os << "| parameter | estimate | std | std (corr.) | OLS | initial |\n|---|---|---|---|---|---|\n";
  for (int k = 0; k < l.size; ++k)
    os << "| " << l.names[static_cast<std::size_t>(k)] << " | " << fixed(e.phi[k], 6) << " | " << fixed(e.phi_std[k], 3)
       << " | " << fixed(r.phi_std_correlated[k], 3) << " | " << fixed(r.ols[k], 6) << " | " << fixed(e.phi_initial[k], 6) << " |\n";
  os << "\nRegressor (column-scaled): rank " << r.excitation.rank << " of " << l.size << ", condition number "
     << fixed(r.excitation.condition_number, 4) << ". Residual std " << fixed(e.residual_sigma, 4) << " N m.\n\n";
  // The checks a fit's own error cannot make (docs/identification.md).
  if (std::isfinite(r.holdout.error))
    os << "Held out: the last quarter of each identification log, fitted without it (OLS), has a torque error of "
       << percent(r.holdout.error) << ", against " << percent(r.holdout.in_fit) << " in the fit of every sample"
       << (r.holdout.warned ? " (warned: the fit does not carry over)" : "") << ".\n";
  os << "Logged torques against the design's robot (least-squares factor, 1 for the right unit):";
  for (const auto* group : {&r.identification, &r.validation})
    for (const LogFit& f : *group) os << " " << f.log.name << " " << fixed(f.design_torque_scale, 4) << ";";
  os << "\n\n";
  os << "Solver: " << e.termination << " after " << e.iterations << " iterations, cost " << fixed(e.initial_cost, 6)
     << " -> " << fixed(e.final_cost, 6) << ", " << fixed(e.time_seconds, 3) << " s.\n\n";
  os << "## Torque errors\n\nEach cell: residual RMS per joint [N m], then ||residual|| / ||tau||.\n\n";
  os << "| log | role | measured RMS | identified |";
  for (const auto& c : r.comparisons) os << " " << c.name << " |";
  os << "\n|---|---|---|---|";
  for (std::size_t i = 0; i < r.comparisons.size(); ++i) os << "---|";
  os << "\n";
  auto row = [&](const LogFit& f, const std::string& role, std::size_t i, bool validation) {
    std::ostringstream m;
    for (Eigen::Index j = 0; j < f.metrics.measured_rms.size(); ++j)
      m << (j ? " / " : "") << std::fixed << std::setprecision(3) << f.metrics.measured_rms[j];
    os << "| " << f.log.name << " | " << role << " | " << m.str() << " | " << rms_cell(f.metrics) << " |";
    for (const auto& c : r.comparisons) os << " " << rms_cell(validation ? c.validation[i] : c.identification[i]) << " |";
    os << "\n";
  };
  for (std::size_t i = 0; i < r.identification.size(); ++i) row(r.identification[i], "identification", i, false);
  for (std::size_t i = 0; i < r.validation.size(); ++i) row(r.validation[i], "validation", i, true);
  filter_report(os, r);
  if (r.physical) {
    const PhysicalFit& pf = *r.physical;
    os << "\n## Physically consistent fit\n\nEvery body's mass properties are a real body's (log-Cholesky factor of its "
          "pseudo-inertia, Rucker and Wensing 2022); armatures >= 0. Torque errors beside the unconstrained fit "
          "(||residual|| / ||tau||):\n\n| log | role | unconstrained | physically consistent |\n|---|---|---|---|\n";
    for (std::size_t i = 0; i < r.identification.size(); ++i)
      os << "| " << r.identification[i].log.name << " | identification | " << percent(r.identification[i].metrics.relative_error)
         << " | " << percent(r.physical_identification[i].relative_error) << " |\n";
    for (std::size_t i = 0; i < r.validation.size(); ++i)
      os << "| " << r.validation[i].log.name << " | validation | " << percent(r.validation[i].metrics.relative_error) << " | "
         << percent(r.physical_validation[i].relative_error) << " |\n";
    os << "\n| link | mass [kg] | com [m] | inertia about the com Ixx, Iyy, Izz, Ixy, Ixz, Iyz [kg m^2] | armature [kg m^2] |\n"
          "|---|---|---|---|---|\n";
    const auto& joints = design.robot.chain->description().joints;
    for (std::size_t i = 0; i < pf.bodies.size(); ++i) {
      const BodyInertia& b = pf.bodies[i];
      os << "| " << joints[i].link << " | " << fixed(b.mass, 5) << " | " << fixed(b.com[0], 4) << ", " << fixed(b.com[1], 4)
         << ", " << fixed(b.com[2], 4) << " | " << fixed(b.inertia(0, 0), 4) << ", " << fixed(b.inertia(1, 1), 4) << ", "
         << fixed(b.inertia(2, 2), 4) << ", " << fixed(b.inertia(0, 1), 3) << ", " << fixed(b.inertia(0, 2), 3) << ", "
         << fixed(b.inertia(1, 2), 3) << " | " << fixed(pf.pi[static_cast<Eigen::Index>(10 * pf.bodies.size() + i)], 4) << " |\n";
    }
    os << "\nSolver: " << pf.termination << " after " << pf.iterations << " iterations, " << fixed(pf.time_seconds, 3)
       << " s. The torques determine only the base parameters; the other combinations stay near the description "
          "(a weak prior). Use the fit in a design with robot.inertial_parameters (docs/identification.md).\n";
    const auto& desc = design.robot.chain_base->descriptions;
    os << "\n## Base parameters\n\n| parameter | combines | unconstrained | physically consistent |\n|---|---|---|---|\n";
    for (int k = 0; k < l.theta_count; ++k)
      os << "| theta" << k + 1 << " | " << desc[static_cast<std::size_t>(k)] << " | " << fixed(e.phi[k], 6) << " | "
         << fixed(pf.phi[k], 6) << " |\n";
  }
  os << "\n## Warnings\n\n";
  if (r.warnings.empty() && r.filter_sensitivity.warnings.empty()) os << "None.\n";
  for (const auto& w : r.warnings) os << "- " << w << "\n";
  for (const auto& w : r.filter_sensitivity.warnings) os << "- " << w << "\n";
  return os.str();
}

}  // namespace mrac::identify
