#include "control/discrete_mrac.h"

#include <algorithm>
#include <stdexcept>

#include "common/smooth_sign.h"
#include "control/projection.h"
#include "control/saturation.h"

namespace mrac {

namespace {

constexpr int kFilterOrder = 3;  // W_phi's order for every structure synthesis accepts
constexpr int kLineSearchSteps = 40;

// x_r+ = Phi x_r + Gamma r for W_m of order M, the sums in the order of the loop it replaces:
// with M known the compiler unrolls it (a sample's loop overhead was as large as its arithmetic).
template <int M>
void advance_reference(const Eigen::MatrixXd& Phi, const Eigen::VectorXd& Gamma, double r, double* xr) {
  double next[M];
  for (int a = 0; a < M; ++a) {
    next[a] = Gamma[a] * r;
    for (int b = 0; b < M; ++b) next[a] += Phi(a, b) * xr[b];
  }
  for (int a = 0; a < M; ++a) xr[a] = next[a];
}

}  // namespace

DiscreteMracController::DiscreteMracController(const RobotModel& model, const MracSpec& spec,
                                               const SynthesisResult& gains, const Eigen::VectorXd& theta_hat0,
                                               const Eigen::VectorXd& torque_limit, double T, Discretization method,
                                               const PhysicalEstimate* physical)
    : model_(model), spec_(spec), gains_(gains), theta_hat0_(theta_hat0),
      torque_limit_(torque_limit.size() == model.dof() ? torque_limit : Eigen::VectorXd::Zero(model.dof())), T_(T),
      llt_(model.dof()) {
  if (!(T > 0)) throw std::logic_error("DiscreteMracController: the sample period must be > 0");
  n_ = model.dof();
  p_ = model.num_parameters();
  e_ = p_;
  estimate0_ = theta_hat0;
  if (spec.projection.physically_consistent) {
    if (!physical || !physical->projection)
      throw std::logic_error("DiscreteMracController: physically consistent estimates need their projection");
    physical_ = std::make_unique<ChainPhysicalProjection>(*physical->projection);
    estimate0_ = physical->pi_hat0;
    e_ = physical_->num_standard();
    previous_.setZero(e_);
  }
  if ((torque_limit_.array() <= 0).all()) spec_.saturation = SaturationAdaptation::computed;
  int offset = 0;
  joints_.resize(static_cast<std::size_t>(n_));
  for (int i = 0; i < n_; ++i) {
    Joint& J = joints_[static_cast<std::size_t>(i)];
    J.g = &gains_.joints.at(static_cast<std::size_t>(i));
    if (J.g->W_phi.den.size() != kFilterOrder + 1) throw std::logic_error("DiscreteMracController: W_phi must be of order 3");
    CanonicalForm f = canonical_form(J.g->W_m);
    // Relative degree 2 and order at most 3 (normalize_reference_model): update() relies on it.
    if (f.A.rows() < 2 || f.A.rows() > 3) throw std::logic_error("DiscreteMracController: W_m has order 2 or 3");
    J.ref_order = static_cast<int>(f.A.rows());
    J.ref_offset = offset;
    offset += J.ref_order + 4;  // reference model, w1, w2, q_hat, q_hat_dot
    DiscreteLinear d = discretize(f.A, f.B, T, method);
    J.ref_Phi = d.Phi;
    J.ref_Gamma = d.Gamma.col(0);
    J.ref_c0 = f.c;
    J.ref_c2 = f.c * f.A * f.A;
    J.ref_c2b = (f.c * f.A * f.B)(0);
    d = discretize(Eigen::MatrixXd::Constant(1, 1, -J.g->lambda), Eigen::MatrixXd::Constant(1, 1, J.g->l), T, method);
    J.w_phi = d.Phi(0, 0);
    J.w_gamma = d.Gamma(0, 0);
    Eigen::Matrix2d Ao, Bo;
    Ao << -spec.L1[i], 1, -spec.L2[i], 0;
    Bo << spec.L1[i], 0, spec.L2[i], 1;
    d = discretize(Ao, Bo, T, method);
    J.obs_Phi = d.Phi;
    J.obs_Gamma = d.Gamma;
    f = canonical_form(J.g->W_phi);
    d = discretize(f.A, f.B, T, method);
    J.phi_Phi = d.Phi;
    J.phi_Gamma = d.Gamma.col(0);
    J.phi_out = f.c.transpose();
  }
  z_offset_ = offset;
  s_offset_ = z_offset_ + n_ * p_ * kFilterOrder;
  th_offset_ = s_offset_ + (spec_.saturation == SaturationAdaptation::applied ? kFilterOrder * n_ : 0);
  num_states_ = th_offset_ + e_;
  for (auto* v : {&v_, &ev_, &qhat_dot_, &deficit_, &u_last_}) v->setZero(n_);
  theta_.setZero(p_);
  dtheta_.setZero(e_);
  descent_.setZero(p_);
  Y_.setZero(n_, p_);
  Dhat_.setZero(n_, n_);
}

void DiscreteMracController::initial_state(double* x) const {
  Eigen::Map<Eigen::VectorXd> all(x, num_states_);
  all.setZero();  // as the continuous controller: everything at rest (docs/theory.md)
  all.tail(e_) = estimate0_;
}

void DiscreteMracController::theta_hat(const double* x, Eigen::VectorXd& out) const {
  if (physical_) physical_->base(x + th_offset_, out);
  else out = Eigen::Map<const Eigen::VectorXd>(x + th_offset_, p_);
}

void DiscreteMracController::velocity_estimate(const ControlInput&, const double* x, Eigen::VectorXd& out) const {
  for (int i = 0; i < n_; ++i) {
    const Joint& J = joints_[static_cast<std::size_t>(i)];
    out[i] = x[J.ref_offset + J.ref_order + 3];
  }
}

void DiscreteMracController::evaluate(const ControlInput&, const double*, double* dx, Eigen::VectorXd& u) {
  for (int k = 0; k < num_states_; ++k) dx[k] = 0;  // the state moves at samples only
  u = u_last_;
}

// theta_hat_{k+1} = theta_hat_k + T Proj(-Gamma zeta e_v), then back inside the projection's
// reach and, with the physical projection, inside det M >= inertia_det_min (the segment from a
// point inside to the Euler step crosses that convex set's boundary once: bisection).
void DiscreteMracController::adapt(double* x) {
  double* th = x + th_offset_;
  const ProjectionSpec& pr = spec_.projection;
  for (int j = 0; j < p_; ++j) {  // the law's direction -zeta e_v (38)
    double zeta_ev = 0;
    for (int i = 0; i < n_; ++i) {
      const Joint& J = joints_[static_cast<std::size_t>(i)];
      const double* z = x + z_offset_ + (i * p_ + j) * kFilterOrder;
      zeta_ev += (J.phi_out[0] * z[0] + J.phi_out[1] * z[1] + J.phi_out[2] * z[2]) * ev_[i];
    }
    descent_[j] = -spec_.adaptation_sign * zeta_ev;
  }
  if (physical_) {
    adapt_physical(x);
    return;
  }
  for (int j = 0; j < p_; ++j) theta_[j] = th[j];
  for (int j = 0; j < p_; ++j)
    dtheta_[j] = project(th[j], spec_.gamma[j] * descent_[j], pr.lower[j], pr.upper[j], pr.delta[j]);
  if (pr.positive_definite_inertia)
    project_two_link_inertia(th, spec_.gamma.data(), pr.inertia_det_min, pr.inertia_det_start, dtheta_.data());
  for (int j = 0; j < p_; ++j)
    th[j] = std::clamp(th[j] + T_ * dtheta_[j], pr.lower[j] - pr.delta[j], pr.upper[j] + pr.delta[j]);
  const bool left = two_link_inertia_det(th) < pr.inertia_det_min;
  if (pr.positive_definite_inertia && left && two_link_inertia_det(theta_.data()) >= pr.inertia_det_min) {
    double inside = 0, outside = 1;
    double trial[3];
    for (int it = 0; it < kLineSearchSteps; ++it) {
      const double mid = 0.5 * (inside + outside);
      for (int j = 0; j < 3; ++j) trial[j] = theta_[j] + mid * (th[j] - theta_[j]);
      (two_link_inertia_det(trial) >= pr.inertia_det_min ? inside : outside) = mid;
    }
    for (int j = 0; j < p_; ++j) th[j] = theta_[j] + inside * (th[j] - theta_[j]);
  }
}

// A chain's physical estimate: pi_hat_{k+1} = P(pi_hat_k + T Proj16(...)), P the projection onto
// the physical set and the box's reach (ChainPhysicalProjection::project): inside after every
// sample.
void DiscreteMracController::adapt_physical(double* x) {
  double* th = x + th_offset_;
  physical_->rate(theta_, descent_, dtheta_.data());
  Eigen::Map<Eigen::VectorXd> estimate(th, e_);
  previous_ = estimate;  // in the set: the last sample's projection kept it there
  estimate += T_ * dtheta_;
  physical_->project(th, true, previous_.data());
}

void DiscreteMracController::update(const ControlInput& in, double* x, Eigen::VectorXd& u) {
  const Eigen::VectorXd& q = in.q;
  double* th = x + th_offset_;
  for (int i = 0; i < n_; ++i) {
    const Joint& J = joints_[static_cast<std::size_t>(i)];
    const JointGains& g = *J.g;
    const double* xr = x + J.ref_offset;
    const double* w = xr + J.ref_order;  // w1, w2, q_hat, q_hat_dot
    double qd_ddot = J.ref_c2b * in.r[i];
    for (int k = 0; k < J.ref_order; ++k) qd_ddot += J.ref_c2[k] * xr[k];
    v_[i] = g.d0 * q[i] + g.d1 * w[0] + g.d2 * w[1] + g.k * in.r[i];  // eq. (18)
    qhat_dot_[i] = w[3];
    ev_[i] = v_[i] - qd_ddot;                                            // eq. (34)
  }
  if (physical_) physical_->base(th, theta_);
  else for (int j = 0; j < p_; ++j) theta_[j] = th[j];
  model_.regressor(q, qhat_dot_, v_, Y_);
  for (int i = 0; i < n_; ++i) u[i] = Y_.row(i).dot(theta_);             // eqs. (24)-(25)
  if (spec_.comp_viscous.size() == n_)
    for (int i = 0; i < n_; ++i)
      u[i] += spec_.comp_viscous[i] * qhat_dot_[i] +
              spec_.comp_coulomb[i] * smooth_sign(qhat_dot_[i], spec_.comp_velocity, spec_.comp_tanh);
  const bool at_limit =
      spec_.saturation != SaturationAdaptation::computed && saturation_deficit(u, torque_limit_, deficit_);
  if (spec_.saturation == SaturationAdaptation::applied) {
    if (at_limit) deficit_acceleration(model_, theta_, q, Dhat_, llt_, deficit_);
    for (int i = 0; i < n_; ++i) {
      const double* s = x + s_offset_ + i * kFilterOrder;
      ev_[i] -= joints_[static_cast<std::size_t>(i)].phi_out.dot(Eigen::Map<const Eigen::Vector3d>(s));
    }
  }
  if (!(at_limit && spec_.saturation == SaturationAdaptation::stop)) adapt(x);
  // Advance the linear parts over the period with their inputs held.
  for (int i = 0; i < n_; ++i) {
    const Joint& J = joints_[static_cast<std::size_t>(i)];
    double* xr = x + J.ref_offset;
    if (J.ref_order == 2) advance_reference<2>(J.ref_Phi, J.ref_Gamma, in.r[i], xr);
    else advance_reference<3>(J.ref_Phi, J.ref_Gamma, in.r[i], xr);
    double* w = xr + J.ref_order;
    w[0] = J.w_phi * w[0] + J.w_gamma * v_[i];
    w[1] = J.w_phi * w[1] + J.w_gamma * q[i];
    const double qh = w[2], qhd = w[3];
    w[2] = J.obs_Phi(0, 0) * qh + J.obs_Phi(0, 1) * qhd + J.obs_Gamma(0, 0) * q[i] + J.obs_Gamma(0, 1) * v_[i];
    w[3] = J.obs_Phi(1, 0) * qh + J.obs_Phi(1, 1) * qhd + J.obs_Gamma(1, 0) * q[i] + J.obs_Gamma(1, 1) * v_[i];
    const auto step = [&](double* z, double input) {
      Eigen::Map<Eigen::Vector3d> zs(z);
      const Eigen::Vector3d now = zs;
      zs.noalias() = J.phi_Phi * now + J.phi_Gamma * input;
    };
    for (int j = 0; j < p_; ++j) step(x + z_offset_ + (i * p_ + j) * kFilterOrder, Y_(i, j));
    if (spec_.saturation == SaturationAdaptation::applied) step(x + s_offset_ + i * kFilterOrder, at_limit ? deficit_[i] : 0.0);
  }
  for (int i = 0; i < n_; ++i) u_last_[i] = u[i];
}

}  // namespace mrac
