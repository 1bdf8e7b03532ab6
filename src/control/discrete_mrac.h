// The MRAC of section 3 as the program a robot runs: called once per sample period T with the
// measured q and the reference r, it returns the torque to hold until the next sample. The
// linear parts (the reference model W_m, the filters (19), the observer (31), the zeta filters
// W_phi (38) and, for saturation_adaptation "applied", the deficit filters) are discretized
// exactly for held inputs (ZOH) or by Tustin; the adaptation law is integrated by one Euler step
// per sample, after which the estimate is put back inside the projection's reach
// [a - delta, b + delta] and, for the two-link arm's physical projection, inside
// det M >= inertia_det_min. docs/theory.md, "Discrete-time controller".
// State layout (one vector, so the simulator logs it as any controller's): per joint the
// reference model, w1, w2, q_hat, q_hat_dot, then the zeta filters (3 n p), the deficit filters
// (3 n, "applied" only), theta_hat (p) or, for a chain's physically consistent estimate, pi_hat
// (11 n; control/physical_projection.h). No allocation in update() or evaluate().
#pragma once

#include <Eigen/Cholesky>
#include <vector>

#include <memory>

#include "control/controller.h"
#include "control/physical_projection.h"
#include "control/discretization.h"
#include "synth/mrac_synthesis.h"

namespace mrac {

class DiscreteMracController final : public Controller {
 public:
  // T: sample period [s] > 0. torque_limit: per joint [N m], 0 for none.
  DiscreteMracController(const RobotModel& model, const MracSpec& spec, const SynthesisResult& gains,
                         const Eigen::VectorXd& theta_hat0, const Eigen::VectorXd& torque_limit, double T,
                         Discretization method,
                         const PhysicalEstimate* physical = nullptr);
  std::string name() const override { return "mrac"; }
  int num_states() const override { return num_states_; }
  void initial_state(double* x) const override;
  void evaluate(const ControlInput& in, const double* x, double* dx, Eigen::VectorXd& u) override;
  void theta_hat(const double* x, Eigen::VectorXd& out) const override;
  void velocity_estimate(const ControlInput& in, const double* x, Eigen::VectorXd& out) const override;
  bool discrete() const override { return true; }
  void update(const ControlInput& in, double* x, Eigen::VectorXd& u) override;
  // What the physically consistent projection did; its fallbacks are the samples that ran out of
  // its work bound and ended by bisection (ChainPhysicalProjection::project).
  std::optional<ProjectionWork> projection_work() const override {
    return physical_ ? std::optional(physical_->work()) : std::nullopt;
  }

 private:
  struct Joint {
    const JointGains* g = nullptr;
    int ref_order = 0, ref_offset = 0;     // W_m's states in x
    Eigen::MatrixXd ref_Phi;               // W_m: x_r+ = Phi x_r + Gamma r
    Eigen::VectorXd ref_Gamma;
    Eigen::RowVectorXd ref_c0, ref_c2;     // q_d = c0 x_r, q_d'' = c2 x_r + c2b r
    double ref_c2b = 0;
    double w_phi = 0, w_gamma = 0;         // filters (19): w+ = w_phi w + w_gamma input
    Eigen::Matrix2d obs_Phi;               // observer (31), inputs (q, v)
    Eigen::Matrix2d obs_Gamma;
    Eigen::Matrix3d phi_Phi;               // W_phi in controllable canonical form, input Y_ij
    Eigen::Vector3d phi_Gamma, phi_out;    // zeta_ji = phi_out . z_ij
  };
  const RobotModel& model_;
  MracSpec spec_;
  SynthesisResult gains_;
  Eigen::VectorXd theta_hat0_, torque_limit_;
  std::unique_ptr<ChainPhysicalProjection> physical_;  // null: theta_hat is the state
  Eigen::VectorXd estimate0_;  // theta_hat0, or its physical pi_hat0
  double T_;
  int n_ = 0, p_ = 0, e_ = 0, num_states_ = 0, z_offset_ = 0, s_offset_ = 0, th_offset_ = 0;
  std::vector<Joint> joints_;
  // Scratch, sized once.
  Eigen::VectorXd v_, ev_, qhat_dot_, theta_, dtheta_, deficit_, u_last_, descent_;
  Eigen::VectorXd previous_;  // a physical estimate before its sample's step: project()'s fallback
  Eigen::MatrixXd Y_, Dhat_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  void adapt(double* x);  // theta_hat in x to the next sample
  void adapt_physical(double* x);
};

}  // namespace mrac
