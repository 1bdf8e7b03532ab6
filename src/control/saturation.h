// The saturation deficit du = sat(u) - u that the adaptation remedies use (docs/theory.md,
// "Adaptation under saturation"); shared by the continuous and the discrete MRAC. No allocation
// when the outputs are sized.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>

#include "robot/robot_model.h"

namespace mrac {

// deficit[i] = clamp(u[i], -limit[i], limit[i]) - u[i] (0 where limit[i] <= 0: no limit).
// Returns whether any joint is beyond its limit.
inline bool saturation_deficit(const Eigen::VectorXd& u, const Eigen::VectorXd& limit, Eigen::VectorXd& deficit) {
  bool any = false;
  for (Eigen::Index i = 0; i < u.size(); ++i) {
    deficit[i] = limit[i] > 0 ? std::clamp(u[i], -limit[i], limit[i]) - u[i] : 0.0;
    any = any || deficit[i] != 0;
  }
  return any;
}

// deficit <- D(q, theta)^-1 deficit: the acceleration the deficit costs, as the model sees it.
// Where D(q, theta) is not positive definite there is no model to map it with: zero.
inline void deficit_acceleration(const RobotModel& model, const Eigen::VectorXd& theta, const Eigen::VectorXd& q,
                                 Eigen::MatrixXd& D, Eigen::LLT<Eigen::MatrixXd>& llt, Eigen::VectorXd& deficit) {
  model.mass_matrix(theta, q, D);
  llt.compute(D);
  if (llt.info() == Eigen::Success) llt.solveInPlace(deficit);
  else deficit.setZero();
}

}  // namespace mrac
