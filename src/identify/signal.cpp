#include "identify/signal.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>

namespace mrac::identify {

std::vector<Biquad> butterworth_lowpass(int order, double cutoff, double fs) {
  if (order < 1 || !(cutoff > 0) || !(cutoff < fs / 2))
    throw std::invalid_argument("butterworth_lowpass: need order >= 1 and 0 < cutoff < fs/2");
  const double pi = std::numbers::pi;
  const double warped = 2 * fs * std::tan(pi * cutoff / fs);  // pre-warped analog cutoff [rad/s]
  std::vector<Biquad> sections;
  // Poles with positive imaginary part, k = 0 .. N/2 - 1; each gives a conjugate pair.
  for (int k = 0; k < order / 2; ++k) {
    const std::complex<double> s =
        warped * std::exp(std::complex<double>(0, pi * (2.0 * k + order + 1) / (2.0 * order)));
    const std::complex<double> z = (1.0 + s / (2 * fs)) / (1.0 - s / (2 * fs));
    Biquad q;
    q.a1 = -2 * z.real();
    q.a2 = std::norm(z);
    const double gain = (1 + q.a1 + q.a2) / 4;  // numerator (1 + z^-1)^2 has DC value 4
    q.b0 = gain;
    q.b1 = 2 * gain;
    q.b2 = gain;
    sections.push_back(q);
  }
  if (order % 2 == 1) {  // the real pole s = -warped
    const double s = -warped;
    const double z = (1 + s / (2 * fs)) / (1 - s / (2 * fs));
    Biquad q;
    q.a1 = -z;
    const double gain = (1 - z) / 2;
    q.b0 = gain;
    q.b1 = gain;
    sections.push_back(q);
  }
  return sections;
}

double cascade_magnitude(const std::vector<Biquad>& sections, double f, double fs) {
  const std::complex<double> zi = std::exp(std::complex<double>(0, -2 * std::numbers::pi * f / fs));
  std::complex<double> h = 1.0;
  for (const auto& q : sections)
    h *= (q.b0 + q.b1 * zi + q.b2 * zi * zi) / (1.0 + q.a1 * zi + q.a2 * zi * zi);
  return std::abs(h);
}

double butterworth_magnitude(int order, double cutoff, double f, double fs) {
  const double ratio = std::tan(std::numbers::pi * f / fs) / std::tan(std::numbers::pi * cutoff / fs);
  return 1 / std::sqrt(1 + std::pow(ratio, 2 * order));
}

Eigen::VectorXd filter_forward(const std::vector<Biquad>& sections, const Eigen::VectorXd& x, bool steady) {
  Eigen::VectorXd y = x;
  for (const auto& q : sections) {
    // Direct form II transposed. Steady state for a constant input c (unit DC gain, output c):
    // s2 = (b2 - a2) c, s1 = (1 - b0) c.
    const double c = y.size() > 0 && steady ? y[0] : 0.0;
    double s1 = (1 - q.b0) * c, s2 = (q.b2 - q.a2) * c;
    for (Eigen::Index i = 0; i < y.size(); ++i) {
      const double in = y[i];
      const double out = q.b0 * in + s1;
      s1 = q.b1 * in - q.a1 * out + s2;
      s2 = q.b2 * in - q.a2 * out;
      y[i] = out;
    }
  }
  return y;
}

Eigen::VectorXd filtfilt(const std::vector<Biquad>& sections, const Eigen::VectorXd& x, int pad) {
  const Eigen::Index n = x.size();
  if (n < 2) return x;
  Eigen::Index p = pad >= 0 ? pad : 3 * (2 * static_cast<Eigen::Index>(sections.size()) + 1);
  p = std::min<Eigen::Index>(p, n - 1);
  Eigen::VectorXd ext(n + 2 * p);
  for (Eigen::Index k = 0; k < p; ++k) {
    ext[k] = 2 * x[0] - x[p - k];
    ext[p + n + k] = 2 * x[n - 1] - x[n - 2 - k];
  }
  ext.segment(p, n) = x;
  Eigen::VectorXd forward = filter_forward(sections, ext);
  Eigen::VectorXd reversed = forward.reverse();
  Eigen::VectorXd backward = filter_forward(sections, reversed);
  return backward.reverse().segment(p, n);
}

Eigen::VectorXd central_difference(const Eigen::VectorXd& x, double h) {
  const Eigen::Index n = x.size();
  Eigen::VectorXd d = Eigen::VectorXd::Zero(n);
  if (n < 2) return d;
  if (n == 2) {
    d.setConstant((x[1] - x[0]) / h);
    return d;
  }
  for (Eigen::Index i = 1; i + 1 < n; ++i) d[i] = (x[i + 1] - x[i - 1]) / (2 * h);
  d[0] = (-3 * x[0] + 4 * x[1] - x[2]) / (2 * h);
  d[n - 1] = (3 * x[n - 1] - 4 * x[n - 2] + x[n - 3]) / (2 * h);
  return d;
}

Eigen::VectorXd interpolate_linear(const Eigen::VectorXd& t, const Eigen::VectorXd& x,
                                   const Eigen::VectorXd& grid) {
  Eigen::VectorXd out(grid.size());
  Eigen::Index j = 0;
  for (Eigen::Index i = 0; i < grid.size(); ++i) {
    const double g = grid[i];
    while (j + 2 < t.size() && t[j + 1] < g) ++j;
    const double w = (g - t[j]) / (t[j + 1] - t[j]);
    out[i] = x[j] + std::clamp(w, 0.0, 1.0) * (x[j + 1] - x[j]);
  }
  return out;
}

}  // namespace mrac::identify
