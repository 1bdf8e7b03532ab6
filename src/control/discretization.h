// Discretization of a linear block x' = A x + B u for a controller that runs once per sample
// period T with its inputs held over the period (docs/theory.md, "Discrete-time controller").
#pragma once

#include <Eigen/Core>

namespace mrac {

enum class Discretization {
  zoh,     // exact for inputs held over the period: Phi = e^{A T}, Gamma = int_0^T e^{A s} ds B
  tustin,  // bilinear: Phi = (I - A T/2)^-1 (I + A T/2), Gamma = (I - A T/2)^-1 B T
};

struct DiscreteLinear {
  Eigen::MatrixXd Phi, Gamma;  // x_{k+1} = Phi x_k + Gamma u_k
};

// A: m x m, B: m x r, T > 0 [s]. ZOH by the matrix exponential of [[A, B], [0, 0]] T.
DiscreteLinear discretize(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double T, Discretization method);

}  // namespace mrac
