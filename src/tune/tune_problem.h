// A tuning problem: a design (constant), its free variables and scenario sets. Evaluating a
// candidate builds one design per scenario and simulates them in parallel; evaluate() is const
// and keeps no state between calls, so candidates can be evaluated concurrently too.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "config/design.h"
#include "sim/simulator.h"
#include "tune/tune_spec.h"

namespace mrac {

struct ScenarioOutcome {
  std::string name;
  double weight = 1;
  double cost = 0;  // unweighted
  SimulationResult result;
};

struct Evaluation {
  double cost = 0;  // sum of weight * scenario cost
  std::vector<ScenarioOutcome> scenarios;
  std::vector<double> constraints;  // value - max for each constraint (<= 0 is feasible)
};

class TuneProblem {
 public:
  // Validates every variable against the design (path exists or can be created, value within
  // bounds, the design stays loadable at both bounds). Throws InputError naming the field.
  TuneProblem(const Design& design, TuneSpec spec);

  const TuneSpec& spec() const { return spec_; }
  int dimension() const { return static_cast<int>(spec_.variables.size()); }
  std::vector<double> initial() const;                               // the design's values
  std::vector<double> from_unit(const std::vector<double>& u) const;  // [0,1]^k -> natural units
  std::vector<double> to_unit(const std::vector<double>& x) const;
  // The full design (JSON text) with the variables set to x, and optionally a scenario patch.
  std::string design_text(const std::vector<double>& x, const std::string& scenario_patch = "{}") const;
  Evaluation evaluate(const std::vector<double>& x, const std::vector<TuneScenario>& set, int threads) const;
  // The cost of one finished run under the spec's weights (documented in docs/tuning.md).
  double scenario_cost(const Design& design, const SimulationResult& r) const;
  // What checking the scenarios warned beyond the design at its initial values: a scenario's
  // patched design (its patch's own warnings), a patch that sets what a variable tunes. Each
  // once, in order; printed on stderr as warned.
  const std::vector<std::string>& scenario_warnings() const { return scenario_warnings_; }

 private:
  struct Documents;  // the design's effective JSON, parsed once (tune_problem.cpp)
  std::shared_ptr<const Documents> documents_;
  std::string source_, directory_;
  TuneSpec spec_;
  std::vector<std::string> scenario_warnings_;
  // The design with the variables set to x and the scenario patched, as a simulation reads it:
  // parsed from the JSON in memory, without writing and reading text.
  Design design_for(const std::vector<double>& x, const std::string& scenario_patch) const;
  void warn_overridden_variables(const TuneScenario& sc) const;
};

}  // namespace mrac
