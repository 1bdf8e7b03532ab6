#pragma once

#include <string>

namespace mrac {
// mrac excite: designs the excitation trajectory of a design's `excite` section for the parameter
// set of its `identify` section, and writes trajectory.csv, excitation.json, report.md,
// config.json, log_<k>_<name>.csv (each identify log's motion, playable the same way) and plots
// into out_dir (atomically). Returns the exit status.
int run_excite_command(const std::string& design_path, const std::string& out_dir);
}  // namespace mrac
