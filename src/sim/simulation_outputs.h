// The files of a simulation run: log.csv (streamed), metrics.json, config.json (the effective
// design), and plots of tracking errors and parameter estimates (PNG + SVG via gnuplot).
#pragma once

#include <filesystem>
#include <string>

#include "config/design.h"
#include "sim/simulator.h"

namespace mrac {

// Above this share of a run at a torque limit a joint is reported (simulate, tune): the
// controller's design, and the adaptation law, which assumes the computed torque is applied,
// no longer describe the loop.
inline constexpr double kSaturatedShareReported = 0.05;

std::string metrics_to_json(const Design& design, const SimulationResult& result);

// Runs the design into `dir` (an existing folder, typically a StagedDirectory's staging folder).
// Plots are skipped, with a note on stderr, when gnuplot is missing.
SimulationResult simulate_into(const Design& design, const std::filesystem::path& dir);

// The unit of joint i's position: "m" for a chain's prismatic joint, else "rad".
std::string position_unit(const Design& design, int joint);

}  // namespace mrac
