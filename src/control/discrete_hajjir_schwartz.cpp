#include "control/discrete_hajjir_schwartz.h"

#include <algorithm>
#include <stdexcept>

#include "control/projection.h"

namespace mrac {

DiscreteHajjirSchwartzController::DiscreteHajjirSchwartzController(const RobotModel& model,
                                                                   const HajjirSchwartzSpec& spec,
                                                                   const Eigen::VectorXd& theta_hat0,
                                                                   const std::vector<TransferFunction>& reference_models,
                                                                   double T, Discretization method)
    : model_(model), spec_(spec), theta_hat0_(theta_hat0), T_(T), n_(model.dof()), p_(model.num_parameters()),
      ldlt_(model.dof()) {  // sized in place: assigning a sized LDLT reads its unset m_info (UBSan)
  if (!(T > 0)) throw std::logic_error("DiscreteHajjirSchwartzController: the sample period must be > 0");
  if (static_cast<int>(reference_models.size()) != n_)
    throw std::logic_error("DiscreteHajjirSchwartzController: one reference model per joint");
  adapted_.assign(static_cast<std::size_t>(p_), false);
  for (int j : spec.adapted) adapted_[static_cast<std::size_t>(j)] = true;
  const double G = spec.G;
  int offset = 0;
  joints_.resize(static_cast<std::size_t>(n_));
  for (int i = 0; i < n_; ++i) {
    Joint& J = joints_[static_cast<std::size_t>(i)];
    const CanonicalForm f = canonical_form(reference_models[static_cast<std::size_t>(i)]);
    J.ref_order = static_cast<int>(f.A.rows());
    if (J.ref_order > 4) throw std::logic_error("DiscreteHajjirSchwartzController: W_m of order <= 4");
    J.offset = offset;
    offset += J.ref_order + 3;
    DiscreteLinear d = discretize(f.A, f.B, T, method);
    J.ref_Phi = d.Phi;
    J.ref_Gamma = d.Gamma.col(0);
    J.c0 = f.c;
    J.c1 = f.c * f.A;
    J.c2 = J.c1 * f.A;
    J.c2b = (J.c1 * f.B)(0);
    // (14): x_hat1' = x_hat2 + G L1 (e - x_hat1), x_hat2' = G^2 L2 (e - x_hat1) - K x_bar.
    Eigen::Matrix2d A, B;
    A << -G * spec.L1[i], 1, -G * G * spec.L2[i], 0;
    B << G * spec.L1[i], 0, G * G * spec.L2[i], -1;
    d = discretize(A, B, T, method);
    J.obs_Phi = d.Phi;
    J.obs_Gamma = d.Gamma;
    // (15a): eta' = c0 (x_bar2 - eta) - K x_bar.
    d = discretize(Eigen::MatrixXd::Constant(1, 1, -spec.c0), Eigen::RowVector2d(spec.c0, -1), T, method);
    J.eta_phi = d.Phi(0, 0);
    J.eta_gamma = d.Gamma.row(0).transpose();
  }
  th_offset_ = offset;
  num_states_ = offset + p_;
  for (auto* v : {&e_, &xbar1_, &xbar2_, &kxbar_, &qd_ddot_, &qbar_, &qbar_dot_, &zero_, &accel_, &w_, &dinv_w_,
                  &u_last_})
    v->setZero(n_);
  theta_.setZero(p_);
  phi_.setZero(p_);
  D_.setZero(n_, n_);
  Y_.setZero(n_, p_);
}

void DiscreteHajjirSchwartzController::initial_state(double* x) const {
  Eigen::Map<Eigen::VectorXd> all(x, num_states_);
  all.setZero();  // as the continuous baseline: observer, filter and reference model at rest
  all.tail(p_) = theta_hat0_;
}

void DiscreteHajjirSchwartzController::theta_hat(const double* x, Eigen::VectorXd& out) const {
  out = Eigen::Map<const Eigen::VectorXd>(x + th_offset_, p_);
}

void DiscreteHajjirSchwartzController::velocity_estimate(const ControlInput&, const double* x,
                                                         Eigen::VectorXd& out) const {
  for (int i = 0; i < n_; ++i) {
    const Joint& J = joints_[static_cast<std::size_t>(i)];
    const double* z = x + J.offset;
    out[i] = J.c1.dot(Eigen::Map<const Eigen::VectorXd>(z, J.ref_order)) + z[J.ref_order + 1];
  }
}

void DiscreteHajjirSchwartzController::evaluate(const ControlInput&, const double*, double* dx, Eigen::VectorXd& u) {
  for (int k = 0; k < num_states_; ++k) dx[k] = 0;  // the state moves at samples only
  u = u_last_;
}

void DiscreteHajjirSchwartzController::update(const ControlInput& in, double* x, Eigen::VectorXd& u) {
  const Eigen::VectorXd& q = in.q;
  double* th = x + th_offset_;
  for (int i = 0; i < n_; ++i) {
    const Joint& J = joints_[static_cast<std::size_t>(i)];
    const double* z = x + J.offset;
    const Eigen::Map<const Eigen::VectorXd> zr(z, J.ref_order);
    const double* xh = z + J.ref_order;  // x_hat1, x_hat2, eta
    const double qd = J.c0.dot(zr), qd_dot = J.c1.dot(zr);
    qd_ddot_[i] = J.c2.dot(zr) + J.c2b * in.r[i];
    e_[i] = q[i] - qd;
    xbar1_[i] = std::clamp(xh[0], -spec_.sat_e[i], spec_.sat_e[i]);
    xbar2_[i] = std::clamp(xh[1], -spec_.sat_edot[i], spec_.sat_edot[i]);
    kxbar_[i] = spec_.KP[i] * xbar1_[i] + spec_.KD[i] * xbar2_[i];
    qbar_[i] = qd + xbar1_[i];
    qbar_dot_[i] = qd_dot + xbar2_[i];
    accel_[i] = -kxbar_[i] + qd_ddot_[i];
    w_[i] = xbar2_[i] - xh[2];
  }
  for (int j = 0; j < p_; ++j) theta_[j] = th[j];
  model_.mass_matrix(theta_hat0_, q, D_);        // D_hat fixed
  model_.regressor(qbar_, qbar_dot_, zero_, Y_);  // Y_bar, eq. (12)
  u.noalias() = D_ * accel_;
  u.noalias() += Y_ * theta_;                     // eq. (11)
  ldlt_.compute(D_);
  dinv_w_ = ldlt_.solve(w_);
  phi_.noalias() = Y_.transpose() * dinv_w_;      // eq. (15b)
  const ProjectionSpec& pr = spec_.projection;
  for (int j = 0; j < p_; ++j) {
    if (!adapted_[static_cast<std::size_t>(j)]) continue;
    const double rate = project(th[j], -spec_.c1 * phi_[j], pr.lower[j], pr.upper[j], pr.delta[j]);
    th[j] = std::clamp(th[j] + T_ * rate, pr.lower[j] - pr.delta[j], pr.upper[j] + pr.delta[j]);
  }
  // Advance the linear parts over the period with their inputs held.
  for (int i = 0; i < n_; ++i) {
    const Joint& J = joints_[static_cast<std::size_t>(i)];
    double* z = x + J.offset;
    double next[4] = {0, 0, 0, 0};  // W_m of order <= 4
    for (int a = 0; a < J.ref_order; ++a) {
      next[a] = J.ref_Gamma[a] * in.r[i];
      for (int b = 0; b < J.ref_order; ++b) next[a] += J.ref_Phi(a, b) * z[b];
    }
    for (int a = 0; a < J.ref_order; ++a) z[a] = next[a];
    double* xh = z + J.ref_order;
    const double x1 = xh[0], x2 = xh[1];
    xh[0] = J.obs_Phi(0, 0) * x1 + J.obs_Phi(0, 1) * x2 + J.obs_Gamma(0, 0) * e_[i] + J.obs_Gamma(0, 1) * kxbar_[i];
    xh[1] = J.obs_Phi(1, 0) * x1 + J.obs_Phi(1, 1) * x2 + J.obs_Gamma(1, 0) * e_[i] + J.obs_Gamma(1, 1) * kxbar_[i];
    xh[2] = J.eta_phi * xh[2] + J.eta_gamma[0] * xbar2_[i] + J.eta_gamma[1] * kxbar_[i];
  }
  u_last_ = u;
}

}  // namespace mrac
