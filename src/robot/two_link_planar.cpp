#include <bit>
#include <cmath>
#include <cstdint>

#include "robot/robot_model.h"

namespace mrac {

namespace {
// The same bits, not just equal values: sin(-0) is -0.
bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }
}  // namespace

void TwoLinkPlanar::SinCos::at(double x) {
  if (same_bits(x, angle)) return;
  angle = x;
  anchored.at(x, s, c);
}

// cos(q1 + q2 + o) from the products rather than a third evaluation.
TwoLinkPlanar::Angles TwoLinkPlanar::angles(const Eigen::VectorXd& q) const {
  trig_[0].at(q[0] + offset_);
  trig_[1].at(q[1]);
  const double s1 = trig_[0].s, c1 = trig_[0].c, s2 = trig_[1].s, c2 = trig_[1].c;
  return {c1, s2, c2, c1 * c2 - s1 * s2};
}

void TwoLinkPlanar::mass_matrix(const Eigen::VectorXd& t, const Eigen::VectorXd& q,
                                Eigen::Ref<Eigen::MatrixXd> D) const {
  const double c2 = std::cos(q[1]);
  D(0, 0) = t[0] + t[1] + 2 * t[2] * c2;
  D(0, 1) = D(1, 0) = t[1] + t[2] * c2;
  D(1, 1) = t[1];
}

void TwoLinkPlanar::coriolis(const Eigen::VectorXd& t, const Eigen::VectorXd& q,
                             const Eigen::VectorXd& qd, Eigen::Ref<Eigen::MatrixXd> C) const {
  const double h = t[2] * std::sin(q[1]);
  C(0, 0) = -h * qd[1];
  C(0, 1) = -h * (qd[0] + qd[1]);
  C(1, 0) = h * qd[0];
  C(1, 1) = 0;
}

void TwoLinkPlanar::gravity(const Eigen::VectorXd& t, const Eigen::VectorXd& q,
                            Eigen::Ref<Eigen::VectorXd> g) const {
  const double c1 = std::cos(q[0] + offset_), c12 = std::cos(q[0] + q[1] + offset_);
  g[0] = g0_ * (t[3] * c1 + t[4] * c12);
  g[1] = g0_ * t[4] * c12;
}

void TwoLinkPlanar::regressor(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                              const Eigen::VectorXd& a, Eigen::Ref<Eigen::MatrixXd> Y) const {
  const Angles angles = this->angles(q);
  const double c2 = angles.c2, s2 = angles.s2, c1 = angles.c1, c12 = angles.c12;
  // Row 1: t1 a1 + t2 (a1 + a2) + t3 (c2 (2 a1 + a2) - s2 (2 q1' q2' + q2'^2)) + g (t4 c1 + t5 c12)
  Y(0, 0) = a[0];
  Y(0, 1) = a[0] + a[1];
  Y(0, 2) = c2 * (2 * a[0] + a[1]) - s2 * (2 * qd[0] * qd[1] + qd[1] * qd[1]);
  Y(0, 3) = g0_ * c1;
  Y(0, 4) = g0_ * c12;
  // Row 2: t2 (a1 + a2) + t3 (c2 a1 + s2 q1'^2) + g t5 c12
  Y(1, 0) = 0;
  Y(1, 1) = a[0] + a[1];
  Y(1, 2) = c2 * a[0] + s2 * qd[0] * qd[0];
  Y(1, 3) = 0;
  Y(1, 4) = g0_ * c12;
}

bool TwoLinkPlanar::forward_dynamics(const Eigen::VectorXd& t, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                     const Eigen::VectorXd& tau, Eigen::Ref<Eigen::VectorXd> qdd) const {
  const Angles angles = this->angles(q);
  const double s2 = angles.s2, c2 = angles.c2, c1 = angles.c1, c12 = angles.c12;
  const double h = t[2] * s2;
  // r = tau - C q' - g, C and g as in mass_matrix, coriolis and gravity above.
  const double r0 = tau[0] + h * (2 * qd[0] * qd[1] + qd[1] * qd[1]) - g0_ * (t[3] * c1 + t[4] * c12);
  const double r1 = tau[1] - h * qd[0] * qd[0] - g0_ * t[4] * c12;
  const double d00 = t[0] + t[1] + 2 * t[2] * c2, d01 = t[1] + t[2] * c2, d11 = t[1];
  const double det = d00 * d11 - d01 * d01;  // > 0: D is positive definite
  qdd[0] = (d11 * r0 - d01 * r1) / det;
  qdd[1] = (d00 * r1 - d01 * r0) / det;
  return true;
}

}  // namespace mrac
