// The baseline of Hajjir and Schwartz (paper, section 2) as a discrete-time program, called once
// per sample period T (docs/theory.md, "Discrete-time controller"): per joint the reference model
// W_m, the observer (14) with inputs (e_k, K x_bar_k) and the filter eta of (15a) with inputs
// (x_bar2_k, K x_bar_k), each discretized for inputs held over the period (ZOH or Tustin); the
// torque (11) from the sample; one Euler step of the identifier (15b) with the projection (16),
// clipped to [a - delta, b + delta], for the adapted parameters. State: per joint W_m's states
// then x_hat1, x_hat2, eta; then theta_hat (p). No allocation in update() or evaluate().
#pragma once

#include <Eigen/Cholesky>
#include <vector>

#include "common/transfer_function.h"
#include "control/controller.h"
#include "control/discretization.h"

namespace mrac {

class DiscreteHajjirSchwartzController final : public Controller {
 public:
  // reference_models: W_m per joint (normalized: unit DC gain, relative degree >= 2); T [s] > 0.
  DiscreteHajjirSchwartzController(const RobotModel& model, const HajjirSchwartzSpec& spec,
                                   const Eigen::VectorXd& theta_hat0, const std::vector<TransferFunction>& reference_models,
                                   double T, Discretization method);
  std::string name() const override { return "hajjir_schwartz"; }
  int num_states() const override { return num_states_; }
  void initial_state(double* x) const override;
  void evaluate(const ControlInput& in, const double* x, double* dx, Eigen::VectorXd& u) override;
  void theta_hat(const double* x, Eigen::VectorXd& out) const override;
  // q_d' + x_hat2 of the state after the latest update [rad/s].
  void velocity_estimate(const ControlInput& in, const double* x, Eigen::VectorXd& out) const override;
  bool discrete() const override { return true; }
  void update(const ControlInput& in, double* x, Eigen::VectorXd& u) override;

 private:
  struct Joint {
    int ref_order = 0, offset = 0;      // W_m's states, then x_hat1, x_hat2, eta
    Eigen::MatrixXd ref_Phi;            // W_m: z+ = Phi z + Gamma r
    Eigen::VectorXd ref_Gamma;
    Eigen::RowVectorXd c0, c1, c2;      // q_d = c0 z, q_d' = c1 z, q_d'' = c2 z + c2b r
    double c2b = 0;
    Eigen::Matrix2d obs_Phi, obs_Gamma;  // (x_hat1, x_hat2), inputs (e, K x_bar)
    double eta_phi = 0;                  // eta+ = eta_phi eta + eta_gamma . (x_bar2, K x_bar)
    Eigen::Vector2d eta_gamma;
  };
  const RobotModel& model_;
  HajjirSchwartzSpec spec_;
  Eigen::VectorXd theta_hat0_;
  std::vector<bool> adapted_;
  double T_;
  int n_ = 0, p_ = 0, th_offset_ = 0, num_states_ = 0;
  std::vector<Joint> joints_;
  // Scratch, sized once.
  Eigen::VectorXd e_, xbar1_, xbar2_, kxbar_, qd_ddot_, qbar_, qbar_dot_, zero_, theta_, accel_, w_, dinv_w_, phi_, u_last_;
  Eigen::MatrixXd D_, Y_;
  Eigen::LDLT<Eigen::MatrixXd> ldlt_;
};

}  // namespace mrac
