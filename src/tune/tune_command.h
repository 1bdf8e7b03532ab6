// `mrac tune design.json --out DIR`: tuned.json, report.json, cost history and before/after
// plots, progress on stderr. Throws InputError on a bad design or tune section.
#pragma once

#include <string>

namespace mrac {

struct TuneSummary {
  double initial_cost = 0, final_cost = 0;
  double initial_held_out = 0, final_held_out = 0;
  int evaluations = 0;
  double wall_time = 0;  // [s]
};

TuneSummary run_tune_command(const std::string& design_path, const std::string& out_dir, bool quiet = false);

}  // namespace mrac
