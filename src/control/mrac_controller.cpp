// The MRAC of Schwartz, section 3: virtual control (18), filters (19), observer (31), torque
// (24)-(25) from the regressor at (q, qhat_dot, v), virtual error (34), zeta = W_phi[Y^T] (38)
// and the adaptation law theta_hat' = Proj(-Gamma zeta e_v) (37 with gain and sign fixed; see
// docs/theory.md, "Adaptation law").
#include "control/mrac_controller.h"

#include "common/smooth_sign.h"
#include "control/projection.h"
#include "control/saturation.h"

#include <stdexcept>

namespace mrac {

MracController::MracController(const RobotModel& model, const MracSpec& spec, const SynthesisResult& gains,
                               const Eigen::VectorXd& theta_hat0, const Eigen::VectorXd& torque_limit,
                               const PhysicalEstimate* physical)
    : model_(model), spec_(spec), gains_(gains), theta_hat0_(theta_hat0),
      torque_limit_(torque_limit.size() == model.dof() ? torque_limit : Eigen::VectorXd::Zero(model.dof())),
      llt_(model.dof()) {
  n_ = model.dof();
  p_ = model.num_parameters();
  e_ = p_;
  estimate0_ = theta_hat0;
  if (spec.projection.physically_consistent) {
    if (!physical || !physical->projection)
      throw std::logic_error("MracController: physically consistent estimates need their projection");
    physical_ = std::make_unique<ChainPhysicalProjection>(*physical->projection);
    estimate0_ = physical->pi_hat0;
    inside_ = estimate0_;
    e_ = physical_->num_standard();
  }
  for (const auto& g : gains.joints) {
    // Delta(s) of eq. (23) is cubic for every structure synthesis accepts: W_phi has order 3.
    if (g.W_phi.den.size() != kOrder + 1) throw std::logic_error("MracController: W_phi must be of order 3");
    // W_phi realized in controllable canonical form: den monic, numerator padded to order m.
    Eigen::VectorXd den = g.W_phi.den / g.W_phi.den[0];
    Eigen::VectorXd num = Eigen::VectorXd::Zero(kOrder);
    num.tail(g.W_phi.num.size()) = g.W_phi.num / g.W_phi.den[0];
    phi_den_.push_back(den.tail(kOrder).reverse());  // a0, a1, ..., a_{m-1}
    phi_num_.push_back(num.reverse());           // b0, b1, ..., b_{m-1}
  }
  qhat_dot_.resize(n_);
  v_.resize(n_);
  ev_.resize(n_);
  theta_.resize(p_);
  Y_.resize(n_, p_);
  zeta_ev_.resize(p_);
  descent_.resize(p_);
  deficit_.setZero(n_);
  Dhat_.setZero(n_, n_);
  if ((torque_limit_.array() <= 0).all()) spec_.saturation = SaturationAdaptation::computed;  // nothing saturates
}

int MracController::num_states() const {
  const int deficit = spec_.saturation == SaturationAdaptation::applied ? kOrder * n_ : 0;
  return 4 * n_ + n_ * p_ * kOrder + deficit + e_;
}

// The saturation deficit as the virtual error sees it: s = W_phi[D_hat^-1 (sat(u) - u)] per
// joint (docs/theory.md, "Adaptation under saturation"). ev_ is corrected by its output.
void MracController::deficit_filters(const Eigen::VectorXd& q, const double* s, double* ds) {
  if (deficit_.squaredNorm() > 0) deficit_acceleration(model_, theta_, q, Dhat_, llt_, deficit_);
  for (int i = 0; i < n_; ++i) {
    const double* a = phi_den_[static_cast<std::size_t>(i)].data();
    const double* b = phi_num_[static_cast<std::size_t>(i)].data();
    const double* si = s + i * kOrder;
    double* dsi = ds + i * kOrder;
    dsi[0] = si[1];
    dsi[1] = si[2];
    dsi[2] = deficit_[i] - (a[0] * si[0] + a[1] * si[1] + a[2] * si[2]);
    ev_[i] -= b[0] * si[0] + b[1] * si[1] + b[2] * si[2];
  }
}

void MracController::initial_state(double* x) const {
  Eigen::Map<Eigen::VectorXd> all(x, num_states());
  all.setZero();  // filters, observer and zeta at rest (docs/theory.md, "Initial states")
  all.segment(estimate_offset(), e_) = estimate0_;
}

void MracController::theta_hat(const double* x, Eigen::VectorXd& out) const {
  const double* estimate = x + estimate_offset();
  if (physical_) physical_->base(estimate, out);
  else out = Eigen::Map<const Eigen::VectorXd>(estimate, p_);
}

void MracController::velocity_estimate(const ControlInput&, const double* x, Eigen::VectorXd& out) const {
  out = Eigen::Map<const Eigen::VectorXd>(x + 3 * n_, n_);
}

void MracController::compute_torque(const ControlInput& in, const double* x, Eigen::VectorXd& u) {
  const double* w1 = x;
  const double* w2 = x + n_;
  const double* qhat_dot = x + 3 * n_;
  const double* th = x + estimate_offset();
  const Eigen::VectorXd& q = in.q;
  for (int i = 0; i < n_; ++i) {
    const JointGains& g = gains_.joints[static_cast<std::size_t>(i)];
    v_[i] = g.d0 * q[i] + g.d1 * w1[i] + g.d2 * w2[i] + g.k * in.r[i];  // eq. (18)
    qhat_dot_[i] = qhat_dot[i];
  }
  if (physical_) physical_->base(th, theta_);
  else for (int j = 0; j < p_; ++j) theta_[j] = th[j];
  model_.regressor(q, qhat_dot_, v_, Y_);
  for (int i = 0; i < n_; ++i) u[i] = Y_.row(i).dot(theta_);  // eqs. (24)-(25)
  if (spec_.comp_viscous.size() == n_) {  // known friction, at the estimated velocity
    for (int i = 0; i < n_; ++i)
      u[i] += spec_.comp_viscous[i] * qhat_dot_[i] +
              spec_.comp_coulomb[i] * smooth_sign(qhat_dot_[i], spec_.comp_velocity, spec_.comp_tanh);
  }
}

void MracController::torque(const ControlInput& in, const double* x, double*, Eigen::VectorXd& u) {
  compute_torque(in, x, u);
}

void MracController::evaluate(const ControlInput& in, const double* x, double* dx, Eigen::VectorXd& u) {
  const double* w1 = x;
  const double* w2 = x + n_;
  const double* qhat = x + 2 * n_;
  const double* qhat_dot = x + 3 * n_;
  const int z_offset = 4 * n_ + e_, deficit_offset = z_offset + n_ * p_ * kOrder;
  const double* z = x + z_offset;
  const double* th = x + estimate_offset();
  double* dz = dx + z_offset;
  double* dth = dx + estimate_offset();
  const Eigen::VectorXd& q = in.q;
  compute_torque(in, x, u);
  for (int i = 0; i < n_; ++i) {
    const JointGains& g = gains_.joints[static_cast<std::size_t>(i)];
    dx[i] = -g.lambda * w1[i] + g.l * v_[i];        // eq. (19a)
    dx[n_ + i] = -g.lambda * w2[i] + g.l * q[i];    // eq. (19b)
    const double innovation = q[i] - qhat[i];      // eq. (31)
    dx[2 * n_ + i] = qhat_dot[i] + spec_.L1[i] * innovation;
    dx[3 * n_ + i] = spec_.L2[i] * innovation + v_[i];
    ev_[i] = v_[i] - in.qd_ddot[i];                 // eq. (34)
  }
  const bool at_limit =
      spec_.saturation != SaturationAdaptation::computed && saturation_deficit(u, torque_limit_, deficit_);
  if (spec_.saturation == SaturationAdaptation::applied) {
    if (!at_limit) deficit_.setZero();
    deficit_filters(q, x + deficit_offset, dx + deficit_offset);
  }
  // zeta = W_phi[Y^T] (38): one third-order filter per (joint i, parameter j) with input Y(i, j),
  // in controllable canonical form, written out: this is the right-hand side's hot spot.
  double* zeta_ev = zeta_ev_.data();
  for (int j = 0; j < p_; ++j) zeta_ev[j] = 0;
  for (int i = 0; i < n_; ++i) {
    const double* a = phi_den_[static_cast<std::size_t>(i)].data();
    const double* b = phi_num_[static_cast<std::size_t>(i)].data();
    const double a0 = a[0], a1 = a[1], a2 = a[2], b0 = b[0], b1 = b[1], b2 = b[2], ev = ev_[i];
    for (int j = 0; j < p_; ++j) {
      const double* zs = z + (i * p_ + j) * kOrder;
      double* dzs = dz + (i * p_ + j) * kOrder;
      const double z0 = zs[0], z1 = zs[1], z2 = zs[2];
      dzs[0] = z1;
      dzs[1] = z2;
      dzs[2] = Y_(i, j) - (a0 * z0 + a1 * z1 + a2 * z2);
      zeta_ev[j] += (b0 * z0 + b1 * z1 + b2 * z2) * ev;
    }
  }
  const ProjectionSpec& pr = spec_.projection;
  if (physical_) {
    descent_ = -spec_.adaptation_sign * zeta_ev_;
    physical_->rate(theta_, descent_, dth);  // the bodies: project_state() after each step
  } else {
    for (int j = 0; j < p_; ++j)
      dth[j] = project(th[j], -spec_.adaptation_sign * spec_.gamma[j] * zeta_ev_[j], pr.lower[j], pr.upper[j], pr.delta[j]);
  }
  if (pr.positive_definite_inertia)
    project_two_link_inertia(th, spec_.gamma.data(), pr.inertia_det_min, pr.inertia_det_start, dth);
  if (at_limit && spec_.saturation == SaturationAdaptation::stop)
    for (int j = 0; j < e_; ++j) dth[j] = 0;
}

bool MracController::project_state(double* x, bool output) {
  if (!physical_) return false;
  double* pi = x + estimate_offset();
  const bool moved = physical_->project(pi, false, inside_.data());
  // Only a point known to be in the set: an estimate left alone may be beyond the box by the
  // integrator's rounding (box false checks it only once something is cut).
  if (moved && !output && physical_->last_in_set()) inside_ = Eigen::Map<const Eigen::VectorXd>(pi, e_);
  return moved;
}

}  // namespace mrac
