// Evaluation of the reference inputs r(t) of a scenario [rad].
#pragma once

#include <vector>

#include "config/design.h"

namespace mrac {

// r(t), right-continuous at jumps (the value at a jump time is the one after it).
double evaluate_signal(const SignalSpec& s, double t);
// r(t) on an integration segment: which piece of a piecewise signal applies is decided at
// piece_time (the segment's midpoint), so the value at either end of a segment is the limit
// from inside it, whatever rounding does at the jump time itself.
double evaluate_signal(const SignalSpec& s, double t, double piece_time);
// Times in (0, duration) where the signal jumps; the simulator restarts integration there.
std::vector<double> signal_breakpoints(const SignalSpec& s, double duration);

}  // namespace mrac
