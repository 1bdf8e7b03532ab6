// The identification stage as a library call: logs in, estimate and its diagnostics out.
// run_identify_command (identify_command.h) wraps it with file outputs.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "identify/estimator.h"
#include "identify/filter_choice.h"
#include "identify/identify_spec.h"
#include "identify/log_data.h"
#include "identify/physical_fit.h"

#include <optional>

namespace mrac {
struct Design;
}

namespace mrac::identify {

struct LogFit {
  ProcessedLog log;
  Regression regression;
  Metrics metrics;   // of the identified parameters
  // The least-squares factor from the torques the design's robot predicts for this log's motion
  // to the logged ones (1 for a right model in the right unit; NaN without a robot.theta).
  double design_torque_scale = std::numeric_limits<double>::quiet_NaN();
};

struct Comparison {
  std::string name;
  Eigen::VectorXd phi;
  std::vector<Metrics> identification, validation;  // per log
  Metrics identification_stacked;
};

// Whether the fit carries over within the logs: ordinary least squares on the first 3/4 of every
// identification log's samples, its relative torque error on the last quarter, against the full
// fit's on that quarter. A log that excites too little (too short, too little motion) fits
// its own samples with parameters that predict nothing: the first error far above the second.
struct HoldoutCheck {
  double fraction = 0.25;                                     // of each log's samples, its end
  double error = std::numeric_limits<double>::quiet_NaN();    // ||residual|| / ||tau|| there, fitted without it
  double in_fit = std::numeric_limits<double>::quiet_NaN();   // the same with the fit of all samples
  bool warned = false;
};

struct IdentificationResult {
  ParameterLayout layout;
  FrictionModel friction;
  std::vector<LogFit> identification, validation;
  Metrics identification_stacked;
  Excitation excitation;
  Eigen::VectorXd ols;            // ordinary least squares on the stacked logs
  HoldoutCheck holdout;
  std::string initial_source;     // "design" or "ols"
  Estimate estimate;
  double correlation_factor = 1;  // variance inflation for correlated residuals (estimator.h)
  Eigen::VectorXd phi_std_correlated;  // sqrt(correlation_factor) phi_std
  std::vector<Comparison> comparisons;
  std::vector<std::string> warnings;
  double preprocessing_seconds = 0;
  // The pre-processing used: spec.preprocess with the cutoff chosen when it was "auto" or a list.
  PreprocessSpec preprocess;
  std::optional<CutoffSelection> cutoff_selection;  // when the cutoff was chosen
  double cutoff_selection_seconds = 0;
  // The fit repeated at a higher cutoff (filter_choice.h); its warnings are not in `warnings`
  // (they go to warn() and to filter_sensitivity.warnings).
  FilterSensitivity filter_sensitivity;
  double filter_sensitivity_seconds = 0;
  // Serial chains: the physically consistent fit of the standard parameters, and its errors.
  std::optional<PhysicalFit> physical;
  std::vector<Metrics> physical_identification, physical_validation;
  Metrics physical_stacked;
};

IdentificationResult identify(const Design& design, const IdentifySpec& spec);

// The held-out check of the fits' regressions (n joints: each sample is n rows of W), against
// phi_full (the fit of every sample). warned: the quarter's error above 2 x in_fit and
// in_fit + 0.02 (identify.cpp says why).
HoldoutCheck holdout_check(const std::vector<LogFit>& fits, int n, const Eigen::VectorXd& phi_full);

// identified.json and report.md contents.
std::string result_to_json(const Design& design, const IdentifySpec& spec, const IdentificationResult& result);
std::string result_report(const Design& design, const IdentifySpec& spec, const IdentificationResult& result);

}  // namespace mrac::identify
