#include "excite/fourier_series.h"

#include <Eigen/QR>
#include <cmath>
#include <numbers>

namespace mrac::excite {

FourierSeries::FourierSeries(int harmonics, double period) : harmonics_(harmonics), period_(period) {
  const int N = harmonics;
  // The rest conditions A c = 0: sum a_k = 0 (qdot(0)), sum k b_k = 0 (qddot(0) / w).
  Eigen::MatrixXd At = Eigen::MatrixXd::Zero(2 * N, 2);
  for (int k = 0; k < N; ++k) {
    At(k, 0) = 1;
    At(N + k, 1) = k + 1;
  }
  // The last 2N - 2 columns of the full Q of A^T = Q R span the null space of A, orthonormally.
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(At);
  const Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(2 * N, 2 * N);
  basis_ = Q.rightCols(2 * N - 2);
}

void FourierSeries::rows(double t, RowRef pq, RowRef pqd,
                         RowRef pqdd) const {
  const int N = harmonics_;
  const double w = 2 * std::numbers::pi / period_;
  for (int k = 0; k < N; ++k) {
    const double wk = w * (k + 1);
    // The phase is reduced to one period first, so that long runs keep full precision.
    const double phase = wk * std::fmod(t, period_);
    const double s = std::sin(phase), c = std::cos(phase);
    pq[k] = s / wk;
    pq[N + k] = (1 - c) / wk;
    pqd[k] = c;
    pqd[N + k] = s;
    pqdd[k] = -wk * s;
    pqdd[N + k] = wk * c;
  }
}

void FourierSeries::matrices(const Eigen::VectorXd& times, Eigen::MatrixXd& Pq, Eigen::MatrixXd& Pqd,
                             Eigen::MatrixXd& Pqdd) const {
  const Eigen::Index M = times.size();
  Pq.resize(M, coefficients());
  Pqd.resize(M, coefficients());
  Pqdd.resize(M, coefficients());
  for (Eigen::Index i = 0; i < M; ++i) rows(times[i], Pq.row(i), Pqd.row(i), Pqdd.row(i));
}

SampledTrajectory sample(const FourierSeries& series, const Eigen::VectorXd& q0, const Eigen::MatrixXd& coefficients,
                         const Eigen::VectorXd& times) {
  Eigen::MatrixXd Pq, Pqd, Pqdd;
  series.matrices(times, Pq, Pqd, Pqdd);
  SampledTrajectory s;
  s.t = times;
  s.q = Pq * coefficients;
  s.q.rowwise() += q0.transpose();
  s.qd = Pqd * coefficients;
  s.qdd = Pqdd * coefficients;
  return s;
}

}  // namespace mrac::excite
