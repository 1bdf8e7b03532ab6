#include "robot/chain_description.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>

#include "common/error.h"

namespace mrac {
namespace {

// Principal moments are computed, not read, so their last digits are noise: 6 significant
// digits say which inequality fails without printing that noise.
// Moments below 1e-12 of the largest are the eigensolver's rounding (a rank-1 tensor's zeros come
// out as +-1e-24): printed as 0, so that the message shows the tensor's rank, not noise.
std::string format_moments(const Eigen::Vector3d& m) {
  const double largest = m.cwiseAbs().maxCoeff();
  const auto shown = [&](double v) { return std::abs(v) <= 1e-12 * largest ? 0.0 : v; };
  std::ostringstream os;
  os.precision(6);
  os << shown(m[0]) << ", " << shown(m[1]) << ", " << shown(m[2]);
  return os.str();
}

std::string asymmetry(const Eigen::Matrix3d& I, double tolerance) {
  const double scale = I.cwiseAbs().maxCoeff();
  static const char* axes = "xyz";
  for (int r = 0; r < 3; ++r)
    for (int c = r + 1; c < 3; ++c)
      if (std::abs(I(r, c) - I(c, r)) > tolerance * scale)
        return std::string("inertia must be symmetric (I") + axes[r] + axes[c] + " = " +
               format_number(I(r, c)) + ", I" + axes[c] + axes[r] + " = " + format_number(I(c, r)) + ")";
  return "";
}

}  // namespace

std::string physical_inertia_violation(const BodyInertia& body, double tolerance) {
  if (!std::isfinite(body.mass)) return "mass must be finite (got " + format_number(body.mass) + ")";
  if (!(body.mass > 0)) return "mass must be > 0 (got " + format_number(body.mass) + ")";
  if (!body.com.allFinite()) return "centre of mass must be finite";
  if (!body.inertia.allFinite()) return "inertia must be finite";
  if (std::string why = asymmetry(body.inertia, tolerance); !why.empty()) return why;
  // Ascending order, so the triangle inequality only needs checking for the largest moment.
  const Eigen::Vector3d m =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(body.inertia, Eigen::EigenvaluesOnly).eigenvalues();
  if (!(m[0] > 0)) return "inertia must be positive definite (principal moments " + format_moments(m) + ")";
  if (m[2] > (m[0] + m[1]) * (1 + tolerance))
    return "inertia violates the triangle inequality (principal moments " + format_moments(m) +
           ": the largest exceeds the sum of the other two)";
  return "";
}

Eigen::Matrix<double, 10, 1> body_parameters(const BodyInertia& b) {
  // Parallel-axis theorem: I_O = I_c + m (|c|^2 1 - c c^T).
  const Eigen::Matrix3d I = b.inertia + b.mass * (b.com.squaredNorm() * Eigen::Matrix3d::Identity() - b.com * b.com.transpose());
  Eigen::Matrix<double, 10, 1> p;
  p << b.mass, b.mass * b.com, I(0, 0), I(0, 1), I(0, 2), I(1, 1), I(1, 2), I(2, 2);
  return p;
}

BodyInertia body_from_parameters(const Eigen::Matrix<double, 10, 1>& p) {
  BodyInertia b;
  b.mass = p[0];
  b.com = p.segment<3>(1) / p[0];
  Eigen::Matrix3d I;
  I << p[4], p[5], p[6], p[5], p[7], p[8], p[6], p[8], p[9];
  b.inertia = I + p[0] * (b.com * b.com.transpose() - b.com.squaredNorm() * Eigen::Matrix3d::Identity());
  return b;
}

}  // namespace mrac
