// The excitation design problem (mrac excite): the constant problem built once from a design,
// separate from the per-thread workspace, so that evaluations are re-entrant. NLopt, the
// optimizer, stays out of this header.
//
// A candidate is z (joints x (2N - 2) free Fourier coefficients, fourier_series.h). It is made
// kinematically feasible by scaling each joint's coefficients down (never up) to its position,
// velocity and acceleration limits on the grid; the torque limits are a penalty in the objective
// and are enforced exactly on the final trajectory (finalize).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "excite/excite_spec.h"
#include "excite/fourier_series.h"
#include "identify/estimator.h"
#include "identify/identify_spec.h"

namespace mrac {
struct Design;
class RobotModel;
}  // namespace mrac

namespace mrac::excite {

// The information in one sampled trajectory about the identified parameters phi.
struct Information {
  double condition_number = 0;     // of W with unit-norm columns (as mrac identify reports it); inf when singular
  double log_det = 0;              // log det(W^T S^-1 W), S = diag(torque_noise^2) per row; -inf when singular
  Eigen::VectorXd predicted_std;   // per phi entry: sqrt(diag((W^T S^-1 W)^-1)) for `samples` samples [phi units]
  double samples = 0;              // the number of samples the prediction assumes
};

// Per joint, over the trajectory: the extreme values and the margin to each limit (limit - value,
// >= 0 when feasible; +inf when no limit).
struct LimitReport {
  Eigen::VectorXd q_min, q_max, qdot, qddot, torque;
  Eigen::VectorXd margin_q_min, margin_q_max, margin_qdot, margin_qddot, margin_torque;
  bool feasible = true;
};

struct CandidateValue {
  double objective = 0;         // criterion + torque penalty: what is minimized
  double criterion = 0;         // log(condition number), or -log det / m (D-optimal)
  double condition_number = 0;
  double log_det = 0;            // of the information matrix on the grid (grid samples, weighted)
  Eigen::VectorXd torque_ratio; // per joint: max |tau| / limit (0 without limit)
  bool feasible = false;        // torque within limits on the grid (kinematics always are)
  double amplitude = 1;         // common factor applied to meet the torque limits (torque_scaling)
};

class ExcitationWorkspace;

class ExcitationProblem {
 public:
  // Throws InputError when the design cannot be excited as asked (no robot.theta for torque
  // limits, holding q0 already exceeds a torque limit, ...).
  ExcitationProblem(const Design& design, const ExciteSpec& spec, const identify::IdentifySpec& identify);
  ~ExcitationProblem();

  int joints() const { return n_; }
  int dimension() const { return n_ * series_.free_variables(); }
  int parameters() const { return layout_.size; }
  const identify::ParameterLayout& layout() const { return layout_; }
  const identify::FrictionModel& friction() const { return identify_.friction; }
  const FourierSeries& series() const { return series_; }
  const ExciteSpec& spec() const { return spec_; }
  const Design& design() const { return design_; }
  const identify::IdentifySpec& identify_spec() const { return identify_; }
  const Eigen::VectorXd& grid() const { return grid_; }

  // Coefficients (2N x n) of z, before scaling.
  Eigen::MatrixXd coefficients(const Eigen::VectorXd& z) const;
  // Coefficients scaled per joint (factor <= 1) to the kinematic limits on `times`.
  Eigen::MatrixXd kinematic_scaled(const Eigen::MatrixXd& coefficients, const Eigen::VectorXd& times) const;

  // The objective of one candidate on the optimization grid (kinematic scaling included). ws: one
  // per caller; an evaluation runs threads() threads itself.
  CandidateValue evaluate(const Eigen::VectorXd& z, ExcitationWorkspace& ws) const;
  CandidateValue evaluate_coefficients(const Eigen::MatrixXd& coefficients, ExcitationWorkspace& ws) const;

  // The final trajectory's coefficients: kinematically scaled on `times` and then, if a torque
  // limit is exceeded there, scaled down together (bisection) until none is. Feasible on `times`.
  Eigen::MatrixXd finalize(const Eigen::MatrixXd& coefficients, const Eigen::VectorXd& times) const;

  // Predicted torque of the design's robot (theta, friction) along a trajectory: N x n [N m].
  Eigen::MatrixXd torque(const SampledTrajectory& s) const;
  LimitReport limits(const SampledTrajectory& s, const Eigen::MatrixXd& tau) const;
  // The information of a sampled trajectory, computed through mrac identify's own regression
  // and excitation analysis (the oracle path: QR and SVD, no normal equations).
  // `samples`: how many log samples the std prediction assumes (rows of s are scaled to it).
  Information information(const SampledTrajectory& s, double samples) const;
  // Per joint, a floor under the predicted std of viscous[j] [N m s/rad] that no trajectory
  // within |qdot_j| <= limits.qdot[j] can go below with `samples` samples, whatever its shape
  // and whatever else is identified: sigma_j / (sqrt(samples) B_j), where B_j = V_j (1 - s(V_j)/2)
  // (about V_j / 2) when Coulomb friction is identified on joint j with smooth sign s, and V_j
  // when it is not (docs/theory.md, "A floor under the viscous friction's std"). NaN where
  // viscous[j] is not identified.
  Eigen::VectorXd viscous_std_floor(double samples) const;

  // Threads an evaluation uses (spec.threads, or the machine's cores).
  int threads() const { return threads_; }

 private:
  friend class ExcitationWorkspace;
  const Design& design_;
  ExciteSpec spec_;
  identify::IdentifySpec identify_;
  identify::ParameterLayout layout_;
  FourierSeries series_;
  int n_ = 0, threads_ = 1;
  Eigen::VectorXd grid_, theta_;
  Eigen::MatrixXd Pq_, Pqd_, Pqdd_;      // grid x 2N
  bool torque_limited_ = false;
  std::vector<std::vector<int>> active_;  // per joint: the columns of W its rows can fill
  void find_active_columns();
  template <typename F>
  void for_chunks(ExcitationWorkspace& ws, F&& run_chunk) const;
  // Max over joints and grid of |tau_j| / limit_j along q0 + alpha (the workspace's motion).
  double torque_ratio(ExcitationWorkspace& ws, double alpha) const;
  // The largest alpha in [0, 1] (bisection) with torque_ratio <= 1.
  double torque_feasible_amplitude(ExcitationWorkspace& ws) const;
  std::unique_ptr<RobotModel> model_;    // for the single-threaded helpers (torque, information)
};

// Mutable scratch for evaluate(): a robot model of its own (chains keep workspace inside), and
// the regressor block of each chunk of the grid.
class ExcitationWorkspace {
 public:
  explicit ExcitationWorkspace(const ExcitationProblem& problem);
  ~ExcitationWorkspace();

 private:
  friend class ExcitationProblem;
  struct Chunk;
  std::vector<std::unique_ptr<Chunk>> chunks_;
  Eigen::MatrixXd Q_, Qd_, Qdd_, G_, Gw_;
  std::vector<Eigen::MatrixXd> Gj_;  // per joint, on its active columns
};

}  // namespace mrac::excite
