#include "identify/identify_spec.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "common/error.h"
#include "common/smooth_sign.h"
#include "config/design.h"
#include "config/json_reader.h"

namespace mrac::identify {

namespace {

using config::Json;
using config::Node;
using config::ObjectReader;
using config::non_negative;
using config::positive;
using config::require;

// true/false for all joints, or one boolean per joint.
std::vector<bool> per_joint_flags(const Node& node, int n) {
  if (node.json().is_boolean()) return std::vector<bool>(static_cast<std::size_t>(n), node.boolean());
  require(node.json().is_array(), node.path(),
          "must be true, false or an array of " + std::to_string(n) + " booleans, one per joint (got " +
              node.type_name() + ")");
  const auto items = node.elements();
  require(static_cast<int>(items.size()) == n, node.path(),
          "must have " + std::to_string(n) + " booleans, one per joint (got " + std::to_string(items.size()) + ")");
  std::vector<bool> out;
  for (const auto& item : items) out.push_back(item.boolean());
  return out;
}

std::vector<std::string> column_names(const Node& node, int n) {
  require(node.json().is_array(), node.path(),
          "must be an array of " + std::to_string(n) + " column names, one per joint (got " + node.type_name() + ")");
  const auto items = node.elements();
  require(static_cast<int>(items.size()) == n, node.path(),
          "must name " + std::to_string(n) + " columns, one per joint (got " + std::to_string(items.size()) + ")");
  std::vector<std::string> out;
  for (const auto& item : items) {
    out.push_back(item.string());
    require(!out.back().empty(), item.path(), "must be a non-empty column name");
  }
  return out;
}

LogSpec read_log(const Node& node, int n, const std::string& directory) {
  ObjectReader r(node);
  LogSpec log;
  log.json_path = node.path();
  log.file = config::resolve_path(r.string("file"), r.child_path("file"), directory);
  {
    ObjectReader c(r.at("columns"));
    log.t = c.string("t");
    require(!log.t.empty(), c.child_path("t"), "must be a non-empty column name");
    log.q = column_names(c.at("q"), n);
    log.tau = column_names(c.at("tau"), n);
    if (auto qd = c.find("qdot")) log.qdot = column_names(*qd, n);
    if (auto qdd = c.find("qddot")) log.qddot = column_names(*qdd, n);
    // One column for two signals (q of two joints, or q and tau) reads the same numbers twice:
    // a slip of the mapping, never a model.
    std::vector<std::pair<std::string, std::string>> named{{log.t, c.child_path("t")}};
    const auto add = [&](const char* key, const std::vector<std::string>& names) {
      for (std::size_t j = 0; j < names.size(); ++j)
        named.emplace_back(names[j], c.child_path(key) + "[" + std::to_string(j) + "]");
    };
    add("q", log.q);
    add("tau", log.tau);
    add("qdot", log.qdot);
    add("qddot", log.qddot);
    for (std::size_t a = 0; a < named.size(); ++a)
      for (std::size_t b = 0; b < a; ++b)
        require(named[a].first != named[b].first, named[a].second,
                "names column \"" + named[a].first + "\", already named by " + named[b].second +
                    ": each signal needs its own column");
    c.finish();
  }
  log.sign = Eigen::VectorXd::Ones(n);
  if (auto s = r.find("sign")) {
    log.sign = s->vector_or_scalar(n);
    for (int j = 0; j < n; ++j)
      require(log.sign[j] == 1 || log.sign[j] == -1, s->path() + (s->json().is_array() ? "[" + std::to_string(j) + "]" : ""),
              "must be 1 or -1 (got " + format_number(log.sign[j]) + ")");
  }
  log.offset = Eigen::VectorXd::Zero(n);
  if (auto o = r.find("offset")) log.offset = o->vector_or_scalar(n);
  log.q_scale = Eigen::VectorXd::Ones(n);
  if (auto x = r.find("q_scale")) {
    log.q_scale = x->vector_or_scalar(n);
    for (int j = 0; j < n; ++j)
      require(log.q_scale[j] > 0, x->path(), "must be > 0 (a unit conversion; the direction is log.sign's)");
  }
  // A torque whose sign convention is the other of its joint's (a motor's, against the encoder's):
  // a negative tau_scale flips it alone; log.sign flips q and tau together.
  log.tau_scale = Eigen::VectorXd::Ones(n);
  if (auto x = r.find("tau_scale")) {
    log.tau_scale = x->vector_or_scalar(n);
    for (int j = 0; j < n; ++j)
      require(log.tau_scale[j] != 0 && std::isfinite(log.tau_scale[j]), x->path(),
              "must be a finite number other than 0: N m per logged unit (negative flips the torque alone; the "
              "joint's direction is log.sign's)");
  }
  if (auto x = r.find("t_scale")) {
    log.t_scale = x->number();
    require(log.t_scale > 0 && std::isfinite(log.t_scale), x->path(),
            "must be a finite number > 0: seconds per unit of the time column (0.001 for ms, 1e-9 for ns)");
  }
  if (auto x = r.find("lines")) {
    const std::string rule = "must be [first, last]: the file's line numbers (1-based, as messages name them) of the "
                             "log's first and last rows, first <= last";
    require(x->json().is_array() && x->elements().size() == 2, x->path(), rule);
    const auto items = x->elements();
    const int first = items[0].integer(), last = items[1].integer();
    require(first >= 1 && first <= last, x->path(), rule + " (got [" + std::to_string(first) + ", " + std::to_string(last) + "])");
    log.first_line = static_cast<std::size_t>(first);
    log.last_line = static_cast<std::size_t>(last);
  }
  r.finish();
  return log;
}

std::vector<LogSpec> read_logs(const Node& node, int n, const std::string& directory) {
  std::vector<LogSpec> out;
  if (node.json().is_array()) {
    const auto items = node.elements();
    require(!items.empty(), node.path(), "must be a log object or a non-empty array of them");
    for (const auto& item : items) out.push_back(read_log(item, n, directory));
  } else {
    out.push_back(read_log(node, n, directory));
  }
  return out;
}

PreprocessSpec read_preprocess(const Node& node) {
  ObjectReader r(node);
  PreprocessSpec p;
  if (auto x = r.find("resample_dt")) p.resample_dt = positive(*x);
  if (auto f = r.find("filter")) {
    ObjectReader fr(*f);
    p.filter.enabled = true;
    const std::string type = fr.string("type", "butterworth");
    require(type == "butterworth", fr.child_path("type"), "must be \"butterworth\" (got \"" + type + "\")");
    p.filter.order = fr.at("order").integer();
    require(p.filter.order >= 1 && p.filter.order <= 12, fr.child_path("order"), "must be between 1 and 12");
    const Node cutoff = fr.at("cutoff");
    const std::string rule =
        "must be a cutoff frequency [Hz] > 0, \"auto\" (chosen among 1 to 20 Hz by held-out validation) or a "
        "non-empty array of candidate cutoffs [Hz] to choose from";
    if (cutoff.json().is_string()) {
      const std::string text = cutoff.json().get<std::string>();
      require(text == "auto", cutoff.path(), rule + " (got \"" + text + "\")");
      p.filter.automatic = true;
      p.filter.candidates = kAutoCutoffs;
    } else if (cutoff.json().is_array()) {
      const auto items = cutoff.elements();
      require(!items.empty(), cutoff.path(), rule + " (got an empty array)");
      for (const auto& item : items) p.filter.candidates.push_back(positive(item));
    } else {
      require(cutoff.json().is_number(), cutoff.path(), rule + " (got " + cutoff.type_name() + ")");
      p.filter.cutoff = positive(cutoff);
    }
    if (auto t = fr.find("torque")) p.filter.torque = t->boolean();
    fr.finish();
  }
  if (auto x = r.find("trim")) p.trim = non_negative(*x);
  if (auto x = r.find("decimate")) {
    p.decimate = x->integer();
    require(p.decimate >= 1, x->path(), "must be a whole number >= 1");
  }
  if (auto x = r.find("drop_stale")) p.drop_stale = x->boolean();
  if (auto x = r.find("despike")) p.despike = x->boolean();
  r.finish();
  return p;
}

FrictionModel read_friction(const Node& node, int n) {
  ObjectReader r(node);
  FrictionModel f;
  f.viscous = r.has("viscous") ? per_joint_flags(r.at("viscous"), n) : std::vector<bool>(n, false);
  f.coulomb = r.has("coulomb") ? per_joint_flags(r.at("coulomb"), n) : std::vector<bool>(n, false);
  if (auto s = r.find("smooth_sign")) {
    f.smooth_sign = s->string();
    if (f.smooth_sign == "atan100") {  // the data publisher's (2/pi) atan(100 v)
      f.smooth_sign = "atan";
      f.velocity_scale = 0.01;
      require(!r.has("velocity_scale"), r.child_path("velocity_scale"),
              "\"atan100\" fixes the velocity scale at 0.01 rad/s; use \"atan\" to choose it");
    }
    require(f.smooth_sign == "atan" || f.smooth_sign == "tanh", s->path(),
            "must be \"atan\", \"atan100\" or \"tanh\" (got \"" + f.smooth_sign + "\")");
  }
  if (auto v = r.find("velocity_scale")) f.velocity_scale = positive(*v);
  r.finish();
  return f;
}

Eigen::VectorXd optional_vector(ObjectReader& r, const std::string& key, int n) {
  if (auto v = r.find(key)) return v->vector_or_scalar(n);
  return Eigen::VectorXd::Zero(n);
}

IdentifySpec read_spec(const Node& node, const Design& design, bool logs_required) {
  ObjectReader r(node);
  IdentifySpec s;
  const int n = design.robot.joints;
  const int p = static_cast<int>(design.robot.theta.size());
  if (logs_required || r.has("log")) s.logs = read_logs(r.at("log"), n, design.directory);
  if (auto v = r.find("validation")) s.validation = read_logs(*v, n, design.directory);
  if (auto pre = r.find("preprocess")) s.preprocess = read_preprocess(*pre);
  s.friction.viscous.assign(n, false);
  s.friction.coulomb.assign(n, false);
  if (auto f = r.find("friction")) s.friction = read_friction(*f, n);
  s.armature.assign(n, false);
  if (auto a = r.find("armature")) s.armature = per_joint_flags(*a, n);
  s.offset.assign(n, false);
  if (auto o = r.find("offset")) s.offset = per_joint_flags(*o, n);
  if (auto l = r.find("loss")) {
    if (l->json().is_string()) {
      s.loss = l->string();
      require(s.loss == "none", l->path(),
              "must be \"none\" or an object {\"type\": \"huber\" | \"cauchy\", \"scale\": N m} (got \"" + s.loss + "\")");
    } else {
      ObjectReader lr(*l);
      s.loss = lr.string("type");
      require(s.loss == "none" || s.loss == "huber" || s.loss == "cauchy", lr.child_path("type"),
              "must be \"none\", \"huber\" or \"cauchy\" (got \"" + s.loss + "\")");
      if (s.loss != "none") s.loss_scale = positive(lr.at("scale"));
      lr.finish();
    }
  }
  s.initial = r.string("initial", "design");
  require(s.initial == "design" || s.initial == "ols", r.child_path("initial"),
          "must be \"design\" (robot.theta) or \"ols\" (ordinary least squares) (got \"" + s.initial + "\")");
  if (s.initial == "design")
    require(p > 0, r.child_path("initial"), "\"design\" needs robot.theta; use \"ols\"");
  if (auto c = r.find("physical_constraints")) s.physical_constraints = c->boolean();
  if (auto m = r.find("max_iterations")) {
    s.max_iterations = m->integer();
    require(s.max_iterations >= 1, m->path(), "must be >= 1");
  }
  if (auto pl = r.find("plots")) s.plots = pl->boolean();
  if (auto c = r.find("compare")) {
    for (const auto& item : c->elements()) {
      ObjectReader cr(item);
      ComparisonSpec cmp;
      cmp.name = cr.string("name");
      cmp.theta = cr.at("theta").vector(p);
      cmp.viscous = optional_vector(cr, "viscous", n);
      cmp.coulomb = optional_vector(cr, "coulomb", n);
      cmp.armature = optional_vector(cr, "armature", n);
      cr.finish();
      s.compare.push_back(cmp);
    }
  }
  r.finish();
  return s;
}

}  // namespace

double FrictionModel::sign(double v) const { return mrac::smooth_sign(v, velocity_scale, smooth_sign == "tanh"); }

std::string expand_environment(const std::string& text, const std::string& json_path) {
  return config::expand_environment(text, json_path);
}

IdentifySpec read_identify_spec(const Design& design, bool logs_required) {
  if (design.identify_json.empty()) fail(design.source + ": identify", "is required for identification but missing");
  const Json document = config::parse_json_text(design.identify_json, design.source);
  try {
    return read_spec(Node(document, "identify"), design, logs_required);
  } catch (const InputError& e) {
    throw InputError(design.source + ": " + e.where(), e.rule());
  }
}

}  // namespace mrac::identify
