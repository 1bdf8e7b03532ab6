#include "synth/mrac_synthesis.h"

#include <cmath>

#include "common/error.h"

namespace mrac {

// Beyond this relative mismatch between W(s) and W_m(s) at the test points the gains are refused:
// a correct synthesis matches to rounding (1e-16 to 1e-12 for lambda within a few decades of the
// model's poles), and the paper's premise W = W_m no longer holds.
constexpr double kMatchingRefused = 1e-6;

namespace {

Eigen::VectorXd coeffs(std::initializer_list<double> c) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(c.size()));
  Eigen::Index i = 0;
  for (double x : c) v[i++] = x;
  return v;
}

std::string describe_roots(const Eigen::VectorXcd& r) {
  std::string out;
  for (Eigen::Index i = 0; i < r.size(); ++i) {
    out += (i ? ", " : "") + format_number(r[i].real());
    if (r[i].imag() != 0.0)
      out += (r[i].imag() > 0 ? "+" : "-") + format_number(std::abs(r[i].imag())) + "i";
  }
  return out;
}

const char* kAccepted =
    "accepted: b0/(s^2 + a1 s + a0), or b1 (s + z)/(s^3 + a2 s^2 + a1 s + a0) with z > 0, "
    "all poles in the open left half plane";

}  // namespace

TransferFunction normalize_reference_model(const TransferFunction& in, const std::string& where) {
  TransferFunction tf{trim_leading_zeros(in.num), trim_leading_zeros(in.den)};
  if (tf.num.size() == 1 && tf.num[0] == 0.0) fail(where, "numerator must not be zero");
  if (tf.den.size() == 1) fail(where, "denominator must have degree >= 1 (it is a constant)");
  const double lead = tf.den[0];
  tf.num /= lead;
  tf.den /= lead;
  if (tf.relative_degree() != 2)
    fail(where, "relative degree must be 2, since q'' = v puts two integrators in the loop (got " +
                    std::to_string(tf.relative_degree()) + "); " + kAccepted);
  if (tf.order() > 3)
    fail(where, "order " + std::to_string(tf.order()) +
                    " is too high: the structure of eqs. (18)-(23) matches at most order 3; " +
                    kAccepted);
  const Eigen::VectorXcd poles = tf.poles();
  for (Eigen::Index i = 0; i < poles.size(); ++i) {
    const double scale = std::max(1.0, std::abs(poles[i]));
    if (std::abs(poles[i].real()) <= 1e-9 * scale)
      fail(where, "marginally stable: pole on the imaginary axis (poles: " + describe_roots(poles) +
                      "); " + kAccepted);
    if (poles[i].real() > 0)
      fail(where, "unstable: pole in the right half plane (poles: " + describe_roots(poles) + "); " +
                      kAccepted);
  }
  if (tf.order() == 3) {
    const double z = tf.num[1] / tf.num[0];
    if (!(z > 0))
      fail(where, "the zero at s = " + format_number(-z) +
                      " must lie in the open left half plane (at -z with z > 0), because it becomes "
                      "the filter pole lambda = z; " + kAccepted);
  }
  return tf;
}

JointGains synthesize_joint(const TransferFunction& W_m_in, const SynthesisOptions& options,
                            const std::string& where) {
  if (!std::isfinite(options.l) || options.l == 0.0)
    fail(options.l_path, "the filter input gain l must be a non-zero finite number (got " +
                             format_number(options.l) + ")");
  JointGains g;
  g.W_m = normalize_reference_model(W_m_in, where);
  g.l = options.l;
  const Eigen::VectorXd& a = g.W_m.den;  // monic: a = [1, a_{n-1}, ..., a0]
  const Eigen::VectorXd& b = g.W_m.num;
  if (g.W_m.order() == 2) {
    g.structure = "second_order";
    if (!options.lambda)
      fail(options.lambda_path,
           "is required for a second-order reference model (the filter pole lambda > 0 is free)");
    g.lambda = *options.lambda;
    if (!(g.lambda > 0))
      fail(options.lambda_path, "must be > 0, the filter 1/(s + lambda) must be stable (got " +
                                    format_number(g.lambda) + ")");
    // (s + lambda)(s^2 + a1 s + a0) = s^3 + (lambda - d1 l) s^2 - d0 s - (d0 lambda + d2 l)
    const double a1 = a[1], a0 = a[2];
    g.d1 = -a1 / g.l;
    g.d0 = -(a1 * g.lambda + a0);
    g.d2 = a1 * g.lambda * g.lambda / g.l;
    g.k = b[0];
  } else {
    g.structure = "third_order_with_zero";
    const double z = b[1] / b[0];
    if (options.lambda && std::abs(*options.lambda - z) > 1e-9 * std::max(1.0, z))
      fail(options.lambda_path,
           "must equal the reference model's zero z = " + format_number(z) +
               " for a third-order model (lambda = z), or be omitted (got " +
               format_number(*options.lambda) + ")");
    g.lambda = z;
    // s^3 + a2 s^2 + a1 s + a0 = s^3 + (lambda - d1 l) s^2 - d0 s - (d0 lambda + d2 l)
    const double a2 = a[1], a1 = a[2], a0 = a[3];
    g.d1 = (g.lambda - a2) / g.l;
    g.d0 = -a1;
    g.d2 = (a1 * g.lambda - a0) / g.l;
    g.k = b[0];
  }
  // Realized transfer functions, built from the gains alone (eqs. 23, 29, 36).
  const Eigen::VectorXd lam = coeffs({1.0, g.lambda});
  const Eigen::VectorXd lam_minus_d1 = coeffs({1.0, g.lambda - g.d1 * g.l});
  const Eigen::VectorXd d0lam_plus_d2 = coeffs({g.d0, g.d0 * g.lambda + g.d2 * g.l});
  const Eigen::VectorXd den =
      polyadd(polymul(coeffs({1.0, 0.0, 0.0}), lam_minus_d1), -d0lam_plus_d2);
  g.W = {g.k * lam, den};
  g.W_eta = {lam_minus_d1, den};
  g.W_phi = {d0lam_plus_d2, den};
  g.poles = roots(den);
  g.matching_error = relative_mismatch(g.W, g.W_m, matching_test_points(g.W_m));
  // Gains that overflow, or that realize W_m only with a large error (a lambda far from the
  // model's poles cancels in double precision), make a loop that is not the reference model's.
  const double gains[] = {g.lambda, g.d0, g.d1, g.d2, g.k, g.l};
  for (double v : gains)
    if (!std::isfinite(v))
      fail(options.lambda_path, "the synthesized gains are not finite (lambda = " + format_number(g.lambda) +
                                    ", l = " + format_number(g.l) + "): choose them nearer the reference model's poles");
  if (!(g.matching_error <= kMatchingRefused))
    fail(options.lambda_path, "the synthesized loop W(s) matches W_m(s) only to a relative error of " +
                                  format_number(g.matching_error) + " (more than " + format_number(kMatchingRefused) +
                                  "): lambda = " + format_number(g.lambda) +
                                  " is too far from the reference model's poles for double precision");
  return g;
}

SynthesisResult synthesize_mrac(const std::vector<TransferFunction>& models,
                                const SynthesisOptions& options,
                                const std::vector<std::string>& wheres) {
  SynthesisResult result;
  for (std::size_t i = 0; i < models.size(); ++i) {
    result.joints.push_back(synthesize_joint(models[i], options, wheres.at(i)));
    result.max_matching_error = std::max(result.max_matching_error, result.joints.back().matching_error);
  }
  return result;
}

std::vector<std::complex<double>> matching_test_points(const TransferFunction& W_m) {
  // Bandwidth scale: the geometric mean of the pole magnitudes.
  const Eigen::VectorXcd p = W_m.poles();
  double log_scale = 0;
  for (Eigen::Index i = 0; i < p.size(); ++i) log_scale += std::log(std::abs(p[i]));
  const double scale = p.size() ? std::exp(log_scale / static_cast<double>(p.size())) : 1.0;
  std::vector<std::complex<double>> points;
  for (int i = 0; i <= 56; ++i) {
    const double w = scale * std::pow(10.0, -3.0 + 7.0 * i / 56.0);
    points.emplace_back(0.0, w);
  }
  for (int i = 0; i < 16; ++i) {
    const double angle = 2.0 * M_PI * (i + 0.5) / 16.0;
    points.push_back(std::polar(0.7 * scale, angle));
    points.push_back(std::polar(3.0 * scale, angle));
  }
  return points;
}

double relative_mismatch(const TransferFunction& A, const TransferFunction& B,
                         const std::vector<std::complex<double>>& points) {
  double worst = 0;
  for (const auto& s : points) {
    const std::complex<double> b = B(s);
    worst = std::max(worst, std::abs(A(s) - b) / std::abs(b));
  }
  return worst;
}

}  // namespace mrac
