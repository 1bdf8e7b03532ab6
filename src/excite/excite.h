// The excitation design stage as a library call: a design in, the optimized periodic trajectory
// and its diagnostics out. run_excite_command (excite_command.h) writes the files.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "excite/excitation_problem.h"
#include "tune/optimizer.h"

namespace mrac::excite {

// A logged motion (an identify.log entry), evaluated the same way as the designed one.
struct LogEvaluation {
  std::string name, file;
  SampledTrajectory trajectory;   // after identify's pre-processing, t from 0
  Eigen::MatrixXd torque;         // the logged torque (filtered as identify filters it) [N m]
  Information information;        // samples: the log's own
  LimitReport reached;            // extremes, and margins to excite.limits
};

struct RandomBaseline {
  int candidates = 0;
  double best_condition = 0, median_condition = 0;  // over the candidates, made feasible
  double best_criterion = 0;                        // the optimizer's starting point
  Eigen::MatrixXd best_coefficients;                // 2N x n
};

struct ExcitationResult {
  Eigen::MatrixXd coefficients;     // 2N x n, of the final trajectory: (a_1..a_N, b_1..b_N) per joint
  SampledTrajectory trajectory;     // at sample_rate over all periods, t = 0 .. periods x period
  Eigen::MatrixXd torque;           // predicted along it [N m]
  Information designed, start;      // over one period at sample_rate, samples = rate x period x periods
  Eigen::VectorXd viscous_std_floor;  // per joint, for the designed samples (ExcitationProblem::viscous_std_floor)
  CandidateValue designed_value;    // on the optimization grid
  LimitReport limits;               // of trajectory
  RandomBaseline random;
  OptimizationResult optimization;  // in the unit box
  std::vector<LogEvaluation> logs;
  std::vector<std::string> notes;   // logs skipped and why, limits defaulted, ...
  double seconds = 0;
};

using ExciteProgress = std::function<void(const std::string& stage, int evaluation, double best, double seconds)>;

// Throws InputError for designs that cannot be excited as asked (excitation_problem.h).
ExcitationResult design_excitation(const Design& design, const ExciteSpec& spec, const identify::IdentifySpec& identify,
                                   const ExciteProgress& progress = {});
// The same on a problem already built (the command builds one for its outputs' names).
ExcitationResult design_excitation(const ExcitationProblem& problem, const ExciteProgress& progress = {});

}  // namespace mrac::excite
