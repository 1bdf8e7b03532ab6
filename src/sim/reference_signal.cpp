#include "sim/reference_signal.h"

#include <algorithm>
#include <cmath>

namespace mrac {

namespace {

// Square wave: the half-period index of w t + phase decides the sign. `slack` (relative) moves
// a point that rounding left just before an edge onto the edge's new value.
double square(const SignalSpec& s, double t, double slack) {
  const double x = (2 * M_PI * s.frequency * t + s.phase) / M_PI;
  const long k = static_cast<long>(std::floor(x + slack * std::max(1.0, std::abs(x))));
  return s.offset + (((k % 2) + 2) % 2 == 0 ? s.amplitude : -s.amplitude);
}

}  // namespace

double evaluate_signal(const SignalSpec& s, double t) {
  // At an edge t_k = (k pi - phase)/w, w t_k + phase rounds to within a few ulps of k pi, on
  // either side; the 1e-9 slack matches the simulator's merging of boundaries.
  if (s.kind == SignalKind::square) return square(s, t, 1e-9);
  return evaluate_signal(s, t, t);
}

double evaluate_signal(const SignalSpec& s, double t, double piece_time) {
  if (s.kind == SignalKind::step) return piece_time >= s.time ? s.amplitude : 0.0;
  if (s.kind == SignalKind::steps) {
    double v = 0;
    for (std::size_t i = 0; i < s.times.size() && piece_time >= s.times[i]; ++i) v = s.values[i];
    return v;
  }
  if (s.kind == SignalKind::square) return square(s, piece_time, 0.0);
  const double w = 2 * M_PI * s.frequency;
  if (s.kind == SignalKind::sine) return s.offset + s.amplitude * std::sin(w * t + s.phase);
  if (s.kind == SignalKind::sines) {
    double v = s.offset;
    for (std::size_t i = 0; i < s.amplitudes.size(); ++i)
      v += s.amplitudes[i] * std::sin(2 * M_PI * s.frequencies[i] * t + s.phases[i]);
    return v;
  }
  // csv: linear interpolation, held constant outside the samples.
  if (t <= s.times.front()) return s.values.front();
  if (t >= s.times.back()) return s.values.back();
  const auto it = std::upper_bound(s.times.begin(), s.times.end(), t);
  const std::size_t i = static_cast<std::size_t>(it - s.times.begin());
  const double f = (t - s.times[i - 1]) / (s.times[i] - s.times[i - 1]);
  return s.values[i - 1] + f * (s.values[i] - s.values[i - 1]);
}

std::vector<double> signal_breakpoints(const SignalSpec& s, double duration) {
  std::vector<double> out;
  if (s.kind == SignalKind::step) out.push_back(s.time);
  if (s.kind == SignalKind::steps) out = s.times;
  if (s.kind == SignalKind::square) {
    // sin(w t + phase) changes sign at w t + phase = k pi.
    const double w = 2 * M_PI * s.frequency;
    for (double k = std::ceil(s.phase / M_PI); (k * M_PI - s.phase) / w < duration; k += 1.0)
      out.push_back((k * M_PI - s.phase) / w);
  }
  out.erase(std::remove_if(out.begin(), out.end(), [&](double t) { return t <= 0 || t >= duration; }), out.end());
  return out;
}

void evaluate_trajectory(const TrajectorySpec& s, double t, double piece_time, Eigen::VectorXd& q,
                         Eigen::VectorXd& qdot, Eigen::VectorXd& qddot) {
  const Eigen::Index n = s.q.cols();
  const std::size_t last = s.times.size() - 1;
  if (piece_time >= s.times.back()) {
    // Played to the end: held at rest at the last position.
    for (Eigen::Index i = 0; i < n; ++i) {
      q[i] = s.q(static_cast<Eigen::Index>(last), i);
      qdot[i] = 0;
      qddot[i] = 0;
    }
    return;
  }
  if (t <= s.times.front() || last == 0) {
    for (Eigen::Index i = 0; i < n; ++i) {
      q[i] = s.q(0, i);
      qdot[i] = s.qdot(0, i);
      qddot[i] = s.qddot(0, i);
    }
    return;
  }
  // Interval [t_k, t_k+1] holding t (the last one for t at or past the last time: the limit from
  // inside when the piece is still "inside").
  const auto it = std::upper_bound(s.times.begin(), s.times.end(), t);
  const std::size_t k1 = std::min(static_cast<std::size_t>(it - s.times.begin()), last);
  const auto a = static_cast<Eigen::Index>(k1 - 1), b = static_cast<Eigen::Index>(k1);
  const double h = s.times[k1] - s.times[k1 - 1];
  const double x = std::min((t - s.times[k1 - 1]) / h, 1.0);
  // Cubic Hermite basis on [0, 1]: p = h00 p0 + h h10 m0 + h01 p1 + h h11 m1.
  const double x2 = x * x, x3 = x2 * x;
  const double h00 = 2 * x3 - 3 * x2 + 1, h10 = x3 - 2 * x2 + x, h01 = -2 * x3 + 3 * x2, h11 = x3 - x2;
  for (Eigen::Index i = 0; i < n; ++i) {
    q[i] = h00 * s.q(a, i) + h * h10 * s.qdot(a, i) + h01 * s.q(b, i) + h * h11 * s.qdot(b, i);
    qdot[i] = h00 * s.qdot(a, i) + h * h10 * s.qddot(a, i) + h01 * s.qdot(b, i) + h * h11 * s.qddot(b, i);
    qddot[i] = (1 - x) * s.qddot(a, i) + x * s.qddot(b, i);
  }
}

std::vector<double> trajectory_breakpoints(const TrajectorySpec& s, double duration) {
  const double end = s.times.back();
  if (end > 0 && end < duration) return {end};
  return {};
}

}  // namespace mrac
