// The `tune` section of a design file: free variables, cost weights, scenario lists and the
// optimizer stages. Read strictly (paths name the field); see docs/tuning.md.
#pragma once

#include <string>
#include <vector>

namespace mrac {

namespace config {
class ObjectReader;
}

// One free variable: the number at `path` in the design ("controller.gamma",
// "controller.observer.L1[1]"). Without an index, an array there is tied: one value for all.
struct TuneVariable {
  std::string name;
  std::string path;
  double lower = 0, upper = 0;  // bounds, in the variable's units
  bool log = false;             // search log(value) uniformly (lower > 0 required)
  double initial = 0;           // the design's value (resolved when the problem is built)
};

// A variation of the design's scenario: a JSON merge patch (RFC 7386) applied to `scenario`.
struct TuneScenario {
  std::string name;
  double weight = 1;
  std::string patch_json;  // "{}" for the design's own scenario
};

struct CostWeights {
  double ise = 1;          // int e^2 dt, summed over joints [1/(rad^2 s)]
  double itae = 0;         // int t |e| dt
  double peak = 0;         // max |e| over joints
  double effort = 0;       // int u^2 dt
  double torque_rate = 0;  // RMS du/dt
  double saturation = 0;   // share of samples at the torque limit
  double divergence_penalty = 1e6;  // cost of a diverged run, see docs/tuning.md
};

struct StageSpec {
  std::string algorithm;   // NLopt name without "NLOPT_": "GN_DIRECT_L", "LN_BOBYQA", ...; "" skips
  int max_evaluations = 100;
  double max_time = 0;     // [s] wall time, 0 = none (a time budget makes results machine-dependent)
  double xtol_rel = 1e-4, ftol_rel = 1e-6;
  std::string local_algorithm;  // for GN_MLSL / GN_MLSL_LDS: the local optimizer
};

struct TuneConstraint {
  std::string metric;      // a per-joint metric, e.g. "max_abs_torque": max over scenarios and joints
  double max = 0;
};

struct TuneSpec {
  std::vector<TuneVariable> variables;
  CostWeights cost;
  std::vector<TuneScenario> scenarios, held_out;
  StageSpec global, local;
  std::vector<TuneConstraint> constraints;
  unsigned seed = 1;
  int threads = 0;         // 0: the machine's cores
};

// Reads design.tune_json; `source` is the design file for messages. Throws InputError.
TuneSpec parse_tune_spec(const std::string& tune_json, const std::string& source);

// The NLopt algorithms accepted, by stage (global: GN_*, local: LN_*).
const std::vector<std::string>& global_algorithms();
const std::vector<std::string>& local_algorithms();
bool algorithm_supports_constraints(const std::string& name);

// An optimizer stage at parent.<key> ({"algorithm", "max_evaluations", "max_time", "xtol_rel",
// "ftol_rel", "local_algorithm"}); absent: `fallback` with default_evaluations. The algorithm
// must be one of `allowed`. Shared by the sections that run NLopt (tune, excite).
StageSpec read_stage(config::ObjectReader& parent, const std::string& key, const std::vector<std::string>& allowed,
                     const std::string& fallback, int default_evaluations = 100);

}  // namespace mrac
