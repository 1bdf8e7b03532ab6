// The baseline of Hajjir and Schwartz (paper, section 2) and computed torque (eqs. 3, 5).
#pragma once

#include <Eigen/Cholesky>

#include "control/controller.h"

namespace mrac {

// Observer (14) on the tracking error, saturated estimate x_bar = Sat(x_hat), control (11) in
// regressor form u = D_hat(q)(-K x_bar + qd'') + Y(q_bar, q_bar', 0) theta_hat, identifier
// (15a)-(15b) with the projection (16). D_hat is fixed at the initial estimate; only the
// parameters listed in spec.adapted change. State: x_hat (2n), eta (n), theta_hat (p).
class HajjirSchwartzController final : public Controller {
 public:
  HajjirSchwartzController(const RobotModel& model, const HajjirSchwartzSpec& spec,
                           const Eigen::VectorXd& theta_hat0);
  std::string name() const override { return "hajjir_schwartz"; }
  int num_states() const override { return 3 * n_ + p_; }
  void initial_state(double* x) const override;
  void evaluate(const ControlInput& in, const double* x, double* dx, Eigen::VectorXd& u) override;
  void theta_hat(const double* x, Eigen::VectorXd& out) const override;
  void velocity_estimate(const ControlInput& in, const double* x, Eigen::VectorXd& out) const override;

 private:
  const RobotModel& model_;
  HajjirSchwartzSpec spec_;
  Eigen::VectorXd theta_hat0_;
  std::vector<bool> adapted_;
  int n_, p_;
  Eigen::VectorXd xbar1_, xbar2_, qbar_, qbar_dot_, zero_, theta_, accel_, ybar_theta_, w_, dinv_w_, phi_;
  Eigen::MatrixXd D_, Y_;
  Eigen::LDLT<Eigen::MatrixXd> ldlt_;
};

// u = D(q) (qd'' - KD (q' - qd') - KP (q - qd)) + C(q, q') q' + g(q) with the plant's exact
// (nominal) parameters and measured velocity: the ideal of eq. (3), (5). No state.
class ComputedTorqueController final : public Controller {
 public:
  ComputedTorqueController(const RobotModel& model, const ComputedTorqueSpec& spec, const Eigen::VectorXd& theta);
  std::string name() const override { return "computed_torque"; }
  int num_states() const override { return 0; }
  void initial_state(double*) const override {}
  void evaluate(const ControlInput& in, const double* x, double* dx, Eigen::VectorXd& u) override;
  void theta_hat(const double*, Eigen::VectorXd& out) const override { out = theta_; }
  void velocity_estimate(const ControlInput& in, const double*, Eigen::VectorXd& out) const override {
    out = in.qdot;
  }

 private:
  const RobotModel& model_;
  ComputedTorqueSpec spec_;
  Eigen::VectorXd theta_, a_;
  Eigen::MatrixXd Y_;
};

}  // namespace mrac
