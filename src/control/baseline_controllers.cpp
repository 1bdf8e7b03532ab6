#include "control/baseline_controllers.h"

#include <algorithm>
#include <stdexcept>

#include "common/error.h"
#include "control/discrete_hajjir_schwartz.h"
#include "control/discrete_mrac.h"
#include "control/mrac_controller.h"
#include "control/physical_projection.h"
#include "control/projection.h"
#include "robot/chain_model.h"
#include "synth/design_synthesis.h"
#include "synth/mrac_synthesis.h"

namespace mrac {

HajjirSchwartzController::HajjirSchwartzController(const RobotModel& model, const HajjirSchwartzSpec& spec,
                                                   const Eigen::VectorXd& theta_hat0)
    : model_(model), spec_(spec), theta_hat0_(theta_hat0), n_(model.dof()), p_(model.num_parameters()),
      ldlt_(model.dof()) {  // sized in place: assigning a sized LDLT reads its unset m_info (UBSan)
  adapted_.assign(static_cast<std::size_t>(p_), false);
  for (int j : spec.adapted) adapted_[static_cast<std::size_t>(j)] = true;
  for (auto* v : {&xbar1_, &xbar2_, &qbar_, &qbar_dot_, &zero_, &accel_, &ybar_theta_, &w_, &dinv_w_}) v->setZero(n_);
  theta_.setZero(p_);
  phi_.setZero(p_);
  D_.setZero(n_, n_);
  Y_.setZero(n_, p_);
}

void HajjirSchwartzController::initial_state(double* x) const {
  Eigen::Map<Eigen::VectorXd> all(x, num_states());
  all.setZero();
  all.tail(p_) = theta_hat0_;
}

void HajjirSchwartzController::theta_hat(const double* x, Eigen::VectorXd& out) const {
  out = Eigen::Map<const Eigen::VectorXd>(x + 3 * n_, p_);
}

void HajjirSchwartzController::velocity_estimate(const ControlInput& in, const double* x,
                                                 Eigen::VectorXd& out) const {
  out = in.qd_dot + Eigen::Map<const Eigen::VectorXd>(x + n_, n_);  // qd' + x_hat2
}

void HajjirSchwartzController::evaluate(const ControlInput& in, const double* x, double* dx, Eigen::VectorXd& u) {
  const double* xhat1 = x;
  const double* xhat2 = x + n_;
  const double* eta = x + 2 * n_;
  const double* th = x + 3 * n_;
  const double G = spec_.G;
  for (int i = 0; i < n_; ++i) {
    xbar1_[i] = std::clamp(xhat1[i], -spec_.sat_e[i], spec_.sat_e[i]);
    xbar2_[i] = std::clamp(xhat2[i], -spec_.sat_edot[i], spec_.sat_edot[i]);
    const double Kxbar = spec_.KP[i] * xbar1_[i] + spec_.KD[i] * xbar2_[i];
    const double innovation = (in.q[i] - in.qd[i]) - xhat1[i];              // C (x - x_hat)
    dx[i] = xhat2[i] + G * spec_.L1[i] * innovation;                         // eq. (14)
    dx[n_ + i] = G * G * spec_.L2[i] * innovation - Kxbar;
    dx[2 * n_ + i] = spec_.c0 * (xbar2_[i] - eta[i]) - Kxbar;                // eq. (15a)
    qbar_[i] = in.qd[i] + xbar1_[i];
    qbar_dot_[i] = in.qd_dot[i] + xbar2_[i];
    accel_[i] = -Kxbar + in.qd_ddot[i];
    w_[i] = xbar2_[i] - eta[i];
  }
  for (int j = 0; j < p_; ++j) theta_[j] = th[j];
  model_.mass_matrix(theta_hat0_, in.q, D_);                                 // D_hat fixed
  model_.regressor(qbar_, qbar_dot_, zero_, Y_);                             // Y_bar, eq. (12)
  ybar_theta_.noalias() = Y_ * theta_;
  u.noalias() = D_ * accel_;
  u += ybar_theta_;                                                          // eq. (11)
  ldlt_.compute(D_);
  dinv_w_ = ldlt_.solve(w_);
  phi_.noalias() = Y_.transpose() * dinv_w_;                                 // eq. (15b)
  const ProjectionSpec& pr = spec_.projection;
  for (int j = 0; j < p_; ++j)
    dx[3 * n_ + j] = adapted_[static_cast<std::size_t>(j)]
                         ? project(th[j], -spec_.c1 * phi_[j], pr.lower[j], pr.upper[j], pr.delta[j])
                         : 0.0;
}

ComputedTorqueController::ComputedTorqueController(const RobotModel& model, const ComputedTorqueSpec& spec,
                                                   const Eigen::VectorXd& theta)
    : model_(model), spec_(spec), theta_(theta), a_(Eigen::VectorXd::Zero(model.dof())),
      Y_(Eigen::MatrixXd::Zero(model.dof(), model.num_parameters())) {}

void ComputedTorqueController::evaluate(const ControlInput& in, const double*, double*, Eigen::VectorXd& u) {
  for (int i = 0; i < a_.size(); ++i)
    a_[i] = in.qd_ddot[i] - spec_.KD[i] * (in.qdot[i] - in.qd_dot[i]) - spec_.KP[i] * (in.q[i] - in.qd[i]);
  model_.regressor(in.q, in.qdot, a_, Y_);
  u.noalias() = Y_ * theta_;
}

std::unique_ptr<Controller> make_controller(const Design& design, const RobotModel& model) {
  const std::string where = design.source + ": controller";
  if (!design.has_controller) fail(where, "is required for simulation but missing");
  const ControllerSpec& c = design.controller;
  const Eigen::VectorXd& theta0 = design.scenario.theta_hat0;
  if (c.type == "mrac") {
    if (c.mrac.L1.size() != model.dof())
      fail(where + ".observer", "is required for simulation (mrac synth does not use it): {\"L1\": ..., \"L2\": ...} "
                                "or {\"bandwidth\": ..., \"damping\": ...}");
    PhysicalEstimate physical;
    if (c.mrac.projection.physically_consistent) physical = physical_estimate(model, c.mrac, theta0, design.scenario.pi_hat0);
    if (design.scenario.discretization)
      return std::make_unique<DiscreteMracController>(model, c.mrac, synthesize_design(design), theta0,
                                                      design.scenario.torque_limit, design.scenario.sampling_period,
                                                      *design.scenario.discretization, &physical);
    return std::make_unique<MracController>(model, c.mrac, synthesize_design(design), theta0,
                                            design.scenario.torque_limit, &physical);
  }
  if (c.type == "hajjir_schwartz" && design.scenario.discretization) {
    std::vector<TransferFunction> W_m;
    for (std::size_t i = 0; i < design.reference_models.size(); ++i)
      W_m.push_back(normalize_reference_model(design.reference_models[i],
                                              design.source + ": " + design.reference_model_paths.at(i)));
    return std::make_unique<DiscreteHajjirSchwartzController>(model, c.hajjir_schwartz, theta0, W_m,
                                                              design.scenario.sampling_period,
                                                              *design.scenario.discretization);
  }
  if (c.type == "hajjir_schwartz") return std::make_unique<HajjirSchwartzController>(model, c.hajjir_schwartz, theta0);
  return std::make_unique<ComputedTorqueController>(model, c.computed_torque, design.robot.theta);
}

}  // namespace mrac
