#include "tune/tune_spec.h"

#include <algorithm>
#include <set>

#include "common/error.h"
#include "config/json_reader.h"

namespace mrac {

namespace {

using config::Node;
using config::ObjectReader;
using config::require;

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

const std::vector<std::string> kMetrics = {"max_abs_error", "rms_error",  "max_abs_torque", "rms_torque",
                                           "rms_torque_rate", "saturated_fraction", "ise", "itae", "effort"};

TuneVariable read_variable(const Node& node) {
  ObjectReader r(node);
  TuneVariable v;
  v.path = r.string("path");
  v.name = r.string("name", v.path);
  v.lower = r.number("lower");
  v.upper = r.number("upper");
  v.log = r.has("log") ? r.at("log").boolean() : false;
  require(v.lower < v.upper, node.path(), "lower must be < upper (got " + format_number(v.lower) + ", " +
                                              format_number(v.upper) + ")");
  require(!v.log || v.lower > 0, r.child_path("lower"), "must be > 0 for a log-scaled variable");
  r.finish();
  return v;
}

// names: the scenarios' names so far (tuning and held-out share report.json and the logs' names,
// so a name must be unique across both).
std::vector<TuneScenario> read_scenarios(ObjectReader& r, const std::string& key, bool required,
                                         std::set<std::string>& names) {
  std::vector<TuneScenario> out;
  auto node = r.find(key);
  if (!node) {
    require(!required, r.child_path(key), "is required: a list of scenario variations");
    return out;
  }
  for (const Node& item : node->elements()) {
    ObjectReader s(item);
    TuneScenario sc;
    const bool named = s.has("name");
    sc.name = s.string("name", (key == "held_out" ? "held-out scenario " : "scenario ") + std::to_string(out.size() + 1));
    require(names.insert(sc.name).second, named ? s.child_path("name") : item.path(),
            named ? "\"" + sc.name + "\" names another scenario already: each needs its own name (report.json lists them by it)"
                  : "its default name \"" + sc.name + "\" is another scenario's: give it a \"name\" of its own");
    sc.weight = s.number("weight", 1.0);
    require(sc.weight >= 0, s.child_path("weight"), "must be >= 0");
    if (auto p = s.find("patch")) {
      ObjectReader check(*p);  // must be an object
      check.allow({});
      sc.patch_json = p->json().dump();
      // Keys are checked when the patched scenario is loaded (strictly, like any scenario).
    } else {
      sc.patch_json = "{}";
    }
    s.finish();
    out.push_back(sc);
  }
  require(!required || !out.empty(), node->path(), "must list at least one scenario");
  return out;
}

}  // namespace

StageSpec read_stage(ObjectReader& parent, const std::string& key, const std::vector<std::string>& allowed,
                     const std::string& fallback, int default_evaluations) {
  StageSpec st;
  st.max_evaluations = default_evaluations;
  auto node = parent.find(key);
  if (!node) {
    st.algorithm = fallback;
    return st;
  }
  ObjectReader r(*node);
  st.algorithm = r.string("algorithm", fallback);
  require(st.algorithm.empty() || std::find(allowed.begin(), allowed.end(), st.algorithm) != allowed.end(),
          r.child_path("algorithm"), "unknown or unsuitable algorithm \"" + st.algorithm + "\" (accepted: " + join(allowed) + ")");
  st.max_evaluations = r.has("max_evaluations") ? r.at("max_evaluations").integer() : default_evaluations;
  require(st.max_evaluations >= 1, r.child_path("max_evaluations"), "must be >= 1");
  st.max_time = r.number("max_time", 0.0);
  require(st.max_time >= 0, r.child_path("max_time"), "must be >= 0 [s] (0: no time budget)");
  st.xtol_rel = r.number("xtol_rel", 1e-4);
  st.ftol_rel = r.number("ftol_rel", 1e-6);
  require(st.xtol_rel >= 0 && st.ftol_rel >= 0, r.path(), "tolerances must be >= 0");
  if (st.algorithm.rfind("GN_MLSL", 0) == 0) {
    st.local_algorithm = r.string("local_algorithm", "LN_BOBYQA");
    require(std::find(local_algorithms().begin(), local_algorithms().end(), st.local_algorithm) != local_algorithms().end(),
            r.child_path("local_algorithm"), "must be one of " + join(local_algorithms()));
  }
  r.finish();
  return st;
}

const std::vector<std::string>& global_algorithms() {
  static const std::vector<std::string> v = {"GN_DIRECT", "GN_DIRECT_L", "GN_CRS2_LM", "GN_ISRES", "GN_ESCH",
                                             "GN_MLSL", "GN_MLSL_LDS"};
  return v;
}

const std::vector<std::string>& local_algorithms() {
  static const std::vector<std::string> v = {"LN_BOBYQA", "LN_SBPLX", "LN_NELDERMEAD", "LN_COBYLA", "LN_PRAXIS"};
  return v;
}

bool algorithm_supports_constraints(const std::string& name) { return name == "GN_ISRES" || name == "LN_COBYLA"; }

TuneSpec parse_tune_spec(const std::string& tune_json, const std::string& source) {
  if (tune_json.empty()) fail(source + ": tune", "is required for tuning but missing");
  const config::Json doc = config::parse_json_text(tune_json, source);
  TuneSpec spec;
  try {
    ObjectReader r(Node(doc, "tune"));
    for (const Node& v : r.at("variables").elements()) spec.variables.push_back(read_variable(v));
    require(!spec.variables.empty(), r.child_path("variables"), "must list at least one variable");
    for (std::size_t i = 0; i < spec.variables.size(); ++i)
      for (std::size_t j = 0; j < i; ++j)
        require(spec.variables[i].path != spec.variables[j].path, r.child_path("variables") + "[" + std::to_string(i) + "]",
                "path \"" + spec.variables[i].path + "\" is already a variable");
    if (auto c = r.find("cost")) {
      ObjectReader cr(*c);
      CostWeights& w = spec.cost;
      for (auto [key, field] : {std::pair{"ise", &w.ise}, {"itae", &w.itae}, {"peak", &w.peak}, {"effort", &w.effort},
                                {"torque_rate", &w.torque_rate}, {"saturation", &w.saturation},
                                {"divergence_penalty", &w.divergence_penalty}}) {
        *field = cr.number(key, *field);
        require(*field >= 0, cr.child_path(key), "must be >= 0");
      }
      cr.finish();
    }
    std::set<std::string> names;
    spec.scenarios = read_scenarios(r, "scenarios", true, names);
    spec.held_out = read_scenarios(r, "held_out", false, names);
    spec.global = read_stage(r, "global", global_algorithms(), "GN_DIRECT_L");
    spec.local = read_stage(r, "local", local_algorithms(), "LN_BOBYQA");
    require(!spec.global.algorithm.empty() || !spec.local.algorithm.empty(), r.path(),
            "at least one of global.algorithm and local.algorithm must be set");
    if (auto c = r.find("constraints")) {
      for (const Node& item : c->elements()) {
        ObjectReader cr(item);
        TuneConstraint k;
        k.metric = cr.string("metric");
        require(std::find(kMetrics.begin(), kMetrics.end(), k.metric) != kMetrics.end(), cr.child_path("metric"),
                "unknown metric \"" + k.metric + "\" (known: " + join(kMetrics) + ")");
        k.max = cr.number("max");
        cr.finish();
        spec.constraints.push_back(k);
      }
      for (const StageSpec* st : {&spec.global, &spec.local})
        require(st->algorithm.empty() || algorithm_supports_constraints(st->algorithm), r.child_path("constraints"),
                "need algorithms that support inequality constraints (GN_ISRES, LN_COBYLA); got \"" + st->algorithm + "\"");
    }
    spec.seed = static_cast<unsigned>(r.has("seed") ? r.at("seed").seed() : 1);
    spec.threads = r.has("threads") ? r.at("threads").integer() : 0;
    require(spec.threads >= 0, r.child_path("threads"), "must be >= 0 (0: all cores)");
    r.finish();
  } catch (const InputError& e) {
    throw InputError(source + ": " + e.where(), e.rule());
  }
  return spec;
}

}  // namespace mrac
