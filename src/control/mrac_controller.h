// The paper's MRAC (section 3). State, in this order: w1, w2 (n each), observer qhat, qhat_dot
// (n each), the estimate: theta_hat (p), or for a chain with projection.physically_consistent the
// standard parameters pi_hat (11 n) whose K pi_hat is theta_hat (control/physical_projection.h);
// then the zeta filter states (3 n p: W_phi has order 3) and, with spec.saturation == applied, the
// filters of the saturation deficit (3 n). The torque reads the states before the filters only.
#pragma once

#include <Eigen/Cholesky>

#include <memory>

#include "control/controller.h"
#include "control/physical_projection.h"
#include "synth/mrac_synthesis.h"

namespace mrac {

class MracController final : public Controller {
 public:
  MracController(const RobotModel& model, const MracSpec& spec, const SynthesisResult& gains,
                 const Eigen::VectorXd& theta_hat0, const Eigen::VectorXd& torque_limit,
                 const PhysicalEstimate* physical = nullptr);  // required with physically_consistent
  std::string name() const override { return "mrac"; }
  int num_states() const override;
  int output_states() const override { return 4 * n_ + e_; }  // up to the estimate's end
  int estimate_offset() const { return 4 * n_; }              // where theta_hat or pi_hat starts
  void initial_state(double* x) const override;
  void evaluate(const ControlInput& in, const double* x, double* dx, Eigen::VectorXd& u) override;
  // Eqs. (18) and (24)-(25) alone: the filters' and the estimate's derivatives are not computed.
  void torque(const ControlInput& in, const double* x, double* dx_scratch, Eigen::VectorXd& u) override;
  void theta_hat(const double* x, Eigen::VectorXd& out) const override;
  void velocity_estimate(const ControlInput& in, const double* x, Eigen::VectorXd& out) const override;
  // A chain's physically consistent estimate: eq. (16) in the right-hand side, the bodies and
  // armatures by projection after each step (ChainPhysicalProjection::project). Should the
  // projection run out of its work bound, it bisects towards the last estimate of the
  // integration it moved into the set (pi_hat0 at first), as the discrete controller does; an
  // output's projection leaves that point as it is.
  bool projects() const override { return physical_ != nullptr; }
  bool project_state(double* x, bool output = false) override;
  std::optional<ProjectionWork> projection_work() const override {
    return physical_ ? std::optional(physical_->work()) : std::nullopt;
  }

 private:
  const RobotModel& model_;
  MracSpec spec_;
  SynthesisResult gains_;
  Eigen::VectorXd theta_hat0_;
  std::unique_ptr<ChainPhysicalProjection> physical_;  // null: theta_hat is the state
  Eigen::VectorXd estimate0_;  // the initial estimate state: theta_hat0, or its physical pi_hat0
  Eigen::VectorXd inside_;     // project_state()'s fallback point: the last step's estimate it left in the set
  Eigen::VectorXd torque_limit_;  // [N m] per joint, 0: none (the actuators' limits, known to the controller)
  static constexpr int kOrder = 3;  // of W_phi, hence of each zeta filter
  int n_ = 0, p_ = 0, e_ = 0;  // joints, parameters, estimate states (p or 11 n)
  std::vector<Eigen::VectorXd> phi_den_, phi_num_;  // ascending: a0..a_{m-1}, b0..b_{m-1}
  // Scratch, sized once.
  Eigen::VectorXd qhat_dot_, v_, ev_, theta_, zeta_ev_, deficit_, descent_;
  Eigen::MatrixXd Y_, Dhat_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  // v_, qhat_dot_, theta_, Y_ and the torque u at (in, x).
  void compute_torque(const ControlInput& in, const double* x, Eigen::VectorXd& u);
  void deficit_filters(const Eigen::VectorXd& q, const double* s, double* ds);
};

}  // namespace mrac
