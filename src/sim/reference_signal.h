// Evaluation of the reference inputs r(t) of a scenario [rad].
#pragma once

#include <Eigen/Core>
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

// The played trajectory at t (design.h, TrajectorySpec): q_d by cubic Hermite interpolation of
// the q samples with the qdot samples as slopes, q_d' likewise of qdot with qddot as slopes, q_d''
// linear in qddot. Before the first time the first sample is held; from the last time on, q_d is
// the last q and q_d' = q_d'' = 0. Which of "inside" and "after the end" applies is decided at
// piece_time (as for signals), so that a segment ending at the last time sees the limit from
// inside. q, qdot, qddot must have one entry per joint; nothing allocates (binary search).
void evaluate_trajectory(const TrajectorySpec& s, double t, double piece_time, Eigen::VectorXd& q,
                         Eigen::VectorXd& qdot, Eigen::VectorXd& qddot);
// The last time, when it lies in (0, duration): q_d' and q_d'' jump to 0 there.
std::vector<double> trajectory_breakpoints(const TrajectorySpec& s, double duration);

}  // namespace mrac
