#include "sim/reference_signal.h"

#include <algorithm>
#include <cmath>

namespace mrac {

double evaluate_signal(const SignalSpec& s, double t) {
  if (s.kind == SignalKind::step) return t >= s.time ? s.amplitude : 0.0;
  if (s.kind == SignalKind::steps) {
    double v = 0;
    for (std::size_t i = 0; i < s.times.size() && t >= s.times[i]; ++i) v = s.values[i];
    return v;
  }
  const double w = 2 * M_PI * s.frequency;
  if (s.kind == SignalKind::sine) return s.offset + s.amplitude * std::sin(w * t + s.phase);
  if (s.kind == SignalKind::square) return s.offset + (std::sin(w * t + s.phase) >= 0 ? s.amplitude : -s.amplitude);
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
