// A rigid body's pseudo-inertia J = integral of [x; 1][x; 1]^T dm (4 x 4, body frame), from its
// 10 standard parameters pi_i = [m, m cx, m cy, m cz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz] (inertia
// about the body-frame origin, robot/serial_chain.h):
//   J = [[S, h], [h^T, m]],  S = tr(I)/2 1 - I,  h = m c.
// The parameters are those of a real body (density >= 0) iff J is positive semidefinite, and of
// a body with volume iff J is positive definite (Wensing, Kim and Slotine, "Linear matrix
// inequalities for physically consistent inertial parameter identification", IEEE RA-L 2018).
// Units: J [kg m^2] in its 3 x 3 block, [kg m] in h, [kg] in m.
#pragma once

#include <Eigen/Core>

namespace mrac {

// pi_i: 10 values.
Eigen::Matrix4d pseudo_inertia(const double* pi_i);

// Smallest eigenvalue of J(pi_i). gradient (10 values, may be null): its derivative with respect
// to pi_i, v^T (dJ/dpi_i) v for the unit eigenvector v (J is linear in pi_i, so this is the
// derivative wherever the smallest eigenvalue is simple, and a supergradient of this concave
// function everywhere).
double pseudo_inertia_min_eigenvalue(const double* pi_i, double* gradient = nullptr);

// The gradient (10 values, written to gradient) of v^T J(pi_i) v with respect to pi_i for a
// fixed v (4 values): exact, J being linear in pi_i. For a unit v, v^T J v >= l is a half-space
// that contains every pi_i with J(pi_i) >= l 1: a cut of the body's semidefinite constraint.
void pseudo_inertia_form_gradient(const Eigen::Vector4d& v, double* gradient);

}  // namespace mrac
