#include "tune/tune_problem.h"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <limits>
#include <cmath>
#include <exception>
#include <nlohmann/json.hpp>
#include <thread>

#include "common/error.h"
#include "config/design_document.h"

namespace mrac {

namespace {

using Json = nlohmann::json;

struct PathToken {
  std::string key;  // empty for an index
  int index = -1;
};

std::vector<PathToken> parse_path(const std::string& path, const std::string& where) {
  std::vector<PathToken> tokens;
  std::size_t i = 0;
  while (i < path.size()) {
    if (path[i] == '[') {
      const auto close = path.find(']', i);
      if (close == std::string::npos) fail(where, "unbalanced '[' in path \"" + path + "\"");
      const std::string digits = path.substr(i + 1, close - i - 1);
      int index = -1;
      const auto parsed = std::from_chars(digits.data(), digits.data() + digits.size(), index);
      if (digits.empty() || parsed.ec != std::errc() || parsed.ptr != digits.data() + digits.size() || index < 0)
        fail(where, "index in path \"" + path + "\" must be a whole number from 0 to " +
                        std::to_string(std::numeric_limits<int>::max()));
      tokens.push_back({"", index});
      i = close + 1;
      if (i < path.size() && path[i] == '.') ++i;
    } else {
      const auto end = path.find_first_of(".[", i);
      const std::string key = path.substr(i, end == std::string::npos ? std::string::npos : end - i);
      if (key.empty()) fail(where, "empty key in path \"" + path + "\"");
      tokens.push_back({key, -1});
      i = end == std::string::npos ? path.size() : (path[end] == '.' ? end + 1 : end);
    }
  }
  if (tokens.empty() || !tokens.front().key.size()) fail(where, "path must start with a section name");
  return tokens;
}

// The JSON value at the path, creating objects on the way; an index must exist.
Json& locate(Json& doc, const std::vector<PathToken>& tokens, const std::string& where) {
  Json* j = &doc;
  for (const PathToken& t : tokens) {
    if (t.index >= 0) {
      if (!j->is_array() || t.index >= static_cast<int>(j->size()))
        fail(where, "index [" + std::to_string(t.index) + "] does not exist in the design (write that value per joint there)");
      j = &(*j)[static_cast<std::size_t>(t.index)];
    } else {
      if (j->is_null()) *j = Json::object();
      if (!j->is_object()) fail(where, "\"" + t.key + "\" is not inside an object in the design");
      j = &(*j)[t.key];
    }
  }
  return *j;
}

// Whether a scenario patch, merged into the design's scenario as an RFC 7386 merge patch, sets
// the value at a "scenario..." path, so that a variable there has no effect in that scenario.
// An object in the patch merges; anything else (a number, an array, null) replaces what it
// meets, the variable's value included. Returns the part of the path that the patch sets, or "".
std::string patch_sets(const Json& patch, const std::vector<PathToken>& tokens) {
  if (tokens.front().key != "scenario") return "";
  const Json* node = &patch;
  std::string set = "scenario";
  for (std::size_t k = 1; k < tokens.size(); ++k) {
    if (tokens[k].index >= 0) return set;  // an object in the patch where the design has an array
    const auto it = node->find(tokens[k].key);
    if (it == node->end()) return "";
    set += "." + tokens[k].key;
    node = &*it;
    if (!node->is_object()) return set;
  }
  return set;  // an object where the design has the variable's number
}

void set_value(Json& target, double value) {
  if (target.is_array()) {
    for (auto& e : target) e = value;  // tied: one value for every element
  } else {
    target = value;
  }
}

double read_value(const Json& target, const std::string& where) {
  if (target.is_number()) return target.get<double>();
  if (target.is_array() && !target.empty() && target[0].is_number()) {
    const double first = target[0].get<double>();
    for (const auto& e : target)
      if (!e.is_number() || e.get<double>() != first)
        fail(where, "the design's array there has different values; tune its elements separately ([0], [1], ...)");
    return first;
  }
  fail(where, "the design has no number there (give the value in the design file first)");
}

}  // namespace

struct TuneProblem::Documents {
  Json full;       // the effective design
  Json simulated;  // the same without its tune section, which a run does not read
};

TuneProblem::TuneProblem(const Design& design, TuneSpec spec)
    : source_(design.source), directory_(design.directory), spec_(std::move(spec)) {
  auto documents = std::make_shared<Documents>();
  documents->full = Json::parse(design.effective_json);
  documents->simulated = documents->full;
  documents->simulated.erase("tune");
  documents_ = documents;
  Json base = documents_->full;
  for (std::size_t i = 0; i < spec_.variables.size(); ++i) {
    TuneVariable& v = spec_.variables[i];
    const std::string where = source_ + ": tune.variables[" + std::to_string(i) + "].path";
    Json& target = locate(base, parse_path(v.path, where), where);
    v.initial = read_value(target, where);
    if (v.initial < v.lower || v.initial > v.upper)
      fail(source_ + ": tune.variables[" + std::to_string(i) + "]",
           "the design's value " + format_number(v.initial) + " at " + v.path + " lies outside [lower, upper] = [" +
               format_number(v.lower) + ", " + format_number(v.upper) + "]");
  }
  // Every bound corner of each variable must give a loadable design (checked once, up front).
  std::vector<double> x = initial();
  for (std::size_t i = 0; i < x.size(); ++i) {
    for (double bound : {spec_.variables[i].lower, spec_.variables[i].upper}) {
      std::vector<double> y = x;
      y[i] = bound;
      try {
        validate_simulation(design_for(y, "{}"));
      } catch (const InputError& e) {
        fail(source_ + ": tune.variables[" + std::to_string(i) + "]",
             "at its bound " + format_number(bound) + " the design is invalid: " + e.what());
      }
    }
  }
  // The unpatched design as the scenarios are read (from the effective document: a URDF's
  // warnings name its file absolutely there): what a patch warns beyond it is the patch's.
  std::vector<std::string> baseline;
  {
    const WarningRecorder recorder;
    validate_simulation(design_for(x, "{}"));
    baseline = recorder.texts();
  }
  for (const auto* set : {&spec_.scenarios, &spec_.held_out})
    for (const auto& sc : *set) {
      const WarningRecorder recorder;
      try {
        validate_simulation(design_for(x, sc.patch_json));
      } catch (const InputError& e) {
        fail(source_ + ": tune scenario \"" + sc.name + "\"", std::string("its patched scenario is invalid: ") + e.what());
      }
      warn_overridden_variables(sc);
      for (const std::string& w : recorder.texts())
        if (std::find(baseline.begin(), baseline.end(), w) == baseline.end() &&
            std::find(scenario_warnings_.begin(), scenario_warnings_.end(), w) == scenario_warnings_.end())
          scenario_warnings_.push_back(w);
    }
}

// A variable that a scenario's patch overrides is tuned for the other scenarios only: valid,
// but rarely meant, and invisible in the results.
void TuneProblem::warn_overridden_variables(const TuneScenario& sc) const {
  if (sc.patch_json == "{}") return;
  const Json patch = Json::parse(sc.patch_json);
  for (std::size_t i = 0; i < spec_.variables.size(); ++i) {
    const std::string where = source_ + ": tune.variables[" + std::to_string(i) + "].path";
    const std::string set = patch_sets(patch, parse_path(spec_.variables[i].path, where));
    if (!set.empty())
      warn(source_ + ": tune scenario \"" + sc.name + "\": its patch sets " + set + ", which holds tune.variables[" +
           std::to_string(i) + "] (" + spec_.variables[i].path +
           "): the patch's value wins there, so that variable has no effect in this scenario");
  }
}

std::vector<double> TuneProblem::initial() const {
  std::vector<double> x;
  for (const auto& v : spec_.variables) x.push_back(v.initial);
  return x;
}

std::vector<double> TuneProblem::from_unit(const std::vector<double>& u) const {
  std::vector<double> x(u.size());
  for (std::size_t i = 0; i < u.size(); ++i) {
    const TuneVariable& v = spec_.variables[i];
    const double t = std::clamp(u[i], 0.0, 1.0);
    x[i] = v.log ? std::exp(std::log(v.lower) + t * (std::log(v.upper) - std::log(v.lower)))
                 : v.lower + t * (v.upper - v.lower);
    if (t == 0.0) x[i] = v.lower;  // exact at the ends, whatever exp(log()) rounds to
    if (t == 1.0) x[i] = v.upper;
    x[i] = std::clamp(x[i], v.lower, v.upper);
  }
  return x;
}

std::vector<double> TuneProblem::to_unit(const std::vector<double>& x) const {
  std::vector<double> u(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const TuneVariable& v = spec_.variables[i];
    u[i] = v.log ? (std::log(x[i]) - std::log(v.lower)) / (std::log(v.upper) - std::log(v.lower))
                 : (x[i] - v.lower) / (v.upper - v.lower);
  }
  return u;
}

namespace {

// Variables first, then the scenario's patch (which wins where both set a value).
Json patched(Json doc, const TuneSpec& spec, const std::string& source, const std::vector<double>& x,
             const std::string& scenario_patch) {
  for (std::size_t i = 0; i < x.size(); ++i) {
    const std::string where = source + ": tune.variables[" + std::to_string(i) + "].path";
    set_value(locate(doc, parse_path(spec.variables[i].path, where), where), x[i]);
  }
  if (scenario_patch != "{}") doc["scenario"].merge_patch(Json::parse(scenario_patch));
  return doc;
}

}  // namespace

std::string TuneProblem::design_text(const std::vector<double>& x, const std::string& scenario_patch) const {
  return patched(documents_->full, spec_, source_, x, scenario_patch).dump(2);
}

Design TuneProblem::design_for(const std::vector<double>& x, const std::string& scenario_patch) const {
  return parse_design_document(patched(documents_->simulated, spec_, source_, x, scenario_patch), source_, directory_);
}

double TuneProblem::scenario_cost(const Design& design, const SimulationResult& r) const {
  const CostWeights& w = spec_.cost;
  if (r.diverged) {
    // Finite and graded: an earlier divergence costs more, so the optimizer sees a slope.
    const double T = design.scenario.duration;
    return w.divergence_penalty * (2.0 - std::clamp(r.diverged_at / T, 0.0, 1.0));
  }
  double cost = 0, peak = 0;
  for (const JointMetrics& j : r.joints) {
    cost += w.ise * j.ise + w.itae * j.itae + w.effort * j.effort + w.torque_rate * j.rms_torque_rate +
            w.saturation * j.saturated_fraction;
    peak = std::max(peak, j.max_abs_error);
  }
  return cost + w.peak * peak;
}

namespace {
double metric_value(const JointMetrics& j, const std::string& m) {
  if (m == "max_abs_error") return j.max_abs_error;
  if (m == "rms_error") return j.rms_error;
  if (m == "max_abs_torque") return j.max_abs_torque;
  if (m == "rms_torque") return j.rms_torque;
  if (m == "rms_torque_rate") return j.rms_torque_rate;
  if (m == "saturated_fraction") return j.saturated_fraction;
  if (m == "ise") return j.ise;
  if (m == "itae") return j.itae;
  return j.effort;
}
}  // namespace

Evaluation TuneProblem::evaluate(const std::vector<double>& x, const std::vector<TuneScenario>& set, int threads) const {
  Evaluation ev;
  ev.scenarios.resize(set.size());
  std::vector<std::exception_ptr> errors(set.size());
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t k = next++; k < set.size(); k = next++) {
      try {
        const Design d = design_for(x, set[k].patch_json);
        ScenarioOutcome& o = ev.scenarios[k];
        o.name = set[k].name;
        o.weight = set[k].weight;
        o.result = simulate(d);
        o.cost = scenario_cost(d, o.result);
      } catch (...) {
        errors[k] = std::current_exception();
      }
    }
  };
  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int n_threads = std::clamp(threads > 0 ? threads : hw, 1, static_cast<int>(std::max<std::size_t>(1, set.size())));
  std::vector<std::thread> pool;
  for (int t = 1; t < n_threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
  for (const auto& o : ev.scenarios) ev.cost += o.weight * o.cost;  // fixed order: deterministic
  for (const TuneConstraint& c : spec_.constraints) {
    double worst = -HUGE_VAL;
    for (const auto& o : ev.scenarios)
      for (const auto& j : o.result.joints) worst = std::max(worst, metric_value(j, c.metric));
    ev.constraints.push_back(worst - c.max);
  }
  return ev;
}

}  // namespace mrac
