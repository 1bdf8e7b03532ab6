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

}  // namespace mrac
