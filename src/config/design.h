// The design file: one JSON document that describes a whole design. Every subcommand reads the
// sections it needs; loading is strict (unknown keys, wrong types, missing or non-finite values
// are InputErrors naming the JSON path). The schema is documented in docs/cli.md.
// Units: SI throughout (rad, rad/s, s, N m, kg, m).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "control/discretization.h"
#include "robot/robot_spec.h"
#include "common/transfer_function.h"

namespace mrac {

// Projection of eq. (16): theta_hat stays within [lower - delta, upper + delta].
struct ProjectionSpec {
  Eigen::VectorXd lower, upper;  // a_i, b_i (units of theta_i)
  Eigen::VectorXd delta;         // per parameter, > 0
  // Two-link arm: a second projection keeps det M(theta_hat) >= inertia_det_min, where
  // M = [[theta1, theta3], [theta3, theta2]], so that D_hat(q) stays positive definite for every q
  // (docs/theory.md, "Physical estimates"). It starts to act below inertia_det_start.
  bool positive_definite_inertia = false;
  double inertia_det_min = 0, inertia_det_start = 0;  // [kg^2 m^4]
  // Serial chain: the estimate is carried as standard parameters kept physically consistent
  // (control/physical_projection.h): every body's pseudo-inertia eigenvalue and every armature at
  // or above consistency_margin x the nominal's.
  bool physically_consistent = false;
  double consistency_margin = 0.1;
};

// What the adaptation does while a joint's computed torque exceeds its limit (docs/theory.md,
// "Adaptation under saturation").
enum class SaturationAdaptation {
  computed,  // the paper's law: adapt as if the computed torque had been applied
  stop,      // theta_hat' = 0 while any joint is at its limit
  applied,   // adapt on the applied torque: e_v minus W_phi[D_hat^-1 (u_applied - u)]
};

struct MracSpec {
  std::optional<double> lambda;  // filter pole [1/s]
  double l = 1.0;                // filter input gain
  Eigen::VectorXd L1, L2;        // observer gains per joint [1/s], [1/s^2]
  Eigen::VectorXd gamma;         // adaptation gains per parameter (diagonal Gamma)
  // +1: theta_hat' = Proj(-Gamma zeta e_v) (gradient descent, default); -1: the sign of eq. (37)
  // as printed, kept so that its divergence can be shown (docs/theory.md).
  double adaptation_sign = 1;
  ProjectionSpec projection;
  // Known friction added to the torque (24): u += Fv qhat' + Fc s(qhat' / v0) (docs/theory.md,
  // "Friction compensation"). Empty: none.
  Eigen::VectorXd comp_viscous, comp_coulomb;  // per joint [N m s/rad], [N m]
  double comp_velocity = 0.01;                 // v0 [rad/s]
  bool comp_tanh = true;                       // s = tanh, else (2/pi) atan
  SaturationAdaptation saturation = SaturationAdaptation::computed;
};

struct HajjirSchwartzSpec {
  double G = 10;                 // observer gain constant, eq. (10)
  Eigen::VectorXd L1, L2;        // rows of L, per joint: Gamma L = [G L1; G^2 L2]
  Eigen::VectorXd KP, KD;        // K = [KP KD], per joint [1/s^2], [1/s]
  double c0 = 2, c1 = 1;         // identifier constants, eq. (15)
  Eigen::VectorXd sat_e, sat_edot;  // saturation bounds a_i of Omega_x [rad], [rad/s]
  std::vector<int> adapted;      // 0-based indices of adapted parameters
  ProjectionSpec projection;
};

struct ComputedTorqueSpec {
  Eigen::VectorXd KP, KD;        // per joint [1/s^2], [1/s]
};

struct ControllerSpec {
  std::string type;              // "mrac", "hajjir_schwartz", "computed_torque"
  MracSpec mrac;
  HajjirSchwartzSpec hajjir_schwartz;
  ComputedTorqueSpec computed_torque;
};

// A reference input r(t) for one joint [rad].
enum class SignalKind { step, steps, sine, square, sines, csv };

struct SignalSpec {
  std::string type;              // step, steps, sine, square, sines, csv
  SignalKind kind = SignalKind::step;
  double amplitude = 0, time = 0, frequency = 0, phase = 0, offset = 0;  // [rad], [s], [Hz], [rad]
  std::vector<double> times, values;                 // steps; csv samples (t [s], r [rad])
  std::vector<double> amplitudes, frequencies, phases;  // sines
};

// A desired trajectory played instead of the reference model's output (scenario.trajectory;
// computed torque only): samples of q_d, q_d', q_d'' per joint from a CSV file. Between samples
// q_d is the cubic Hermite interpolant of q with qdot as slopes, q_d' that of qdot with qddot as
// slopes, q_d'' linear; before the first time the first sample is held, from the last time on
// q_d is the last q with q_d' = q_d'' = 0 (a trajectory meant to be played ends at rest).
struct TrajectorySpec {
  std::string file;                     // the CSV file, resolved
  std::string time_column = "t";
  std::vector<double> times;            // [s], strictly increasing
  Eigen::MatrixXd q, qdot, qddot;       // row k: sample k, column i: joint i [rad], [rad/s], [rad/s^2]
};

struct ScenarioSpec {
  double duration = 10;                 // [s]
  std::vector<SignalSpec> reference;    // per joint (empty with a trajectory)
  std::optional<TrajectorySpec> trajectory;  // given: q_d comes from it, not from W_m r
  Eigen::VectorXd q0, qdot0;            // initial plant state [rad], [rad/s]
  Eigen::VectorXd theta_hat0;           // initial estimate (resolved from a scale if given so)
  // A chain's physically consistent MRAC: the initial standard parameters (11 n, K pi_hat0 =
  // theta_hat0), from identify's physically consistent fit or given; empty: lifted from theta_hat0.
  Eigen::VectorXd pi_hat0;
  std::string integrator = "dopri5";    // "dopri5" (adaptive) or "rk4" (fixed step)
  double rtol = 1e-6, atol = 1e-8;
  double dt = 1e-3;                     // [s] rk4 step; dopri5 initial step
  double output_interval = 0.01;        // [s]
  double sampling_period = 0;           // [s] 0: continuous-time controller
  // With a sampling period: the discrete-time controller (its linear parts discretized so, its
  // state updated once per sample), or none: the continuous controller integrated between
  // samples with its inputs held (the hybrid mode, kept for comparison).
  std::optional<Discretization> discretization;
  // [s] With a sampling period: the torque computed from the sample at t_k is applied from
  // t_k + computation_delay (one period: the next sample; a fraction: within the period), the
  // previous one until then (0 before the first arrives). At most kMaxDelaySamples periods.
  double computation_delay = 0;
  static constexpr int kMaxDelaySamples = 100;
  Eigen::VectorXd quantization;         // encoder resolution per joint [rad], 0: none
  Eigen::VectorXd noise_std;            // position noise per joint [rad], 0: none
  unsigned long long seed = 1;
  // Per joint [N m]; 0 here means the joint has none (null in the design file, where 0 is refused).
  Eigen::VectorXd torque_limit;
  double payload_time = -1;             // [s] < 0: no payload change
  Eigen::VectorXd payload_delta_theta;  // change of the plant's theta at payload_time
  double divergence_bound = 1e3;        // |q| [rad] or |qdot| [rad/s] beyond it: diverged
  double settling_tolerance = 0.02;     // [rad]
  // Measurement noise added to extra log columns q_meas<i>, u_meas<i> (for identification
  // examples); the simulation itself is unaffected. 0: no such columns.
  double log_noise_q = 0;               // [rad]
  double log_noise_u = 0;               // [N m]
  unsigned long long log_noise_seed = 1;
};

struct Design {
  std::string source;                   // file name, for messages
  std::string directory;                // the design file's folder, for relative paths
  RobotSpec robot;
  std::vector<TransferFunction> reference_models;  // per joint, as given (not normalized)
  std::vector<std::string> reference_model_paths;  // their JSON paths, for messages
  bool has_controller = false;
  ControllerSpec controller;
  bool has_scenario = false;
  ScenarioSpec scenario;
  std::string effective_json;           // the input with every default made explicit
  std::vector<std::string> warnings;    // those its reading issued (also printed), in order
  std::string tune_json, identify_json, excite_json; // raw sections, read strictly by their stages
};

// Loads a design file. Throws InputError ("<file>: <path>: <rule>") on any violation.
Design load_design(const std::string& path);
// Same, from text; `source` names it in messages and `directory` resolves relative paths.
Design parse_design(const std::string& text, const std::string& source,
                    const std::string& directory = ".");

}  // namespace mrac
