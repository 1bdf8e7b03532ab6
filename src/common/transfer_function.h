// Rational transfer functions of one complex variable s, coefficients in descending powers.
#pragma once

#include <Eigen/Core>
#include <complex>

namespace mrac {

// num(s) / den(s); coefficient vectors in descending powers of s (num[0] multiplies s^deg).
struct TransferFunction {
  Eigen::VectorXd num;
  Eigen::VectorXd den;

  std::complex<double> operator()(std::complex<double> s) const;
  int order() const { return static_cast<int>(den.size()) - 1; }
  int relative_degree() const { return static_cast<int>(den.size() - num.size()); }
  Eigen::VectorXcd poles() const;
};

// Controllable canonical form of a strictly proper num/den: x' = A x + B u, y = c x, with A the
// companion matrix of den made monic (last row -a0 .. -a_{m-1}), B = e_m.
struct CanonicalForm {
  Eigen::MatrixXd A;
  Eigen::VectorXd B;
  Eigen::RowVectorXd c;
};
CanonicalForm canonical_form(const TransferFunction& tf);

// Polynomial helpers on descending-power coefficient vectors.
std::complex<double> polyval(const Eigen::VectorXd& p, std::complex<double> s);
Eigen::VectorXd polymul(const Eigen::VectorXd& a, const Eigen::VectorXd& b);
Eigen::VectorXd polyadd(const Eigen::VectorXd& a, const Eigen::VectorXd& b);
// Removes exactly-zero leading coefficients (a user's "0 s^3" term); keeps at least one.
Eigen::VectorXd trim_leading_zeros(const Eigen::VectorXd& p);
// Roots from the eigenvalues of the companion matrix; empty for a constant.
Eigen::VectorXcd roots(const Eigen::VectorXd& p);
// Monic polynomial with the given roots; complex roots must come in conjugate pairs.
Eigen::VectorXd poly_from_roots(const Eigen::VectorXcd& r);

}  // namespace mrac
