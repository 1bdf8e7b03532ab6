// Evaluation of the reference inputs r(t) of a scenario [rad].
#pragma once

#include <vector>

#include "config/design.h"

namespace mrac {

double evaluate_signal(const SignalSpec& s, double t);
// Times in (0, duration) where the signal jumps; the simulator restarts integration there.
std::vector<double> signal_breakpoints(const SignalSpec& s, double duration);

}  // namespace mrac
