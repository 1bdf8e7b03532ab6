// The `identify` section of a design file, read strictly (docs/identification.md has the schema).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

namespace mrac {
struct Design;
}

namespace mrac::identify {

// One CSV log and how its columns map onto the model's q, qdot, qddot and tau (per joint).
struct LogSpec {
  std::string file;         // resolved path (relative to the design file; ${VAR} expanded)
  std::string json_path;    // "identify.log[0]", for messages
  std::string t;            // time column [s]
  std::vector<std::string> q, tau, qdot, qddot;  // qdot, qddot: empty when not given
  Eigen::VectorXd sign;     // +-1 per joint: q_model = sign q_log + offset, qdot, qddot, tau likewise
  Eigen::VectorXd offset;   // [rad] per joint
  Eigen::VectorXd q_scale;  // > 0 per joint: rad (or m) per logged unit, e.g. pi/180 for degrees
  Eigen::VectorXd tau_scale;  // != 0 per joint: N m per logged unit, e.g. torque constant x gear ratio (< 0 flips the torque alone)
  double t_scale = 1;         // > 0: s per logged unit of the time column (1e-9 for ROS's nanoseconds)
  // The file's lines [first, last] (1-based, as messages name them) whose data rows are the log:
  // one run of a file that holds two, or the part before a long gap. 0, 0: every row.
  std::size_t first_line = 0, last_line = 0;
};

struct FilterSpec {
  bool enabled = false;
  int order = 4;
  double cutoff = 0;        // [Hz]; 0 while it is still to be chosen among `candidates`
  bool torque = true;       // the same filter on the torque
  // "cutoff": "auto" or a list: the cutoff is chosen among these [Hz] by held-out validation
  // (identify/filter_choice.h); empty for a fixed cutoff. "auto" gives kAutoCutoffs (those below
  // every log's Nyquist frequency are kept), a list as given (each must be below them; the
  // selection sorts it and drops duplicates).
  std::vector<double> candidates;
  bool automatic = false;   // "auto" (rather than an explicit list)
};

// The candidates of "cutoff": "auto" [Hz]: 1 to 20 Hz, about 4 per octave below 6 Hz and 3
// above; the band where the motion of a robot arm and its sensor noise meet (docs/identification.md).
inline const std::vector<double> kAutoCutoffs{1, 1.5, 2, 3, 4, 5, 6, 8, 10, 12, 15, 20};

struct PreprocessSpec {
  double resample_dt = 0;   // [s] 0: no resampling (then the time stamps must be even)
  FilterSpec filter;
  double trim = 0;          // [s] dropped at both ends after filtering and differentiation
  int decimate = 1;         // keep every k-th sample (after trimming)
  bool drop_stale = false;  // drop rows repeating the previous row's q (a logger faster than its
                            // drives), before resampling, so that interpolation bridges them
  bool despike = false;     // replace glitches (identify/log_checks.h's spikes()) in q, tau and a logged
                            // qdot by their neighbours' median, before resampling
};

struct FrictionModel {
  std::vector<bool> viscous, coulomb;  // per joint
  std::string smooth_sign = "atan";    // "atan": (2/pi) atan(v / v0); "tanh": tanh(v / v0)
  double velocity_scale = 0.01;        // v0 [rad/s]
  double sign(double v) const;
};

// A parameter set evaluated on every log beside the identified one (e.g. a published model).
struct ComparisonSpec {
  std::string name;
  Eigen::VectorXd theta, viscous, coulomb, armature;  // per joint; zeros when not given
};

struct IdentifySpec {
  std::vector<LogSpec> logs, validation;
  PreprocessSpec preprocess;
  FrictionModel friction;
  std::vector<bool> armature;          // per joint
  std::vector<bool> offset;            // per joint: a constant torque [N m] (sensor bias, asymmetric friction)
  std::string loss = "none";           // "none", "huber", "cauchy"
  double loss_scale = 1;               // [N m]
  std::string initial = "design";      // "design" (robot.theta) or "ols"
  bool physical_constraints = true;    // two-link arm: theta1, theta2 > 0, theta1 theta2 > theta3^2
  int max_iterations = 100;
  bool plots = true;
  std::vector<ComparisonSpec> compare;
};

// Reads design.identify_json. Errors: InputError "<design file>: identify.<path>: <rule>".
// logs_required false (mrac excite, which designs the motion before any log exists): `log` may
// be absent, and then logs is empty.
IdentifySpec read_identify_spec(const Design& design, bool logs_required = true);

// Expands "${NAME}" and "${NAME:-default}" in a path; an unset NAME without default is an
// InputError at json_path.
std::string expand_environment(const std::string& text, const std::string& json_path);

}  // namespace mrac::identify
