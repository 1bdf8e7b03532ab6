#include "config/design.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>

#include "common/error.h"
#include "config/chain_section.h"
#include "config/design_document.h"
#include "config/json_reader.h"
#include "io/csv.h"
#include "robot/chain_model.h"
#include "control/physical_projection.h"
#include "robot/pseudo_inertia.h"
#include "control/projection.h"
#include "robot/inertia_check.h"
#include "robot/robot_model.h"
#include "sim/reference_signal.h"

namespace mrac {

namespace {

using config::Json;
using config::Node;
using config::ObjectReader;
using config::non_negative;
using config::positive;
using config::require;
using config::to_json;

void require_all(const Eigen::VectorXd& v, const std::string& path, bool strictly_positive) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    const bool ok = strictly_positive ? v[i] > 0 : v[i] >= 0;
    require(ok, path + (v.size() > 1 ? "[" + std::to_string(i) + "]" : ""),
            std::string(strictly_positive ? "must be > 0" : "must be >= 0") + " (got " +
                format_number(v[i]) + ")");
  }
}

// Optional per-joint (or one-for-all) vector; non-negative; default zeros recorded.
Eigen::VectorXd per_joint(ObjectReader& r, const std::string& key, int n, double fallback,
                          bool strictly_positive = false) {
  auto node = r.find(key);
  if (!node) {
    r.record(key, fallback);
    return Eigen::VectorXd::Constant(n, fallback);
  }
  Eigen::VectorXd v = node->vector_or_scalar(n);
  require_all(v, node->path(), strictly_positive);
  return v;
}

// ---- robot -------------------------------------------------------------------------------

// Plausibility: valid numbers that are almost certainly in the wrong unit get a warning naming
// the field and the likely mistake (SI throughout: rad, m, kg).
constexpr double kAngleWarning = 2 * 3.141592653589793;   // |angle| beyond one turn: degrees?
constexpr double kLengthWarning = 10;                     // [m] beyond: millimetres?
constexpr double kMassWarning = 1000;                     // [kg] beyond: grams?
constexpr double kQuantizationWarning = 0.1;              // [rad] coarser: bits or counts?
// Samples of a reference over the run when its range is checked against joint limits.
constexpr int kLimitSamples = 2000;

// indexed: v is per joint (or per element of the field), and the message names the element.
void warn_if_beyond(const Eigen::VectorXd& v, double bound, const std::string& path, const std::string& unit,
                    const std::string& mistake, bool indexed = true) {
  for (Eigen::Index i = 0; i < v.size(); ++i)
    if (std::abs(v[i]) > bound) {
      warn(path + (indexed && v.size() > 1 ? "[" + std::to_string(i) + "]" : "") + " = " + format_number(v[i]) + " " + unit +
           " is beyond " + format_number(bound) + " " + unit + ": " + mistake);
      return;
    }
}

TwoLinkPhysical read_physical(const Node& node) {
  ObjectReader r(node);
  const Eigen::VectorXd m = r.at("masses").vector(2);
  const Eigen::VectorXd l = r.at("lengths").vector(2);
  require_all(m, r.child_path("masses"), true);
  require_all(l, r.child_path("lengths"), true);
  warn_if_beyond(m, kMassWarning, r.child_path("masses"), "kg", "grams? (masses are in kg)");
  warn_if_beyond(l, kLengthWarning, r.child_path("lengths"), "m", "millimetres? (lengths are in m)");
  TwoLinkPhysical p;
  p.m1 = m[0], p.m2 = m[1], p.l1 = l[0], p.l2 = l[1];
  Eigen::VectorXd lc = l / 2, inertia(2);
  inertia << m[0] * l[0] * l[0] / 12, m[1] * l[1] * l[1] / 12;  // uniform rods by default
  if (auto n = r.find("com_distances")) {
    lc = n->vector(2);
    require_all(lc, n->path(), false);
  } else {
    r.record("com_distances", to_json(lc));
  }
  if (auto n = r.find("inertias")) {
    inertia = n->vector(2);
    require_all(inertia, n->path(), false);
  } else {
    r.record("inertias", to_json(inertia));
  }
  p.lc1 = lc[0], p.lc2 = lc[1], p.I1 = inertia[0], p.I2 = inertia[1];
  r.finish();
  return p;
}

Eigen::VectorXd two_link_theta(const TwoLinkPhysical& p) {
  Eigen::VectorXd t(5);
  t << p.m1 * p.lc1 * p.lc1 + p.I1 + p.m2 * p.l1 * p.l1, p.I2 + p.m2 * p.lc2 * p.lc2,
      p.m2 * p.l1 * p.lc2, p.m1 * p.lc1 + p.m2 * p.l1, p.m2 * p.lc2;
  return t;
}

void check_two_link_theta(const Eigen::VectorXd& t, const std::string& path) {
  // theta1, theta2 > 0 and theta1 theta2 > theta3^2 keep D(q) positive definite for every q.
  require(t[0] > 0 && t[1] > 0, path, "theta1 and theta2 must be > 0 (inertias)");
  require(t[0] * t[1] > t[2] * t[2], path,
          "must satisfy theta1 theta2 > theta3^2, or D(q) is not positive definite for all q");
}

RobotSpec read_robot(const Node& node, const std::string& directory) {
  ObjectReader r(node);
  RobotSpec robot;
  robot.model = r.string("model", "");
  if (config::is_chain_section(r)) {
    require(robot.model.empty() || robot.model == "serial_chain", r.child_path("model"),
            "must be \"serial_chain\" (or absent) with \"urdf\" or \"dh\"");
    config::read_chain_robot(r, robot, directory);
  } else if (robot.model.empty()) {
    robot.joints = r.at("joints").integer();
    require(robot.joints >= 1, r.child_path("joints"), "must be >= 1");
  } else if (robot.model == "two_link_planar") {
    robot.joints = 2;
    if (auto j = r.find("joints"))
      require(j->integer() == 2, j->path(), "must be 2 for model two_link_planar");
    auto phys = r.find("physical");
    auto theta = r.find("theta");
    // Neither: an arm whose parameters are to be identified (mrac identify with "initial": "ols");
    // the stages that need theta (simulate, tune, excite, identify's "design" start) say so.
    if (!phys && !theta) {
      // robot.theta stays empty
    } else if (phys) {
      robot.physical = read_physical(*phys);
      robot.theta = two_link_theta(*robot.physical);
      // Both given (as in an effective design): they must agree.
      if (theta) {
        const Eigen::VectorXd given = theta->vector(5);
        require((given - robot.theta).cwiseAbs().maxCoeff() <= 1e-9 * robot.theta.cwiseAbs().maxCoeff(),
                theta->path(), "disagrees with the theta computed from robot.physical");
      }
    } else {
      robot.theta = theta->vector(5);
    }
    if (phys || theta) {
      check_two_link_theta(robot.theta, r.child_path(phys ? "physical" : "theta"));
      r.record("theta", to_json(robot.theta));
    }
  } else {
    fail(r.child_path("model"), "unknown robot model \"" + robot.model +
                                    "\" (known: \"two_link_planar\", or omit it and give \"joints\")");
  }
  if (robot.model != "serial_chain") {
    robot.gravity = r.number("gravity", 9.81);
    require(robot.gravity >= 0, r.child_path("gravity"), "must be >= 0 [m/s^2]");
    robot.q1_offset = r.number("q1_offset", 0.0);
    warn_if_beyond(Eigen::VectorXd::Constant(1, robot.q1_offset), kAngleWarning, r.child_path("q1_offset"), "rad",
                   "degrees? (angles are in rad: -pi/2 = -1.5708 for hanging down)");
    robot.viscous = Eigen::VectorXd::Zero(robot.joints);
    robot.coulomb = Eigen::VectorXd::Zero(robot.joints);
  }
  if (auto f = r.find("friction")) {
    // A chain's description gives the defaults (URDF <dynamics>); the design may override them.
    ObjectReader fr(*f);
    if (fr.has("viscous") || robot.model != "serial_chain") robot.viscous = per_joint(fr, "viscous", robot.joints, 0.0);
    if (fr.has("coulomb") || robot.model != "serial_chain") robot.coulomb = per_joint(fr, "coulomb", robot.joints, 0.0);
    if (auto c = fr.find("coulomb_velocity")) robot.coulomb_velocity = positive(*c);
    fr.finish();
  }
  r.finish();
  return robot;
}

// ---- reference model ---------------------------------------------------------------------

TransferFunction read_reference_object(const Node& node) {
  ObjectReader r(node);
  const bool rational = r.has("num") || r.has("den");
  const bool poles = r.has("poles") || r.has("dc_gain");
  const bool second = r.has("natural_frequency") || r.has("damping");
  require(int(rational) + int(poles) + int(second) == 1, node.path(),
          "must be one of {\"num\", \"den\"}, {\"poles\", \"dc_gain\"} or "
          "{\"natural_frequency\", \"damping\"}");
  TransferFunction tf;
  if (rational) {
    tf.num = r.at("num").vector();
    tf.den = r.at("den").vector();
  } else if (poles) {
    // A real pole is a number; [re, im] stands for the conjugate pair re +- i im.
    std::vector<std::complex<double>> roots_list;
    for (const Node& p : r.at("poles").elements()) {
      if (p.json().is_array()) {
        const Eigen::VectorXd c = p.vector(2);
        roots_list.emplace_back(c[0], c[1]);
        if (c[1] != 0.0) roots_list.emplace_back(c[0], -c[1]);
      } else {
        roots_list.emplace_back(p.number(), 0.0);
      }
    }
    require(!roots_list.empty(), r.child_path("poles"), "must list at least one pole");
    Eigen::VectorXcd rr(static_cast<Eigen::Index>(roots_list.size()));
    for (std::size_t i = 0; i < roots_list.size(); ++i) rr[static_cast<Eigen::Index>(i)] = roots_list[i];
    tf.den = poly_from_roots(rr);
    const double g = r.number("dc_gain", 1.0);
    require(g != 0.0, r.child_path("dc_gain"), "must be non-zero");
    tf.num = Eigen::VectorXd::Constant(1, g * tf.den[tf.den.size() - 1]);
  } else {
    const double wn = positive(r.at("natural_frequency"));
    const double zeta = positive(r.at("damping"));
    tf.den = Eigen::Vector3d(1.0, 2 * zeta * wn, wn * wn);
    tf.num = Eigen::VectorXd::Constant(1, wn * wn);
  }
  r.finish();
  return tf;
}

// ---- controller --------------------------------------------------------------------------

// theta and its standard deviation from an identified.json written by `mrac identify`.
struct IdentifiedEstimate {
  Eigen::VectorXd theta, std;
};

IdentifiedEstimate read_identified(const Node& file, const std::string& directory, int p, bool correlated) {
  const std::string name = config::resolve_path(file.string(), file.path(), directory);
  const Json doc = config::read_json_file(name);
  ObjectReader r(Node(doc, name));
  r.allow({});
  IdentifiedEstimate e;
  e.theta = Node(doc.contains("theta") ? doc.at("theta") : Json(), name + ": theta").vector(p);
  const char* key = correlated ? "theta_std_correlated" : "theta_std";
  if (doc.contains(key)) e.std = Node(doc.at(key), name + ": " + key).vector(p);
  else fail(name + ": " + key, "is missing: not an identified.json of mrac identify with this robot");
  return e;
}

// Bounds scaled about theta by [s0, s1], about each parameter's own sign: a chain's base
// parameters can be negative, and [0.5, 1.5] then means theta +- 50 % for every one of them.
void scaled_bounds(const Eigen::VectorXd& theta, const Eigen::Vector2d& scale, ProjectionSpec& spec) {
  spec.lower = (theta.array() >= 0).select(scale[0] * theta, scale[1] * theta);
  spec.upper = (theta.array() >= 0).select(scale[1] * theta, scale[0] * theta);
}

// The boundary layer by default: a tenth of each parameter's half-width of the bounds, so that it
// scales with the parameter (a fixed 0.1 in every unit let a small theta change sign; a chain's
// base parameters span orders of magnitude). docs/theory.md, "Physical estimates".
Eigen::VectorXd default_delta(const ProjectionSpec& spec) {
  const double size = std::max({1.0, spec.lower.cwiseAbs().maxCoeff(), spec.upper.cwiseAbs().maxCoeff()});
  return (0.05 * (spec.upper - spec.lower)).cwiseMax(1e-6 * size);
}

// A counterexample to "D(q, theta_hat) is positive definite wherever the projection lets
// theta_hat go": the box [lower - delta, upper + delta] searched at sampled configurations.
std::optional<IndefiniteInertia> search_indefinite_in_reach(const RobotSpec& robot, const ProjectionSpec& spec) {
  const auto model = make_robot_model(robot);
  Eigen::VectorXd q_min = Eigen::VectorXd::Constant(robot.joints, -INFINITY), q_max = -q_min;
  if (robot.chain)
    for (int i = 0; i < robot.joints; ++i) {
      q_min[i] = robot.chain->description().joints[static_cast<std::size_t>(i)].position_min;
      q_max[i] = robot.chain->description().joints[static_cast<std::size_t>(i)].position_max;
    }
  return find_indefinite_inertia(*model, spec.lower - spec.delta, spec.upper + spec.delta, q_min, q_max);
}

// The same search, remembered: the tuner parses its design for every candidate and scenario,
// and a chain's search (up to 64 configurations x p mass matrices, a dozen times for default
// bounds) would be repeated for bounds it has already checked.
std::optional<IndefiniteInertia> indefinite_in_reach(const RobotSpec& robot, const ProjectionSpec& spec) {
  std::string key = robot.model + '\n' + (robot.chain ? robot.chain->description().source : std::string());
  for (const Eigen::VectorXd* v : {&robot.theta, &spec.lower, &spec.upper, &spec.delta})
    key.append(reinterpret_cast<const char*>(v->data()), static_cast<std::size_t>(v->size()) * sizeof(double));
  static std::mutex mutex;
  static std::map<std::string, std::optional<IndefiniteInertia>> known;
  {
    const std::lock_guard<std::mutex> lock(mutex);
    if (const auto it = known.find(key); it != known.end()) return it->second;
  }
  auto found = search_indefinite_in_reach(robot, spec);
  const std::lock_guard<std::mutex> lock(mutex);
  if (known.size() > 4096) known.clear();  // bounded: a tuner that varies the bounds
  known.emplace(key, found);
  return found;
}

std::string format_vector(const Eigen::VectorXd& v) {
  std::string out = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) out += (i ? ", " : "") + format_number(v[i]);
  return out + "]";
}

// The default bounds of a chain: theta * [0.5, 1.5], narrowed until no estimate they let the
// projection reach makes D(q) indefinite (checked, not proven: find_indefinite_inertia).
void physical_default_scale(const RobotSpec& robot, ProjectionSpec& spec) {
  double half_width = 0.5;
  for (int attempt = 0; attempt < 12; ++attempt, half_width *= 0.7) {
    scaled_bounds(robot.theta, Eigen::Vector2d(1 - half_width, 1 + half_width), spec);
    spec.delta = default_delta(spec);
    if (!indefinite_in_reach(robot, spec)) return;
  }
}

// The two-link arm's second projection (det M >= inertia_det_min): on by default for the MRAC.
void read_inertia_projection(ObjectReader& r, const RobotSpec& robot, bool available, ProjectionSpec& spec) {
  if (!available) {
    auto on = r.find("positive_definite_inertia");
    require((!on || !on->boolean()) && !r.has("inertia_det_min"), r.child_path("positive_definite_inertia"),
            "true is available for the MRAC of the two-link arm only (a chain's bounds are checked instead)");
    return;
  }
  auto on = r.find("positive_definite_inertia");
  spec.positive_definite_inertia = on ? on->boolean() : true;  // stated in the effective design below
  if (!spec.positive_definite_inertia) {
    require(!r.has("inertia_det_min"), r.child_path("inertia_det_min"), "needs positive_definite_inertia true");
    return;
  }
  const Eigen::VectorXd nominal = robot.theta.size() == 5 ? robot.theta : Eigen::VectorXd(0.5 * (spec.lower + spec.upper));
  const double det = two_link_inertia_det(nominal.data());
  require(nominal[1] > 0 && det > 0, r.path(),
          std::string("the ") + (robot.theta.size() == 5 ? "robot's theta" : "centre of the bounds") +
              " has no positive definite inertia (theta1 theta2 - theta3^2 = " + format_number(det) +
              ", theta2 = " + format_number(nominal[1]) + ")");
  if (auto m = r.find("inertia_det_min")) {
    spec.inertia_det_min = positive(*m);
    require(spec.inertia_det_min < det, m->path(),
            "must be below the nominal theta1 theta2 - theta3^2 = " + format_number(det) + " [kg^2 m^4]");
  } else {
    spec.inertia_det_min = 0.1 * det;
  }
  spec.inertia_det_start = std::min(2 * spec.inertia_det_min, 0.5 * (spec.inertia_det_min + det));
}

// identify's physically consistent fit in an identified.json, when it has one for this chain:
// pi_hat0 its standard parameters, theta_hat0 their base parameters.
void read_physical_fit(const Node& file, const std::string& directory, const BaseParameters& base, ScenarioSpec& s) {
  const std::string name = config::resolve_path(file.string(), file.path(), directory);
  const Json doc = config::read_json_file(name);
  if (!doc.contains("physically_consistent") || !doc.at("physically_consistent").contains("standard_parameters")) return;
  const Json& pc = doc.at("physically_consistent").at("standard_parameters");
  const Eigen::VectorXd pi = Node(pc, name + ": physically_consistent.standard_parameters").vector(static_cast<int>(base.K.cols()));
  s.pi_hat0 = pi;
  s.theta_hat0 = base.K * pi;
}

// scenario.pi_hat0: physical standard parameters; theta_hat0 their base parameters (or, when
// given too, equal to them).
void read_initial_standard_parameters(const Node& node, const SerialChain& chain, const BaseParameters& base,
                                      bool theta_given, ScenarioSpec& s) {
  const int n = chain.dof();
  s.pi_hat0 = node.vector(11 * n);
  const Eigen::VectorXd theta = base.K * s.pi_hat0;
  if (theta_given)
    require((theta - s.theta_hat0).norm() <= 1e-9 * std::max(1.0, theta.norm()), node.path(),
            "has base parameters K pi_hat0 that differ from theta_hat0 (by " + format_number((theta - s.theta_hat0).norm()) +
                "); give one of them");
  s.theta_hat0 = theta;
  const auto names = chain.standard_parameter_names();
  for (int i = 0; i < n; ++i) {
    const double lambda = pseudo_inertia_min_eigenvalue(s.pi_hat0.data() + 10 * i);
    require(lambda > 0, node.path(), "body " + names[static_cast<std::size_t>(10 * i)].substr(2) +
                                         " is not physical (smallest pseudo-inertia eigenvalue " + format_number(lambda) + ")");
    require(s.pi_hat0[10 * n + i] >= 0, node.path(),
            "armature " + names[static_cast<std::size_t>(10 * n + i)] + " is negative");
  }
}

// Eq. (16) keeps an estimate that starts within [a - delta, b + delta] inside it. One that starts
// outside is drawn in slowly by the continuous law and clipped in at the first sample by the
// discrete controllers, so the two do not start from the same estimate: a warning says so (an
// error would refuse designs whose bounds are defaults, e.g. a chain's narrowed ones). Non-adapted
// parameters are held where they start and are not checked.
void warn_outside_projection(const Eigen::VectorXd& theta_hat0, const ProjectionSpec& pr,
                             const Eigen::VectorXd& adapted, const std::string& where) {
  if (pr.lower.size() != theta_hat0.size() || pr.delta.size() != theta_hat0.size()) return;
  for (Eigen::Index i = 0; i < theta_hat0.size(); ++i) {
    if (adapted.size() == theta_hat0.size() && adapted[i] == 0) continue;
    const double lo = pr.lower[i] - pr.delta[i], hi = pr.upper[i] + pr.delta[i];
    if (theta_hat0[i] >= lo && theta_hat0[i] <= hi) continue;
    warn(where + ": theta_hat0[" + std::to_string(i) + "] = " + format_number(theta_hat0[i]) +
         " lies outside the projection's reach [lower - delta, upper + delta] = [" + format_number(lo) + ", " +
         format_number(hi) + "] (controller.projection): the continuous controller draws it in over time, a "
         "discrete one clips it in at its first sample; widen the bounds or delta, or start inside them");
    return;  // one warning names the first; the rest are alike
  }
}

// The chain's MRAC starts from a theta_hat0 that some physical bodies have.
void require_physical_lift(const SerialChain& chain, const BaseParameters& base, const Eigen::VectorXd& theta_hat0,
                           double margin, const std::string& path) {
  const PhysicalLift lift = lift_to_physical(base.K, chain.standard_parameters(), theta_hat0, margin);
  if (lift.body < 0 && lift.armature < 0) return;
  const auto names = chain.standard_parameter_names();
  const std::string what = lift.body >= 0
      ? "body " + names[static_cast<std::size_t>(10 * lift.body)].substr(2) + "'s pseudo-inertia stays indefinite"
      : "the armature " + names[static_cast<std::size_t>(10 * chain.dof() + lift.armature)] + " stays negative";
  fail(path, "gives an initial estimate that no physical bodies have: " + what +
                 " for every standard parameter set with these base parameters that a search found (smallest "
                 "eigenvalue or armature " + format_number(lift.value) + " near the description's); start nearer "
                 "the description (or from identify's physically consistent fit), or set "
                 "controller.projection.physically_consistent false");
}

// A chain's MRAC: estimates kept physically consistent (on by default; docs/theory.md, "Chains:
// physically consistent estimates").
void read_physical_projection(ObjectReader& r, bool available, ProjectionSpec& spec) {
  if (!available) {
    auto on = r.find("physically_consistent");
    require((!on || !on->boolean()) && !r.has("consistency_margin"), r.child_path("physically_consistent"),
            "true is available for the MRAC of a serial chain only (the two-link arm has positive_definite_inertia)");
    return;
  }
  auto on = r.find("physically_consistent");
  spec.physically_consistent = on ? on->boolean() : true;
  if (auto m = r.find("consistency_margin")) {
    require(spec.physically_consistent, m->path(), "needs physically_consistent true");
    spec.consistency_margin = positive(*m);
    require(spec.consistency_margin < 1, m->path(),
            "must be below 1 (a fraction of each body's nominal smallest pseudo-inertia eigenvalue)");
  }
}

// inertia_projection: the controller computes its torque with D(q, theta_hat) (the MRAC), so the
// bounds are checked for an indefinite inertia, and the two-link arm's projection is offered.
ProjectionSpec read_projection(ObjectReader& parent, const RobotSpec& robot, int p, const std::string& directory,
                               bool inertia_projection = false) {
  ProjectionSpec spec;
  const std::string path = parent.child_path("projection");
  auto node = parent.find("projection");
  require(node.has_value() || robot.theta.size() == p, path,
          "is required when the robot is given without parameters");
  const Json empty = Json::object();
  ObjectReader r(node ? *node : Node(empty, path));
  const bool explicit_bounds = r.has("lower") || r.has("upper");
  bool default_bounds = false;
  if (auto id = r.find("identified")) {
    // theta_hat +- k std from `mrac identify` (the correlated std unless "std": "white").
    require(!explicit_bounds && !r.has("bounds_scale"), id->path(),
            "give the bounds one way: \"identified\", \"lower\"/\"upper\" or \"bounds_scale\"");
    const double k = r.has("std_multiple") ? positive(r.at("std_multiple")) : 3.0;
    const std::string kind = r.string("std", "correlated");
    require(kind == "correlated" || kind == "white", r.child_path("std"), "must be \"correlated\" or \"white\"");
    const IdentifiedEstimate e = read_identified(*id, directory, p, kind == "correlated");
    spec.lower = e.theta - k * e.std;
    spec.upper = e.theta + k * e.std;
  } else if (explicit_bounds) {
    spec.lower = r.at("lower").vector(p);
    spec.upper = r.at("upper").vector(p);
  } else {
    require(robot.theta.size() == p, r.child_path("bounds_scale"),
            "needs the robot's theta; give \"lower\" and \"upper\" instead");
    Eigen::Vector2d scale(0.5, 1.5);
    if (auto s = r.find("bounds_scale")) scale = s->vector(2);
    else default_bounds = true;
    scaled_bounds(robot.theta, scale, spec);
  }
  for (Eigen::Index i = 0; i < p; ++i)
    require(spec.lower[i] <= spec.upper[i], path,
            "lower bound must not exceed upper bound for parameter " + std::to_string(i + 1) + " (" +
                format_number(spec.lower[i]) + " > " + format_number(spec.upper[i]) + ")");
  if (auto d = r.find("delta")) {
    spec.delta = d->vector_or_scalar(p);
    require_all(spec.delta, d->path(), true);
  } else {
    spec.delta = default_delta(spec);
  }
  read_inertia_projection(r, robot, inertia_projection && robot.model == "two_link_planar", spec);
  read_physical_projection(r, inertia_projection && robot.chain != nullptr, spec);
  // (The effective design states the bounds themselves, below, whichever way they were given.)
  if (default_bounds && robot.chain && inertia_projection && !r.has("delta") && !spec.physically_consistent)
    physical_default_scale(robot, spec);
  if (node) r.finish();
  // Only the MRAC computes its torque with D(q, theta_hat); the baseline's D_hat is fixed at theta_hat0.
  if (inertia_projection && !spec.positive_definite_inertia && !spec.physically_consistent && robot.model != "")
    if (const auto bad = indefinite_in_reach(robot, spec))
      warn(path + ": the bounds widened by delta let theta_hat reach " +
           (p <= 8 ? format_vector(bad->theta) : std::string("a corner of the bounds")) +
           ", where D(q) is not positive definite (smallest eigenvalue " + format_number(bad->min_eigenvalue) +
           " at q = " + format_vector(bad->q) + " rad): the torque law would use a non-physical inertia; "
           "narrow the bounds or delta" +
           (robot.model == "two_link_planar" ? std::string(", or set positive_definite_inertia true")
                                              : std::string(", or set physically_consistent true")));
  // The effective design states the bounds that were used, whichever way they were given.
  {
    Json effective{{"lower", to_json(spec.lower)}, {"upper", to_json(spec.upper)}, {"delta", to_json(spec.delta)}};
    if (inertia_projection && robot.model == "two_link_planar") {
      effective["positive_definite_inertia"] = spec.positive_definite_inertia;
      if (spec.positive_definite_inertia) effective["inertia_det_min"] = spec.inertia_det_min;
    }
    if (inertia_projection && robot.chain) {
      effective["physically_consistent"] = spec.physically_consistent;
      if (spec.physically_consistent) effective["consistency_margin"] = spec.consistency_margin;
    }
    if (node && node->twin()) *node->twin() = effective;
    else if (!node) parent.record("projection", effective);
  }
  return spec;
}

// A chain's base parameter that is 0 in the nominal model (a product of inertia of a symmetric
// body, say) gets bounds [0, 0] from a scale: it is not adapted (gamma 0, stated in the effective
// design), rather than held by a boundary layer that makes the equations stiff.
void freeze_zero_parameters(ObjectReader& c, const RobotSpec& robot, const ProjectionSpec& projection,
                            Eigen::VectorXd& gamma) {
  if (!robot.chain) return;
  bool changed = false;
  for (Eigen::Index i = 0; i < gamma.size(); ++i)
    if (projection.lower[i] == 0 && projection.upper[i] == 0 && gamma[i] != 0) gamma[i] = 0, changed = true;
  if (!changed) return;
  if (auto g = c.find("gamma"); g && g->twin()) *g->twin() = to_json(gamma);
  else c.record("gamma", to_json(gamma));
}

// controller.friction_compensation: given per joint, or the friction `mrac identify` estimated.
void read_friction_compensation(ObjectReader& c, int n, const std::string& directory, MracSpec& m) {
  auto node = c.find("friction_compensation");
  if (!node) return;
  ObjectReader r(*node);
  std::string sign = "tanh";
  if (auto id = r.find("identified")) {
    require(!r.has("viscous") && !r.has("coulomb"), id->path(), "give \"identified\" or \"viscous\"/\"coulomb\", not both");
    const std::string name = config::resolve_path(id->string(), id->path(), directory);
    const Json doc = config::read_json_file(name);
    require(doc.contains("friction"), name + ": friction", "is missing: not an identified.json of mrac identify");
    const Json& f = doc.at("friction");
    const Node fn(f, name + ": friction");
    ObjectReader fr(fn);
    fr.allow({"viscous_std", "coulomb_std"});
    m.comp_viscous = fr.at("viscous").vector(n);
    m.comp_coulomb = fr.at("coulomb").vector(n);
    sign = fr.string("smooth_sign");
    m.comp_velocity = positive(fr.at("velocity_scale"));
    fr.finish();
    m.comp_viscous = m.comp_viscous.cwiseMax(0.0);  // a negative estimate would inject energy
    m.comp_coulomb = m.comp_coulomb.cwiseMax(0.0);
    if (node->twin())
      *node->twin() = Json{{"viscous", to_json(m.comp_viscous)}, {"coulomb", to_json(m.comp_coulomb)},
                           {"velocity_scale", m.comp_velocity}, {"smooth_sign", sign}};
  } else {
    m.comp_viscous = per_joint(r, "viscous", n, 0.0);
    m.comp_coulomb = per_joint(r, "coulomb", n, 0.0);
    m.comp_velocity = r.number("velocity_scale", 0.01);
    require(m.comp_velocity > 0, r.child_path("velocity_scale"), "must be > 0 [rad/s]");
    sign = r.string("smooth_sign", "tanh");
  }
  require(sign == "tanh" || sign == "atan", r.child_path("smooth_sign"), "must be \"tanh\" or \"atan\"");
  m.comp_tanh = sign == "tanh";
  r.finish();
}

void read_observer(ObjectReader& c, int n, Eigen::VectorXd& L1, Eigen::VectorXd& L2) {
  auto node = c.find("observer");
  require(node.has_value(), c.child_path("observer"),
          "is required: {\"L1\": ..., \"L2\": ...} or {\"bandwidth\": ..., \"damping\": ...}");
  ObjectReader r(*node);
  if (r.has("bandwidth") || r.has("damping")) {
    // Observer error polynomial s^2 + L1 s + L2 = s^2 + 2 zeta w s + w^2.
    const double w = positive(r.at("bandwidth"));
    const double z = positive(r.at("damping"));
    L1 = Eigen::VectorXd::Constant(n, 2 * z * w);
    L2 = Eigen::VectorXd::Constant(n, w * w);
  } else {
    L1 = r.at("L1").vector_or_scalar(n);
    L2 = r.at("L2").vector_or_scalar(n);
    require_all(L1, r.child_path("L1"), true);
    require_all(L2, r.child_path("L2"), true);
  }
  r.finish();
}

ControllerSpec read_controller(const Node& node, const RobotSpec& robot, const std::string& directory) {
  ObjectReader c(node);
  ControllerSpec spec;
  const int n = robot.joints;
  const int p = robot.theta.size() > 0 ? static_cast<int>(robot.theta.size()) : 0;
  spec.type = c.string("type");
  if (spec.type == "mrac") {
    MracSpec& m = spec.mrac;
    if (auto lam = c.find("lambda")) m.lambda = lam->number();
    m.l = c.number("l", 1.0);
    // Synthesis does not use the observer; simulation requires it (make_controller).
    if (c.has("observer")) read_observer(c, n, m.L1, m.L2);
    if (p > 0) {
      m.gamma = per_joint(c, "gamma", p, 0.1);
      const std::string law = c.string("adaptation_law", "descent");
      require(law == "descent" || law == "as_printed", c.child_path("adaptation_law"),
              "must be \"descent\" (Proj(-Gamma zeta e_v)) or \"as_printed\" (Proj(+Gamma zeta e_v), eq. 37)");
      m.adaptation_sign = law == "descent" ? 1.0 : -1.0;
      m.projection = read_projection(c, robot, p, directory, true);
      freeze_zero_parameters(c, robot, m.projection, m.gamma);
      read_friction_compensation(c, n, directory, m);
      const std::string sat = c.string("saturation_adaptation", "computed");
      if (sat == "stop") m.saturation = SaturationAdaptation::stop;
      else if (sat == "applied") m.saturation = SaturationAdaptation::applied;
      else require(sat == "computed", c.child_path("saturation_adaptation"),
                   "must be \"computed\" (the paper's law), \"stop\" (no adaptation while a joint is at its torque "
                   "limit) or \"applied\" (adapt on the applied torque; docs/theory.md)");
    } else {
      c.allow({"gamma", "projection", "adaptation_law", "saturation_adaptation"});
    }
  } else if (spec.type == "hajjir_schwartz") {
    HajjirSchwartzSpec& h = spec.hajjir_schwartz;
    h.G = positive(c.at("G"));
    h.L1 = c.at("L1").vector_or_scalar(n);
    h.L2 = c.at("L2").vector_or_scalar(n);
    require_all(h.L1, c.child_path("L1"), true);
    require_all(h.L2, c.child_path("L2"), true);
    h.KP = c.at("KP").vector_or_scalar(n);
    h.KD = c.at("KD").vector_or_scalar(n);
    require_all(h.KP, c.child_path("KP"), true);
    require_all(h.KD, c.child_path("KD"), true);
    h.c0 = positive(c.at("c0"));
    h.c1 = non_negative(c.at("c1"));
    h.sat_e = per_joint(c, "saturation_e", n, 1.0, true);
    h.sat_edot = per_joint(c, "saturation_edot", n, 10.0, true);
    if (auto a = c.find("adapt")) {
      for (const Node& e : a->elements()) {
        const int i = e.integer();
        require(i >= 1 && i <= p, e.path(), "must be a parameter index from 1 to " + std::to_string(p));
        h.adapted.push_back(i - 1);
      }
    }
    require(p > 0, c.child_path("type"), "hajjir_schwartz needs a robot model with parameters");
    if (h.adapted.empty()) {
      // By default every parameter of C and g adapts: those not in the model's inertia-only
      // set (theta3..theta5 for the two-link arm, paper section 4).
      const std::vector<int> inertia_only = make_robot_model(robot)->inertia_only_parameters();
      Json recorded = Json::array();
      for (int j = 0; j < p; ++j)
        if (std::find(inertia_only.begin(), inertia_only.end(), j) == inertia_only.end()) {
          h.adapted.push_back(j);
          recorded.push_back(j + 1);
        }
      c.record("adapt", recorded);
    }
    h.projection = read_projection(c, robot, p, directory);
  } else if (spec.type == "computed_torque") {
    spec.computed_torque.KP = per_joint(c, "KP", n, 100.0, true);
    spec.computed_torque.KD = per_joint(c, "KD", n, 20.0, true);
  } else {
    fail(c.child_path("type"), "unknown controller type \"" + spec.type +
                                   "\" (known: \"mrac\", \"hajjir_schwartz\", \"computed_torque\")");
  }
  c.finish();
  return spec;
}

// ---- scenario ----------------------------------------------------------------------------

// scenario.torque_limit [N m]: a number for every joint, or an array with null for a joint
// without a limit; absent (or null): none. 0 is refused: it reads as "no torque at all". A
// chain's effort limits (URDF <limit effort>) are the default. Returned with 0 for "none".
Eigen::VectorXd read_torque_limit(ObjectReader& r, const RobotSpec& robot) {
  const int n = robot.joints;
  Eigen::VectorXd limit = Eigen::VectorXd::Zero(n);
  auto node = r.find("torque_limit");
  Json recorded = Json::array();
  if (!node || node->json().is_null()) {
    for (int i = 0; i < n && robot.chain; ++i) {
      const double e = robot.chain->description().joints[static_cast<std::size_t>(i)].effort_limit;
      if (std::isfinite(e) && e > 0) limit[i] = e;
    }
  } else {
    const std::string rule = "must be > 0 [N m]; for no limit omit torque_limit, or give null for that joint";
    if (node->json().is_number()) {
      limit.setConstant(node->number());
      require(limit[0] > 0, node->path(), rule + " (got " + format_number(limit[0]) + ")");
      return limit;
    }
    require(node->json().is_array() && static_cast<int>(node->json().size()) == n, node->path(),
            "must be a number or an array of " + std::to_string(n) + " numbers or nulls, one per joint");
    for (int i = 0; i < n; ++i) {
      const Node e = node->element(static_cast<std::size_t>(i));
      if (e.json().is_null()) continue;
      limit[i] = e.number();
      require(limit[i] > 0, e.path(), rule + " (got " + format_number(limit[i]) + ")");
    }
    return limit;
  }
  for (int i = 0; i < n; ++i) recorded.push_back(limit[i] > 0 ? Json(limit[i]) : Json(nullptr));
  if (node && node->twin()) *node->twin() = recorded;
  else r.record("torque_limit", recorded);
  return limit;
}

std::vector<double> std_vector(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

SignalSpec read_signal(const Node& node, const std::string& directory) {
  ObjectReader r(node);
  SignalSpec s;
  s.type = r.string("type");
  if (s.type == "step") {
    s.kind = SignalKind::step;
    s.amplitude = r.number("amplitude", 1.0);
    s.time = r.number("time", 0.0);
    require(s.time >= 0, r.child_path("time"), "must be >= 0 s: the run starts at t = 0");
  } else if (s.type == "steps") {
    s.kind = SignalKind::steps;
    s.times = std_vector(r.at("times").vector());
    s.values = std_vector(r.at("values").vector(static_cast<int>(s.times.size())));
    require(s.times.empty() || s.times[0] >= 0, r.child_path("times"), "must be >= 0 s: the run starts at t = 0");
    for (std::size_t i = 1; i < s.times.size(); ++i)
      require(s.times[i] > s.times[i - 1], r.child_path("times"), "must be strictly increasing");
  } else if (s.type == "sine" || s.type == "square") {
    s.kind = s.type == "sine" ? SignalKind::sine : SignalKind::square;
    s.amplitude = r.number("amplitude", 1.0);
    s.frequency = positive(r.at("frequency"));
    s.phase = r.number("phase", 0.0);
    s.offset = r.number("offset", 0.0);
  } else if (s.type == "sines") {
    s.kind = SignalKind::sines;
    s.amplitudes = std_vector(r.at("amplitudes").vector());
    const int m = static_cast<int>(s.amplitudes.size());
    s.frequencies = std_vector(r.at("frequencies").vector(m));
    for (std::size_t i = 0; i < s.frequencies.size(); ++i)
      require(s.frequencies[i] > 0, r.child_path("frequencies"), "must all be > 0 [Hz]");
    if (auto ph = r.find("phases")) s.phases = std_vector(ph->vector(m));
    else s.phases.assign(s.amplitudes.size(), 0.0);
    s.offset = r.number("offset", 0.0);
  } else if (s.type == "csv") {
    s.kind = SignalKind::csv;
    const Node file_node = r.at("file");
    const std::string file = config::resolve_path(file_node.string(), file_node.path(), directory);
    const std::string column = r.string("column");
    const std::string time_column = r.string("time_column", "t");
    // The effective design names the file absolutely, as a trajectory's: it reruns from any folder.
    if (Json* twin = node.twin()) (*twin)["file"] = std::filesystem::absolute(file).lexically_normal().string();
    const std::vector<std::string> only{time_column, column};  // the file's other columns are not read
    const CsvTable table = read_csv(file, &only);
    s.times = table.column(time_column);
    s.values = table.column(column);
    require_strictly_increasing(table, time_column);
  } else {
    fail(r.child_path("type"), "unknown signal type \"" + s.type +
                                   "\" (known: step, steps, sine, square, sines, csv)");
  }
  r.finish();
  return s;
}

// scenario.trajectory: {"file": "excitation.csv", "time_column": "t"}. The file has the time
// column and q<i>, qdot<i>, qddot<i> for every joint i = 1..n (other columns are ignored).
TrajectorySpec read_trajectory(const Node& node, int n, const std::string& directory) {
  ObjectReader r(node);
  TrajectorySpec tr;
  const Node file = r.at("file");
  tr.file = config::resolve_path(file.string(), file.path(), directory);
  tr.time_column = r.string("time_column", "t");
  r.finish();
  // The effective design names the file absolutely, so that it loads from any output folder.
  if (Json* twin = node.twin()) (*twin)["file"] = std::filesystem::absolute(tr.file).lexically_normal().string();
  std::vector<std::string> needed{tr.time_column};
  for (const char* prefix : {"q", "qdot", "qddot"})
    for (int i = 1; i <= n; ++i) needed.push_back(prefix + std::to_string(i));
  const CsvTable table = read_csv(tr.file, &needed);  // the file's other columns are not read
  const std::string last = std::to_string(n);
  for (const auto& name : needed) {
    if (table.has(name)) continue;
    std::string header;
    for (const auto& h : table.header) header += (header.empty() ? "" : ", ") + h;
    fail(tr.file, "missing column \"" + name + "\" (" + node.path() + " needs " + tr.time_column + ", q1..q" +
                      last + ", qdot1..qdot" + last + ", qddot1..qddot" + last + "; the header has: " + header + ")");
  }
  require_strictly_increasing(table, tr.time_column);
  tr.times = table.column(tr.time_column);
  const auto rows = static_cast<Eigen::Index>(table.rows());
  tr.q.resize(rows, n);
  tr.qdot.resize(rows, n);
  tr.qddot.resize(rows, n);
  for (int i = 0; i < n; ++i) {
    const std::string joint = std::to_string(i + 1);
    const auto& q = table.column("q" + joint);
    const auto& qd = table.column("qdot" + joint);
    const auto& qdd = table.column("qddot" + joint);
    for (Eigen::Index k = 0; k < rows; ++k) {
      const auto u = static_cast<std::size_t>(k);
      tr.q(k, i) = q[u];
      tr.qdot(k, i) = qd[u];
      tr.qddot(k, i) = qdd[u];
    }
  }
  return tr;
}

// controller: the design's controller, or null when it has none (simulation then refuses it).
ScenarioSpec read_scenario(const Node& node, const RobotSpec& robot, const ControllerSpec* controller,
                           const std::string& directory) {
  ObjectReader r(node);
  ScenarioSpec s;
  const int n = robot.joints;
  s.duration = positive(r.at("duration"));
  // Bounds that keep every count the simulator derives (log rows, samples, its step budget)
  // representable and the run finite: ten days of simulated time at most.
  constexpr double kMaxDuration = 1e6;    // [s]
  constexpr double kMaxSteps = 1e8;       // log rows or controller samples
  require(s.duration <= kMaxDuration, r.child_path("duration"),
          "must be <= 1e6 s (got " + format_number(s.duration) + ")");
  if (auto traj = r.find("trajectory")) {
    // A played trajectory replaces the reference model's output q_d = W_m r: only computed
    // torque tracks an arbitrary q_d; the MRAC and the baseline track their reference model.
    require(!r.has("reference"), traj->path(), "give \"trajectory\" or \"reference\", not both");
    require(!controller || controller->type == "computed_torque", traj->path(),
            "only controller.type \"computed_torque\" can play a trajectory (got \"" +
                (controller ? controller->type : std::string()) +
                "\"; the MRAC and the Hajjir-Schwartz controller track their reference model by design)");
    s.trajectory = read_trajectory(*traj, n, directory);
  } else if (auto ref = r.find("reference")) {
    if (ref->json().is_array()) {
      const auto items = ref->elements();
      require(static_cast<int>(items.size()) == n, ref->path(),
              "must have one signal per joint (" + std::to_string(n) + "), or be one object for all");
      for (const auto& item : items) s.reference.push_back(read_signal(item, directory));
    } else {
      s.reference.assign(n, read_signal(*ref, directory));
    }
  } else {
    fail(r.child_path("reference"), "is required but missing (or give \"trajectory\")");
  }
  // Each distinct signal once (one object for all joints: once): levels that look like degrees
  // are warned; a step after the end of the run never acts, almost certainly a wrong time.
  const bool per_joint_reference = r.has("reference") && r.at("reference").json().is_array();
  const std::size_t distinct = per_joint_reference ? s.reference.size() : std::min<std::size_t>(1, s.reference.size());
  for (std::size_t j = 0; j < distinct; ++j) {
    const SignalSpec& sig = s.reference[j];
    const std::string at = r.child_path("reference") + (per_joint_reference ? "[" + std::to_string(j) + "]" : "");
    Eigen::VectorXd levels(2 + sig.values.size() + sig.amplitudes.size());
    levels << sig.amplitude, sig.offset, Eigen::Map<const Eigen::VectorXd>(sig.values.data(), static_cast<Eigen::Index>(sig.values.size())),
        Eigen::Map<const Eigen::VectorXd>(sig.amplitudes.data(), static_cast<Eigen::Index>(sig.amplitudes.size()));
    warn_if_beyond(levels, kAngleWarning, at, "rad", "degrees? (reference angles are in rad)", false);
    if (sig.kind == SignalKind::step)
      require(sig.time < s.duration, at + ".time",
              "must be before the end of the run (scenario.duration " + format_number(s.duration) + " s; got " +
                  format_number(sig.time) + " s): the step would never act");
    if (sig.kind == SignalKind::steps && !sig.times.empty())
      require(sig.times.back() < s.duration, at + ".times",
              "must all be before the end of the run (scenario.duration " + format_number(s.duration) + " s; the last is " +
                  format_number(sig.times.back()) + " s)");
  }
  // Samples that end before the run does: the rest of the run holds the last one (a trajectory at
  // rest at its last position, a csv reference at its last value), rarely what was meant. A gap
  // of up to two sample spacings is a file that ends one sample before the run: not warned.
  const auto warn_short = [&](const std::vector<double>& times, const std::string& at, const char* held) {
    if (times.size() < 2) return;
    const double spacing = (times.back() - times.front()) / static_cast<double>(times.size() - 1);
    const double gap = s.duration - times.back();
    if (gap > 2 * spacing && gap > 1e-9 * s.duration)
      warn(at + ": its samples end at " + format_number(times.back()) + " s, " + format_number(gap) +
           " s before the end of the run (scenario.duration " + format_number(s.duration) + " s), which " + held);
  };
  if (s.trajectory) warn_short(s.trajectory->times, r.child_path("trajectory"), "holds the last position at rest");
  for (std::size_t j = 0; j < distinct; ++j)
    if (s.reference[j].kind == SignalKind::csv)
      warn_short(s.reference[j].times,
                 r.child_path("reference") + (per_joint_reference ? "[" + std::to_string(j) + "]" : ""),
                 "holds the last value");
  // A chain's reference past a joint's position limits drives the arm into its stops: warned
  // with the signal's range over the run (sampled finely, and just inside each of its pieces).
  if (robot.chain && !s.reference.empty()) {
    const auto& joints = robot.chain->description().joints;
    for (int i = 0; i < n && i < static_cast<int>(joints.size()); ++i) {
      const ChainJoint& J = joints[static_cast<std::size_t>(i)];
      if (!std::isfinite(J.position_min) && !std::isfinite(J.position_max)) continue;
      const SignalSpec& sig = s.reference[static_cast<std::size_t>(i)];
      std::vector<double> times = signal_breakpoints(sig, s.duration);
      for (int k = 0; k <= kLimitSamples; ++k) times.push_back(s.duration * k / kLimitSamples);
      double lo = HUGE_VAL, hi = -HUGE_VAL;
      for (double t : times)
        for (double at : {t, std::min(s.duration, t + 1e-9 * std::max(1.0, s.duration))}) {
          const double v = evaluate_signal(sig, at);
          lo = std::min(lo, v), hi = std::max(hi, v);
        }
      const std::string unit = J.position_unit();
      if (lo < J.position_min || hi > J.position_max)
        warn(r.child_path("reference") + (per_joint_reference ? "[" + std::to_string(i) + "]" : "") + ": reaches " +
             format_number(lo < J.position_min ? lo : hi) + " " + unit + ", outside joint '" + J.name + "''s limits [" +
             format_number(J.position_min) + ", " + format_number(J.position_max) + "] " + unit +
             " (the model has no stops: the simulation goes past them, the arm would not)");
    }
  }
  // The plant starts at rest at 0, or with a trajectory at its first sample (no transient).
  s.q0 = s.trajectory ? Eigen::VectorXd(s.trajectory->q.row(0).transpose()) : Eigen::VectorXd::Zero(n);
  s.qdot0 = s.trajectory ? Eigen::VectorXd(s.trajectory->qdot.row(0).transpose()) : Eigen::VectorXd::Zero(n);
  if (auto init = r.find("initial_state")) {
    ObjectReader ir(*init);
    if (auto q = ir.find("q")) {
      s.q0 = q->vector(n);
      warn_if_beyond(s.q0, kAngleWarning, q->path(), "rad", "degrees? (angles are in rad)");
    }
    if (auto qd = ir.find("qdot")) s.qdot0 = qd->vector(n);
    ir.finish();
  }
  const int p = static_cast<int>(robot.theta.size());
  auto th = r.find("theta_hat0");
  auto scale = r.find("theta_hat0_scale");
  require(!(th && scale), r.child_path("theta_hat0"), "give theta_hat0 or theta_hat0_scale, not both");
  const bool physical = controller && controller->type == "mrac" &&
                        controller->mrac.projection.physically_consistent && robot.chain;
  if (th && th->json().is_object()) {
    ObjectReader tr(*th);
    const Node file = tr.at("identified");
    s.theta_hat0 = read_identified(file, directory, p, true).theta;
    tr.finish();
    // Physically consistent estimates start from identify's physically consistent fit when it has
    // one: its bodies are physical, where the unconstrained estimate's may not be.
    if (physical) read_physical_fit(file, directory, *robot.chain_base, s);
    if (th->twin()) *th->twin() = to_json(s.theta_hat0);
    if (s.pi_hat0.size() > 0) r.record("pi_hat0", to_json(s.pi_hat0));
  } else if (th) {
    s.theta_hat0 = th->vector(p);
  }
  else s.theta_hat0 = r.number("theta_hat0_scale", 1.0) * robot.theta;
  if (controller && controller->type == "mrac" && controller->mrac.projection.positive_definite_inertia &&
      s.theta_hat0.size() == 5) {
    const Eigen::VectorXd& t = s.theta_hat0;
    const double det = two_link_inertia_det(t.data());
    require(t[1] > 0 && det > controller->mrac.projection.inertia_det_min, r.child_path(th ? "theta_hat0" : "theta_hat0_scale"),
            "gives an initial estimate outside the physical set the projection keeps (theta1 theta2 - theta3^2 = " +
                format_number(det) + ", theta2 = " + format_number(t[1]) + "; needs theta2 > 0 and theta1 theta2 - theta3^2 > "
                "controller.projection.inertia_det_min = " + format_number(controller->mrac.projection.inertia_det_min) + ")");
  }
  if (controller && controller->type == "mrac")
    warn_outside_projection(s.theta_hat0, controller->mrac.projection, controller->mrac.gamma,
                              r.child_path(th ? "theta_hat0" : "theta_hat0_scale"));
  if (controller && controller->type == "hajjir_schwartz") {
    Eigen::VectorXd adapted = Eigen::VectorXd::Zero(s.theta_hat0.size());
    for (int j : controller->hajjir_schwartz.adapted)
      if (j < adapted.size()) adapted[j] = 1;
    warn_outside_projection(s.theta_hat0, controller->hajjir_schwartz.projection, adapted,
                              r.child_path(th ? "theta_hat0" : "theta_hat0_scale"));
  }
  if (auto pi = r.find("pi_hat0")) {
    require(physical, pi->path(), "is for a serial chain's MRAC with physically consistent estimates");
    read_initial_standard_parameters(*pi, *robot.chain, *robot.chain_base, th.has_value() && !th->json().is_object(), s);
  }
  if (physical && s.pi_hat0.size() == 0)
    require_physical_lift(*robot.chain, *robot.chain_base, s.theta_hat0, controller->mrac.projection.consistency_margin,
                          r.child_path(th ? "theta_hat0" : "theta_hat0_scale"));
  if (auto integ = r.find("integrator")) {
    ObjectReader ir(*integ);
    s.integrator = ir.string("method", "dopri5");
    require(s.integrator == "dopri5" || s.integrator == "rk4", ir.child_path("method"),
            "must be \"dopri5\" (adaptive Dormand-Prince) or \"rk4\" (fixed step)");
    if (auto x = ir.find("rtol")) s.rtol = positive(*x);
    if (auto x = ir.find("atol")) s.atol = positive(*x);
    if (auto x = ir.find("dt")) s.dt = positive(*x);
    ir.allow({"rtol", "atol", "dt"});
    ir.finish();
  }
  if (auto x = r.find("output_interval")) s.output_interval = positive(*x);
  require(s.output_interval <= s.duration, r.child_path("output_interval"), "must not exceed duration");
  require(s.duration / s.output_interval <= kMaxSteps, r.child_path("output_interval"),
          "gives more than 1e8 log rows over the duration (got " + format_number(s.output_interval) + " s)");
  if (auto x = r.find("sampling_period")) {
    s.sampling_period = positive(*x);
    require(s.sampling_period <= s.duration, x->path(), "must not exceed duration");
    require(s.duration / s.sampling_period <= 1e7, x->path(),
            "gives more than 1e7 controller samples over the duration (got " + format_number(s.sampling_period) + " s)");
  }
  if (auto dz = r.find("discretization")) {
    const std::string m = dz->string();
    require(m == "zoh" || m == "tustin" || m == "none", dz->path(),
            "must be \"zoh\" (exact for held inputs), \"tustin\" (bilinear) or \"none\" (the continuous "
            "controller integrated between samples)");
    if (m != "none") {
      require(s.sampling_period > 0, dz->path(), "needs scenario.sampling_period (the discrete controller's period)");
      s.discretization = m == "zoh" ? Discretization::zoh : Discretization::tustin;
    }
  } else {
    r.record("discretization", "none");
  }
  if (auto x = r.find("computation_delay")) {
    require(s.sampling_period > 0, x->path(),
            "needs scenario.sampling_period (the delay is that of the torque computed at each sample)");
    s.computation_delay = non_negative(*x);
    require(s.computation_delay <= ScenarioSpec::kMaxDelaySamples * s.sampling_period, x->path(),
            "must not exceed " + std::to_string(ScenarioSpec::kMaxDelaySamples) + " sampling periods (got " +
                format_number(s.computation_delay) + " s for a period of " + format_number(s.sampling_period) +
                " s; the delay is in seconds)");
  } else if (s.sampling_period > 0) {
    r.record("computation_delay", 0.0);
  }
  s.quantization = per_joint(r, "quantization", n, 0.0);
  warn_if_beyond(s.quantization, kQuantizationWarning, r.child_path("quantization"), "rad",
                 "bits or encoder counts? (the resolution in rad, e.g. 2 pi / 2^bits)");
  s.torque_limit = read_torque_limit(r, robot);
  s.noise_std = Eigen::VectorXd::Zero(n);
  if (auto noise = r.find("position_noise")) {
    ObjectReader nr(*noise);
    s.noise_std = per_joint(nr, "std", n, 0.0);
    s.seed = nr.at("seed").seed();
    nr.finish();
    require(s.sampling_period > 0 || s.noise_std.isZero(), noise->path(),
            "needs scenario.sampling_period: noise is drawn once per controller sample");
  }
  if (auto pl = r.find("payload")) {
    ObjectReader pr(*pl);
    s.payload_time = non_negative(pr.at("time"));
    require(s.payload_time < s.duration, pr.child_path("time"),
            "must be before the end of the run (scenario.duration " + format_number(s.duration) + " s; got " +
                format_number(s.payload_time) + " s): the payload would never act");
    const bool by_mass = pr.has("mass");
    require(by_mass != pr.has("delta_theta"), pl->path(), "give exactly one of \"mass\" or \"delta_theta\"");
    if (by_mass) {
      const double m = non_negative(pr.at("mass"));
      if (robot.chain) {
        // A point mass at the tip link's origin.
        s.payload_delta_theta = chain_point_mass_delta(*robot.chain, *robot.chain_base, m);
      } else {
        require(robot.physical.has_value(), pr.child_path("mass"),
                "needs robot.physical (the link lengths); give delta_theta instead");
        const auto& ph = *robot.physical;
        // A point mass at the tip of link 2.
        s.payload_delta_theta.resize(5);
        s.payload_delta_theta << m * ph.l1 * ph.l1, m * ph.l2 * ph.l2, m * ph.l1 * ph.l2, m * ph.l1, m * ph.l2;
      }
    } else {
      s.payload_delta_theta = pr.at("delta_theta").vector(p);
      // The plant after the payload must be an arm as robot.theta is (D(q) positive definite);
      // a chain's theta is checked through its bodies, a change of base parameters cannot be.
      if (!robot.chain && robot.theta.size() == 5)
        check_two_link_theta(robot.theta + s.payload_delta_theta, pr.child_path("delta_theta") + " (robot.theta + delta_theta)");
    }
    pr.finish();
  }
  if (auto x = r.find("divergence_bound")) s.divergence_bound = positive(*x);
  if (auto x = r.find("settling_tolerance")) s.settling_tolerance = positive(*x);
  if (auto ln = r.find("log_noise")) {
    ObjectReader lr(*ln);
    s.log_noise_q = non_negative(lr.at("q_std"));
    s.log_noise_u = non_negative(lr.at("u_std"));
    s.log_noise_seed = lr.at("seed").seed();
    lr.finish();
  }
  r.finish();
  return s;
}

}  // namespace

Design parse_design(const std::string& text, const std::string& source, const std::string& directory) {
  return parse_design_document(config::parse_json_text(text, source), source, directory);
}

Design parse_design_document(const nlohmann::json& document, const std::string& source, const std::string& directory) {
  Json effective = document;
  Design d;
  d.source = source;
  d.directory = directory;
  const WarningRecorder recorder;
  try {
    ObjectReader top(Node(document, "", &effective));
    d.robot = read_robot(top.at("robot"), directory);
    const int n = d.robot.joints;
    if (auto rm = top.find("reference_model")) {
      if (rm->json().is_array()) {
        const auto items = rm->elements();
        require(static_cast<int>(items.size()) == n, rm->path(),
                "must have one model per joint (" + std::to_string(n) + " joints, got " +
                    std::to_string(items.size()) + "), or be one object for all joints");
        for (const auto& item : items) {
          d.reference_models.push_back(read_reference_object(item));
          d.reference_model_paths.push_back(item.path());
        }
      } else {
        d.reference_models.assign(n, read_reference_object(*rm));
        d.reference_model_paths.assign(n, rm->path());
      }
    }
    if (auto c = top.find("controller")) {
      d.has_controller = true;
      d.controller = read_controller(*c, d.robot, directory);
    }
    if (auto s = top.find("scenario")) {
      d.has_scenario = true;
      d.scenario = read_scenario(*s, d.robot, d.has_controller ? &d.controller : nullptr, directory);
    }
    if (auto t = top.find("tune")) d.tune_json = t->json().dump();
    if (auto i = top.find("identify")) d.identify_json = i->json().dump();
    if (auto x = top.find("excite")) d.excite_json = x->json().dump();
    top.allow({"description"});
    top.finish();
  } catch (const InputError& e) {
    throw InputError(source + ": " + e.where(), e.rule());
  }
  d.effective_json = effective.dump(2);
  d.warnings = recorder.texts();
  return d;
}

Design load_design(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open design file for reading");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  const std::string directory = std::filesystem::path(path).parent_path().string();
  return parse_design(buffer.str(), path, directory.empty() ? "." : directory);
}

}  // namespace mrac
