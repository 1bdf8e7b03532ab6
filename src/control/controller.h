// The controllers of the paper behind one interface. A controller object holds its constant
// configuration and its own scratch space: one object per simulation run, so runs are
// independent and can proceed in parallel. evaluate() does not allocate.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "config/design.h"
#include "control/physical_projection.h"
#include "robot/robot_model.h"

namespace mrac {

// What a controller may use at time t.
struct ControlInput {
  double t = 0;
  Eigen::VectorXd q;         // measured joint positions [rad] (sampled/noisy/quantized if so set)
  Eigen::VectorXd qdot;      // true joint velocities [rad/s]: only computed_torque may use them
  Eigen::VectorXd r;         // reference input [rad]
  Eigen::VectorXd qd, qd_dot, qd_ddot;  // reference model output q_d and its derivatives
};

class Controller {
 public:
  virtual ~Controller() = default;
  virtual std::string name() const = 0;
  virtual int num_states() const = 0;
  // How many leading states torque(), theta_hat(), velocity_estimate() and project_state(x, true)
  // read: the others (filters that feed only the state derivative) an output may leave unset, so
  // the simulator interpolates only these for an output (docs/runtime.md, "Speed").
  virtual int output_states() const { return num_states(); }
  virtual void initial_state(double* x) const = 0;
  // Torque u [N m] and the controller's state derivative dx at state x.
  virtual void evaluate(const ControlInput& in, const double* x, double* dx, Eigen::VectorXd& u) = 0;
  // The torque evaluate() returns at (in, x), the same bits, for an output that needs no state
  // derivative; dx_scratch: num_states() doubles that an implementation may overwrite (the
  // default evaluates into it).
  virtual void torque(const ControlInput& in, const double* x, double* dx_scratch, Eigen::VectorXd& u) {
    evaluate(in, x, dx_scratch, u);
  }
  // Current parameter estimate (the true theta for computed torque).
  virtual void theta_hat(const double* x, Eigen::VectorXd& out) const = 0;
  // Velocity the controller uses [rad/s] (observer estimate, or the true velocity).
  virtual void velocity_estimate(const ControlInput& in, const double* x, Eigen::VectorXd& out) const = 0;
  // A discrete-time controller's state changes at samples only: update() computes the torque
  // from the sample at in.t and advances x to the next sample; between samples evaluate()
  // returns that torque with dx = 0. Continuous controllers keep the defaults.
  virtual bool discrete() const { return false; }
  virtual void update(const ControlInput&, double*, Eigen::VectorXd&) {}
  // A continuous controller whose state must stay in a set its right-hand side does not keep (a
  // chain's physically consistent estimate, docs/theory.md): project_state() moves x into the set and
  // returns true when it changed x. The simulator calls it after every accepted integration step
  // and on every interpolated output (output true: x is not the integration's, and must leave
  // nothing behind in the controller), and restarts its stepper from a projected state.
  virtual bool projects() const { return false; }
  virtual bool project_state(double*, bool /*output*/ = false) { return false; }
  // A chain's physically consistent estimate (either form): what its projection did so far;
  // nothing for a controller without one.
  virtual std::optional<ProjectionWork> projection_work() const { return std::nullopt; }
};

// Builds the controller a design describes, for the robot model and its true theta.
// Synthesizes the MRAC gains. Throws InputError on an invalid design.
std::unique_ptr<Controller> make_controller(const Design& design, const RobotModel& model);

// For an MRAC whose projection is physically_consistent: the projection of the chain that model
// is (a ChainRobotModel), starting from pi_hat0 when given (standard parameters with K pi_hat0 =
// theta_hat0), else from theta_hat0 lifted to physical standard parameters. Throws
// std::logic_error when model is no chain or theta_hat0 has no physical lift (the design loader
// refuses both, naming the path).
struct PhysicalEstimate;
PhysicalEstimate physical_estimate(const RobotModel& model, const MracSpec& spec, const Eigen::VectorXd& theta_hat0,
                                   const Eigen::VectorXd& pi_hat0 = {});

}  // namespace mrac
