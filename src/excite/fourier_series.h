// Periodic excitation trajectories: a finite Fourier series per joint that starts and ends at
// rest (Swevers et al. 1997, with the rest conditions built into the parametrization).
// Units: t [s], q [rad] (or m), qdot [rad/s], qddot [rad/s^2].
#pragma once

#include <Eigen/Core>

namespace mrac::excite {

// One joint, N harmonics of the base pulsation w = 2 pi / T:
//   q(t)     = q0 + sum_k [a_k sin(w k t) + b_k (1 - cos(w k t))] / (w k)
//   qdot(t)  = sum_k  a_k cos(w k t) + b_k sin(w k t)
//   qddot(t) = sum_k w k (b_k cos(w k t) - a_k sin(w k t))
// q(0) = q0 by construction; qdot(0) = sum a_k and qddot(0) = w sum k b_k are set to zero by
// writing the coefficients c = (a_1..a_N, b_1..b_N) = B z, with B (2N x 2N-2) an orthonormal
// basis of the null space of those two linear conditions. Periodicity repeats both at t = kT, so
// every such trajectory starts and ends at rest at q0 and can be repeated. z is free: the
// optimizer works without equality constraints, and |c| = |z|.
class FourierSeries {
 public:
  // harmonics >= 2 (one harmonic leaves no free coefficient), period > 0 [s].
  FourierSeries(int harmonics, double period);
  int harmonics() const { return harmonics_; }
  double period() const { return period_; }
  int coefficients() const { return 2 * harmonics_; }      // per joint
  int free_variables() const { return 2 * harmonics_ - 2; }  // per joint
  const Eigen::MatrixXd& null_basis() const { return basis_; }

  // Rows of the linear maps c -> q - q0, qdot, qddot at time t (each 1 x 2N).
  using RowRef = Eigen::Ref<Eigen::RowVectorXd, 0, Eigen::InnerStride<>>;
  void rows(double t, RowRef pq, RowRef pqd,
            RowRef pqdd) const;
  // The same maps at each time, stacked (times.size() x 2N).
  void matrices(const Eigen::VectorXd& times, Eigen::MatrixXd& Pq, Eigen::MatrixXd& Pqd, Eigen::MatrixXd& Pqdd) const;

 private:
  int harmonics_;
  double period_;
  Eigen::MatrixXd basis_;
};

// A sampled trajectory of n joints: rows are samples.
struct SampledTrajectory {
  Eigen::VectorXd t;               // [s]
  Eigen::MatrixXd q, qd, qdd;      // N x n
};

// Samples q0 + series(coefficients) at `times`; coefficients is 2N x n (column j: joint j's c).
SampledTrajectory sample(const FourierSeries& series, const Eigen::VectorXd& q0, const Eigen::MatrixXd& coefficients,
                         const Eigen::VectorXd& times);

}  // namespace mrac::excite
