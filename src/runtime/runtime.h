// The embeddable runtime (issue 11): the discrete-time MRAC as a robot's control loop runs it.
// Depends on Eigen only (no JSON, Ceres, NLopt, Boost). Construct once from the parameters that
// `mrac export` writes (runtime.txt, format in docs/runtime.md); then, once per sample,
// step(q_measured, r, u) gives the torque to hold until the next sample. After construction
// nothing allocates, throws or does I/O (tests/runtime/runtime_test.cpp counts allocations).
// Units: q, r [rad]; u [N m]; the sample period [s].
#pragma once

#include <Eigen/Core>
#include <iosfwd>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "config/design.h"        // the MracSpec and ProjectionSpec structs (header only)
#include "control/physical_projection.h"  // the ProjectionWork struct
#include "robot/chain_description.h"
#include "synth/mrac_synthesis.h" // the JointGains struct (header only)

namespace mrac {

class RobotModel;
class DiscreteMracController;

// Everything the controller needs, as numbers.
struct RuntimeParameters {
  std::string robot = "two_link_planar";  // "two_link_planar" (the closed form) or "serial_chain"
  double gravity = 9.81;                  // [m/s^2] two-link arm
  double q1_offset = 0;                   // [rad] two-link arm
  // serial_chain: the chain (joint geometry, bodies, armatures; gravity in the base frame, SI
  // units: robot/chain_description.h), its base parameters theta = K pi (K: p x 11 n) with the
  // regressor's lead columns (base_independent, p), and for a physically consistent estimate
  // (mrac.projection.physically_consistent) the initial standard parameters pi_hat0 (11 n).
  ChainDescription chain;
  std::vector<int> base_independent;
  Eigen::MatrixXd base_K;
  Eigen::VectorXd pi_hat0;
  double sample_period = 1e-3;            // [s]
  Discretization method = Discretization::zoh;
  MracSpec mrac;                          // observer, gamma, projection, friction compensation, remedy
  SynthesisResult gains;                  // per joint: lambda, d0, d1, d2, k, l, W_m, W_phi
  Eigen::VectorXd theta_hat0;             // initial estimate
  Eigen::VectorXd torque_limit;           // [N m] per joint, 0: none
  // The design's robot.theta and its joint friction (viscous [N m s/rad], Coulomb [N m] with the
  // smooth sign tanh(qdot / coulomb_velocity), robot/robot_spec.h), for example programs that
  // simulate the plant; the controller does not use them (it knows theta_hat only).
  Eigen::VectorXd plant_theta, plant_viscous, plant_coulomb;
  double plant_coulomb_velocity = 0.01;  // [rad/s]
};

// runtime.txt: one "key value..." line per field, numbers with 17 significant digits, so that a
// round trip is exact. Throws std::runtime_error naming the file, line and rule.
void write_runtime_parameters(const RuntimeParameters& p, std::ostream& out);
RuntimeParameters read_runtime_parameters(const std::string& path);

// The robot model the parameters describe (the two-link closed form, or the chain with its base
// parameters), as the runtime builds it: for programs that simulate the plant (examples/).
std::unique_ptr<RobotModel> make_runtime_model(const RuntimeParameters& p);

class MracRuntime {
 public:
  // Allocates; throws std::invalid_argument naming the field when a vector's size does not match
  // the robot's joints or parameters (read_runtime_parameters also checks values and rules).
  // One object per control loop: its members are not safe to call from two threads at once;
  // separate objects are independent.
  explicit MracRuntime(const RuntimeParameters& parameters);
  ~MracRuntime();
  MracRuntime(const MracRuntime&) = delete;
  MracRuntime& operator=(const MracRuntime&) = delete;

  int dof() const { return n_; }
  int num_parameters() const { return p_; }
  double sample_period() const { return parameters_.sample_period; }
  // One sample: q measured and r at t_k (dof() arrays each) -> u (dof()) to apply over
  // [t_k, t_k + T). q is the joints' position, continuous (unwrapped: an encoder's 2 pi wrap is a
  // 2 pi jump to the controller); r is the reference model W_m's input, not q_d. Called once per
  // sample_period(); a late or missed sample is not compensated (the discretization assumes T).
  // A non-finite q or r is refused: u is the last torque (0 after reset), the state is kept, and
  // the result is false. The arrays must hold dof() values (not checked: raw pointers).
  bool step(const double* q, const double* r, double* u) noexcept;
  // The same with the sizes checked: false, with u untouched and the state kept, when q, r or u
  // does not hold exactly dof() values (a driver's array of another arm's size).
  bool step(std::span<const double> q, std::span<const double> r, std::span<double> u) noexcept;
  void reset() noexcept;  // back to the initial state (theta_hat0, filters at rest), last torque 0
  // The whole controller state, for a bumpless restart: state_size() doubles, in an order of this
  // version and design only (save and restore with the same export). restore_state refuses (false,
  // state kept) a size other than state_size() or a non-finite value.
  int state_size() const { return static_cast<int>(state_.size()); }
  void save_state(double* out) const noexcept;
  bool restore_state(const double* in, int size) noexcept;
  // num_parameters() values (K pi_hat for a physical chain), valid until the next call of any
  // member; it writes an internal buffer: not to be called from another thread during step().
  const double* theta_hat() const noexcept;
  // A chain's physically consistent estimate: the samples since construction whose projection
  // ran out of its work bound (12 cutting-plane rounds, 96 QP solves) and kept the estimate
  // physical by bisection towards the last one, not at the nearest physical point; 0 otherwise.
  long projection_fallbacks() const noexcept;
  // All of what that projection did since construction (control/physical_projection.h): the
  // samples it moved the estimate, its rounds and QP solves, the most rounds of one sample, the
  // fallbacks; zeros without a physically consistent estimate.
  ProjectionWork projection_work() const noexcept;

 private:
  RuntimeParameters parameters_;
  std::unique_ptr<RobotModel> model_;
  std::unique_ptr<DiscreteMracController> controller_;
  int n_ = 0, p_ = 0;
  std::vector<double> state_, initial_;
  Eigen::VectorXd u_;
  mutable Eigen::VectorXd theta_;  // theta_hat()'s buffer
  struct Input;
  std::unique_ptr<Input> in_;
};

}  // namespace mrac
