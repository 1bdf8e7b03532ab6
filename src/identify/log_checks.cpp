#include "identify/log_checks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "common/error.h"

namespace mrac::identify {

namespace {

// A step this many times the median is a gap: logger jitter moves a stamp by less than a step,
// so it makes steps of at most 2x; 3x means at least two samples are missing.
constexpr double kGapFactor = 3;
// A gap of this many median steps is a dropped connection or a pause, not jitter.
constexpr double kLongGapSteps = 25;
// Time stamps in milliseconds: an arm is logged at 2 Hz or faster (slower cannot resolve its
// dynamics), so a median step of 0.5 "s" over more than 1000 rows (over 8 minutes at under
// 2 Hz) is implausible in seconds, while 1000 rows at 1 ms is an ordinary 1 s log.
constexpr double kMillisecondStep = 0.5;
constexpr Eigen::Index kMillisecondRows = 1000;
// Any stale row the values' resolution does not explain is reported: with noise on every joint,
// or a joint moving by more than its resolution, an exact repeat of all joints does not happen
// by chance.
constexpr std::size_t kStaleRowsReported = 1;
// Fewer distinct values are no evidence of a lattice (any two values are on one).
constexpr std::size_t kMinLevels = 8;
// A value is on the lattice when within 1e-6 of its magnitude (values printed with 7 or more
// significant digits) ...
constexpr double kLatticeRelative = 1e-6;
// ... and within 5 % of a step, so that values that are not quantized pass with probability
// 10 % each, far below kLatticeShare.
constexpr double kLatticeStepShare = 0.05;
// "Most values": a few glitches or outliers must not hide the lattice.
constexpr double kLatticeShare = 0.95;
// A step below 1e-12 of the values' magnitude cannot be told from the rounding of doubles.
constexpr double kFinestQuantum = 1e-12;
// A stale run is explained when no joint moved more than one quantum per step plus one: the
// values' rounding; half a quantum more absorbs the printing error of values a whole number of
// quanta apart.
constexpr double kStaleSlackQuanta = 1.5;
// A quantum is reported when it is at least 0.35 sigma of the noise between samples: below,
// quantization noise (step / sqrt(12)) is under 10 % of the noise and adds under 1 % to its
// variance.
constexpr double kQuantumReported = 0.35;
// Velocity lag search range [samples] (filters and drive delays of real arms are shorter).
constexpr int kMaxLagSamples = 20;
// A lag under half a sample is within the timing resolution of the log itself.
constexpr double kLagReported = 0.5;
// Below this peak correlation the logged velocity does not follow dq/dt (a joint at rest, or a
// wrong column) and its lag is not measured.
constexpr double kMinCorrelation = 0.5;

struct Columns {
  const std::string& file;
  const std::string& t;
  const std::vector<std::string>& q;
  const std::vector<std::string>& qdot;
  const std::vector<std::size_t>* lines;  // the file line of each row, or nullptr
};

std::string num(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3g", value);
  return buffer;
}

std::string count_of(std::size_t n, const std::string& noun) {
  return std::to_string(n) + " " + noun + (n == 1 ? "" : "s");
}

std::string joint_column(const std::string& name, const char* symbol, std::size_t j) {
  return "column \"" + name + "\" (" + symbol + std::to_string(j + 1) + ")";
}

double mad(const std::vector<double>& v) {
  const double m = median(v);
  std::vector<double> dev;
  dev.reserve(v.size());
  for (double x : v) dev.push_back(std::abs(x - m));
  return median(dev);
}

void check_sizes(const Columns& c, const Eigen::VectorXd& t, const Eigen::MatrixXd& q, const Eigen::MatrixXd& qdot) {
  if (q.rows() != t.size() || q.cols() != static_cast<Eigen::Index>(c.q.size()))
    fail(c.file, "diagnostics: q is " + std::to_string(q.rows()) + " x " + std::to_string(q.cols()) + " for " +
                     std::to_string(t.size()) + " time stamps and " + std::to_string(c.q.size()) + " q columns");
  if (qdot.size() != 0 && (qdot.rows() != q.rows() || qdot.cols() != q.cols() || c.qdot.size() != c.q.size()))
    fail(c.file, "diagnostics: qdot (" + std::to_string(qdot.rows()) + " x " + std::to_string(qdot.cols()) + ", " +
                     std::to_string(c.qdot.size()) + " columns) does not match q");
}

// ", each with its lines: \"lines\": [a, b] and [c, d]" for a split before row i, when the file's
// lines are known.
std::string split_at(const Columns& c, Eigen::Index i) {
  if (!c.lines || c.lines->size() <= static_cast<std::size_t>(i)) return "";
  const auto& l = *c.lines;
  const auto k = static_cast<std::size_t>(i);
  return ", each with its file lines: \"lines\": [" + std::to_string(l.front()) + ", " + std::to_string(l[k - 1]) + "] and [" +
         std::to_string(l[k]) + ", " + std::to_string(l.back()) + "]";
}

void check_gaps(const Columns& c, const Eigen::VectorXd& t, LogDiagnostics& d) {
  Eigen::Index longest = 1;
  for (Eigen::Index i = 1; i < t.size(); ++i) {
    const double step = t[i] - t[i - 1];
    if (step > kGapFactor * d.median_dt) ++d.gaps;
    if (step >= t[longest] - t[longest - 1]) longest = i;
  }
  if (d.gaps == 0) return;
  d.findings.push_back(c.file + ": column \"" + c.t + "\": " + count_of(d.gaps, "gap") +
                       " in the time stamps (steps above " + num(kGapFactor) + " x the median step " +
                       num(d.median_dt) + " s), the longest " + num(d.max_dt) + " s after t = " +
                       num(t[longest - 1]) + " s: preprocess.resample_dt interpolates linearly across them, so "
                       "the samples inside a gap are made up; cut the log where the arm moved during a gap");
  // A gap of many samples is not a logger's hiccup: a dropped connection, a pause. Said apart,
  // with the remedy the loader has: split the file there (identify.log takes a list of logs).
  if (d.max_dt > kLongGapSteps * d.median_dt)
    d.findings.push_back(c.file + ": column \"" + c.t + "\": a gap of " + num(d.max_dt) + " s after t = " +
                         num(t[longest - 1]) + " s, about " + std::to_string(std::lround(d.max_dt / d.median_dt) - 1) +
                         " samples missing: a straight line across it is not the arm's motion; unless the arm was "
                         "at rest, fit the parts as two logs (identify.log takes a list)" + split_at(c, longest));
}

void check_time(const Columns& c, const Eigen::VectorXd& t, LogDiagnostics& d) {
  if (t.size() < 2) return;
  std::vector<double> steps;
  for (Eigen::Index i = 1; i < t.size(); ++i) steps.push_back(t[i] - t[i - 1]);
  d.median_dt = median(steps);
  d.max_dt = *std::max_element(steps.begin(), steps.end());
  d.dt_jitter = d.median_dt > 0 ? mad(steps) / d.median_dt : 0;
  check_gaps(c, t, d);
  // Refused, not warned: every rate, derivative and cutoff would be off by the same factor, and a
  // resampling at resample_dt of a span in ns would need a grid of 1e12 samples.
  if (d.median_dt >= kMillisecondStep && t.size() > kMillisecondRows)
    fail(c.file + ": column \"" + c.t + "\"",
         "the median time step is " + num(d.median_dt) + " s over " + std::to_string(t.size()) +
             " rows, which is implausible in seconds (an arm is logged at 2 Hz or faster, so steps of " +
             num(kMillisecondStep) + " s or more over more than " + std::to_string(kMillisecondRows) +
             " rows cannot be seconds): the column is in milliseconds, microseconds or nanoseconds (ROS); give the "
             "log's t_scale, the seconds per unit: 0.001, 1e-6 or 1e-9");
}

std::string q_column_list(const std::vector<std::string>& q) {
  if (q.size() == 1) return "column \"" + q.front() + "\"";
  return "every q column (\"" + q.front() + "\" to \"" + q.back() + "\")";
}

// A run of repeats after row a, ended by row b, is explained by the values' resolution (a slow
// joint printed or counted coarsely, or the arm at rest) when no joint moved from a to b by more
// than one quantum per step plus one of rounding (kStaleSlackQuanta).
bool explained_by_resolution(const Eigen::MatrixXd& q, Eigen::Index a, Eigen::Index b, const std::vector<double>& quantum) {
  if (b >= q.rows()) return true;  // a run at the end: no evidence either way
  for (Eigen::Index j = 0; j < q.cols(); ++j)
    if (std::abs(q(b, j) - q(a, j)) > (static_cast<double>(b - a) + kStaleSlackQuanta) * quantum[static_cast<std::size_t>(j)])
      return false;
  return true;
}

// Counts every stale row; reports those the resolution does not explain.
void check_stale(const Columns& c, const Eigen::VectorXd& t, const Eigen::MatrixXd& q, LogDiagnostics& d) {
  if (q.cols() == 0) return;
  std::size_t unexplained = 0, longest = 0;
  for (Eigen::Index a = 0; a < q.rows();) {
    Eigen::Index b = a + 1;
    while (b < q.rows() && t[b] > t[b - 1] && (q.row(b).array() == q.row(a).array()).all()) ++b;
    const auto run = static_cast<std::size_t>(b - a - 1);
    d.stale_rows += run;
    if (run > 0 && !explained_by_resolution(q, a, b, d.q_quantum)) {
      unexplained += run;
      longest = std::max(longest, run);
    }
    a = b;
  }
  if (unexplained < kStaleRowsReported) return;
  const auto percent = [&](std::size_t rows) { return num(100.0 * static_cast<double>(rows) / static_cast<double>(q.rows())); };
  const std::string moving = unexplained == d.stale_rows ? "" : ", " + std::to_string(unexplained) + " of them (" +
                                                                 percent(unexplained) + " %) while the arm moved";
  d.findings.push_back(c.file + ": " + std::to_string(d.stale_rows) + " rows (" + percent(d.stale_rows) +
                       " %) repeat the previous row's values in " + q_column_list(c.q) + " under a new time stamp" +
                       moving + ", the longest run " + count_of(longest, "row") +
                       " (stale samples: the logger ran faster than the drives reported): set "
                       "preprocess.drop_stale: true to drop them before resampling (with preprocess.resample_dt); "
                       "kept, they make dq/dt drop to zero and jump at each one");
}

// Noise sigma between samples, from the third differences (a smooth motion barely shows in
// them; white noise has variance 20 sigma^2 there), robustly (MAD).
double sample_noise(const Eigen::VectorXd& x) {
  std::vector<double> d3;
  for (Eigen::Index i = 3; i < x.size(); ++i) d3.push_back(x[i] - 3 * x[i - 1] + 3 * x[i - 2] - x[i - 3]);
  return 1.4826 * mad(d3) / std::sqrt(20.0);
}

void check_quantum(const Columns& c, const Eigen::MatrixXd& q, LogDiagnostics& d) {
  for (Eigen::Index j = 0; j < q.cols(); ++j) {
    const double step = value_quantum(q.col(j));
    d.q_quantum.push_back(step);
    if (step == 0) continue;
    const double noise = sample_noise(q.col(j));
    if (step < kQuantumReported * noise) continue;
    const auto k = static_cast<std::size_t>(j);
    d.findings.push_back(c.file + ": " + joint_column(c.q[k], "q", k) + " is quantized to " + num(step) +
                         " rad (encoder counts or printed digits, not small against the noise between samples, " +
                         num(noise) + " rad): differentiating it twice amplifies the steps; the "
                         "low-pass filter's cutoff (preprocess.filter.cutoff) must be low enough to smooth them");
  }
}

void check_lag(const Columns& c, const Eigen::VectorXd& t, const Eigen::MatrixXd& q, const Eigen::MatrixXd& qdot,
               LogDiagnostics& d) {
  for (Eigen::Index j = 0; j < q.cols(); ++j) {
    const double lag = velocity_lag_samples(t, q.col(j), qdot.col(j), kMaxLagSamples);
    d.qdot_lag.push_back(std::isnan(lag) ? 0 : lag * d.median_dt);
    if (std::isnan(lag) || std::abs(lag) <= kLagReported) continue;
    const auto k = static_cast<std::size_t>(j);
    d.findings.push_back(c.file + ": " + joint_column(c.qdot[k], "qdot", k) + (lag > 0 ? " lags" : " leads") +
                         " the derivative of column \"" + c.q[k] + "\" by " + num(std::abs(lag)) +
                         (num(std::abs(lag)) == "1" ? " sample (" : " samples (") +
                         num(std::abs(lag) * d.median_dt) + " s; a filter or a delay in the drive): identify "
                         "without the logged velocity, i.e. remove the qdot mapping (log.columns.qdot) so that "
                         "the toolkit differentiates q");
  }
}

// Pearson correlation of v[i] with dx[i - lag] over the samples both have.
double correlation_at(const Eigen::VectorXd& v, const Eigen::VectorXd& dx, int lag) {
  const Eigen::Index m = v.size(), start = std::max<Eigen::Index>(0, lag);
  const Eigen::Index length = m - std::abs(lag);
  const Eigen::ArrayXd a = v.segment(start, length).array() - v.segment(start, length).mean();
  const Eigen::ArrayXd b = dx.segment(start - lag, length).array() - dx.segment(start - lag, length).mean();
  const double norm = std::sqrt((a * a).sum() * (b * b).sum());
  return norm > 0 ? (a * b).sum() / norm : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

std::string millisecond_hint(const LogDiagnostics& d) {
  if (!(d.median_dt >= kMillisecondStep)) return "";
  return " (its median time step is " + num(d.median_dt) +
         " s: are the times in milliseconds? the toolkit reads t in seconds; the log's t_scale converts them)";
}

std::vector<std::size_t> non_stale_rows(const Eigen::MatrixXd& q) {
  std::vector<std::size_t> keep;
  for (Eigen::Index i = 0; i < q.rows(); ++i)
    if (i == 0 || q.cols() == 0 || (q.row(i).array() != q.row(i - 1).array()).any())
      keep.push_back(static_cast<std::size_t>(i));
  return keep;
}

double value_quantum(const Eigen::VectorXd& x) {
  std::vector<double> u(x.data(), x.data() + x.size());
  std::sort(u.begin(), u.end());
  u.erase(std::unique(u.begin(), u.end()), u.end());
  if (u.size() < kMinLevels) return 0;
  double smallest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < u.size(); ++i) smallest = std::min(smallest, u[i] - u[i - 1]);
  const double magnitude = std::max(std::abs(u.front()), std::abs(u.back()));
  if (smallest < kFinestQuantum * magnitude) return 0;
  // The smallest difference carries the rounding of two values; the median of the one-step
  // differences, then a least-squares fit over all levels, carry far less.
  std::vector<double> one_step;
  for (std::size_t i = 1; i < u.size(); ++i)
    if (u[i] - u[i - 1] < 1.5 * smallest) one_step.push_back(u[i] - u[i - 1]);
  double step = median(one_step), skr = 0, skk = 0;
  for (double level : u) {
    const double k = std::round((level - u.front()) / step);
    skr += k * (level - u.front());
    skk += k * k;
  }
  step = skr / skk;
  Eigen::Index on_lattice = 0;
  for (double value : x) {
    const double r = value - u.front();
    const double tol = std::min(kLatticeRelative * (std::abs(value) + std::abs(u.front())), kLatticeStepShare * step);
    if (std::abs(r - std::round(r / step) * step) <= tol) ++on_lattice;
  }
  return static_cast<double>(on_lattice) >= kLatticeShare * static_cast<double>(x.size()) ? step : 0;
}

double velocity_lag_samples(const Eigen::VectorXd& t, const Eigen::VectorXd& x, const Eigen::VectorXd& v, int max_lag) {
  const double none = std::numeric_limits<double>::quiet_NaN();
  const Eigen::Index m = x.size() - 2;  // interior samples, where the central difference is centred
  max_lag = static_cast<int>(std::min<Eigen::Index>(max_lag, (m - 1) / 4));
  if (max_lag < 1) return none;
  Eigen::VectorXd dx(m);
  for (Eigen::Index i = 1; i <= m; ++i) dx[i - 1] = (x[i + 1] - x[i - 1]) / (t[i + 1] - t[i - 1]);
  const Eigen::VectorXd vi = v.segment(1, m);
  std::vector<double> c;
  for (int lag = -max_lag; lag <= max_lag; ++lag) c.push_back(correlation_at(vi, dx, lag));
  std::size_t peak = 0;
  for (std::size_t k = 1; k < c.size(); ++k)
    if (!std::isnan(c[k]) && (std::isnan(c[peak]) || c[k] > c[peak])) peak = k;
  if (!(c[peak] >= kMinCorrelation)) return none;
  double offset = 0;
  if (peak > 0 && peak + 1 < c.size()) {
    const double curvature = c[peak - 1] - 2 * c[peak] + c[peak + 1];
    if (curvature < 0) offset = 0.5 * (c[peak - 1] - c[peak + 1]) / curvature;
  }
  return static_cast<double>(peak) - max_lag + offset;
}

namespace {
// No arm joint travels 20 rad (3.2 turns) or 20 m in one log unless it turns continuously; a
// joint logged in degrees travels 57 times its radians, in encoder counts thousands.
constexpr double kMaxJointSpan = 20;  // [rad] or [m]
// A step of more than pi between samples while the median step is a hundredth of it: an angle
// wrapped to +-pi (the joint would have turned half a revolution within one sample).
constexpr double kWrapStep = std::numbers::pi;
constexpr double kWrapMedianShare = 0.01;
// A glitch: a sample farther from the median of the kSpikeWindow samples around it than
// kSpikeFactor times the local step, the median of the kScaleWindow - 1 steps between the
// samples around it (or the column's resolution, the kResolutionQuantile quantile of its nonzero
// steps, when larger), while the samples either side of it agree. Local, so that a
// glitch of 2 rad in a motion that moves 0.04 rad a sample is one, and a fast motion amid long
// rests is not (a whole-log scale missed the first and flagged the second); a median, so that
// the glitch's own two to four steps do not raise it. For noise alone the median step is 0.95
// std: the threshold is 9.5 std, which a Gaussian sample never reaches; an encoder's flicker of
// one count is a tenth of it. A step that persists (a wrap, a Coulomb reversal) is no glitch:
// the median of five follows it. Up to two glitches in a row are found.
constexpr Eigen::Index kSpikeWindow = 5;
constexpr Eigen::Index kScaleWindow = 11;
constexpr double kSpikeFactor = 10;
constexpr double kResolutionQuantile = 0.1;
constexpr Eigen::Index kGlitchesInARow = 2;
constexpr int kDespikePasses = 3;  // despike()'s, at most
// A torque column's glitches are said when their squares (about their neighbours' median) are
// this share of the column's about its mean, or more. The real arm's logs 12 and 13 hold
// one-sample spikes of the actuators' torque estimate, 2-13 % of their columns' squares, which
// the shipped fit's 5 Hz filter makes harmless (despiking them moves the validation errors by
// 0.1-0.2 points, either way: docs/identification.md); a logger's 1e6 N m is 100 %.
constexpr double kTorqueGlitchShare = 0.2;
}  // namespace

std::vector<Eigen::Index> spikes(const Eigen::VectorXd& x, Eigen::VectorXd* medians) {
  const Eigen::Index N = x.size();
  std::vector<Eigen::Index> out;
  if (N < kScaleWindow) return out;
  std::vector<double> steps(static_cast<std::size_t>(N - 1)), positive;
  for (Eigen::Index i = 1; i < N; ++i) {
    steps[static_cast<std::size_t>(i - 1)] = std::abs(x[i] - x[i - 1]);
    if (steps[static_cast<std::size_t>(i - 1)] > 0) positive.push_back(steps[static_cast<std::size_t>(i - 1)]);
  }
  // The column's resolution: a low quantile of its nonzero steps (an encoder's count, a printed
  // digit), which a glitch's own steps do not move.
  double resolution = 0;
  if (!positive.empty()) {
    const auto at = positive.begin() + static_cast<std::ptrdiff_t>(kResolutionQuantile * static_cast<double>(positive.size() - 1));
    std::nth_element(positive.begin(), at, positive.end());
    resolution = *at;
  }
  // Per sample: its distance r to the median of the 5 around it, and the threshold from the
  // median of the 10 steps between the 11 around it (windows shifted inward at the ends).
  std::vector<double> r(static_cast<std::size_t>(N)), threshold(static_cast<std::size_t>(N)), m(static_cast<std::size_t>(N));
  double window[kScaleWindow];
  for (Eigen::Index i = 0; i < N; ++i) {
    const Eigen::Index a = std::clamp<Eigen::Index>(i - kSpikeWindow / 2, 0, N - kSpikeWindow);
    for (Eigen::Index k = 0; k < kSpikeWindow; ++k) window[k] = x[a + k];
    std::nth_element(window, window + kSpikeWindow / 2, window + kSpikeWindow);
    const auto u = static_cast<std::size_t>(i);
    m[u] = window[kSpikeWindow / 2];
    r[u] = x[i] - m[u];
    threshold[u] = kSpikeFactor * resolution;
    if (!(std::abs(r[u]) > threshold[u])) continue;  // below the floor: the local step need not be found
    const Eigen::Index d = std::clamp<Eigen::Index>(i - kScaleWindow / 2, 0, (N - 1) - (kScaleWindow - 1));
    for (Eigen::Index k = 0; k + 1 < kScaleWindow; ++k) window[k] = steps[static_cast<std::size_t>(d + k)];
    std::nth_element(window, window + kScaleWindow / 2, window + kScaleWindow - 1);
    threshold[u] = kSpikeFactor * std::max(window[kScaleWindow / 2], resolution);
  }
  const auto off = [&](Eigen::Index i) { return std::abs(r[static_cast<std::size_t>(i)]) > threshold[static_cast<std::size_t>(i)]; };
  const auto sign = [&](Eigen::Index i) { return r[static_cast<std::size_t>(i)] > 0; };
  for (Eigen::Index i = 0; i < N; ++i) {
    if (!off(i)) continue;
    Eigen::Index end = i + 1;  // the run [i, end): one sample, or two off to the same side
    if (end < N && off(end) && sign(end) == sign(i)) ++end;
    if (end < N && off(end) && sign(end) == sign(i)) {  // three or more: a plateau, not a glitch
      while (end < N && off(end) && sign(end) == sign(i)) ++end;
      i = end - 1;
      continue;
    }
    // A glitch leaves the signal where it was: the samples either side of the run (two on one
    // side at an end) agree to half the smallest distance, and each of the run is off both the
    // same way. Chatter (+4, -4 N m in turn, a real controller's) is not one.
    const Eigen::Index before = i - 1, after = end;
    const Eigen::Index p = before >= 0 ? before : after + 1, q = after < N ? after : before - 1;
    bool glitch = p >= 0 && p < N && q >= 0 && q < N;
    double smallest = std::numeric_limits<double>::infinity();
    for (Eigen::Index k = i; k < end && glitch; ++k) {
      smallest = std::min(smallest, std::abs(r[static_cast<std::size_t>(k)]));
      for (Eigen::Index side : {p, q}) {
        const double away = x[k] - x[side];
        glitch = glitch && (away > 0) == sign(k) && std::abs(away) > threshold[static_cast<std::size_t>(k)];
      }
    }
    if (glitch && std::abs(x[p] - x[q]) <= 0.5 * smallest)
      for (Eigen::Index k = i; k < end; ++k) {
        out.push_back(k);
        if (medians) (*medians)[k] = m[static_cast<std::size_t>(k)];
      }
    i = end - 1;
  }
  return out;
}

std::size_t despike(Eigen::Ref<Eigen::VectorXd> x, Eigen::Index& first, double& first_value, double& replaced_by) {
  // Passes until none is found (at most kDespikePasses): a glitch hid a smaller one beside it by
  // the local step it raised.
  std::size_t count = 0;
  Eigen::VectorXd medians = Eigen::VectorXd::Zero(x.size());
  for (int pass = 0; pass < kDespikePasses; ++pass) {
    const Eigen::VectorXd before = x;
    const auto found = spikes(before, &medians);
    if (found.empty()) break;
    for (Eigen::Index i : found) x[i] = medians[i];
    if (count == 0) first = found.front(), first_value = before[first], replaced_by = medians[first];
    count += found.size();
  }
  return count;
}

namespace {

// "column \"tau1\": 1 sample far off its neighbours (at line 2001: 1e+06 where their median is
// 0.12 N m)".
std::string spike_text(const std::string& column, std::size_t count, std::size_t line, double value, double median,
                       const char* unit) {
  return column + ": " + count_of(count, "sample") + " far off " + (count == 1 ? "its" : "their") + " neighbours (" +
         std::string(count == 1 ? "" : "the first ") + "at line " + std::to_string(line) + ": " + num(value) +
         " where their median is " + num(median) + " " + unit + ")";
}

}  // namespace

void check_units(const std::string& file, const std::vector<std::string>& q_columns,
                 const std::vector<std::string>& tau_columns, const Eigen::MatrixXd& q, const Eigen::MatrixXd& tau,
                 const std::vector<std::size_t>& lines, LogDiagnostics& d, const std::vector<std::string>& qdot_columns,
                 const Eigen::MatrixXd& qdot, bool despiked) {
  const Eigen::Index N = q.rows();
  if (N < 2) return;
  // Glitches first: a q glitch of 100 rad is not a joint in degrees.
  const auto glitches = [&](const Eigen::VectorXd& x, const std::string& name, const char* unit, bool differentiated) {
    Eigen::VectorXd medians = Eigen::VectorXd::Zero(x.size());
    const auto found = spikes(x, &medians);
    if (found.empty()) return found;
    // Their weight in a least-squares fit: their distance to their neighbours' median, squared,
    // against the column's squares about its mean.
    double off = 0;
    for (Eigen::Index i : found) off += (x[i] - medians[i]) * (x[i] - medians[i]);
    const double total = (x.array() - x.mean()).square().sum(), share = total > 0 ? off / total : 1.0;
    // A torque enters the fit as it is (filtered, mostly): glitches that weigh less than this
    // there are left unsaid. q and qdot are differentiated: every glitch counts.
    if (!differentiated && share < kTorqueGlitchShare) return found;
    d.findings.push_back(spike_text(file + ": column \"" + name + "\"", found.size(),
                                    lines[static_cast<std::size_t>(found.front())], x[found.front()],
                                    medians[found.front()], unit) +
                         ", " + num(100 * share) +
                         " % of the column's squares about its mean" +
                         (despiked ? std::string(", left after preprocess.despike's passes: a run of glitches, or a fault "
                                                 "that lasts; cut it out (log.lines)")
                                   : std::string(": a logging glitch? A least-squares fit squares it (and differentiates q "
                                                 "and qdot); preprocess.despike replaces such samples by their neighbours' "
                                                 "median")));
    return found;
  };
  for (Eigen::Index j = 0; j < tau.cols(); ++j) glitches(tau.col(j), tau_columns[static_cast<std::size_t>(j)], "N m", false);
  for (Eigen::Index j = 0; j < qdot.cols(); ++j) glitches(qdot.col(j), qdot_columns[static_cast<std::size_t>(j)], "rad/s", true);
  std::vector<char> glitch(static_cast<std::size_t>(N));
  for (Eigen::Index j = 0; j < q.cols(); ++j) {
    const std::string column = file + ": column \"" + q_columns[static_cast<std::size_t>(j)] + "\"";
    std::fill(glitch.begin(), glitch.end(), 0);
    for (Eigen::Index i : glitches(q.col(j), q_columns[static_cast<std::size_t>(j)], "rad", true)) glitch[static_cast<std::size_t>(i)] = 1;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (Eigen::Index i = 0; i < N; ++i)
      if (!glitch[static_cast<std::size_t>(i)]) lo = std::min(lo, q(i, j)), hi = std::max(hi, q(i, j));
    if (hi - lo > kMaxJointSpan) {  // first: degrees wrapped to +-180 jump by 360, not by 2 pi
      d.findings.push_back(column + ": q spans " + num(lo) + " to " + num(hi) + " (" + num(hi - lo) +
                           ", in rad or m after q_scale): degrees or encoder counts? q_scale converts them (pi/180, or "
                           "2 pi / counts per turn); a joint that turns continuously may span this");
      continue;
    }
    std::vector<double> steps;
    std::size_t jumps = 0, first = 0;
    for (Eigen::Index i = 1; i < N; ++i) {
      if (glitch[static_cast<std::size_t>(i)] || glitch[static_cast<std::size_t>(i - 1)]) continue;  // a glitch's steps
      const double step = q(i, j) - q(i - 1, j);
      steps.push_back(std::abs(step));
      // A wrap jumps by 2 pi, give or take a sample's motion; a fast joint at a low rate jumps by
      // whatever it moved.
      const double off_turn = step - 2 * kWrapStep * std::round(step / (2 * kWrapStep));
      if (std::abs(step) > kWrapStep && std::abs(off_turn) < kWrapStep / 2 && !jumps++) first = static_cast<std::size_t>(i);
    }
    const double median_step = median(steps);
    if (jumps > 0 && median_step < kWrapMedianShare * kWrapStep)
      d.findings.push_back(column + ": " + count_of(jumps, "jump") + " of about 2 pi between samples (the first at line " +
                           std::to_string(lines[first]) + ", by " + num(q(static_cast<Eigen::Index>(first), j) -
                                                                          q(static_cast<Eigen::Index>(first) - 1, j)) +
                           ") while the median step is " + num(median_step) +
                           ": an angle wrapped to +-pi? unwrap it (add 2 pi at each jump) before identifying");
  }
  // A torque that never changes, or but for one or two rows (a glitch in an empty column: it
  // sets its own scale, so spikes() cannot see it).
  for (Eigen::Index j = 0; j < tau.cols(); ++j) {
    std::vector<double> sorted(tau.col(j).data(), tau.col(j).data() + N);
    std::sort(sorted.begin(), sorted.end());
    const double mode = sorted[static_cast<std::size_t>(N / 2)];  // the value of all but two rows, if one is
    Eigen::Index others = 0, first = -1;
    for (Eigen::Index i = 0; i < N; ++i)
      if (tau(i, j) != mode && others++ == 0) first = i;
    if (others > kGlitchesInARow) continue;
    std::string but;
    if (others > 0)
      but = " but " + std::to_string(others) + " (the first at line " + std::to_string(lines[static_cast<std::size_t>(first)]) +
            ": " + num(tau(first, j)) + ")";
    d.findings.push_back(file + ": column \"" + tau_columns[static_cast<std::size_t>(j)] + "\": the torque is " + num(mode) +
                         " N m in every row" + but + ": nothing was logged there? the fit cannot explain joint " +
                         std::to_string(j + 1) + "'s dynamics with it");
  }
}

LogDiagnostics diagnose_log(const std::string& file, const std::vector<std::string>& q_columns,
                            const std::vector<std::string>& qdot_columns, const Eigen::VectorXd& t,
                            const Eigen::MatrixXd& q, const Eigen::MatrixXd& qdot, const std::string& t_column,
                            const std::vector<std::size_t>* lines) {
  const Columns c{file, t_column, q_columns, qdot_columns, lines};
  check_sizes(c, t, q, qdot);
  LogDiagnostics d;
  check_time(c, t, d);
  check_quantum(c, q, d);  // before check_stale, which needs the quanta
  check_stale(c, t, q, d);
  if (qdot.size() != 0) check_lag(c, t, q, qdot, d);
  return d;
}

}  // namespace mrac::identify
