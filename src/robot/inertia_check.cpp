#include "robot/inertia_check.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace mrac {

namespace {

constexpr int kRelinearizations = 3;

double finite_or(double x, double fallback) { return std::isfinite(x) ? x : fallback; }

}  // namespace

std::optional<IndefiniteInertia> find_indefinite_inertia(const RobotModel& model, const Eigen::VectorXd& lower,
                                                         const Eigen::VectorXd& upper, const Eigen::VectorXd& q_min,
                                                         const Eigen::VectorXd& q_max, int samples) {
  const int n = model.dof(), p = model.num_parameters();
  std::mt19937_64 rng(20261217);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Eigen::MatrixXd> basis(static_cast<std::size_t>(p), Eigen::MatrixXd(n, n));  // D(q, e_i)
  Eigen::MatrixXd D(n, n);
  Eigen::VectorXd q(n), theta(p), e = Eigen::VectorXd::Zero(p);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(n);
  for (int k = 0; k < samples; ++k) {
    for (int i = 0; i < n; ++i) {
      const double lo = finite_or(q_min[i], -std::numbers::pi), hi = finite_or(q_max[i], std::numbers::pi);
      q[i] = k == 0 ? std::clamp(0.0, lo, hi) : lo + (hi - lo) * unit(rng);
    }
    for (int j = 0; j < p; ++j) {
      e[j] = 1;
      model.mass_matrix(e, q, basis[static_cast<std::size_t>(j)]);
      e[j] = 0;
    }
    theta = 0.5 * (lower + upper);
    for (int it = 0; it < kRelinearizations; ++it) {
      D.setZero();
      for (int j = 0; j < p; ++j) D += theta[j] * basis[static_cast<std::size_t>(j)];
      eig.compute(D);
      const Eigen::VectorXd v = eig.eigenvectors().col(0);
      if (eig.eigenvalues()[0] <= 0) return IndefiniteInertia{theta, q, eig.eigenvalues()[0]};
      for (int j = 0; j < p; ++j)  // the vertex that minimizes v' D(theta) v
        theta[j] = v.dot(basis[static_cast<std::size_t>(j)] * v) > 0 ? lower[j] : upper[j];
    }
    D.setZero();
    for (int j = 0; j < p; ++j) D += theta[j] * basis[static_cast<std::size_t>(j)];
    eig.compute(D);
    if (eig.eigenvalues()[0] <= 0) return IndefiniteInertia{theta, q, eig.eigenvalues()[0]};
  }
  return std::nullopt;
}

}  // namespace mrac
