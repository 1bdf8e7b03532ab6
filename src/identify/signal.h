// Signal pre-processing for identification: uniform resampling, a Butterworth low-pass designed
// from its closed-form poles (bilinear transform, second-order sections), zero-phase
// forward-backward filtering, and central-difference differentiation.
// All functions work on uniformly sampled sequences unless stated; no allocation surprises.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace mrac::identify {

// One biquad section: y = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2) x.
struct Biquad {
  double b0 = 1, b1 = 0, b2 = 0, a1 = 0, a2 = 0;
};

// Digital Butterworth low-pass of the given order (>= 1) and cutoff [Hz] at sampling rate
// fs [Hz] (0 < cutoff < fs / 2). Analog prototype poles s_k = exp(i pi (2k + N + 1) / (2N)),
// scaled by the pre-warped cutoff 2 fs tan(pi fc / fs), mapped by z = (1 + s/2fs) / (1 - s/2fs);
// all N zeros at z = -1; every section normalized to unit gain at DC.
std::vector<Biquad> butterworth_lowpass(int order, double cutoff, double fs);

// |H(e^{i 2 pi f / fs})| of a cascade, evaluated from its coefficients.
double cascade_magnitude(const std::vector<Biquad>& sections, double f, double fs);

// The closed-form magnitude of the bilinear-transformed Butterworth low-pass:
// 1 / sqrt(1 + (tan(pi f / fs) / tan(pi fc / fs))^(2N)).
double butterworth_magnitude(int order, double cutoff, double f, double fs);

// Zero-phase filtering: the cascade run forward, then backward. The signal is extended at both
// ends by its odd reflection (2 x[0] - x[k]), `pad` samples long (default 3 (2 S + 1) for S
// sections, at most size - 1), and each pass starts from the steady state for its first input,
// so that a constant or a ramp passes with little edge transient. The magnitude response is
// |H|^2, the phase zero.
Eigen::VectorXd filtfilt(const std::vector<Biquad>& sections, const Eigen::VectorXd& x, int pad = -1);

// The cascade run once, forward, from the steady state for x[0] (or from rest if !steady).
Eigen::VectorXd filter_forward(const std::vector<Biquad>& sections, const Eigen::VectorXd& x,
                               bool steady = true);

// Derivative of a uniformly sampled sequence with step h: central differences
// (x[i+1] - x[i-1]) / 2h inside, second-order one-sided differences at both ends.
Eigen::VectorXd central_difference(const Eigen::VectorXd& x, double h);

// Linear interpolation of (t, x) at the sorted times `grid` (t strictly increasing; grid
// within [t.front(), t.back()]).
Eigen::VectorXd interpolate_linear(const Eigen::VectorXd& t, const Eigen::VectorXd& x,
                                   const Eigen::VectorXd& grid);

}  // namespace mrac::identify
