// The projection operator of eq. (16) (Lee and Khalil), applied componentwise to an update
// direction phi for the estimate theta_hat: inside [a, b] phi passes; beyond a bound, a step
// outward is scaled by 1 - (overshoot / delta), which reaches 0 at a - delta or b + delta,
// so theta_hat never leaves [a - delta, b + delta] (it is continuous in theta_hat, unlike a
// hard clip, which keeps the ODE's right-hand side Lipschitz).
#pragma once

namespace mrac {

inline double project(double theta_hat, double phi, double a, double b, double delta) {
  if (theta_hat >= b && phi > 0) return (1.0 + (b - theta_hat) / delta) * phi;
  if (theta_hat <= a && phi < 0) return (1.0 + (theta_hat - a) / delta) * phi;
  return phi;  // a < theta_hat < b, or moving back inside (cases 1-3 of eq. 16)
}

// The two-link arm's physical set (docs/theory.md, "Physical estimates"): D_hat(q) is positive
// definite for every q iff M = [[t1, t3], [t3, t2]] is, that is t2 > 0 and m = t1 t2 - t3^2 > 0.
// dth is the update of theta_hat = (t1..t5) after the box projection, already scaled by Gamma.
// The part of dth that lowers m is removed in the Gamma metric (the update stays a descent
// direction of the Lyapunov function: theta_tilde' Gamma^-1 (Proj - dth) <= 0 on a convex set,
// and {m >= c, t2 > 0} is convex), fully at m <= m_min and linearly less up to m_start, so m
// never falls below m_min. Needs m_start > m_min > 0.
inline double two_link_inertia_det(const double* t) { return t[0] * t[1] - t[2] * t[2]; }

inline void project_two_link_inertia(const double* th, const double* gamma, double m_min, double m_start,
                                     double* dth) {
  const double m = two_link_inertia_det(th);
  if (m >= m_start) return;
  const double g[3] = {th[1], th[0], -2 * th[2]};  // gradient of m in (t1, t2, t3)
  const double rate = g[0] * dth[0] + g[1] * dth[1] + g[2] * dth[2];
  if (rate >= 0) return;  // m is not decreasing
  const double metric = gamma[0] * g[0] * g[0] + gamma[1] * g[1] * g[1] + gamma[2] * g[2] * g[2];
  if (!(metric > 0)) return;  // t1..t3 are not adapted: m cannot change
  const double c = m <= m_min ? 1.0 : (m_start - m) / (m_start - m_min);
  const double k = c * rate / metric;
  for (int i = 0; i < 3; ++i) dth[i] -= k * gamma[i] * g[i];
}

}  // namespace mrac
