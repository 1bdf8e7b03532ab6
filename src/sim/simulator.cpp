#include "sim/simulator.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <boost/numeric/odeint.hpp>
#include <boost/random/normal_distribution.hpp>
#include <cmath>
#include <limits>
#include <random>

#include "common/all_finite.h"
#include "common/error.h"
#include "control/controller.h"
#include "robot/robot_model.h"
#include "robot/serial_chain.h"
#include "sim/reference_signal.h"
#include "synth/mrac_synthesis.h"

namespace mrac {

namespace {

namespace odeint = boost::numeric::odeint;
using State = std::vector<double>;

struct Diverged {
  double t;
  std::string reason;
  Eigen::VectorXd state;  // q, q' at t when known (a state beyond the bound); else empty
};

// W_m(s) of one joint in controllable canonical form, with output rows for q_d, q_d', q_d''.
struct ReferenceModel {
  int order = 0;
  Eigen::VectorXd a;                 // ascending denominator coefficients a0..a_{m-1} (monic)
  Eigen::RowVectorXd c0, c1, c2;     // C, C A, C A^2
  double c2b = 0;                    // C A B (q_d'' feeds through from r)
};

ReferenceModel realize(const TransferFunction& W_m_raw, const std::string& where) {
  const TransferFunction W = normalize_reference_model(W_m_raw, where);
  const CanonicalForm f = canonical_form(W);
  ReferenceModel rm;
  rm.order = W.order();
  rm.a = -f.A.row(rm.order - 1).transpose();
  rm.c0 = f.c;
  rm.c1 = rm.c0 * f.A;
  rm.c2 = rm.c1 * f.A;
  rm.c2b = rm.c1 * f.B;
  return rm;
}

std::unique_ptr<RobotModel> model_of(const Design& d) {
  try {
    return make_robot_model(d.robot);
  } catch (const InputError& e) {
    throw InputError(d.source + ": " + e.where(), e.rule());
  }
}

double quantize(double x, double step) { return step > 0 ? step * std::round(x / step) : x; }

// The plant's D(q) must be positive definite, or its accelerations are undefined: a chain
// accepted with allow_nonphysical_inertia can have joints that move no inertia at all (a URDF
// without <inertial>s, kinematics only: fine to identify from, not to simulate). Checked at q0,
// where the run starts, for the plant before and after a payload.
void check_plant_inertia(const Design& d, const RobotModel& model) {
  const int n = model.dof();
  const Eigen::VectorXd q = d.scenario.q0.size() == n ? d.scenario.q0 : Eigen::VectorXd::Zero(n);
  std::vector<Eigen::VectorXd> plants{d.robot.theta};
  if (d.scenario.payload_time >= 0 && d.scenario.payload_delta_theta.size() == d.robot.theta.size())
    plants.push_back(d.robot.theta + d.scenario.payload_delta_theta);
  Eigen::MatrixXd D(n, n);
  for (std::size_t k = 0; k < plants.size(); ++k) {
    model.mass_matrix(plants[k], q, D);
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(D);
    const double scale = D.diagonal().cwiseAbs().maxCoeff();
    if (D.allFinite() && eig.info() == Eigen::Success && eig.eigenvalues()[0] > 1e-12 * scale) continue;
    Eigen::Index joint = 0;
    if (eig.info() == Eigen::Success) eig.eigenvectors().col(0).cwiseAbs().maxCoeff(&joint);
    std::string at;
    for (int i = 0; i < n; ++i) at += (i ? ", " : "") + format_number(q[i]);
    const std::string name = "joint " + std::to_string(joint + 1) +
                             (d.robot.chain ? " '" + d.robot.chain->description().joints[static_cast<std::size_t>(joint)].name + "'"
                                            : std::string());
    fail(d.source + ": robot",
         std::string("the plant's mass matrix D(q)") + (k ? " with the payload" : "") + " is not positive definite at q0 = [" +
             at + "] (smallest eigenvalue " + format_number(eig.info() == Eigen::Success ? eig.eigenvalues()[0] : NAN) +
             ", mostly along " + name + "): a motion that moves no inertia has no defined acceleration, so the arm "
             "cannot be simulated; give its links' mass properties (a URDF's <inertial>) or robot.armature");
  }
}

class ClosedLoop {
 public:
  explicit ClosedLoop(const Design& d)
      : d_(d), s_(d.scenario), model_(checked(d, model_of(d))), controller_(make_controller(d, *model_)),
        llt_(model_->dof()) {  // sized in place: assigning a sized LLT reads its unset m_info (UBSan)
    n_ = model_->dof();
    // A played trajectory gives q_d directly: no reference-model states (a reference_model in
    // the design is then unused).
    traj_ = s_.trajectory ? &*s_.trajectory : nullptr;
    for (int i = 0; i < n_ && !traj_; ++i) {
      refs_.push_back(realize(d.reference_models.at(static_cast<std::size_t>(i)),
                              d.source + ": " + d.reference_model_paths.at(static_cast<std::size_t>(i))));
      ref_offset_.push_back(ref_states_);
      ref_states_ += refs_.back().order;
      for (int k = 0; k < refs_.back().order; ++k) ref_a_.push_back(refs_.back().a[k]);
    }
    ctrl_offset_ = 2 * n_ + ref_states_;
    r_segment_.setZero(n_);
    r_value_.setZero(n_);
    r_time_.setConstant(n_, std::numeric_limits<double>::quiet_NaN());
    for (int i = 0; i < n_ && !traj_; ++i) {
      const SignalKind k = s_.reference[static_cast<std::size_t>(i)].kind;
      piecewise_constant_.push_back(k == SignalKind::step || k == SignalKind::steps || k == SignalKind::square);
    }
    all_piecewise_constant_ = !traj_ && std::all_of(piecewise_constant_.begin(), piecewise_constant_.end(), [](char c) { return c; });
    // A discrete controller's state changes at samples only: it is kept out of the integrated
    // state, so that between samples only the plant (and the reference model) is integrated.
    if (controller_->discrete()) discrete_state_.assign(static_cast<std::size_t>(controller_->num_states()), 0.0);
    dim_ = ctrl_offset_ + (controller_->discrete() ? 0 : controller_->num_states());
    discrete_ = controller_->discrete();
    for (auto* v : {&in_.q, &in_.qdot, &in_.r, &in_.qd, &in_.qd_dot, &in_.qd_ddot, &u_, &u_applied_, &u_held_,
                    &u_computed_, &y_held_, &q_, &qdot_, &rhs_, &g_, &vel_})
      v->setZero(n_);
    if (s_.computation_delay > 0) {  // torques computed and not yet applied: at most delay / T + 1
      const auto capacity = static_cast<std::size_t>(std::floor(s_.computation_delay / s_.sampling_period + 1e-9)) + 2;
      pending_u_.assign(capacity, Eigen::VectorXd::Zero(n_));
      pending_t_.assign(capacity, 0.0);
    }
    D_.setZero(n_, n_);
    C_.setZero(n_, n_);
    theta_plant_ = d.robot.theta;
    limited_ = (s_.torque_limit.array() > 0).any();
    closed_form_ = model_->forward_dynamics(theta_plant_, q_, qdot_, rhs_, vel_);  // at rest: a probe
    frictional_ = (d.robot.viscous.array() != 0).any() || (d.robot.coulomb.array() != 0).any();
    scratch_.assign(static_cast<std::size_t>(controller_->num_states()) + 1, 0.0);
    rng_.seed(s_.seed);
  }

  static std::unique_ptr<RobotModel> checked(const Design& d, std::unique_ptr<RobotModel> model) {
    check_plant_inertia(d, *model);
    return model;
  }

  int dim() const { return dim_; }
  int dof() const { return n_; }
  Controller& controller() { return *controller_; }
  long rhs_count() const { return rhs_count_; }
  const Eigen::VectorXd& applied_torque() const { return u_applied_; }

  State initial_state() {
    State x(static_cast<std::size_t>(dim_), 0.0);
    for (int i = 0; i < n_; ++i) {
      x[static_cast<std::size_t>(i)] = s_.q0[i];
      x[static_cast<std::size_t>(n_ + i)] = s_.qdot0[i];
    }
    controller_->initial_state(controller_->discrete() ? discrete_state_.data() : x.data() + ctrl_offset_);
    accepted_ = Eigen::Map<const Eigen::VectorXd>(x.data(), 2 * n_);
    before_ = accepted_;
    return x;
  }

  // Called before integrating [t0, t1]: the pieces of piecewise signals are those of the
  // segment's inside, so a jump at t0 or t1 never leaks into it; plant parameters and sampled
  // values are frozen for the segment.
  void begin_segment(const State& x, double t0, double t1) {
    segment_mid_ = 0.5 * (t0 + t1);
    // A step, steps or square signal is constant on a segment's inside (its jumps are
    // boundaries): evaluated once here, at the segment's middle, as evaluate_signal would at
    // every t inside.
    if (!traj_)
      for (int i = 0; i < n_; ++i)
        if (piecewise_constant_[static_cast<std::size_t>(i)])
          r_segment_[i] = evaluate_signal(s_.reference[static_cast<std::size_t>(i)], segment_mid_, segment_mid_);
    if (all_piecewise_constant_) in_.r = r_segment_;  // for the whole segment: reference_inputs() keeps it
    if (s_.payload_time >= 0 && t0 >= s_.payload_time && !payload_applied_) {
      theta_plant_ = d_.robot.theta + s_.payload_delta_theta;
      payload_applied_ = true;
    }
    if (s_.computation_delay > 0) apply_pending(t0);  // before the sample: a delay of one period
    if (s_.sampling_period > 0 && is_sample_time(t0)) sample(x, t0);
  }

  // The right-hand side checks no finiteness: accept() checks each step's result, once a step
  // rather than at each of its stages (6 % of a continuous run's time), and check_output() each
  // interpolated output. A stage's non-finite derivative reaches the step's result (every stage
  // of RK4, and dopri5's but the second and last, weigh in it; the second feeds the third's
  // state, the last is the next step's first and an output's).
  void operator()(const State& x, State& dx, double t) {
    if (++rhs_count_ > rhs_budget_) throw Diverged{t, "integration stalled (step size collapsed): stiff or diverging", {}};
    evaluate(x.data(), dx.data(), t);
  }

  // An accepted step ends at (x, t): refused when non-finite (the run diverged within the step,
  // reported at its start with the last finite q, q'), else q, q' kept as the latest finite (and
  // the step's start as the one before: an output inside the step precedes its end).
  void accept(const State& x, double t) {
    if (!all_finite(x.data(), x.size()))
      throw Diverged{accepted_t_, "non-finite state in the step to t = " + format_number(t) + " s", accepted_};
    std::swap(accepted_, before_);
    for (int i = 0; i < 2 * n_; ++i) accepted_[i] = x[static_cast<std::size_t>(i)];
    accepted_t_ = t;
  }
  // An output interpolated inside the step accept() saw last, whose final derivative (dopri5's
  // seventh stage) no step check has seen: refused when non-finite, reported at the output's t
  // with q, q' at the step's start.
  void check_output(const State& x, double t) const {
    if (!all_finite(x.data(), static_cast<std::size_t>(output_dim())))
      throw Diverged{t, "non-finite state at an output", before_};
  }
  // q, q' at the latest accepted step (or the run's start), and its time [s].
  const Eigen::VectorXd& accepted_state() const { return accepted_; }
  double accepted_time() const { return accepted_t_; }
  // The leading states an output reads (plant, reference model, Controller::output_states()):
  // the simulator interpolates only these for an output inside a step.
  int output_dim() const { return ctrl_offset_ + (discrete_ ? 0 : controller_->output_states()); }

  // Fills in_ and the torques at (x, t); writes dx when given.
  void evaluate(const double* x, double* dx, double t) {
    for (int i = 0; i < n_; ++i) {
      q_[i] = x[i];
      qdot_[i] = x[n_ + i];
    }
    in_.t = t;
    if (discrete_) {
      // A discrete controller's torque is held (u_applied_, set by hold()) and its inputs are set
      // at samples (sample()): a right-hand side needs only r, for the reference model's states,
      // and the plant; an output needs the reference model's outputs.
      if (dx) {
        reference_inputs(t);
        outputs_at_ = std::numeric_limits<double>::quiet_NaN();  // in_.r is r(t) now
      } else if (t != outputs_at_) {  // else sample() has just set them, at this x and t
        reference_outputs(x, t);
      }
    } else {
      reference_outputs(x, t);
      in_.qdot = qdot_;
      if (s_.sampling_period > 0) {
        in_.q = y_held_;
      } else {
        for (int i = 0; i < n_; ++i) in_.q[i] = quantize(q_[i], s_.quantization[i]);
      }
      if (dx) controller_->evaluate(in_, x + ctrl_offset_, dx + ctrl_offset_, u_);
      else controller_->torque(in_, x + ctrl_offset_, scratch_dx(), u_);  // an output's
      if (s_.sampling_period <= 0) {
        u_applied_ = u_;
        if (limited_) saturate(u_applied_);
      }
    }
    if (dx) plant_derivative(x, dx);
  }
  // dx of the plant (D q'' = u - C q' - g - friction) and of the reference model, at q_, qdot_
  // with the applied torque u_applied_; the controller's part of dx is the caller's.
  void plant_derivative(const double* x, double* dx) {
    if (closed_form_) {
      if (frictional_) {
        for (int i = 0; i < n_; ++i) rhs_[i] = u_applied_[i] - plant_friction(d_.robot, i, qdot_[i]);
      }
      model_->forward_dynamics(theta_plant_, q_, qdot_, frictional_ ? rhs_ : u_applied_, vel_);
    } else {
      model_->mass_matrix(theta_plant_, q_, D_);
      model_->coriolis(theta_plant_, q_, qdot_, C_);
      model_->gravity(theta_plant_, q_, g_);
      rhs_.noalias() = u_applied_ - C_ * qdot_;
      rhs_ -= g_;
      for (int i = 0; i < n_; ++i) rhs_[i] -= plant_friction(d_.robot, i, qdot_[i]);
      llt_.compute(D_);  // D is symmetric positive definite (checked on theta at load)
      vel_ = llt_.solve(rhs_);
    }
    for (int i = 0; i < n_; ++i) {
      dx[i] = qdot_[i];
      dx[n_ + i] = vel_[i];
    }
    reference_derivatives(x, dx);
  }

  const ControlInput& input() const { return in_; }
  // The torque computed from the latest sample [N m] (applied from then, or after the delay).
  const Eigen::VectorXd& computed_torque() const { return u_computed_; }
  // q as the controller measured it at the latest sample (noise and quantization in) [rad].
  const Eigen::VectorXd& measured_position() const { return y_held_; }
  // The controller's state: inside the integrated state x, or a discrete controller's own.
  const double* controller_state(const State& x) const {
    return controller_->discrete() ? discrete_state_.data() : x.data() + ctrl_offset_;
  }
  void set_budget(long budget) { rhs_budget_ = budget; }
  // The controller's projection after a step (Controller::project_state): true when x changed.
  bool projects() const { return !controller_->discrete() && controller_->projects(); }
  bool project(State& x, bool output = false) {
    return projects() && controller_->project_state(x.data() + ctrl_offset_, output);
  }

 private:
  bool is_sample_time(double t) const {
    const double k = std::round(t / s_.sampling_period);
    return std::abs(t - k * s_.sampling_period) <= 1e-9 * std::max(1.0, t);
  }

  void sample(const State& x, double t) {
    for (int i = 0; i < n_; ++i) {
      double y = x[static_cast<std::size_t>(i)];
      if (s_.noise_std[i] > 0) y += s_.noise_std[i] * unit_normal_(rng_);
      y_held_[i] = quantize(y, s_.quantization[i]);
    }
    // Torque computed from the new sample, held until the next one (zero-order hold).
    reference_outputs(x.data(), t);
    outputs_at_ = t;
    in_.t = t;
    in_.q = y_held_;
    for (int i = 0; i < n_; ++i) in_.qdot[i] = x[static_cast<std::size_t>(n_ + i)];
    if (controller_->discrete()) controller_->update(in_, discrete_state_.data(), u_computed_);
    else controller_->torque(in_, x.data() + ctrl_offset_, scratch_dx(), u_computed_);
    if (s_.computation_delay > 0) {
      const std::size_t cap = pending_u_.size(), at = (pending_head_ + pending_count_) % cap;
      pending_u_[at] = u_computed_;
      pending_t_[at] = t + s_.computation_delay;
      ++pending_count_;
    } else {
      hold(u_computed_);
    }
  }

  // The torque applied from now to the next boundary of a sampled run: u, saturated.
  void hold(const Eigen::VectorXd& u) {
    u_held_ = u;
    u_applied_ = u;
    if (limited_) saturate(u_applied_);
  }

  // Applies, in order, every pending torque due at t (a segment boundary).
  void apply_pending(double t) {
    while (pending_count_ > 0 && pending_t_[pending_head_] <= t + 1e-9 * std::max(1.0, t)) {
      hold(pending_u_[pending_head_]);
      pending_head_ = (pending_head_ + 1) % pending_u_.size();
      --pending_count_;
    }
  }

  // Where the controller's state derivative goes when only its torque is wanted.
  double* scratch_dx() { return scratch_.data(); }

  // r(t) alone: what the reference model's right-hand side needs.
  void reference_inputs(double t) {
    if (traj_ || all_piecewise_constant_) return;  // no reference-model states, or in_.r set for the segment
    for (int i = 0; i < n_; ++i) {
      if (piecewise_constant_[static_cast<std::size_t>(i)]) {
        in_.r[i] = r_segment_[i];
        continue;
      }
      if (t != r_time_[i]) {  // a sine's or a table's r depends on t alone: RK4's two middle
        r_time_[i] = t;       // stages, and a sample's output, share their t
        r_value_[i] = evaluate_signal(s_.reference[static_cast<std::size_t>(i)], t, segment_mid_);
      }
      in_.r[i] = r_value_[i];
    }
  }

  void reference_outputs(const double* x, double t) {
    if (traj_) {
      evaluate_trajectory(*traj_, t, segment_mid_, in_.qd, in_.qd_dot, in_.qd_ddot);
      in_.r = in_.qd;  // logged as r (same size: no allocation)
      return;
    }
    reference_inputs(t);
    for (int i = 0; i < n_; ++i) {
      const ReferenceModel& rm = refs_[static_cast<std::size_t>(i)];
      const double* z = x + 2 * n_ + ref_offset_[static_cast<std::size_t>(i)];
      double qd = 0, qd_dot = 0, qd_ddot = rm.c2b * in_.r[i];
      for (int k = 0; k < rm.order; ++k) {
        qd += rm.c0[k] * z[k];
        qd_dot += rm.c1[k] * z[k];
        qd_ddot += rm.c2[k] * z[k];
      }
      in_.qd[i] = qd;
      in_.qd_dot[i] = qd_dot;
      in_.qd_ddot[i] = qd_ddot;
    }
  }

  // Controllable canonical form: z_k' = z_{k+1}, z_{m-1}' = r - a . z; the joints' states are
  // consecutive in x, in joint order.
  void reference_derivatives(const double* x, double* dx) const {
    const double* a = ref_a_.data();
    int base = 2 * n_;
    for (std::size_t i = 0; i < refs_.size(); ++i) {
      const int m = refs_[i].order;
      const double r = in_.r[static_cast<Eigen::Index>(i)];
      // The usual orders unrolled (the loop's overhead was as large as its arithmetic), the sums
      // in the same order as the general loop: the same bits.
      if (m == 2) companion_derivative<2>(a, r, x + base, dx + base);
      else if (m == 3) companion_derivative<3>(a, r, x + base, dx + base);
      else companion_derivative(m, a, r, x + base, dx + base);
      a += m;
      base += m;
    }
  }
  template <int M>
  static void companion_derivative(const double* a, double r, const double* z, double* dz) {
    companion_derivative(M, a, r, z, dz);
  }
  static void companion_derivative(int m, const double* a, double r, const double* z, double* dz) {
    double feedback = 0;
    for (int k = 0; k < m; ++k) feedback += a[k] * z[k];
    for (int k = 0; k + 1 < m; ++k) dz[k] = z[k + 1];
    dz[m - 1] = r - feedback;
  }

  void saturate(Eigen::VectorXd& u) const {
    for (int i = 0; i < n_; ++i)
      if (s_.torque_limit[i] > 0) u[i] = std::clamp(u[i], -s_.torque_limit[i], s_.torque_limit[i]);
  }

  const Design& d_;
  const ScenarioSpec& s_;
  std::unique_ptr<RobotModel> model_;
  std::unique_ptr<Controller> controller_;
  int n_ = 0, ref_states_ = 0, ctrl_offset_ = 0, dim_ = 0;
  std::vector<double> discrete_state_;  // a discrete controller's state (after its last update)
  const TrajectorySpec* traj_ = nullptr;  // scenario.trajectory, or null: q_d = W_m r
  std::vector<ReferenceModel> refs_;
  std::vector<int> ref_offset_;
  std::vector<double> ref_a_;               // every joint's a0..a_{m-1}, in joint order
  std::vector<char> piecewise_constant_;    // joint i's r is constant inside a segment
  bool all_piecewise_constant_ = false;     // every joint's: in_.r is set once per segment
  Eigen::VectorXd r_segment_;               // those r on the current segment
  Eigen::VectorXd r_time_, r_value_;        // the other joints' latest r(t), and its t
  ControlInput in_;
  // u_held_: applied between boundaries (before saturation); u_computed_: from the latest sample.
  Eigen::VectorXd u_, u_applied_, u_held_, u_computed_, y_held_, q_, qdot_, rhs_, g_, vel_, theta_plant_;
  Eigen::MatrixXd D_, C_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  std::vector<double> scratch_;
  std::vector<Eigen::VectorXd> pending_u_;  // computed, due at pending_t_: a ring
  std::vector<double> pending_t_;
  std::size_t pending_head_ = 0, pending_count_ = 0;
  std::mt19937_64 rng_;
  // Boost's ziggurat: a few times faster than std::normal_distribution's polar method, and the
  // same sequence with every standard library (std's algorithm is the library's choice).
  boost::random::normal_distribution<double> unit_normal_;
  double segment_mid_ = 0;
  Eigen::VectorXd accepted_, before_;  // q, q' after the latest accepted step, and after the one before
  double accepted_t_ = 0;                // the latest's time [s]
  double outputs_at_ = std::numeric_limits<double>::quiet_NaN();  // in_'s q_d, r are at this t
  bool payload_applied_ = false;
  bool limited_ = false, frictional_ = false;  // any torque limit; any plant friction
  bool closed_form_ = false;                   // the model's forward_dynamics (else D, C, g, LLT)
  bool discrete_ = false;                      // controller_->discrete(), asked once
  long rhs_count_ = 0, rhs_budget_ = 0;
};

// odeint's integrate_times with its dense-output stepper: the same steps and the same outputs,
// bit for bit. Each accepted step's result and each output are checked (ClosedLoop::accept,
// check_output). An output inside a step interpolates only the states an output reads
// (ClosedLoop::output_dim(), into out; the rest of out is stale): the outputs were a fifth of a
// continuous run's time, mostly the interpolation of the zeta filters, most of the MRAC's state,
// which no output reads. The segment's last time is interpolated whole into x, as
// integrate_times leaves it, and starts the next segment.
// With Project, a controller that projects its state (ClosedLoop::project) after every accepted
// step: the outputs are interpolated and then projected, x is the step's projected state, and the
// stepper restarts from it (its FSAL derivative is then stale). x: in, the state at
// times.front(); out, at times.back().
template <bool Project, class DenseStepper, class Observer>
void integrate_dense(DenseStepper& st, ClosedLoop& loop, State& x, const std::vector<double>& times, double dt, State& out,
                     Observer& observer) {
  const double last = times.back();
  const auto at_or_before = [](double t1, double t2) { return t1 - t2 <= std::numeric_limits<double>::epsilon(); };
  auto prefix = boost::make_iterator_range(out.begin(), out.begin() + loop.output_dim());
  if (Project) loop.project(x);
  st.initialize(x, times.front(), dt);
  observer(x, times.front());
  std::size_t i = 1;
  while (i < times.size()) {
    if (at_or_before(st.current_time() + st.current_time_step(), last)) {
      st.do_step(std::ref(loop));
    } else {  // the last step ends on the last time
      st.initialize(st.current_state(), st.current_time(), last - st.current_time());
      st.do_step(std::ref(loop));
    }
    loop.accept(st.current_state(), st.current_time());
    // Outputs inside the step first (they interpolate it), then the projection and restart.
    for (; i < times.size() && at_or_before(times[i], st.current_time()); ++i) {
      if (!Project && i + 1 == times.size()) {
        st.calc_state(times[i], x);
        loop.check_output(x, times[i]);
        observer(x, times[i]);
        continue;
      }
      st.calc_state(times[i], prefix);
      loop.check_output(out, times[i]);  // before a projection could replace a NaN
      if (Project) loop.project(out, true);
      observer(out, times[i]);
    }
    if (Project) {
      x = st.current_state();
      if (loop.project(x)) st.initialize(x, st.current_time(), st.current_time_step());
    }
  }
}

// The same for the fixed-step RK4: steps of dt, shortened to land on each time. Without the
// projection these are odeint's integrate_times steps exactly (the same dt, the same times), with
// less bookkeeping per call: a sampled run calls it once per sample.
template <bool Project, class Observer>
void integrate_fixed(odeint::runge_kutta4<State>& st, ClosedLoop& loop, State& x, const std::vector<double>& times,
                     double dt, Observer& observer) {
  if (Project) loop.project(x);
  double t = times.front();
  observer(x, t);
  for (std::size_t i = 1; i < times.size(); ++i) {
    while (times[i] - t > std::numeric_limits<double>::epsilon()) {
      const double h = std::min(dt, times[i] - t);
      st.do_step(std::ref(loop), x, t, h);
      t += h;
      loop.accept(x, t);
      if (Project) loop.project(x);
    }
    observer(x, times[i]);
  }
}

std::vector<double> segment_boundaries(const ScenarioSpec& s) {
  std::vector<double> b{0.0, s.duration};
  if (s.sampling_period > 0)  // the samples, and with a delay the instants their torques act
    b.reserve(static_cast<std::size_t>((s.computation_delay > 0 ? 2 : 1) * s.duration / s.sampling_period) + 64);
  for (const auto& sig : s.reference)
    for (double t : signal_breakpoints(sig, s.duration)) b.push_back(t);
  if (s.trajectory)
    for (double t : trajectory_breakpoints(*s.trajectory, s.duration)) b.push_back(t);
  if (s.payload_time > 0 && s.payload_time < s.duration) b.push_back(s.payload_time);
  // The signals' breakpoints sorted, then merged with the samples and the delayed instants, each
  // ascending already: a sort of the few, not of the ten thousand samples of a sampled run.
  std::sort(b.begin(), b.end());
  const auto merge_from = [&b](std::size_t start) {
    std::inplace_merge(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(start), b.end());
  };
  if (s.sampling_period > 0) {
    const std::size_t start = b.size();
    for (long k = 1; k * s.sampling_period < s.duration; ++k) b.push_back(static_cast<double>(k) * s.sampling_period);
    merge_from(start);
  }
  if (s.computation_delay > 0) {  // where each computed torque starts to act
    const std::size_t start = b.size();
    for (long k = 0; static_cast<double>(k) * s.sampling_period + s.computation_delay < s.duration; ++k)
      b.push_back(static_cast<double>(k) * s.sampling_period + s.computation_delay);
    merge_from(start);
  }
  // Merge boundaries closer than a nanosecond-scale tolerance (e.g. a step on a sample time).
  std::vector<double> out;
  out.reserve(b.size());
  for (double t : b)
    if (out.empty() || t - out.back() > 1e-9 * std::max(1.0, t)) out.push_back(t);
  out.back() = s.duration;
  return out;
}

// The largest |e| [rad] and |u| [N m] an output may have: the metrics sum squares of e, u and of
// u's rate over at most 1e8 outputs (the loader's cap) of distinct times, more than 1e-17 s apart
// (output_interval >= duration / 1e8; the end row is more than 1e-9 s from the last), so below
// it the rate's square is under 1e235 and every sum far from overflow.
constexpr double kMetricBound = 1e100;
constexpr const char* kMetricOverflow =
    "|e| or |u| beyond 1e100 (rad, N m) at an output, where the metrics' squares would overflow";

// Online metrics at output samples.
class MetricsAccumulator {
 public:
  MetricsAccumulator(int n, const ScenarioSpec& s) : s_(s), m_(static_cast<std::size_t>(n)), prev_u_(n) {}
  void add(double t, const Eigen::VectorXd& e, const Eigen::VectorXd& u) {
    ++count_;
    for (std::size_t i = 0; i < m_.size(); ++i) {
      const auto k = static_cast<Eigen::Index>(i);
      JointMetrics& j = m_[i];
      j.max_abs_error = std::max(j.max_abs_error, std::abs(e[k]));
      j.rms_error += e[k] * e[k];
      if (std::abs(e[k]) > s_.settling_tolerance) j.settling_time = t;
      j.final_error = e[k];
      j.max_abs_torque = std::max(j.max_abs_torque, std::abs(u[k]));
      j.rms_torque += u[k] * u[k];
      if (count_ > 1) {
        const double rate = (u[k] - prev_u_[k]) / (t - prev_t_);
        j.rms_torque_rate += rate * rate;
      }
      if (s_.torque_limit[k] > 0 && std::abs(u[k]) >= s_.torque_limit[k] * (1 - 1e-12)) j.saturated_fraction += 1;
      const double dt = s_.output_interval;
      j.ise += e[k] * e[k] * dt;
      j.itae += t * std::abs(e[k]) * dt;
      j.effort += u[k] * u[k] * dt;
    }
    prev_u_ = u;
    prev_t_ = t;
  }
  std::vector<JointMetrics> finish() const {
    std::vector<JointMetrics> out = m_;
    const double c = std::max<double>(1.0, static_cast<double>(count_));
    for (auto& j : out) {
      j.rms_error = std::sqrt(j.rms_error / c);
      j.rms_torque = std::sqrt(j.rms_torque / c);
      j.rms_torque_rate = std::sqrt(j.rms_torque_rate / std::max(1.0, c - 1));
      j.saturated_fraction /= c;
    }
    return out;
  }
  std::size_t count() const { return count_; }

 private:
  const ScenarioSpec& s_;
  std::vector<JointMetrics> m_;
  Eigen::VectorXd prev_u_;
  double prev_t_ = 0;
  std::size_t count_ = 0;
};

}  // namespace

std::vector<std::string> log_columns(const Design& d) {
  std::vector<std::string> c{"t"};
  const int n = d.robot.joints;
  for (const char* name : {"r", "q", "qdot", "q_ref", "e", "u", "qhat_dot"})
    for (int i = 1; i <= n; ++i) c.push_back(name + std::to_string(i));
  if (d.scenario.sampling_period > 0)  // what the controller measured: replays the run on the runtime
    for (int i = 1; i <= n; ++i) c.push_back("q_sampled" + std::to_string(i));
  for (Eigen::Index j = 1; j <= d.robot.theta.size(); ++j) c.push_back("theta_hat" + std::to_string(j));
  if (d.scenario.log_noise_q > 0 || d.scenario.log_noise_u > 0)
    for (const char* name : {"q_meas", "u_meas"})
      for (int i = 1; i <= n; ++i) c.push_back(name + std::to_string(i));
  if (d.scenario.computation_delay > 0)  // u is the applied torque; this the latest computed
    for (int i = 1; i <= n; ++i) c.push_back("u_computed" + std::to_string(i));
  return c;
}

namespace {
void require_sections(const Design& design) {
  if (!design.robot.model.empty() && design.robot.theta.size() == 0)
    fail(design.source + ": robot", "needs \"physical\" or \"theta\" for simulation (the plant's parameters)");
  if (!design.has_scenario) fail(design.source + ": scenario", "is required for simulation but missing");
  if (design.scenario.trajectory) {
    // Checked at load too; repeated for designs changed in code.
    if (design.has_controller && design.controller.type != "computed_torque")
      fail(design.source + ": scenario.trajectory",
           "only controller.type \"computed_torque\" can play a trajectory (got \"" + design.controller.type + "\")");
    return;  // q_d comes from the trajectory: no reference model needed
  }
  if (design.reference_models.empty()) fail(design.source + ": reference_model", "is required for simulation but missing");
}
}  // namespace

TorqueDemand torque_demand(const Design& design) {
  require_sections(design);
  const ScenarioSpec& s = design.scenario;
  const std::unique_ptr<RobotModel> model = model_of(design);
  const int n = model->dof();
  // The reference models integrated alone (linear, RK4 at 1 ms or finer), or the table.
  std::vector<ReferenceModel> refs;
  std::vector<Eigen::VectorXd> z;
  if (!s.trajectory)
    for (int i = 0; i < n; ++i) {
      refs.push_back(realize(design.reference_models.at(static_cast<std::size_t>(i)),
                             design.source + ": " + design.reference_model_paths.at(static_cast<std::size_t>(i))));
      z.push_back(Eigen::VectorXd::Zero(refs.back().order));
    }
  const double h = std::min(1e-3, s.output_interval);
  const auto steps = static_cast<long>(std::ceil(s.duration / h - 1e-9));
  Eigen::VectorXd q(n), qd(n), qdd(n), tau(n), theta = design.robot.theta;
  Eigen::MatrixXd Y(n, model->num_parameters());
  TorqueDemand d{Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n)};
  auto deriv = [&](const ReferenceModel& rm, const Eigen::VectorXd& x, double input) {
    Eigen::VectorXd dx(rm.order);
    for (int k = 0; k + 1 < rm.order; ++k) dx[k] = x[k + 1];
    dx[rm.order - 1] = input - rm.a.dot(x);
    return dx;
  };
  for (long k = 0; k <= steps; ++k) {
    const double t = std::min(s.duration, static_cast<double>(k) * h);
    if (s.trajectory) {
      evaluate_trajectory(*s.trajectory, t, t, q, qd, qdd);
    } else {
      for (int i = 0; i < n; ++i) {
        const ReferenceModel& rm = refs[static_cast<std::size_t>(i)];
        const double ri = evaluate_signal(s.reference[static_cast<std::size_t>(i)], t);
        q[i] = rm.c0.dot(z[static_cast<std::size_t>(i)]);
        qd[i] = rm.c1.dot(z[static_cast<std::size_t>(i)]);
        qdd[i] = rm.c2.dot(z[static_cast<std::size_t>(i)]) + rm.c2b * ri;
      }
    }
    if (s.payload_time >= 0 && t >= s.payload_time) theta = design.robot.theta + s.payload_delta_theta;
    model->regressor(q, qd, qdd, Y);
    tau = Y * theta;
    for (int i = 0; i < n; ++i) {
      tau[i] += plant_friction(design.robot, i, qd[i]);
      if (std::abs(tau[i]) > d.max_abs[i]) {
        d.max_abs[i] = std::abs(tau[i]);
        d.max_time[i] = t;
      }
      d.hold[i] = std::abs(tau[i]);
    }
    if (s.trajectory || k == steps) continue;
    for (int i = 0; i < n; ++i) {  // RK4 step of joint i's reference model over [t, t + h]
      const ReferenceModel& rm = refs[static_cast<std::size_t>(i)];
      const SignalSpec& sig = s.reference[static_cast<std::size_t>(i)];
      Eigen::VectorXd& x = z[static_cast<std::size_t>(i)];
      const double mid = t + 0.5 * h;
      const double r0 = evaluate_signal(sig, t, mid), r1 = evaluate_signal(sig, mid, mid), r2 = evaluate_signal(sig, t + h, mid);
      const Eigen::VectorXd k1 = deriv(rm, x, r0), k2 = deriv(rm, x + 0.5 * h * k1, r1);
      const Eigen::VectorXd k3 = deriv(rm, x + 0.5 * h * k2, r1), k4 = deriv(rm, x + h * k3, r2);
      x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
  }
  return d;
}

void validate_simulation(const Design& design) {
  require_sections(design);
  ClosedLoop check(design);  // builds (and so validates) model, synthesis, reference models
}

SimulationResult simulate(const Design& design, const LogSink& sink) {
  require_sections(design);
  const ScenarioSpec& s = design.scenario;
  ClosedLoop loop(design);
  const int n = loop.dof();
  SimulationResult result;
  result.controller = loop.controller().name();
  State x = loop.initial_state();
  const std::vector<double> bounds = segment_boundaries(s);
  loop.set_budget(static_cast<long>(2e5 * s.duration) + 64 * static_cast<long>(bounds.size()) + 100000);
  const auto n_out = static_cast<long>(std::floor(s.duration / s.output_interval + 1e-9));
  MetricsAccumulator metrics(n, s);
  std::vector<double> row(log_columns(design).size());
  Eigen::VectorXd e(n), vel(n), th(design.robot.theta.size());
  long next_out = 0;  // index of the next output time k * output_interval
  const Controller& ctrl = loop.controller();
  const bool log_noise = s.log_noise_q > 0 || s.log_noise_u > 0;
  std::mt19937_64 log_rng(s.log_noise_seed);
  std::normal_distribution<double> q_noise(0.0, s.log_noise_q > 0 ? s.log_noise_q : 1.0);
  std::normal_distribution<double> u_noise(0.0, s.log_noise_u > 0 ? s.log_noise_u : 1.0);

  auto record = [&](const State& xs, double t) {
    const auto q_qdot = [&] { return Eigen::Map<const Eigen::VectorXd>(xs.data(), 2 * n); };
    for (int i = 0; i < n; ++i)
      if (std::abs(xs[static_cast<std::size_t>(i)]) > s.divergence_bound ||
          std::abs(xs[static_cast<std::size_t>(n + i)]) > s.divergence_bound)
        throw Diverged{t, "|q| or |qdot| beyond scenario.divergence_bound", q_qdot()};
    loop.evaluate(xs.data(), nullptr, t);
    const ControlInput& in = loop.input();
    const Eigen::VectorXd& u = loop.applied_torque();
    for (int i = 0; i < n; ++i) e[i] = xs[static_cast<std::size_t>(i)] - in.qd[i];
    // From finite states (accept(), check_output()) a torque can still overflow, and the metrics
    // square e, u and u's rate: beyond kMetricBound their sums would (a NaN fails the test too).
    for (int i = 0; i < n; ++i)
      if (!(std::abs(e[i]) <= kMetricBound && std::abs(u[i]) <= kMetricBound))
        throw Diverged{t, kMetricOverflow, q_qdot()};
    ctrl.theta_hat(loop.controller_state(xs), th);
    metrics.add(t, e, u);
    result.end_time = t;
    if (!sink) return;  // a tuner's run: metrics only
    ctrl.velocity_estimate(in, loop.controller_state(xs), vel);
    std::size_t c = 0;
    row[c++] = t;
    for (int i = 0; i < n; ++i) row[c++] = in.r[i];
    for (int i = 0; i < n; ++i) row[c++] = xs[static_cast<std::size_t>(i)];
    for (int i = 0; i < n; ++i) row[c++] = xs[static_cast<std::size_t>(n + i)];
    for (int i = 0; i < n; ++i) row[c++] = in.qd[i];
    for (int i = 0; i < n; ++i) row[c++] = e[i];
    for (int i = 0; i < n; ++i) row[c++] = u[i];
    for (int i = 0; i < n; ++i) row[c++] = vel[i];
    if (s.sampling_period > 0)
      for (int i = 0; i < n; ++i) row[c++] = loop.measured_position()[i];
    for (Eigen::Index j = 0; j < th.size(); ++j) row[c++] = th[j];
    if (log_noise) {
      for (int i = 0; i < n; ++i) row[c++] = xs[static_cast<std::size_t>(i)] + (s.log_noise_q > 0 ? q_noise(log_rng) : 0.0);
      for (int i = 0; i < n; ++i) row[c++] = u[i] + (s.log_noise_u > 0 ? u_noise(log_rng) : 0.0);
    }
    if (s.computation_delay > 0)
      for (int i = 0; i < n; ++i) row[c++] = loop.computed_torque()[i];
    sink(row);
  };

  // Reused across segments, sized once: nothing on the integration path allocates per step.
  std::vector<double> times;
  std::vector<unsigned char> is_output;  // not vector<bool>: its bit packing costs ~2 % of a tuning run
  times.reserve(static_cast<std::size_t>(n_out) + 3);
  is_output.reserve(static_cast<std::size_t>(n_out) + 3);
  odeint::runge_kutta4<State> rk4;
  State interpolated(x.size());  // an output inside a step (projected, with a projection)
  auto stepper = odeint::make_dense_output(s.atol, s.rtol, odeint::runge_kutta_dopri5<State>());
  try {
    double dt = s.dt;
    for (std::size_t k = 0; k + 1 < bounds.size(); ++k) {
      const double t0 = bounds[k], t1 = bounds[k + 1];
      // Times for this segment: its ends plus the output times inside; flags mark outputs.
      times.clear();
      times.push_back(t0);
      is_output.clear();
      is_output.push_back(false);
      while (next_out <= n_out) {
        const double t_out = static_cast<double>(next_out) * s.output_interval;
        if (t_out > t1 + 1e-9 * std::max(1.0, t1)) break;
        if (t_out < t0 - 1e-9 * std::max(1.0, t0)) { ++next_out; continue; }
        const bool at_start = std::abs(t_out - t0) <= 1e-9 * std::max(1.0, t0);
        const bool at_end = std::abs(t_out - t1) <= 1e-9 * std::max(1.0, t1);
        // An output at a boundary belongs to the segment that starts there (post-jump state),
        // except the very last one.
        if (at_end && k + 2 < bounds.size()) break;
        if (at_start) is_output[0] = true;
        else if (at_end) { times.push_back(t1); is_output.push_back(true); }
        else { times.push_back(t_out); is_output.push_back(true); }
        ++next_out;
      }
      // The run's end is always a row, also when output_interval does not divide the duration
      // (final_error and end_time are then at the end, not at the last multiple of the interval).
      if (times.back() != t1) {
        times.push_back(t1);
        is_output.push_back(k + 2 == bounds.size());
      }
      loop.begin_segment(x, t0, t1);
      std::size_t idx = 0;
      auto observer = [&](const State& xs, double t) {
        if (is_output[idx++]) record(xs, t);
      };
      if (loop.projects() && s.integrator == "rk4") {
        integrate_fixed<true>(rk4, loop, x, times, s.dt, observer);
      } else if (loop.projects()) {
        integrate_dense<true>(stepper, loop, x, times, dt, interpolated, observer);
        dt = std::max(stepper.current_time_step(), 1e-9);
      } else if (s.integrator == "rk4") {
        // A discrete controller's segment is a sample period (or less): equal steps tile it, so
        // that rounding in t1 - t0 never adds a step of a few ulps (four right-hand sides).
        const double h = loop.controller().discrete() ? (t1 - t0) / std::max(1.0, std::ceil((t1 - t0) / s.dt - 1e-9)) : s.dt;
        integrate_fixed<false>(rk4, loop, x, times, h, observer);
      } else {
        // Initialized at the segment start, as integrate_times does (no stale FSAL state).
        integrate_dense<false>(stepper, loop, x, times, dt, interpolated, observer);
        dt = std::max(stepper.current_time_step(), 1e-9);
      }
    }
  } catch (const Diverged& d) {
    result.diverged = true;
    result.diverged_at = d.t;
    result.divergence_reason = d.reason;
    result.diverged_state = d.state.size() ? d.state : loop.accepted_state();
  } catch (const odeint::step_adjustment_error&) {  // 500 rejected steps in a row
    result.diverged = true;
    result.diverged_at = loop.accepted_time();
    result.divergence_reason = "integration stalled (no step size was accepted after t): stiff or diverging";
    result.diverged_state = loop.accepted_state();
  }
  // The state reported is the last finite one at or before diverged_at; an output may lie an
  // ulp past the step it interpolates (odeint's time comparison), so no earlier than the last row.
  if (result.diverged) result.diverged_at = std::max(result.diverged_at, result.end_time);
  result.joints = metrics.finish();
  result.final_theta_hat = th;
  result.rhs_evaluations = loop.rhs_count();
  result.projection = ctrl.projection_work();
  result.output_rows = metrics.count();
  if (result.output_rows == 0) ctrl.theta_hat(loop.controller_state(x), result.final_theta_hat);
  return result;
}

}  // namespace mrac
