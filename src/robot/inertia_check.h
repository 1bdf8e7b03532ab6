// Can a box of parameter estimates hold an estimate for which the inertia D(q, theta) is not
// positive definite? A controller whose theta_hat may wander anywhere in the box (projection of
// eq. 16 with its boundary layer) then computes its torque with a non-physical inertia.
#pragma once

#include <Eigen/Core>
#include <optional>

#include "robot/robot_model.h"

namespace mrac {

struct IndefiniteInertia {
  Eigen::VectorXd theta;       // a point of the box (a vertex)
  Eigen::VectorXd q;           // a configuration [rad] at which D(q, theta) is not positive definite
  double min_eigenvalue = 0;   // of D(q, theta), <= 0 [units of theta]
};

// Searches the box [lower, upper] (p parameters of `model`) for a point with D(q, theta) not
// positive definite, over configurations q in [q_min, q_max] (n joints; infinite ends are read
// as -pi / pi). D is linear in theta and its smallest eigenvalue is concave in theta, so over the
// box the minimum is at a vertex: at each sampled q the search starts from the box's centre and
// moves to the vertex that minimizes the linearized eigenvalue, three times. Deterministic. A
// result is a true counterexample; none found is evidence, not a proof (docs/theory.md).
std::optional<IndefiniteInertia> find_indefinite_inertia(const RobotModel& model, const Eigen::VectorXd& lower,
                                                         const Eigen::VectorXd& upper, const Eigen::VectorXd& q_min,
                                                         const Eigen::VectorXd& q_max, int samples = 64);

}  // namespace mrac
