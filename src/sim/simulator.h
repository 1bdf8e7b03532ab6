// Closed-loop simulation of plant + controller + reference model (Boost.Odeint inside).
//
// State: plant q, q' (n each), reference-model states, controller states. Integration is split
// into segments at every discontinuity (reference steps, controller samples, payload change);
// the log is taken at multiples of scenario.output_interval by dense output (dopri5) or by
// stepping onto them (rk4). Metrics are computed at those output times.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "config/design.h"
#include "control/physical_projection.h"

namespace mrac {

struct JointMetrics {
  double max_abs_error = 0;   // max |q - q_d| [rad]
  double rms_error = 0;       // [rad]
  double settling_time = 0;   // [s] last output time with |e| > settling_tolerance (0: never)
  double final_error = 0;     // e at the end [rad]
  double max_abs_torque = 0;  // [N m], applied (after saturation)
  double rms_torque = 0;      // [N m]
  double rms_torque_rate = 0; // [N m / s], from successive output samples
  double saturated_fraction = 0;  // share of output samples at the torque limit
  // Integrals over the run by the rectangle rule on the output grid:
  double ise = 0;             // int e^2 dt [rad^2 s]
  double itae = 0;            // int t |e| dt [rad s^2]
  double effort = 0;          // int u^2 dt [N^2 m^2 s]
};

struct SimulationResult {
  std::string controller;
  std::vector<JointMetrics> joints;
  Eigen::VectorXd final_theta_hat;
  bool diverged = false;
  double diverged_at = 0;          // [s]
  std::string divergence_reason;
  Eigen::VectorXd diverged_state;  // q [rad], q' [rad/s] at divergence: beyond the bound, or the last finite
  double end_time = 0;             // [s] time reached
  long rhs_evaluations = 0;
  std::size_t output_rows = 0;
  std::vector<std::string> warnings;  // from simulate_into: the design's, then the run's (torque demand beyond a limit, saturation)
  // A chain's physically consistent estimate: what its projection did (the controller's own
  // counters); none for the rest.
  std::optional<ProjectionWork> projection;
};

// Receives one log row at each output time; columns as log_columns().
using LogSink = std::function<void(const std::vector<double>&)>;

// Column names: t, r<i>, q<i>, qdot<i>, q_ref<i>, e<i>, u<i>, qhat_dot<i>, in a sampled run
// q_sampled<i> (the latest sample's q as the controller measured it: noise and quantization in,
// the input that replays the run on the runtime), theta_hat<j>; with scenario.log_noise q_meas<i>,
// u_meas<i> (q and u plus seeded Gaussian noise); with a computation delay u_computed<i>.
std::vector<std::string> log_columns(const Design& design);

// Runs the design's scenario. Throws InputError on an invalid design; a numerical divergence
// is reported in the result, not thrown. Re-entrant: all state is local to the call.
SimulationResult simulate(const Design& design, const LogSink& sink = {});

// What the reference asks of the actuators: the torque the nominal model (robot.theta, plus the
// payload's change after its time, plus the plant's friction) needs to follow the desired
// trajectory q_d exactly (the reference model's output, or scenario.trajectory), per joint.
// Computed before a run, so that a specification the torque limits cannot meet is said up front.
struct TorqueDemand {
  Eigen::VectorXd max_abs;     // max over the run of |tau_j| [N m]
  Eigen::VectorXd hold;        // |tau_j| at the end of the run (holding the final set-point) [N m]
  Eigen::VectorXd max_time;    // [s] when max_abs is reached
};
TorqueDemand torque_demand(const Design& design);

// Builds everything a simulation needs (model, synthesized controller, reference models) and
// throws the InputError simulate() would, without integrating.
void validate_simulation(const Design& design);

}  // namespace mrac
