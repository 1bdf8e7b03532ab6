// The low-pass filter's cutoff checked and chosen from the data (issue 13):
// - filter sensitivity: the fit repeated at a second, higher cutoff, and each parameter's shift
//   between the two fits compared with its std (a cutoff that biases the estimate moves it);
// - cutoff selection: for each candidate cutoff, a fit on a training part of the identification
//   logs and its torque prediction error on the held-out part, all candidates scored against the
//   same held-out torque (the reference pre-processing below), so that a low cutoff cannot win by
//   smoothing the torque it is scored against.
// docs/identification.md ("Choosing and checking the filter cutoff") derives the choices.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "identify/estimator.h"
#include "identify/identify_spec.h"
#include "identify/log_data.h"

namespace mrac {
class RobotModel;
}

namespace mrac::identify {

// The second cutoff of the sensitivity check: kSensitivityFactor times the chosen one, at most
// kSensitivityNyquistShare of the lowest Nyquist frequency of the identification logs. Half an
// octave up: it passes the band just above the cutoff where a too-low cutoff removes the motion's
// content, while admitting (1.5^5 = 7.6 times) less differentiated position noise than an octave.
inline constexpr double kSensitivityFactor = 1.5;
inline constexpr double kSensitivityNyquistShare = 0.9;
// A parameter is flagged when |shift| > kSensitivityThreshold std, std the smaller of the two
// fits' correlated std (phi_std_correlated of the main fit; the same formula for the second): a
// too-low cutoff inflates its own fit's residual, and so its std, by the bias it causes, which
// would hide that bias behind the main fit's std.
inline constexpr double kSensitivityThreshold = 1.0;
// ... and beyond this share of the estimate's size: below it, a shift is rounding (a few hundred
// ulps of 1e-16), whatever its number of std.
inline constexpr double kShiftRounding = 1e-12;
// The held-out split of every identification log, the same for each: its samples (after trim
// and decimation) in kValidationBlocks consecutive equal blocks; block b is held out when
// b % kHeldOutEvery == kHeldOutEvery - 1 (blocks 4 and 8 of 8: 25 %, one in the middle, one at the
// end), the rest trains.
inline constexpr int kValidationBlocks = 8;
inline constexpr int kHeldOutEvery = 4;
bool held_out_sample(Eigen::Index i, Eigen::Index samples);

// What every fit of these checks shares with the main fit: the model, the parameters, the
// estimator's options and initial guess (spec.initial); the covariance is not computed.
struct RefitSetup {
  const RobotModel* model = nullptr;
  ParameterLayout layout;
  FrictionModel friction;
  EstimationOptions options;
  std::string initial = "ols";          // "ols" or "design"
  Eigen::VectorXd design_initial;       // phi of robot.theta / robot.friction when "design"
  int min_samples = 10;
};
// The fit of the stacked regression (OLS, or the Ceres fit when it differs: a loss or the
// two-link constraint), without covariance. least: least_squares(stacked), or null. start: the
// initial guess instead of setup.initial's (the sensitivity refit starts from the main estimate,
// so that a robust loss converges in a few iterations to the optimum nearest to it).
Estimate refit(const Regression& stacked, const RefitSetup& setup, const LeastSquares* least = nullptr,
               const Eigen::VectorXd* start = nullptr);

struct CutoffCandidate {
  double cutoff = 0;                  // [Hz]
  double validation_error = 0;        // ||tau_ref - W phi|| / ||tau_ref|| on the held-out samples
  double validation_error_own = 0;    // the same against the candidate's own filtered torque (not fair)
  double training_error = 0;          // on the training samples, against the candidate's own torque
  Eigen::VectorXd phi;                // fitted on the training samples
};

struct CutoffSelection {
  bool automatic = false;             // "auto" (else an explicit list)
  std::vector<double> candidates;     // the ones tried [Hz], ascending
  std::vector<double> dropped;        // "auto" candidates not below some log's Nyquist frequency
  double reference_cutoff = 0;        // [Hz] the held-out torque's filter (highest candidate)
  bool reference_filtered = true;     // false when filter.torque is false: the raw torque
  std::vector<CutoffCandidate> results;  // per candidate
  double chosen = 0;                  // [Hz] the lowest validation error (the lower cutoff on a tie)
  std::size_t training_samples = 0, held_out_samples = 0;  // over all identification logs
};

// Candidates to try (spec.filter.candidates) checked against every log's Nyquist frequency (all
// logs, since the chosen cutoff filters the validation logs too): "auto" drops those not below it
// and fails when none is left; an explicit list fails on any. Errors name
// "<design>: identify.preprocess.filter.cutoff" (or ".cutoff[k]").
std::vector<double> usable_candidates(const FilterSpec& filter, const std::vector<const RawLog*>& logs,
                                      const std::string& design_source, std::vector<double>* dropped);

CutoffSelection select_cutoff(const std::vector<const RawLog*>& identification, const PreprocessSpec& pre,
                              const std::vector<double>& candidates, const RefitSetup& setup);

struct FilterSensitivity {
  bool computed = false;
  std::string note;                   // why not, when not computed
  double cutoff = 0, second_cutoff = 0;  // [Hz]
  Eigen::VectorXd phi, phi_second, shift;   // per parameter
  Eigen::VectorXd std_main, std_second;     // correlated std of each fit (NaN: not identifiable)
  Eigen::VectorXd std, shift_in_std;        // std = min(std_main, std_second); shift / std
  std::vector<std::string> flagged;   // names of the parameters with |shift| > threshold std
  std::vector<std::string> warnings;  // one line per flagged parameter (also sent to warn())
  double relative_error = 0, relative_error_second = 0;  // identification logs, each fit on its own filtering
};

FilterSensitivity filter_sensitivity(const std::vector<const RawLog*>& identification, const PreprocessSpec& pre,
                                     const RefitSetup& setup, const Eigen::VectorXd& phi, const Eigen::VectorXd& std,
                                     double relative_error);

}  // namespace mrac::identify
