#include "control/discretization.h"

#include <Eigen/LU>
#include <unsupported/Eigen/MatrixFunctions>

namespace mrac {

DiscreteLinear discretize(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double T, Discretization method) {
  const Eigen::Index m = A.rows(), r = B.cols();
  DiscreteLinear d;
  if (method == Discretization::zoh) {
    // exp([[A, B], [0, 0]] T) = [[Phi, Gamma], [0, I]] (Van Loan): one exponential gives both.
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(m + r, m + r);
    M.topLeftCorner(m, m) = A * T;
    M.topRightCorner(m, r) = B * T;
    const Eigen::MatrixXd E = M.exp();
    d.Phi = E.topLeftCorner(m, m);
    d.Gamma = E.topRightCorner(m, r);
  } else {
    const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(m, m);
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(I - 0.5 * T * A);
    d.Phi = lu.solve(I + 0.5 * T * A);
    d.Gamma = lu.solve(B * T);
  }
  return d;
}

}  // namespace mrac
