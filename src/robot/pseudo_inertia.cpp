#include "robot/pseudo_inertia.h"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace mrac {

Eigen::Matrix4d pseudo_inertia(const double* p) {
  Eigen::Matrix3d I;
  I << p[4], p[5], p[6], p[5], p[7], p[8], p[6], p[8], p[9];
  Eigen::Matrix4d J;
  J.topLeftCorner<3, 3>() = 0.5 * I.trace() * Eigen::Matrix3d::Identity() - I;
  J.topRightCorner<3, 1>() = Eigen::Map<const Eigen::Vector3d>(p + 1);
  J.bottomLeftCorner<1, 3>() = Eigen::Map<const Eigen::Vector3d>(p + 1).transpose();
  J(3, 3) = p[0];
  return J;
}

namespace {

// g += w v^T (dJ/dpi_i) v.
void add_quadratic_form_gradient(const Eigen::Vector4d& v, double w, double* g) {
  const double s = 0.5 * v.head<3>().squaredNorm();  // d tr(I)/2 on the diagonal of S
  g[0] += w * v[3] * v[3];
  for (int k = 0; k < 3; ++k) g[1 + k] += w * 2 * v[k] * v[3];
  g[4] += w * (s - v[0] * v[0]);   // Ixx
  g[5] += w * -2 * v[0] * v[1];    // Ixy
  g[6] += w * -2 * v[0] * v[2];    // Ixz
  g[7] += w * (s - v[1] * v[1]);   // Iyy
  g[8] += w * -2 * v[1] * v[2];    // Iyz
  g[9] += w * (s - v[2] * v[2]);   // Izz
}

}  // namespace

void pseudo_inertia_form_gradient(const Eigen::Vector4d& v, double* gradient) {
  for (int k = 0; k < 10; ++k) gradient[k] = 0;
  add_quadratic_form_gradient(v, 1.0, gradient);
}

double pseudo_inertia_min_eigenvalue(const double* pi_i, double* gradient) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(
      pseudo_inertia(pi_i), gradient ? Eigen::ComputeEigenvectors : Eigen::EigenvaluesOnly);
  if (gradient) {
    for (int k = 0; k < 10; ++k) gradient[k] = 0;
    add_quadratic_form_gradient(eig.eigenvectors().col(0), 1.0, gradient);
  }
  return eig.eigenvalues()[0];
}

}  // namespace mrac
