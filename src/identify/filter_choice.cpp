#include "identify/filter_choice.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "common/error.h"
#include "robot/robot_model.h"

namespace mrac::identify {

namespace {

// The rows of the samples with mask[i] == keep (sample-major, `joints` rows per sample).
Regression select_samples(const Regression& r, const std::vector<bool>& mask, bool keep, int joints) {
  Eigen::Index count = 0;
  for (bool m : mask) count += m == keep;
  Regression out;
  out.W.resize(count * joints, r.W.cols());
  out.y.resize(count * joints);
  Eigen::Index at = 0;
  for (std::size_t i = 0; i < mask.size(); ++i) {
    if (mask[i] != keep) continue;
    const Eigen::Index row = static_cast<Eigen::Index>(i) * joints;
    out.W.middleRows(at, joints) = r.W.middleRows(row, joints);
    out.y.segment(at, joints) = r.y.segment(row, joints);
    at += joints;
  }
  return out;
}

Eigen::VectorXd select_entries(const Eigen::VectorXd& y, const std::vector<bool>& mask, bool keep, int joints) {
  Eigen::Index count = 0;
  for (bool m : mask) count += m == keep;
  Eigen::VectorXd out(count * joints);
  Eigen::Index at = 0;
  for (std::size_t i = 0; i < mask.size(); ++i)
    if (mask[i] == keep) {
      out.segment(at, joints) = y.segment(static_cast<Eigen::Index>(i) * joints, joints);
      at += joints;
    }
  return out;
}

// The torque of a processed log as the regression's y (sample-major).
Eigen::VectorXd torque_rows(const ProcessedLog& log) {
  const Eigen::Index N = log.tau.rows(), n = log.tau.cols();
  Eigen::VectorXd y(N * n);
  for (Eigen::Index i = 0; i < N; ++i)
    for (Eigen::Index j = 0; j < n; ++j) y[i * n + j] = log.tau(i, j);
  return y;
}


std::string list_hz(const std::vector<double>& v) {
  std::string out;
  for (double x : v) out += (out.empty() ? "" : ", ") + format_number(x);
  return out + " Hz";
}

std::string shown(double x) {
  // 4 significant digits for the warning line
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4g", x);
  return buffer;
}

}  // namespace

bool held_out_sample(Eigen::Index i, Eigen::Index samples) {
  const Eigen::Index block = (kValidationBlocks * i) / std::max<Eigen::Index>(1, samples);
  return block % kHeldOutEvery == kHeldOutEvery - 1;
}

Estimate refit(const Regression& stacked, const RefitSetup& setup, const LeastSquares* least,
               const Eigen::VectorXd* start) {
  const LeastSquares own = least ? LeastSquares{} : least_squares(stacked);
  const LeastSquares& ls = least ? *least : own;
  const Eigen::VectorXd initial = start                   ? *start
                                  : setup.initial == "ols" ? ordinary_least_squares(ls)
                                                           : setup.design_initial;
  EstimationOptions options = setup.options;
  options.covariance = false;
  if (options.loss != "none") return estimate_parameters(stacked, setup.layout, initial, options, {}, ls);
  // Plain least squares, constrained or not: the same minimum from the m x m triangular factor
  // (||W phi - y||^2 = ||R S phi - Q^T y||^2 + const), at a fraction of the time on long logs.
  // (The main fit keeps its per-sample rows when constrained; the optima agree to the solver's
  // tolerance.) final_cost is then that of the compressed problem.
  const Regression compressed = compress(ls);
  return estimate_parameters(compressed, setup.layout, initial, options, {}, least_squares(compressed));
}

std::vector<double> usable_candidates(const FilterSpec& filter, const std::vector<const RawLog*>& logs,
                                      const std::string& design_source, std::vector<double>* dropped) {
  const std::string path = design_source + ": identify.preprocess.filter.cutoff";
  double nyquist = std::numeric_limits<double>::infinity();
  const RawLog* slowest = nullptr;
  for (const RawLog* log : logs)
    if (log->nyquist() < nyquist) nyquist = log->nyquist(), slowest = log;
  std::vector<double> kept;
  for (std::size_t k = 0; k < filter.candidates.size(); ++k) {
    const double c = filter.candidates[k];
    if (c < nyquist) {
      kept.push_back(c);
    } else if (filter.automatic) {
      if (dropped) dropped->push_back(c);
    } else {
      fail(path + "[" + std::to_string(k) + "]",
           "the candidate cutoff " + format_number(c) + " Hz is not below the Nyquist frequency " +
               format_number(nyquist) + " Hz of " + slowest->file + millisecond_hint(slowest->diagnostics));
    }
  }
  std::sort(kept.begin(), kept.end());
  kept.erase(std::unique(kept.begin(), kept.end()), kept.end());
  if (kept.empty())
    fail(path, "\"auto\": none of the candidate cutoffs " + list_hz(filter.candidates) +
                   " is below the Nyquist frequency " + format_number(nyquist) + " Hz of " + slowest->file +
                   millisecond_hint(slowest->diagnostics) + "; give a list of cutoffs below it");
  return kept;
}

CutoffSelection select_cutoff(const std::vector<const RawLog*>& identification, const PreprocessSpec& pre,
                              const std::vector<double>& candidates, const RefitSetup& setup) {
  const int n = setup.layout.joints;
  CutoffSelection s;
  s.automatic = pre.filter.automatic;
  s.candidates = candidates;
  s.reference_cutoff = candidates.back();
  s.reference_filtered = pre.filter.torque;

  // The basis every candidate is scored on: the held-out torque as pre-processed at the highest
  // candidate (or unfiltered when the torque is not filtered), per log, and the split.
  PreprocessSpec reference = pre;
  reference.filter.cutoff = s.reference_cutoff;
  std::vector<Eigen::VectorXd> reference_y;
  std::vector<std::vector<bool>> masks;
  for (const RawLog* log : identification) {
    const ProcessedLog p = process_log(*log, reference, setup.min_samples);
    reference_y.push_back(torque_rows(p));
    std::vector<bool> mask(static_cast<std::size_t>(p.t.size()));
    for (Eigen::Index i = 0; i < p.t.size(); ++i) mask[static_cast<std::size_t>(i)] = held_out_sample(i, p.t.size());
    for (bool m : mask) (m ? s.held_out_samples : s.training_samples) += 1;
    masks.push_back(std::move(mask));
  }

  double best = std::numeric_limits<double>::infinity();
  for (double cutoff : candidates) {
    PreprocessSpec candidate = pre;
    candidate.filter.cutoff = cutoff;
    std::vector<Regression> training, held;
    Eigen::VectorXd ref_parts;  // stacked reference torque of the held-out samples
    std::vector<Eigen::VectorXd> refs;
    for (std::size_t k = 0; k < identification.size(); ++k) {
      const ProcessedLog p = process_log(*identification[k], candidate, setup.min_samples);
      const Regression r = build_regression(*setup.model, setup.layout, setup.friction, p);
      training.push_back(select_samples(r, masks[k], false, n));
      held.push_back(select_samples(r, masks[k], true, n));
      refs.push_back(select_entries(reference_y[k], masks[k], true, n));
    }
    Regression joined_train, joined_test;
    const Regression& train = stacked(training, joined_train);
    const Regression& test = stacked(held, joined_test);
    Eigen::Index rows = 0;
    for (const auto& r : refs) rows += r.size();
    ref_parts.resize(rows);
    Eigen::Index at = 0;
    for (const auto& r : refs) ref_parts.segment(at, r.size()) = r, at += r.size();

    CutoffCandidate c;
    c.cutoff = cutoff;
    c.phi = refit(train, setup).phi;
    const Eigen::VectorXd predicted = test.W * c.phi;
    c.validation_error = (ref_parts - predicted).norm() / ref_parts.norm();
    c.validation_error_own = (test.y - predicted).norm() / test.y.norm();
    c.training_error = (train.y - train.W * c.phi).norm() / train.y.norm();
    if (c.validation_error < best) best = c.validation_error, s.chosen = cutoff;
    s.results.push_back(std::move(c));
  }
  if (!(s.chosen > 0)) s.chosen = candidates.back();  // every error NaN (a zero torque): the least smoothing
  return s;
}

FilterSensitivity filter_sensitivity(const std::vector<const RawLog*>& identification, const PreprocessSpec& pre,
                                     const RefitSetup& setup, const Eigen::VectorXd& phi, const Eigen::VectorXd& std,
                                     double relative_error) {
  FilterSensitivity f;
  if (!pre.filter.enabled) {
    f.note = "no filter (identify.preprocess.filter absent)";
    return f;
  }
  f.cutoff = pre.filter.cutoff;
  double nyquist = std::numeric_limits<double>::infinity();
  for (const RawLog* log : identification) nyquist = std::min(nyquist, log->nyquist());
  f.second_cutoff = std::min(kSensitivityFactor * f.cutoff, kSensitivityNyquistShare * nyquist);
  if (!(f.second_cutoff > f.cutoff * (1 + 1e-9))) {
    f.note = "the cutoff " + format_number(f.cutoff) + " Hz is within " +
             format_number(100 * (1 - kSensitivityNyquistShare)) + " % of the Nyquist frequency " +
             format_number(nyquist) + " Hz: no higher cutoff to compare with";
    return f;
  }
  PreprocessSpec second = pre;
  second.filter.cutoff = f.second_cutoff;
  std::vector<Regression> parts;
  for (const RawLog* log : identification)
    parts.push_back(build_regression(*setup.model, setup.layout, setup.friction, process_log(*log, second, setup.min_samples)));
  Regression joined;
  const Regression& all = stacked(parts, joined);
  const LeastSquares least = least_squares(all);
  const Estimate second_fit = refit(all, setup, &least, &phi);
  f.computed = true;
  f.phi = phi;
  f.phi_second = second_fit.phi;
  f.shift = f.phi_second - phi;
  // The second fit's std as the estimator computes it (residual variance times the inverse
  // normal matrix, the same as Ceres' covariance at an interior optimum), inflated by its own
  // residual correlation like phi_std_correlated.
  {
    const int m = setup.layout.size;
    const double dof = std::max<double>(1.0, static_cast<double>(all.W.rows() - m));
    const double rss = setup.options.loss == "none" ? (all.y - all.W * f.phi_second).squaredNorm()
                                                    : 2 * second_fit.final_cost;
    const double inflation = correlation_factor(parts, setup.layout.joints, f.phi_second);
    // (W^T W)^+ from the column-scaled triangular factor: W S^-1 = Q R, so (W^T W)^+ = S^-1 (R^T R)^+ S^-1.
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(least.R, Eigen::ComputeFullV);
    const Eigen::VectorXd sv = svd.singularValues();
    Eigen::VectorXd inverse_sq = Eigen::VectorXd::Zero(m);
    for (int i = 0; i < m; ++i)
      if (sv[i] > kRankTolerance * sv[0]) inverse_sq[i] = 1 / (sv[i] * sv[i]);
    const Eigen::MatrixXd V = svd.matrixV();
    f.std_second.resize(m);
    for (int k = 0; k < m; ++k)
      f.std_second[k] = std::sqrt(rss / dof * inflation * (V.row(k).array().square() * inverse_sq.transpose().array()).sum()) /
                        least.scales[k];
  }
  f.std_main = std;
  f.std = std.cwiseMin(f.std_second);
  for (Eigen::Index k = 0; k < std.size(); ++k)
    if (!std::isfinite(std[k])) f.std[k] = std[k];  // not identifiable: no std, never flagged
  f.shift_in_std = f.shift.cwiseQuotient(f.std);
  f.relative_error = relative_error;
  f.relative_error_second = (all.y - all.W * f.phi_second).norm() / all.y.norm();
  // The shift says that the estimate depends on the cutoff, not which of the two is right: the
  // lower one may remove motion (bias), the higher one may let in noise the model lacks.
  const std::string remedy =
      pre.filter.candidates.empty()
          ? "the estimate depends on the cutoff: let held-out validation choose it (identify.preprocess.filter.cutoff "
            "\"auto\"), or raise it if the motion has content near " + format_number(f.cutoff) + " Hz"
          : "the estimate depends on the cutoff although this one predicts held-out torque best: count a bias of this "
            "size beside the std, or add candidates between " + format_number(f.cutoff) + " and " +
            format_number(f.second_cutoff) + " Hz";
  for (Eigen::Index k = 0; k < phi.size(); ++k) {
    const double z = f.shift_in_std[k];
    if (!std::isfinite(z) || std::abs(z) <= kSensitivityThreshold) continue;
    // A shift at the rounding of the estimate is no dependence on the cutoff (a log of constant
    // torque fits to a std of 1e-18, so that a shift of 1e-15 counts hundreds of std).
    if (std::abs(f.shift[k]) <= kShiftRounding * std::max(std::abs(phi[k]), std::abs(f.phi_second[k]))) continue;
    const std::string& name = setup.layout.names[static_cast<std::size_t>(k)];
    f.flagged.push_back(name);
    f.warnings.push_back("filter cutoff " + format_number(f.cutoff) + " Hz: " + name + " = " + shown(phi[k]) +
                         ", but " + shown(f.phi_second[k]) + " at " + format_number(f.second_cutoff) +
                         " Hz, a shift of " + shown(z) + " std (std " + shown(f.std[k]) + "); " + remedy);
  }
  return f;
}

}  // namespace mrac::identify
