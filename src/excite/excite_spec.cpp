#include "excite/excite_spec.h"

#include <cmath>
#include <limits>
#include <optional>

#include "common/error.h"
#include "config/design.h"
#include "config/json_reader.h"
#include "robot/chain_description.h"
#include "robot/serial_chain.h"

namespace mrac::excite {

namespace {

using config::Json;
using config::Node;
using config::ObjectReader;
using config::positive;
using config::require;

// Counts that keep the work of one run bounded (a fuzzed design cannot ask for gigabytes).
constexpr int kMaxHarmonics = 50;  // 8 x 50 = 400 points per period: below the default grid
constexpr int kMaxGridPoints = 100000;
constexpr double kMaxTrajectoryRows = 1e7;
// Default budgets: about a minute for a 7-joint arm with 10 harmonics on two cores (docs/excitation.md).
constexpr int kGlobalEvaluations = 1000, kLocalEvaluations = 15000;

std::string index_path(const Node& node, int j) {
  return node.path() + (node.json().is_array() ? "[" + std::to_string(j) + "]" : "");
}

Eigen::VectorXd positive_per_joint(const Node& node, int n, const std::string& unit) {
  const Eigen::VectorXd v = node.vector_or_scalar(n);
  for (int j = 0; j < n; ++j)
    require(v[j] > 0, index_path(node, j), "must be > 0 " + unit + " (got " + format_number(v[j]) + ")");
  return v;
}

// A chain's description limit per joint, when every joint has a finite one (URDF <limit>).
std::optional<Eigen::VectorXd> description_limits(const Design& design, double ChainJoint::*field) {
  if (!design.robot.chain) return std::nullopt;
  const auto& joints = design.robot.chain->description().joints;
  Eigen::VectorXd v(static_cast<Eigen::Index>(joints.size()));
  for (std::size_t j = 0; j < joints.size(); ++j) {
    v[static_cast<Eigen::Index>(j)] = joints[j].*field;
    if (!std::isfinite(v[static_cast<Eigen::Index>(j)])) return std::nullopt;
  }
  return v;
}

// limits.<key>: given, or the robot description's (recorded in the effective design).
Eigen::VectorXd limit(ObjectReader& r, const Design& design, const std::string& key, double ChainJoint::*field,
                      bool must_be_positive, const std::string& unit) {
  const int n = design.robot.joints;
  if (auto x = r.find(key)) return must_be_positive ? positive_per_joint(*x, n, unit) : x->vector_or_scalar(n);
  const auto from_description = field ? description_limits(design, field) : std::nullopt;
  require(from_description.has_value(), r.child_path(key),
          "is required but missing" + std::string(field ? " (the robot description gives no finite value for every joint)" : ""));
  r.record(key, config::to_json(*from_description));
  return *from_description;
}

void read_limits(const Node& node, const Design& design, ExciteSpec& s) {
  const int n = design.robot.joints;
  ObjectReader r(node);
  ExciteLimits& l = s.limits;
  l.q_min = limit(r, design, "q_min", &ChainJoint::position_min, false, "[rad]");
  l.q_max = limit(r, design, "q_max", &ChainJoint::position_max, false, "[rad]");
  for (int j = 0; j < n; ++j)
    require(l.q_min[j] < l.q_max[j], r.child_path("q_max") + "[" + std::to_string(j) + "]",
            "must be > q_min (" + format_number(l.q_min[j]) + " >= " + format_number(l.q_max[j]) + ")");
  l.qdot = limit(r, design, "qdot", &ChainJoint::velocity_limit, true, "[rad/s]");
  l.qddot = limit(r, design, "qddot", nullptr, true, "[rad/s^2]");
  l.torque = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::infinity());
  l.torque_source = "none";
  if (auto t = r.find("torque")) {
    l.torque = positive_per_joint(*t, n, "[N m] (leave it out for no torque limit)");
    l.torque_source = "excite.limits.torque";
  } else if (design.has_scenario && design.scenario.torque_limit.size() == n &&
             (design.scenario.torque_limit.array() > 0).any()) {
    for (int j = 0; j < n; ++j)
      if (design.scenario.torque_limit[j] > 0) l.torque[j] = design.scenario.torque_limit[j];
    l.torque_source = "scenario.torque_limit";
    r.record("torque", config::to_json(l.torque.cwiseMin(1e300)));
  } else if (const auto effort = description_limits(design, &ChainJoint::effort_limit)) {
    l.torque = *effort;
    l.torque_source = "the robot description's effort limits";
    r.record("torque", config::to_json(l.torque));
  }
  r.finish();
}

Json stage_json(const StageSpec& st) {
  return {{"algorithm", st.algorithm}, {"max_evaluations", st.max_evaluations}, {"max_time", st.max_time},
          {"xtol_rel", st.xtol_rel}, {"ftol_rel", st.ftol_rel}};
}

// The values this section used that the design left out, into the effective design (record
// writes only keys that are absent).
void record_defaults(ObjectReader& r, const ExciteSpec& s) {
  r.record("harmonics", s.harmonics);
  r.record("periods", s.periods);
  r.record("q0", config::to_json(s.q0));
  r.record("grid_points", s.grid_points);
  r.record("random_candidates", s.random_candidates);
  r.record("plots", s.plots);
  r.record("optimizer", Json{{"global", stage_json(s.global)}, {"local", stage_json(s.local)}, {"seed", s.seed},
                             {"threads", s.threads}, {"smoothing", s.smoothing}, {"local_restarts", s.local_restarts},
                             {"torque", s.torque_scaling ? "scale" : "penalty"}, {"torque_penalty", s.torque_penalty}});
}

ExciteSpec read_spec(const Node& node, const Design& design) {
  const int n = design.robot.joints;
  ObjectReader r(node);
  ExciteSpec s;
  if (auto h = r.find("harmonics")) {
    s.harmonics = h->integer();
    require(s.harmonics >= 2, h->path(),
            "must be >= 2: starting and ending at rest (zero velocity and acceleration) takes two coefficients "
            "per joint, so one harmonic leaves none free (got " + std::to_string(s.harmonics) + ")");
    require(s.harmonics <= kMaxHarmonics, h->path(), "must be <= " + std::to_string(kMaxHarmonics));
  }
  const bool has_period = r.has("period"), has_frequency = r.has("base_frequency");
  require(!(has_period && has_frequency), r.child_path("base_frequency"), "give either period or base_frequency, not both");
  if (has_period) s.period = positive(r.at("period"));
  if (has_frequency) s.period = 1 / positive(r.at("base_frequency"));
  require(s.period <= 1e4, r.child_path(has_frequency ? "base_frequency" : "period"), "the period must be <= 1e4 s");
  if (!has_period && !has_frequency) r.record("period", s.period);
  if (auto p = r.find("periods")) {
    s.periods = p->integer();
    require(s.periods >= 1 && s.periods <= 1000, p->path(), "must be a whole number from 1 to 1000");
  }
  s.q0 = Eigen::VectorXd::Zero(n);
  if (auto q = r.find("q0")) s.q0 = q->vector_or_scalar(n);
  s.criterion = r.string("criterion", "condition_number");
  require(s.criterion == "condition_number" || s.criterion == "d_optimal", r.child_path("criterion"),
          "must be \"condition_number\" (of the column-scaled regressor) or \"d_optimal\" (log-determinant of the "
          "information matrix) (got \"" + s.criterion + "\")");
  read_limits(r.at("limits"), design, s);
  for (int j = 0; j < n; ++j)
    require(s.q0[j] > s.limits.q_min[j] && s.q0[j] < s.limits.q_max[j], r.child_path("q0") + "[" + std::to_string(j) + "]",
            "must lie strictly inside [limits.q_min, limits.q_max] = [" + format_number(s.limits.q_min[j]) + ", " +
                format_number(s.limits.q_max[j]) + "] (got " + format_number(s.q0[j]) + ")");
  if (auto g = r.find("grid_points")) {
    s.grid_points = g->integer();
    require(s.grid_points >= 8 * s.harmonics && s.grid_points <= kMaxGridPoints, g->path(),
            "must be from 8 x harmonics (" + std::to_string(8 * s.harmonics) + ", eight points per period of the "
            "highest harmonic) to " + std::to_string(kMaxGridPoints) + " (got " + std::to_string(s.grid_points) + ")");
  }  // the default 2000 is at least 8 x kMaxHarmonics
  s.sample_rate = r.has("sample_rate") ? positive(r.at("sample_rate")) : r.number("sample_rate", 1000.0);
  require(s.sample_rate * s.period * s.periods <= kMaxTrajectoryRows, r.child_path("sample_rate"),
          "sample_rate x period x periods must be <= 1e7 trajectory rows");
  const double per_period = s.sample_rate * s.period;
  require(std::abs(per_period - std::round(per_period)) <= 1e-9 * per_period, r.child_path("sample_rate"),
          "sample_rate x period must be a whole number of samples (got " + format_number(per_period) +
              "), so that every period is sampled at the same phases");
  require(s.sample_rate * s.period >= 8 * s.harmonics, r.child_path("sample_rate"),
          "must give at least eight samples per period of the highest harmonic (>= " +
              format_number(8 * s.harmonics / s.period) + " Hz)");
  s.torque_noise = Eigen::VectorXd::Constant(n, 0.1);
  if (auto t = r.find("torque_noise")) s.torque_noise = positive_per_joint(*t, n, "[N m]");
  else r.record("torque_noise", 0.1);
  if (auto o = r.find("optimizer")) {
    ObjectReader opt(*o);
    s.global = read_stage(opt, "global", global_algorithms(), "GN_CRS2_LM", kGlobalEvaluations);
    s.local = read_stage(opt, "local", local_algorithms(), "LN_SBPLX", kLocalEvaluations);
    if (auto seed = opt.find("seed")) s.seed = static_cast<unsigned>(seed->seed());
    if (auto p = opt.find("smoothing")) {
      s.smoothing = p->number();
      require(s.smoothing == 0 || (s.smoothing >= 1 && s.smoothing <= 64), p->path(),
              "must be 0 (exact condition number) or an exponent from 1 to 64");
    }
    if (auto k = opt.find("local_restarts")) {
      s.local_restarts = k->integer();
      require(s.local_restarts >= 0 && s.local_restarts <= 100, k->path(), "must be from 0 to 100");
    }
    if (auto t = opt.find("threads")) {
      s.threads = t->integer();
      require(s.threads >= 0 && s.threads <= 64, t->path(), "must be from 0 (the machine's cores) to 64");
    }
    if (auto p = opt.find("torque_penalty")) s.torque_penalty = positive(*p);
    if (auto t = opt.find("torque")) {
      const std::string mode = t->string();
      require(mode == "scale" || mode == "penalty", t->path(),
              "must be \"scale\" (each candidate scaled down to its torque limits) or \"penalty\" (got \"" + mode + "\")");
      s.torque_scaling = mode == "scale";
    }
    opt.finish();
  } else {
    s.global.algorithm = "GN_CRS2_LM";
    s.global.max_evaluations = kGlobalEvaluations;
    s.local.algorithm = "LN_SBPLX";
    s.local.max_evaluations = kLocalEvaluations;
  }
  if (auto c = r.find("random_candidates")) {
    s.random_candidates = c->integer();
    require(s.random_candidates >= 0 && s.random_candidates <= 100000, c->path(), "must be from 0 to 100000");
  }
  if (auto p = r.find("plots")) s.plots = p->boolean();
  record_defaults(r, s);
  r.finish();
  return s;
}

}  // namespace

ExciteSpec read_excite_spec(const Design& design) {
  if (design.excite_json.empty()) fail(design.source + ": excite", "is required for excitation design but missing");
  const Json document = config::parse_json_text(design.excite_json, design.source);
  Json effective = document;  // the readers write the defaults they apply into it
  try {
    ExciteSpec spec = read_spec(Node(document, "excite", &effective), design);
    Json full = Json::parse(design.effective_json);
    full["excite"] = effective;
    spec.effective_design = full.dump(2);
    return spec;
  } catch (const InputError& e) {
    throw InputError(design.source + ": " + e.where(), e.rule());
  }
}

}  // namespace mrac::excite
