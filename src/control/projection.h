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

}  // namespace mrac
