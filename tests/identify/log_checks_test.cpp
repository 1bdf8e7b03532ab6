// Log diagnostics on synthetic logs with one known defect each, and a clean log that must pass
// without a finding. The motions are sums of two sines per joint (0.3 to 2.2 Hz, up to 1.3 rad),
// the kind of excitation identification runs use.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <random>

#include "common/error.h"
#include "config/design.h"
#include "identify/identify_spec.h"
#include "identify/log_checks.h"
#include "identify/log_data.h"
#include "identify/synthetic_log.h"
#include "io/csv.h"
#include "test_util.h"

namespace mrac::testing {
namespace {

using identify::diagnose_log;
using identify::LogDiagnostics;
const double pi = std::numbers::pi;

struct Log {
  Eigen::VectorXd t;
  Eigen::MatrixXd q, qdot;  // qdot: the exact velocity, delayed by `delay` [s]
};

struct Motion {
  int joints = 2, rows = 4000;
  double dt = 0.002, jitter = 0;  // stamps i dt + U(-jitter, jitter) dt
  double q_noise = 0;             // Gaussian [rad]
  double delay = 0;               // [s] of the logged velocity
  double qdot_noise = 0;          // Gaussian [rad/s] on the logged velocity
  unsigned seed = 1;
};

void joint_motion(int j, double t, double& q, double& qd) {
  const double a[2] = {0.8, 0.5}, f[2] = {0.3 + 0.11 * j, 1.1 + 0.19 * j}, phase[2] = {0.4 * j, 1.0 + j};
  q = qd = 0;
  for (int k = 0; k < 2; ++k) {
    const double w = 2 * pi * f[k];
    q += a[k] * std::sin(w * t + phase[k]);
    qd += a[k] * w * std::cos(w * t + phase[k]);
  }
}

Log make_log(const Motion& m) {
  std::mt19937 rng(m.seed);
  std::normal_distribution<double> gauss(0, 1);
  std::uniform_real_distribution<double> uniform(-1, 1);
  Log log{Eigen::VectorXd(m.rows), Eigen::MatrixXd(m.rows, m.joints), Eigen::MatrixXd(m.rows, m.joints)};
  for (int i = 0; i < m.rows; ++i) {
    log.t[i] = (i + m.jitter * uniform(rng)) * m.dt;
    for (int j = 0; j < m.joints; ++j) {
      double q, qd, unused;
      joint_motion(j, log.t[i], q, unused);
      joint_motion(j, log.t[i] - m.delay, unused, qd);
      log.q(i, j) = q + m.q_noise * gauss(rng);
      log.qdot(i, j) = qd + m.qdot_noise * gauss(rng);
    }
  }
  return log;
}

// The double a CSV reader gets from a value printed with the given format.
Eigen::MatrixXd printed(const Eigen::MatrixXd& x, const char* format) {
  Eigen::MatrixXd out(x.rows(), x.cols());
  char buffer[64];
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    std::snprintf(buffer, sizeof buffer, format, x.data()[i]);
    out.data()[i] = std::strtod(buffer, nullptr);
  }
  return out;
}

std::vector<std::string> names(const std::string& prefix, Eigen::Index n) {
  std::vector<std::string> out;
  for (Eigen::Index j = 0; j < n; ++j) out.push_back(prefix + std::to_string(j + 1));
  return out;
}

LogDiagnostics diagnose(const Log& log, bool with_qdot) {
  const Eigen::Index n = log.q.cols();
  return diagnose_log("arm.csv", names("pos", n), with_qdot ? names("vel", n) : std::vector<std::string>{}, log.t,
                      log.q, with_qdot ? log.qdot : Eigen::MatrixXd(), "time");
}

std::string all(const LogDiagnostics& d) {
  std::string s;
  for (const auto& f : d.findings) s += "\n  " + f;
  return s;
}

bool has(const LogDiagnostics& d, const std::string& fragment) {
  return std::any_of(d.findings.begin(), d.findings.end(),
                     [&](const std::string& f) { return f.find(fragment) != std::string::npos; });
}

Log rows_of(const Log& log, const std::vector<std::size_t>& rows) {
  Log out{Eigen::VectorXd(rows.size()), Eigen::MatrixXd(rows.size(), log.q.cols()),
          Eigen::MatrixXd(rows.size(), log.q.cols())};
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto r = static_cast<Eigen::Index>(rows[i]), k = static_cast<Eigen::Index>(i);
    out.t[k] = log.t[r];
    out.q.row(k) = log.q.row(r);
    out.qdot.row(k) = log.qdot.row(r);
  }
  return out;
}

// A good log of a 6-joint arm: +-10 % stamp jitter, 1e-4 rad noise printed to 1e-6 rad, the
// logged velocity on time with 1e-3 rad/s noise. No finding; the numbers are those of the
// construction. The stamp steps are dt (1 + u1 - u2), u uniform on +-0.1: triangular on
// +-0.2 dt, whose median absolute deviation is 0.2 (1 - 1/sqrt 2) = 0.0586 dt (band +-10 % for
// 5000 draws).
TEST(LogChecks, CleanLogHasNoFinding) {
  Motion m{.joints = 6, .rows = 5000, .jitter = 0.1, .q_noise = 1e-4, .qdot_noise = 1e-3};
  Log log = make_log(m);
  log.q = printed(log.q, "%.6f");
  const auto d = diagnose(log, true);
  EXPECT_TRUE(d.findings.empty()) << all(d);
  EXPECT_NEAR(d.median_dt, m.dt, 0.02 * m.dt);
  EXPECT_NEAR(d.dt_jitter, 0.0586, 0.006);
  EXPECT_EQ(d.gaps, 0u);
  EXPECT_EQ(d.stale_rows, 0u);
  ASSERT_EQ(d.q_quantum.size(), 6u);
  ASSERT_EQ(d.qdot_lag.size(), 6u);
  for (int j = 0; j < 6; ++j) {
    // The printed digits are found, but the noise hides them: no finding.
    EXPECT_NEAR(d.q_quantum[j], 1e-6, 1e-12) << "joint " << j;
    EXPECT_LT(std::abs(d.qdot_lag[j]), 0.2 * m.dt) << "joint " << j;
  }
  // At full precision the values are on no lattice.
  const auto full = diagnose(make_log(m), false);
  for (double step : full.q_quantum) EXPECT_EQ(step, 0);
  EXPECT_TRUE(full.qdot_lag.empty());
}

// Three gaps of 5, 10 and 4 steps in an even 2 ms log.
TEST(LogChecks, GapsAreCountedWithTheLongest) {
  const Log log = make_log({.rows = 3000});
  std::vector<std::size_t> keep;
  for (std::size_t i = 0; i < 3000; ++i)
    if (!(i > 500 && i < 505) && !(i > 1200 && i < 1210) && !(i > 2000 && i < 2004)) keep.push_back(i);
  const auto d = diagnose(rows_of(log, keep), false);
  EXPECT_EQ(d.gaps, 3u);
  EXPECT_NEAR(d.max_dt, 0.02, 1e-12);
  EXPECT_NEAR(d.median_dt, 0.002, 1e-12);
  EXPECT_NEAR(d.dt_jitter, 0, 1e-9);
  ASSERT_EQ(d.findings.size(), 1u) << all(d);
  EXPECT_TRUE(has(d, "arm.csv: column \"time\": 3 gaps in the time stamps")) << all(d);
  EXPECT_TRUE(has(d, "the longest 0.02 s after t = 2.4 s: preprocess.resample_dt interpolates")) << all(d);
  EXPECT_FALSE(has(d, "split the file")) << all(d);  // 10 steps: a hiccup, not a dropped connection
}

// A gap of 0.5 s (250 samples) is said apart from the hiccups, with the remedy: split the log.
TEST(LogChecks, ALongGapIsSaidApartWithTheSplitToMake) {
  const Log log = make_log({.rows = 3000});
  std::vector<std::size_t> keep;
  for (std::size_t i = 0; i < 3000; ++i)
    if (!(i > 1000 && i < 1250)) keep.push_back(i);
  const auto d = diagnose(rows_of(log, keep), false);
  ASSERT_EQ(d.findings.size(), 2u) << all(d);
  EXPECT_TRUE(has(d, "arm.csv: column \"time\": a gap of 0.5 s after t = 2 s, about 249 samples missing")) << all(d);
  EXPECT_TRUE(has(d, "fit the parts as two logs (identify.log takes a list)")) << all(d);
}

// Stamps in ms at 1 kHz are refused, with the scale to give (until stop 27 they were warned,
// and the fit went on with every rate off by 1000); the same log in seconds, and a short slow
// log, are not.
TEST(LogChecks, MillisecondStampsAreRefused) {
  Log log = make_log({.rows = 3000, .dt = 0.001, .q_noise = 1e-4});
  EXPECT_TRUE(diagnose(log, false).findings.empty()) << all(diagnose(log, false));
  log.t *= 1000;
  try {
    diagnose(log, false);
    ADD_FAILURE() << "stamps in ms accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    for (const char* part : {"column \"time\"", "the median time step is 1 s over 3000 rows", "implausible in seconds",
                             "t_scale", "0.001, 1e-6 or 1e-9"})
      EXPECT_NE(m.find(part), std::string::npos) << m << "\n  lacks: " << part;
  }
  const auto slow = diagnose(make_log({.rows = 500, .dt = 1, .q_noise = 1e-4}), false);
  EXPECT_TRUE(slow.findings.empty()) << all(slow);
}

// 5 % of the rows (chosen at random, some adjacent) repeat the previous row's q.
struct StaleLog {
  Log log;
  std::vector<std::size_t> fresh;  // the rows that are not stale
};

StaleLog make_stale_log(const Motion& m) {
  StaleLog s{make_log(m), {}};
  std::vector<std::size_t> rows(static_cast<std::size_t>(m.rows) - 1);
  for (std::size_t i = 0; i < rows.size(); ++i) rows[i] = i + 1;
  std::shuffle(rows.begin(), rows.end(), std::mt19937(7));
  std::vector<bool> stale(static_cast<std::size_t>(m.rows), false);
  for (std::size_t k = 0; k < static_cast<std::size_t>(m.rows) / 20; ++k) stale[rows[k]] = true;
  for (std::size_t i = 0; i < stale.size(); ++i) {
    if (stale[i]) s.log.q.row(static_cast<Eigen::Index>(i)) = s.log.q.row(static_cast<Eigen::Index>(i) - 1);
    else s.fresh.push_back(i);
  }
  return s;
}

TEST(LogChecks, StaleRowsAreCountedAndDropped) {
  const Motion m{.joints = 7, .rows = 2000, .q_noise = 1e-4};
  const StaleLog s = make_stale_log(m);
  const auto d = diagnose(s.log, false);
  EXPECT_EQ(d.stale_rows, 100u);
  ASSERT_EQ(d.findings.size(), 1u) << all(d);
  EXPECT_TRUE(has(d, "arm.csv: 100 rows (5 %) repeat the previous row's values in every q column (\"pos1\" to "
                     "\"pos7\") under a new time stamp")) << all(d);
  EXPECT_TRUE(has(d, "set preprocess.drop_stale: true")) << all(d);
  EXPECT_EQ(identify::non_stale_rows(s.log.q), s.fresh);
  // A log without stale rows keeps every row.
  const auto kept = identify::non_stale_rows(make_log(m).q);
  ASSERT_EQ(kept.size(), 2000u);
  for (std::size_t i = 0; i < kept.size(); ++i) EXPECT_EQ(kept[i], i);
}

// An encoder-quantized arm resting for its first 500 rows repeats its counts there: 499 stale
// rows, not reported. Every 20th row from 520 on repeated (124 rows, 4.1 %) is reported, and told
// apart from the rest.
TEST(LogChecks, RestIsNotStale) {
  const double count = 2 * pi / std::pow(2.0, 17);
  Log log = make_log({.rows = 3000});
  for (Eigen::Index i = 0; i < 499; ++i) log.q.row(i) = log.q.row(499);
  log.q = (log.q / count).array().round() * count;
  const auto rest = diagnose(log, false);
  EXPECT_EQ(rest.stale_rows, 499u);
  EXPECT_FALSE(has(rest, "repeat the previous row")) << all(rest);
  for (Eigen::Index i = 520; i < 3000; i += 20) log.q.row(i) = log.q.row(i - 1);
  const auto d = diagnose(log, false);
  EXPECT_EQ(d.stale_rows, 623u);
  EXPECT_TRUE(has(d, "623 rows (20.8 %) repeat the previous row's values in every q column (\"pos1\" to \"pos2\") "
                     "under a new time stamp, 124 of them (4.13 %) while the arm moved, the longest run 1 row"))
      << all(d);
}

void write_log(const std::string& path, const Log& log) {
  const Eigen::Index n = log.q.cols();
  std::vector<std::string> header{"time"};
  for (const char* prefix : {"pos", "vel", "tau"})
    for (const auto& name : names(prefix, n)) header.push_back(name);
  CsvWriter out(path, header);
  std::vector<double> row;
  for (Eigen::Index i = 0; i < log.t.size(); ++i) {
    row.assign(1, log.t[i]);
    for (const Eigen::MatrixXd* m : {&log.q, &log.qdot, &log.qdot}) {  // tau: any finite column
      for (Eigen::Index j = 0; j < n; ++j) row.push_back((*m)(i, j));
    }
    out.row(row.data(), row.size());
  }
  out.close();
}

identify::LogSpec spec_for(const std::string& file, Eigen::Index n, bool with_qdot) {
  identify::LogSpec spec;
  spec.file = file;
  spec.json_path = "identify.log";
  spec.t = "time";
  spec.q = names("pos", n);
  spec.tau = names("tau", n);
  if (with_qdot) spec.qdot = spec.qddot = names("vel", n);  // the same columns: only the rows matter here
  spec.sign = Eigen::VectorXd::Ones(n);
  spec.offset = Eigen::VectorXd::Zero(n);
  return spec;
}

// Through load_log: the diagnostics of the raw file are kept, drop_stale removes exactly the
// stale rows (velocities logged and no filter: no even grid needed, the rows are visible), and
// with resampling the dropped rows are bridged by interpolation: q then errs by the noise and
// (2h)^2/8 |q''| ~ 3e-5 rad instead of one step |q'| h ~ 1e-2 rad at the stale rows.
TEST(LogChecks, DropStaleInLoadLogRemovesExactlyThem) {
  const std::string dir = temp_dir("log_checks");
  const Motion m{.joints = 6, .rows = 2000, .q_noise = 1e-4};
  const StaleLog s = make_stale_log(m);
  write_log(dir + "/stale.csv", s.log);
  identify::PreprocessSpec pre;
  pre.drop_stale = true;
  const auto dropped = identify::load_log(spec_for(dir + "/stale.csv", 6, true), pre, 6, 10);
  EXPECT_EQ(dropped.diagnostics.stale_rows, 100u);
  EXPECT_EQ(dropped.raw_rows, 2000u);
  ASSERT_EQ(dropped.t.size(), 1900);
  for (std::size_t i = 0; i < s.fresh.size(); ++i)
    ASSERT_EQ(dropped.t[static_cast<Eigen::Index>(i)], s.log.t[static_cast<Eigen::Index>(s.fresh[i])]) << i;
  pre.drop_stale = false;
  EXPECT_EQ(identify::load_log(spec_for(dir + "/stale.csv", 6, true), pre, 6, 10).t.size(), 2000);

  pre.resample_dt = m.dt;
  const Eigen::MatrixXd truth = make_log({.joints = 6, .rows = 2000}).q;
  const auto error = [&](bool drop) {
    pre.drop_stale = drop;
    return (identify::load_log(spec_for(dir + "/stale.csv", 6, false), pre, 6, 10).q - truth).cwiseAbs().maxCoeff();
  };
  EXPECT_LT(error(true), 1e-3);
  EXPECT_GT(error(false), 3e-3);
  write_log(dir + "/clean.csv", make_log(m));
  EXPECT_EQ(identify::load_log(spec_for(dir + "/clean.csv", 6, false), pre, 6, 10).t.size(), 2000);
}

// q printed with 3 decimals: the quantum is 1e-3 (to the rounding of the parsed doubles), and
// both joints are reported, nothing else.
TEST(LogChecks, PrintedDigitsAreFound) {
  Log log = make_log({.q_noise = 1e-4});
  log.q = printed(log.q, "%.3f");
  const auto d = diagnose(log, false);
  ASSERT_EQ(d.q_quantum.size(), 2u);
  for (double step : d.q_quantum) EXPECT_NEAR(step, 1e-3, 1e-12);
  // Where both joints move by less than a digit per sample the printed rows repeat: counted as
  // stale, but not reported, since the resolution explains them.
  EXPECT_GT(d.stale_rows, 0u);
  ASSERT_EQ(d.findings.size(), 2u) << all(d);
  EXPECT_TRUE(has(d, "arm.csv: column \"pos2\" (q2) is quantized to 0.001 rad (encoder counts or printed digits"))
      << all(d);
  EXPECT_TRUE(has(d, "differentiating it twice amplifies the steps; the low-pass filter's cutoff")) << all(d);
}

// Encoder counts of 2 pi / 2^17 rad, joint 2 with a zero offset of 0.3 rad, printed with 10
// significant digits (relative error 5e-11): the quantum to 1e-6 relative.
TEST(LogChecks, EncoderCountsAreFound) {
  const double count = 2 * pi / std::pow(2.0, 17), zero[2] = {0, 0.3};
  Log log = make_log({});
  for (Eigen::Index j = 0; j < 2; ++j)
    for (Eigen::Index i = 0; i < log.q.rows(); ++i)
      log.q(i, j) = std::round((log.q(i, j) - zero[j]) / count) * count + zero[j];
  log.q = printed(log.q, "%.10g");
  const auto d = diagnose(log, true);
  for (double step : d.q_quantum) EXPECT_NEAR(step / count, 1, 1e-6);
  ASSERT_EQ(d.findings.size(), 2u) << all(d);
  EXPECT_TRUE(has(d, "column \"pos1\" (q1) is quantized to 4.79e-05 rad")) << all(d);
  // The velocity (on time) is still measured through the quantization.
  for (double lag : d.qdot_lag) EXPECT_LT(std::abs(lag), 0.2 * 0.002);
}

// Joint 1's logged velocity is 1, 1.5 or 2 samples late, joint 2's on time: measured within 0.2
// sample (the half sample needs the parabolic refinement).
TEST(LogChecks, LaggingVelocityIsMeasured) {
  for (double samples : {1.0, 1.5, 2.0}) {
    const double h = 0.002;
    Log log = make_log({.q_noise = 1e-4, .delay = samples * h});
    log.qdot.col(1) = make_log({}).qdot.col(1);
    const auto d = diagnose(log, true);
    ASSERT_EQ(d.qdot_lag.size(), 2u);
    EXPECT_NEAR(d.qdot_lag[0] / h, samples, 0.2);
    EXPECT_NEAR(d.qdot_lag[1] / h, 0, 0.2);
    ASSERT_EQ(d.findings.size(), 1u) << all(d);
    EXPECT_TRUE(has(d, "arm.csv: column \"vel1\" (qdot1) lags the derivative of column \"pos1\" by ")) << all(d);
    EXPECT_TRUE(has(d, "remove the qdot mapping (log.columns.qdot)")) << all(d);
  }
}

// A first-order low-pass y += a (v - y) delays slow signals by (1 - a) / a samples: 3 at a = 1/4.
TEST(LogChecks, FilteredVelocityLagsByItsDelay) {
  Log log = make_log({.q_noise = 1e-4});
  for (Eigen::Index i = 1; i < log.qdot.rows(); ++i)
    log.qdot.row(i) = log.qdot.row(i - 1) + 0.25 * (log.qdot.row(i) - log.qdot.row(i - 1));
  const auto d = diagnose(log, true);
  for (double lag : d.qdot_lag) EXPECT_NEAR(lag / 0.002, 3, 0.3);
  EXPECT_EQ(d.findings.size(), 2u) << all(d);
}

TEST(LogChecks, MismatchedSizesNameTheFile) {
  const Log log = make_log({});
  try {
    diagnose_log("arm.csv", names("pos", 3), {}, log.t, log.q, Eigen::MatrixXd());
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("arm.csv"), std::string::npos) << e.what();
  }
}

TEST(LogChecks, DropStaleOptionIsRead) {
  const std::string log =
      R"("log": {"file": "arm.csv", "columns": {"t": "time", "q": ["pos1", "pos2"], "tau": ["tau1", "tau2"]}})";
  const auto read = [&](const std::string& pre) {
    const SyntheticArm arm;
    const Design design = parse_design(synthetic_design(arm.theta, log + pre), "design.json", ".");
    return identify::read_identify_spec(design).preprocess;
  };
  EXPECT_FALSE(read("").drop_stale);
  EXPECT_TRUE(read(R"(, "preprocess": {"drop_stale": true, "resample_dt": 0.002})").drop_stale);
  try {
    read(R"(, "preprocess": {"drop_stale": 1})");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("design.json: identify.preprocess.drop_stale"), std::string::npos) << e.what();
  }
}

// Glitches: one sample, or two in a row, far off their neighbours are found, in a smooth motion
// (a glitch of 2 rad where the motion moves up to 0.02 rad a sample), in noise, in a column
// and at the first two samples; nothing is found in noise alone (1e5
// Gaussian samples: the threshold is 9.5 of their std), in an encoder's motion (a flicker of one
// count is a tenth of the threshold), at a step of 2 pi (the median of five follows it), in a
// fast motion amid long rests (the scale is local), or in chatter (+a, -a in turn: the samples
// either side do not agree); despike puts back the neighbours' median.
TEST(LogChecks, GlitchesAreFoundAndNothingElse) {
  using identify::spikes;
  using V = std::vector<Eigen::Index>;
  const Log log = make_log({.rows = 3000, .dt = 0.002, .q_noise = 1e-4});
  const Eigen::VectorXd q = log.q.col(0);
  EXPECT_TRUE(spikes(q).empty());
  const Eigen::VectorXd counts = (q / 3.8e-4).array().round() * 3.8e-4;
  EXPECT_TRUE(spikes(counts).empty());
  std::mt19937 rng(7);
  std::normal_distribution<double> gauss(0, 1);
  Eigen::VectorXd noise(100000);
  for (auto& x : noise) x = gauss(rng);
  EXPECT_TRUE(spikes(noise).empty());
  Eigen::VectorXd step = q;
  step.tail(1500).array() += 2 * pi;
  EXPECT_TRUE(spikes(step).empty());
  EXPECT_TRUE(spikes(Eigen::VectorXd::Constant(100, 0.3)).empty());
  // 4000 samples at rest with a count's flicker, a fast swing of 30 samples, 4000 at rest.
  Eigen::VectorXd rest(8030);
  for (Eigen::Index i = 0; i < rest.size(); ++i)
    rest[i] = 3.8e-4 * static_cast<double>(i % 7 == 0) +
              (i >= 4000 && i < 4030 ? 2 * std::sin(pi * static_cast<double>(i - 4000) / 30) : 0.0);
  EXPECT_TRUE(spikes(rest).empty());
  Eigen::VectorXd chatter = q;
  chatter[1000] += 1, chatter[1001] -= 1;
  EXPECT_TRUE(spikes(chatter).empty());

  Eigen::VectorXd glitched = q;
  glitched[1000] += 2;
  glitched[2000] = glitched[2001] = -50;
  glitched[0] = glitched[1] = 40;  // at the start: two of the first five
  EXPECT_EQ(spikes(glitched), (V{0, 1, 1000, 2000, 2001}));
  // A column otherwise constant gives no scale but the glitch's own: an encoder's flicker at rest
  // looks the same. (check_units says such a torque column: UnitsThatCannotBeSIAreSaid.)
  Eigen::VectorXd held = Eigen::VectorXd::Constant(500, 0.1);
  held[250] = 1.1;
  EXPECT_TRUE(spikes(held).empty());
  noise[500] += 30;
  EXPECT_EQ(spikes(noise), V{500});

  Eigen::Index first = -1;
  double value = 0, by = 0;
  EXPECT_EQ(identify::despike(glitched, first, value, by), 5u);
  EXPECT_EQ(first, 0);
  EXPECT_EQ(value, 40);
  // Each replaced by the median of its window as logged: within the motion's change over two
  // steps (plus the noise) of the true value.
  for (Eigen::Index i : {0, 1, 1000, 2000, 2001}) EXPECT_NEAR(glitched[i], q[i], 0.05) << i;
  EXPECT_NEAR(by, q[0], 0.05);
  EXPECT_TRUE(spikes(glitched).empty());
}

// A log's values in SI units: degrees taken as rad, angles wrapped to +-pi and a torque column
// that never changes are said; the same log in rad, unwrapped, with a torque, is not.
// Glitches are said before units, with their line; one in a logged velocity too.
TEST(LogChecks, UnitsThatCannotBeSIAreSaid) {
  const Log log = make_log({.rows = 3000, .dt = 0.002, .q_noise = 1e-4});
  const Eigen::Index N = log.q.rows();
  std::vector<std::size_t> lines(static_cast<std::size_t>(N));
  for (std::size_t i = 0; i < lines.size(); ++i) lines[i] = i + 2;
  Eigen::MatrixXd tau(N, 2);
  for (Eigen::Index i = 0; i < N; ++i) tau.row(i) << std::sin(0.01 * static_cast<double>(i)), 1 + 0.001 * static_cast<double>(i);
  const auto check = [&](const Eigen::MatrixXd& q, const Eigen::MatrixXd& torque) {
    LogDiagnostics d;
    check_units("arm.csv", names("pos", 2), names("tau", 2), q, torque, lines, d);
    return d;
  };
  const LogDiagnostics fine = check(log.q, tau);
  EXPECT_TRUE(fine.findings.empty()) << all(fine);

  // A glitch of 100 rad is said as one, with its line, not as a joint in degrees; one in a
  // torque column too.
  Eigen::MatrixXd glitch = log.q, glitch_tau = tau;
  glitch(1000, 0) = 100;
  glitch_tau(200, 1) = 1e6;
  const LogDiagnostics glitches = check(glitch, glitch_tau);
  EXPECT_TRUE(has(glitches, "arm.csv: column \"pos1\": 1 sample far off its neighbours (at line 1002: 100 where")) << all(glitches);
  EXPECT_TRUE(has(glitches, "arm.csv: column \"tau2\": 1 sample far off its neighbours (at line 202: 1e+06 where")) << all(glitches);
  EXPECT_TRUE(has(glitches, "preprocess.despike")) << all(glitches);
  EXPECT_FALSE(has(glitches, "q spans")) << all(glitches);
  EXPECT_EQ(glitches.findings.size(), 2u) << all(glitches);
  Eigen::MatrixXd qdot = log.qdot;
  qdot(700, 1) += 50;
  LogDiagnostics velocity;
  check_units("arm.csv", names("pos", 2), names("tau", 2), log.q, tau, lines, velocity, names("vel", 2), qdot);
  EXPECT_TRUE(has(velocity, "arm.csv: column \"vel2\": 1 sample far off its neighbours (at line 702:")) << all(velocity);
  EXPECT_EQ(velocity.findings.size(), 1u) << all(velocity);
  // A wrap elsewhere in a column with a glitch is still said.
  Eigen::MatrixXd both = log.q;
  for (Eigen::Index i = 0; i < N; ++i) both(i, 0) = std::remainder(6 * pi * static_cast<double>(i) / static_cast<double>(N), 2 * pi);
  both(100, 0) += 2;
  const LogDiagnostics glitch_and_wraps = check(both, tau);
  EXPECT_TRUE(has(glitch_and_wraps, "column \"pos1\": 1 sample far off")) << all(glitch_and_wraps);
  EXPECT_TRUE(has(glitch_and_wraps, "column \"pos1\": 3 jumps of about 2 pi")) << all(glitch_and_wraps);

  const LogDiagnostics degrees = check(log.q * (180 / pi), tau);
  EXPECT_TRUE(has(degrees, "arm.csv: column \"pos1\": q spans")) << all(degrees);
  EXPECT_TRUE(has(degrees, "degrees or encoder counts? q_scale converts them")) << all(degrees);

  // Joint 1 turning steadily through 3 revolutions, logged wrapped to [-pi, pi).
  Eigen::MatrixXd wrapped = log.q;
  for (Eigen::Index i = 0; i < N; ++i)
    wrapped(i, 0) = std::remainder(6 * pi * static_cast<double>(i) / static_cast<double>(N), 2 * pi);
  const LogDiagnostics wraps = check(wrapped, tau);
  EXPECT_TRUE(has(wraps, "arm.csv: column \"pos1\": 3 jumps of about 2 pi between samples (the first at line ")) << all(wraps);
  EXPECT_TRUE(has(wraps, "unwrap it")) << all(wraps);
  EXPECT_FALSE(has(wraps, "pos2")) << all(wraps);
  // The same in degrees, wrapped to +-180: units, not a wrap, are what to say.
  const LogDiagnostics wrapped_degrees = check(wrapped * (180 / pi), tau);
  EXPECT_TRUE(has(wrapped_degrees, "column \"pos1\": q spans")) << all(wrapped_degrees);
  EXPECT_FALSE(has(wrapped_degrees, "unwrap")) << all(wrapped_degrees);
  // A fast joint at a low rate jumps by what it moved (here 4 rad at a few samples), not by 2 pi.
  Eigen::MatrixXd fast = log.q;
  for (Eigen::Index i = 500; i < N; i += 500) fast.col(0).tail(N - i).array() += (i / 500) % 2 ? 4.0 : -4.0;
  const LogDiagnostics fast_joint = check(fast, tau);
  EXPECT_FALSE(has(fast_joint, "unwrap")) << all(fast_joint);

  Eigen::MatrixXd dead = tau;
  dead.col(1).setZero();
  Eigen::MatrixXd dead_glitch = dead;
  dead_glitch(300, 1) = 1e6;
  const LogDiagnostics empty_but_one = check(log.q, dead_glitch);
  EXPECT_TRUE(has(empty_but_one, "column \"tau2\": the torque is 0 N m in every row but 1 (the first at line 302: 1e+06)"))
      << all(empty_but_one);
  const LogDiagnostics no_torque = check(log.q, dead);
  ASSERT_EQ(no_torque.findings.size(), 1u) << all(no_torque);
  EXPECT_TRUE(has(no_torque, "arm.csv: column \"tau2\": the torque is 0 N m in every row")) << all(no_torque);
}

}  // namespace
}  // namespace mrac::testing
