#include "common/transfer_function.h"

#include <Eigen/Eigenvalues>

namespace mrac {

std::complex<double> polyval(const Eigen::VectorXd& p, std::complex<double> s) {
  std::complex<double> acc = 0.0;
  for (Eigen::Index i = 0; i < p.size(); ++i) acc = acc * s + p[i];  // Horner
  return acc;
}

Eigen::VectorXd polymul(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  Eigen::VectorXd c = Eigen::VectorXd::Zero(a.size() + b.size() - 1);
  for (Eigen::Index i = 0; i < a.size(); ++i)
    for (Eigen::Index j = 0; j < b.size(); ++j) c[i + j] += a[i] * b[j];
  return c;
}

Eigen::VectorXd polyadd(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const Eigen::Index n = std::max(a.size(), b.size());
  Eigen::VectorXd c = Eigen::VectorXd::Zero(n);
  c.tail(a.size()) += a;
  c.tail(b.size()) += b;
  return c;
}

Eigen::VectorXd trim_leading_zeros(const Eigen::VectorXd& p) {
  Eigen::Index first = 0;
  while (first + 1 < p.size() && p[first] == 0.0) ++first;
  return p.tail(p.size() - first).eval();
}

Eigen::VectorXcd roots(const Eigen::VectorXd& p_in) {
  const Eigen::VectorXd p = trim_leading_zeros(p_in);
  const Eigen::Index n = p.size() - 1;
  if (n <= 0) return Eigen::VectorXcd(0);
  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(n, n);
  companion.row(0) = -p.tail(n).transpose() / p[0];
  if (n > 1) companion.bottomLeftCorner(n - 1, n - 1).setIdentity();
  return Eigen::EigenSolver<Eigen::MatrixXd>(companion, false).eigenvalues();
}

Eigen::VectorXd poly_from_roots(const Eigen::VectorXcd& r) {
  Eigen::VectorXcd c = Eigen::VectorXcd::Ones(1);
  for (Eigen::Index k = 0; k < r.size(); ++k) {
    Eigen::VectorXcd next = Eigen::VectorXcd::Zero(c.size() + 1);
    next.head(c.size()) += c;
    next.tail(c.size()) -= r[k] * c;
    c = next;
  }
  return c.real();
}

std::complex<double> TransferFunction::operator()(std::complex<double> s) const {
  return polyval(num, s) / polyval(den, s);
}

Eigen::VectorXcd TransferFunction::poles() const { return roots(den); }

CanonicalForm canonical_form(const TransferFunction& tf) {
  const Eigen::Index m = tf.den.size() - 1;
  const Eigen::VectorXd den = tf.den / tf.den[0];
  CanonicalForm f;
  f.A = Eigen::MatrixXd::Zero(m, m);
  f.A.topRightCorner(m - 1, m - 1).setIdentity();
  f.A.row(m - 1) = -den.tail(m).reverse().transpose();
  f.B = Eigen::VectorXd::Zero(m);
  f.B[m - 1] = 1;
  f.c = Eigen::RowVectorXd::Zero(m);
  f.c.head(tf.num.size()) = (tf.num / tf.den[0]).reverse().transpose();
  return f;
}

}  // namespace mrac
