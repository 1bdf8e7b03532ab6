// The `excite` section of a design file, read strictly (docs/excitation.md has the schema).
#pragma once

#include <Eigen/Core>
#include <string>

#include "tune/tune_spec.h"

namespace mrac {
struct Design;
}

namespace mrac::excite {

// Limits the whole trajectory must respect, per joint. A torque limit of +inf: none.
struct ExciteLimits {
  Eigen::VectorXd q_min, q_max;  // [rad] (m for prismatic joints)
  Eigen::VectorXd qdot;          // max |qdot| [rad/s]
  Eigen::VectorXd qddot;         // max |qddot| [rad/s^2]
  Eigen::VectorXd torque;        // max |tau| [N m], predicted by the design's robot model with its friction
  std::string torque_source;     // "excite.limits.torque", "scenario.torque_limit" or "none"
};

struct ExciteSpec {
  int harmonics = 5;             // per joint, >= 2
  double period = 10;            // [s] of the base harmonic
  int periods = 1;               // repetitions written to the trajectory
  Eigen::VectorXd q0;            // rest position, start and end [rad]
  std::string criterion = "condition_number";  // or "d_optimal"
  ExciteLimits limits;
  int grid_points = 2000;        // per period: where criterion and constraints are evaluated
  double sample_rate = 1000;     // [Hz] rows of trajectory.csv, and of the log the std prediction assumes
  Eigen::VectorXd torque_noise;  // [N m] per joint: std of the logged torque (prediction, D-optimal weights)
  StageSpec global, local;       // NLopt stages
  // criterion "condition_number": the optimizer minimizes a smooth stand-in, the ratio of the
  // power means of order +-smoothing of the eigenvalues (0: the exact max / min ratio).
  double smoothing = 16;
  int local_restarts = 0;       // the local stage run again from its result, each with its budget
  unsigned seed = 1;
  int threads = 0;               // 0: the machine's cores; results do not depend on it
  int random_candidates = 100;   // random feasible trajectories evaluated for comparison
  // Torque limits inside the optimization: true scales each candidate's amplitude down until it
  // is feasible (every candidate is, at ~10 torque passes per evaluation); false only penalizes.
  bool torque_scaling = true;
  double torque_penalty = 100;   // weight of sum_j max(0, max|tau_j| / limit_j - 1)^2 in the objective
  bool plots = true;
  std::string effective_design;  // the design's effective JSON, with this section's defaults made explicit
};

// Reads design.excite_json. Errors: InputError "<design file>: excite.<path>: <rule>".
ExciteSpec read_excite_spec(const Design& design);

}  // namespace mrac::excite
