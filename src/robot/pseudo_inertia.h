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

// The soft minimum -tau log(sum_k exp(-lambda_k / tau)) of J's eigenvalues, tau > 0 [units of
// J]: concave in pi_i (a concave symmetric function of the eigenvalues), between lambda_min -
// tau log 4 and lambda_min, and smooth where lambda_min is not: bodies of revolution have two
// equal smallest eigenvalues, whose eigenvector (so lambda_min's gradient) jumps. gradient (10
// values, may be null): sum_k w_k v_k^T (dJ/dpi_i) v_k with the softmax weights w_k.
double pseudo_inertia_soft_min(const double* pi_i, double tau, double* gradient = nullptr);

}  // namespace mrac
