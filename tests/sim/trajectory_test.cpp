// A scenario that plays a desired trajectory (scenario.trajectory): tables of q, qdot, qddot
// sampled from closed-form motions, their interpolation against the closed form at the Hermite
// error bounds, computed torque following them, the default initial state, the hold after the
// end, and the design rules (effective design, relative file, refusals).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "common/error.h"
#include "config/design.h"
#include "io/csv.h"
#include "sim/reference_signal.h"
#include "sim/simulator.h"
#include "sim_test_util.h"

namespace mrac {
namespace {

using simtest::col;
using simtest::Json;
using simtest::paper_json;

// q(t) = c + a sin(w t + phi) for one joint; every derivative is bounded by a w^k.
struct Motion {
  double c, a, w, phi;
  double q(double t) const { return c + a * std::sin(w * t + phi); }
  double qdot(double t) const { return a * w * std::cos(w * t + phi); }
  double qddot(double t) const { return -a * w * w * std::sin(w * t + phi); }
  double max_derivative(int k) const { return std::abs(a) * std::pow(w, k); }  // sup |q^(k)|
};

// Interpolation error bounds (sup norm) of a table with step h of one motion:
// cubic Hermite of f with exact slopes: |f - p| <= h^4/384 sup|f''''| (sharp at mid-sample);
// linear: |f - p| <= h^2/8 sup|f''|.
struct InterpolationBounds {
  double q, qdot, qddot;
};
InterpolationBounds bounds_of(const Motion& m, double h) {
  return {std::pow(h, 4) / 384 * m.max_derivative(4), std::pow(h, 4) / 384 * m.max_derivative(5),
          h * h / 8 * m.max_derivative(4)};
}

// Computed torque with the true model makes every joint's error eps = q - q* (q* the closed form)
// obey eps'' + KD eps' + KP eps = KP d0 + KD d1 + d2 exactly, d0, d1, d2 the interpolation errors
// of q_d, q_d', q_d''. With KP = 400, KD = 40 the poles are a double -20: the impulse response of
// 1/(s+20)^2 is t e^{-20t} >= 0 with integral 1/400, that of s/(s+20)^2 is (1 - 20t) e^{-20t} with
// integral of its modulus 2/(20 e). With eps(0) = eps'(0) = 0 (the default initial state):
constexpr double kKP = 400, kKD = 40;
double tracking_bound(const InterpolationBounds& b) { return (kKP * b.q + kKD * b.qdot + b.qddot) / kKP; }
double velocity_bound(const InterpolationBounds& b) {
  return 2 / (20 * std::exp(1.0)) * (kKP * b.q + kKD * b.qdot + b.qddot);
}

// dopri5 at rtol 1e-9, atol 1e-11: the closed loops are exponentially stable (poles -20), so the
// global error on q, qdot stays a small multiple of the local tolerance, as in simulator_test:
// 10 x rtol on O(1) values. Kinks of q_d'' at every sample shrink the steps, they do not add error
// beyond the tolerance the step control keeps.
constexpr double kTightRtol = 1e-9, kTightAtol = 1e-11;
constexpr double kIntegrationTolerance = 10 * kTightRtol;

// Writes t, q<i>, qdot<i>, qddot<i> and an ignored tau<i> at t0 + k h, k = 0..N (t1 = t0 + N h).
// CsvWriter writes the shortest round-trip decimal: the file holds the doubles exactly.
void write_table(const std::string& path, const std::vector<Motion>& motions, double t0, double t1, double h,
                 const std::string& time_column = "t") {
  std::vector<std::string> header{time_column};
  const int n = static_cast<int>(motions.size());
  for (const char* name : {"q", "qdot", "qddot", "tau"})
    for (int i = 1; i <= n; ++i) header.push_back(col(name, i));
  CsvWriter w(path, header);
  const long samples = std::lround((t1 - t0) / h);
  std::vector<double> row(header.size());
  for (long k = 0; k <= samples; ++k) {
    const double t = t0 + static_cast<double>(k) * h;
    std::size_t c = 0;
    row[c++] = t;
    for (const auto& m : motions) row[c++] = m.q(t);
    for (const auto& m : motions) row[c++] = m.qdot(t);
    for (const auto& m : motions) row[c++] = m.qddot(t);
    for (int i = 0; i < n; ++i) row[c++] = 1e3;  // not a trajectory column: must be ignored
    w.row(row.data(), row.size());
  }
  w.close();
}

// The paper's two-link arm under computed torque (KP 400, KD 40, true model) playing `file`;
// no reference model and no reference signal.
Json paper_trajectory_design(const std::string& file, double duration) {
  Json j = paper_json("mrac");
  j.erase("reference_model");
  j["controller"] = {{"type", "computed_torque"}, {"KP", kKP}, {"KD", kKD}};
  j["scenario"].erase("reference");
  j["scenario"].erase("theta_hat0_scale");
  j["scenario"]["trajectory"] = {{"file", file}};
  j["scenario"]["duration"] = duration;
  // Output times k * 0.7 ms fall everywhere inside the 1 ms sample intervals, not only on samples.
  j["scenario"]["output_interval"] = 0.0007;
  j["scenario"]["integrator"] = {{"method", "dopri5"}, {"rtol", kTightRtol}, {"atol", kTightAtol}};
  return j;
}

// Two motions of different amplitude, frequency and phase, q(0) != 0 and qdot(0) != 0.
const std::vector<Motion> kPaperMotions = {{0.4, 0.5, M_PI, 0.0}, {-0.3, 0.4, 2 * M_PI * 0.7, 0.3}};

struct Worst {
  double q = 0, qdot = 0, q_ref = 0;
};

// max over output rows with t <= t_end of |q - q*|, |qdot - q*'|, |q_ref - q*| per joint.
std::vector<Worst> worst_against(const simtest::Run& r, const std::vector<Motion>& motions, double t_end) {
  std::vector<Worst> worst(motions.size());
  const auto t = r.log.column("t");
  for (std::size_t i = 0; i < motions.size(); ++i) {
    const int j = static_cast<int>(i) + 1;
    const auto q = r.log.column(col("q", j)), qd = r.log.column(col("qdot", j)), qref = r.log.column(col("q_ref", j));
    for (std::size_t k = 0; k < t.size() && t[k] <= t_end; ++k) {
      worst[i].q = std::max(worst[i].q, std::abs(q[k] - motions[i].q(t[k])));
      worst[i].qdot = std::max(worst[i].qdot, std::abs(qd[k] - motions[i].qdot(t[k])));
      worst[i].q_ref = std::max(worst[i].q_ref, std::abs(qref[k] - motions[i].q(t[k])));
    }
  }
  return worst;
}

// ---- (1) computed torque follows the closed form -----------------------------------------

TEST(TrajectoryPlayback, ComputedTorqueFollowsTheClosedFormOnThePaperArm) {
  const std::string dir = testing::temp_dir("trajectory_paper");
  const double h = 1e-3, T = 4.0;
  write_table(dir + "/traj.csv", kPaperMotions, 0.0, T, h);
  const simtest::Run r = simtest::run(paper_trajectory_design(dir + "/traj.csv", T));
  ASSERT_FALSE(r.result.diverged) << r.result.divergence_reason;
  ASSERT_GT(r.log.rows.size(), 5000u);
  const auto worst = worst_against(r, kPaperMotions, T);
  for (std::size_t i = 0; i < kPaperMotions.size(); ++i) {
    const InterpolationBounds b = bounds_of(kPaperMotions[i], h);
    const double q_tol = tracking_bound(b) + kIntegrationTolerance;
    const double qdot_tol = velocity_bound(b) + kIntegrationTolerance;
    // q_ref is the Hermite interpolant itself: its bound, plus rounding of O(1) values.
    const double ref_tol = b.q + 1e-14;
    std::printf("paper arm, joint %zu: max |q - q*| = %.3g (bound %.3g), max |qdot - q*'| = %.3g (bound %.3g), "
                "max |q_ref - q*| = %.3g (bound %.3g)\n",
                i + 1, worst[i].q, q_tol, worst[i].qdot, qdot_tol, worst[i].q_ref, ref_tol);
    EXPECT_LE(worst[i].q, q_tol) << "joint " << i + 1;
    EXPECT_LE(worst[i].qdot, qdot_tol) << "joint " << i + 1;
    EXPECT_LE(worst[i].q_ref, ref_tol) << "joint " << i + 1;
    EXPECT_LE(r.result.joints[i].max_abs_error, q_tol + ref_tol) << "joint " << i + 1;
    RecordProperty("max_q_error_joint" + std::to_string(i + 1), std::to_string(worst[i].q));
  }
  // The logged r is q_d; non-vacuous: the arm does move and needs torque.
  const auto r1 = r.log.column("r1"), qref1 = r.log.column("q_ref1");
  EXPECT_EQ(simtest::max_abs_diff(r1, qref1), 0.0);
  double qmax = 0;
  for (double v : r.log.column("q1")) qmax = std::max(qmax, std::abs(v - kPaperMotions[0].c));
  EXPECT_GT(qmax, 0.45);
  EXPECT_GT(r.result.joints[0].max_abs_torque, 10.0);
}

TEST(TrajectoryPlayback, ComputedTorqueFollowsTheClosedFormOnASerialChain) {
  // The 7-joint URDF arm (no plant friction), each joint its own motion.
  const std::string dir = testing::temp_dir("trajectory_chain");
  std::vector<Motion> motions;
  for (int i = 0; i < 7; ++i)
    motions.push_back({0.1 * (i % 2 ? -1 : 1), 0.3 - 0.02 * i, 1.5 + 0.4 * i, 0.2 * i});
  const double h = 1e-3, T = 1.0;
  write_table(dir + "/traj.csv", motions, 0.0, T, h);
  Json j = Json::parse(testing::read_text(testing::source_path("data/examples/arms/iiwa7_mrac.json")));
  j.erase("reference_model");
  j["controller"] = {{"type", "computed_torque"}, {"KP", kKP}, {"KD", kKD}};
  j["scenario"] = {{"duration", T},
                   {"trajectory", {{"file", dir + "/traj.csv"}}},
                   {"output_interval", 0.0007},
                   {"integrator", {{"method", "dopri5"}, {"rtol", kTightRtol}, {"atol", kTightAtol}}}};
  const Design d = parse_design(j.dump(), "iiwa7_trajectory.json", testing::source_path("data/examples/arms"));
  const simtest::Run r = simtest::run(d);
  ASSERT_FALSE(r.result.diverged) << r.result.divergence_reason;
  const auto worst = worst_against(r, motions, T);
  for (std::size_t i = 0; i < motions.size(); ++i) {
    const InterpolationBounds b = bounds_of(motions[i], h);
    const double q_tol = tracking_bound(b) + kIntegrationTolerance;
    std::printf("iiwa7, joint %zu: max |q - q*| = %.3g (bound %.3g)\n", i + 1, worst[i].q, q_tol);
    EXPECT_LE(worst[i].q, q_tol) << "joint " << i + 1;
    EXPECT_LE(worst[i].qdot, velocity_bound(b) + kIntegrationTolerance) << "joint " << i + 1;
    // The effort limits (URDF) are not reached: the exact decoupling above holds.
    EXPECT_EQ(r.result.joints[i].saturated_fraction, 0.0) << "joint " << i + 1;
  }
}

// ---- (2) the interpolation itself ---------------------------------------------------------

// At mid-sample times the Hermite error is h^4/384 f''''(xi) (the bound is reached there), the
// linear one h^2/8 |f''(xi)|; at the samples the values are the table's. Rounding of the basis
// sums of O(1) values adds a few 1e-16: 1e-14 allowed on top of each bound.
constexpr double kRounding = 1e-14;

void check_interpolation(double h) {
  const std::string dir = testing::temp_dir("trajectory_interpolation");
  const double T = 2.0;
  write_table(dir + "/traj.csv", kPaperMotions, 0.0, T, h);
  const Design d = simtest::design_from(paper_trajectory_design(dir + "/traj.csv", T));
  ASSERT_TRUE(d.scenario.trajectory.has_value());
  const TrajectorySpec& tr = *d.scenario.trajectory;
  ASSERT_EQ(tr.times.size(), static_cast<std::size_t>(std::lround(T / h)) + 1);
  Eigen::VectorXd q(2), qd(2), qdd(2);
  std::vector<double> worst(6, 0.0);
  for (std::size_t k = 0; k + 1 < tr.times.size(); ++k) {
    const double tk = tr.times[k];
    evaluate_trajectory(tr, tk, tk, q, qd, qdd);
    for (int i = 0; i < 2; ++i) {
      EXPECT_NEAR(q[i], kPaperMotions[static_cast<std::size_t>(i)].q(tk), kRounding) << "sample " << k;
      EXPECT_NEAR(qd[i], kPaperMotions[static_cast<std::size_t>(i)].qdot(tk), kRounding) << "sample " << k;
      EXPECT_NEAR(qdd[i], kPaperMotions[static_cast<std::size_t>(i)].qddot(tk), kRounding) << "sample " << k;
    }
    const double t = 0.5 * (tk + tr.times[k + 1]);
    evaluate_trajectory(tr, t, t, q, qd, qdd);
    for (std::size_t i = 0; i < 2; ++i) {
      const Motion& m = kPaperMotions[i];
      const auto e = static_cast<Eigen::Index>(i);
      worst[3 * i] = std::max(worst[3 * i], std::abs(q[e] - m.q(t)));
      worst[3 * i + 1] = std::max(worst[3 * i + 1], std::abs(qd[e] - m.qdot(t)));
      worst[3 * i + 2] = std::max(worst[3 * i + 2], std::abs(qdd[e] - m.qddot(t)));
    }
  }
  for (std::size_t i = 0; i < 2; ++i) {
    const InterpolationBounds b = bounds_of(kPaperMotions[i], h);
    std::printf("h = %g s, joint %zu: mid-sample errors q %.3g (bound %.3g), qdot %.3g (bound %.3g), qddot %.3g "
                "(bound %.3g)\n",
                h, i + 1, worst[3 * i], b.q, worst[3 * i + 1], b.qdot, worst[3 * i + 2], b.qddot);
    EXPECT_LE(worst[3 * i], b.q + kRounding) << "q, joint " << i + 1;
    EXPECT_LE(worst[3 * i + 1], b.qdot + kRounding) << "qdot, joint " << i + 1;
    EXPECT_LE(worst[3 * i + 2], b.qddot + kRounding) << "qddot, joint " << i + 1;
    // The bounds are sharp at mid-sample (the sup of |f''''| is reached within a period the table
    // covers): at least half of each is seen, so a more or less accurate scheme than the one
    // specified would show. Only where the bound dominates rounding.
    if (b.q > 1e3 * kRounding) {
      EXPECT_GE(worst[3 * i], 0.5 * b.q) << "q, joint " << i + 1;
    }
    if (b.qdot > 1e3 * kRounding) {
      EXPECT_GE(worst[3 * i + 1], 0.5 * b.qdot) << "qdot, joint " << i + 1;
    }
    EXPECT_GE(worst[3 * i + 2], 0.5 * b.qddot) << "qddot, joint " << i + 1;
  }
}

TEST(TrajectoryInterpolation, MidSampleValuesMeetTheHermiteBoundAt1ms) { check_interpolation(1e-3); }

TEST(TrajectoryInterpolation, MidSampleValuesMeetTheHermiteBoundAt20ms) {
  // At h = 20 ms the bounds (1e-8 to 1e-4) are far above rounding: the error order is seen.
  check_interpolation(20e-3);
}

TEST(TrajectoryInterpolation, HoldsTheFirstSampleBeforeAndRestsAtTheLastAfter) {
  const std::string dir = testing::temp_dir("trajectory_ends");
  write_table(dir + "/traj.csv", kPaperMotions, 0.5, 1.5, 1e-3);
  const Design d = simtest::design_from(paper_trajectory_design(dir + "/traj.csv", 2.0));
  const TrajectorySpec& tr = *d.scenario.trajectory;
  Eigen::VectorXd q(2), qd(2), qdd(2);
  evaluate_trajectory(tr, 0.1, 0.1, q, qd, qdd);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(q[i], tr.q(0, i));
    EXPECT_EQ(qd[i], tr.qdot(0, i));
    EXPECT_EQ(qdd[i], tr.qddot(0, i));
  }
  const Eigen::Index last = tr.q.rows() - 1;
  for (double t : {1.5, 1.7, 100.0}) {
    evaluate_trajectory(tr, t, t, q, qd, qdd);
    for (int i = 0; i < 2; ++i) {
      EXPECT_EQ(q[i], tr.q(last, i)) << t;
      EXPECT_EQ(qd[i], 0.0) << t;
      EXPECT_EQ(qdd[i], 0.0) << t;
    }
  }
  // On a segment that ends at the last time, the value there is the limit from inside.
  evaluate_trajectory(tr, 1.5, 1.4995, q, qd, qdd);
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(q[i], tr.q(last, i), kRounding);
    EXPECT_NEAR(qd[i], tr.qdot(last, i), kRounding);
    EXPECT_NEAR(qdd[i], tr.qddot(last, i), kRounding);
  }
}

// ---- (3) the initial state defaults to the first sample -----------------------------------

TEST(TrajectoryPlayback, InitialStateDefaultsToTheFirstSample) {
  const std::string dir = testing::temp_dir("trajectory_initial");
  write_table(dir + "/traj.csv", kPaperMotions, 0.0, 1.0, 1e-3);
  Json j = paper_trajectory_design(dir + "/traj.csv", 1.0);
  const Design d = simtest::design_from(j);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(d.scenario.q0[i], kPaperMotions[static_cast<std::size_t>(i)].q(0.0));
    EXPECT_EQ(d.scenario.qdot0[i], kPaperMotions[static_cast<std::size_t>(i)].qdot(0.0));
  }
  const simtest::Run r = simtest::run(d);
  ASSERT_FALSE(r.result.diverged);
  // No transient: the plant starts exactly on q_d(0) and with its velocity.
  for (int i = 1; i <= 2; ++i) {
    EXPECT_EQ(r.log.rows.front()[r.log.index(col("e", i))], 0.0);
    EXPECT_EQ(r.log.rows.front()[r.log.index(col("qdot", i))], kPaperMotions[static_cast<std::size_t>(i - 1)].qdot(0));
    EXPECT_LE(r.result.joints[static_cast<std::size_t>(i - 1)].max_abs_error,
              tracking_bound(bounds_of(kPaperMotions[static_cast<std::size_t>(i - 1)], 1e-3)) + kIntegrationTolerance +
                  bounds_of(kPaperMotions[static_cast<std::size_t>(i - 1)], 1e-3).q + kRounding);
  }
  // Non-vacuous: starting at rest at 0 instead (an explicit initial_state) gives the transient.
  j["scenario"]["initial_state"] = {{"q", {0, 0}}};
  const simtest::Run r0 = simtest::run(j);
  EXPECT_NEAR(r0.log.rows.front()[r0.log.index("e1")], -kPaperMotions[0].q(0), 1e-15);
  EXPECT_GT(r0.result.joints[0].max_abs_error, 0.3);
  // Each key of initial_state left out still defaults to the trajectory.
  EXPECT_EQ(simtest::design_from(j).scenario.qdot0[1], kPaperMotions[1].qdot(0));
}

// A table's columns the playback does not use are not read: text there (an exporter's label
// column, an empty field) changes nothing. Before, any non-number in the file refused it.
TEST(TrajectoryPlayback, ColumnsItDoesNotUseMayHoldText) {
  const std::string dir = testing::temp_dir("trajectory_text_column");
  write_table(dir + "/traj.csv", kPaperMotions, 0.0, 0.2, 1e-3);
  const std::string plain = testing::read_text(dir + "/traj.csv");
  std::string labelled;
  std::size_t at = 0;
  for (int line = 0; at < plain.size(); ++line) {
    const std::size_t end = plain.find('\n', at);
    labelled += plain.substr(at, end - at) + (line == 0 ? ",phase" : line % 2 ? ",swing" : ",") + "\n";
    at = end + 1;
  }
  testing::write_text(dir + "/labelled.csv", labelled);
  const simtest::Run a = simtest::run(paper_trajectory_design(dir + "/traj.csv", 0.2));
  const simtest::Run b = simtest::run(paper_trajectory_design(dir + "/labelled.csv", 0.2));
  ASSERT_FALSE(b.result.diverged);
  ASSERT_GT(a.log.rows.size(), 100u);  // 0.2 s at 0.7 ms
  ASSERT_EQ(a.log.rows.size(), b.log.rows.size());
  for (std::size_t k = 0; k < a.log.rows.size(); ++k) ASSERT_EQ(a.log.rows[k], b.log.rows[k]) << "row " << k;
}

// ---- (4) after the end, q is held -----------------------------------------------------------

TEST(TrajectoryPlayback, HeldAtTheLastPositionAfterTheEnd) {
  // Joint 1 ends at rest (q = c - a cos(pi t / T): qdot(T) = 0), joint 2 does not (qdot(T) != 0):
  // from T on q_d = q(T), q_d' = q_d'' = 0, so joint 2's error obeys e'' + 40 e' + 400 e = 0 from
  // e(T) = eps(T), e'(T) = q*'(T) + eps'(T): e = (e0 (1 + 20 s) + e0' s) e^{-20 s}, s = t - T.
  const double T = 1.5, duration = 2.5, h = 1e-3;
  const std::vector<Motion> motions = {{0.2, 0.4, M_PI / T, -M_PI / 2}, kPaperMotions[1]};
  const std::string dir = testing::temp_dir("trajectory_hold");
  write_table(dir + "/traj.csv", motions, 0.0, T, h);
  const simtest::Run r = simtest::run(paper_trajectory_design(dir + "/traj.csv", duration));
  ASSERT_FALSE(r.result.diverged);
  ASSERT_GT(std::abs(motions[1].qdot(T)), 0.5);  // joint 2 really arrives moving
  // Ending 1 s before the run is warned, with both times; ending one sample before it is not.
  const auto ends_early = [](const Design& d) {
    return std::count_if(d.warnings.begin(), d.warnings.end(), [](const std::string& w) {
      return w.find("scenario.trajectory: its samples end at 1.5 s, 1 s before the end of the run") != std::string::npos;
    });
  };
  EXPECT_EQ(ends_early(simtest::design_from(paper_trajectory_design(dir + "/traj.csv", duration))), 1);
  const auto any_early = [](const Design& d) {
    return std::count_if(d.warnings.begin(), d.warnings.end(),
                         [](const std::string& w) { return w.find("samples end at") != std::string::npos; });
  };
  EXPECT_EQ(any_early(simtest::design_from(paper_trajectory_design(dir + "/traj.csv", T + h))), 0);
  EXPECT_EQ(any_early(simtest::design_from(paper_trajectory_design(dir + "/traj.csv", T + 3 * h))), 1);
  const auto worst = worst_against(r, motions, T - 1e-9);
  const auto t = r.log.column("t");
  for (std::size_t i = 0; i < 2; ++i) {
    const int j = static_cast<int>(i) + 1;
    const InterpolationBounds b = bounds_of(motions[i], h);
    const double q_tol = tracking_bound(b) + kIntegrationTolerance;
    const double qdot_tol = velocity_bound(b) + kIntegrationTolerance;
    EXPECT_LE(worst[i].q, q_tol) << "before the end, joint " << j;
    // After T the deviations eps(T), eps'(T) from the oracle's initial values decay by the same
    // homogeneous response, of peak at most |d e0| + |d e0'| / (20 e).
    const double after_tol = q_tol + qdot_tol / (20 * std::exp(1.0)) + kIntegrationTolerance;
    const double q_last = motions[i].q(T), v = motions[i].qdot(T);
    const auto q = r.log.column(col("q", j)), qref = r.log.column(col("q_ref", j)), rr = r.log.column(col("r", j));
    double worst_after = 0;
    std::size_t rows_after = 0;
    for (std::size_t k = 0; k < t.size(); ++k) {
      if (t[k] < T) continue;
      ++rows_after;
      const double s = t[k] - T;
      EXPECT_NEAR(qref[k], q_last, 1e-15) << "q_ref held, t = " << t[k];
      EXPECT_EQ(rr[k], qref[k]);
      worst_after = std::max(worst_after, std::abs(q[k] - (q_last + v * s * std::exp(-20 * s))));
    }
    std::printf("hold, joint %d: max |q - oracle| after the end = %.3g (bound %.3g)\n", j, worst_after, after_tol);
    EXPECT_GT(rows_after, 1000u);
    EXPECT_LE(worst_after, after_tol) << "joint " << j;
    // 50 time constants later the arm stands at the last position.
    EXPECT_NEAR(q.back(), q_last, after_tol) << "joint " << j;
  }
}

// ---- the design ---------------------------------------------------------------------------

TEST(TrajectoryDesign, EffectiveDesignStatesTheSectionAndTheFileRelativeToTheDesign) {
  const std::string dir = testing::temp_dir("trajectory_design");
  write_table(dir + "/excitation.csv", kPaperMotions, 0.0, 0.5, 1e-3, "time");
  Json j = paper_trajectory_design("excitation.csv", 0.5);
  j["scenario"]["trajectory"]["time_column"] = "time";
  testing::write_text(dir + "/design.json", j.dump());
  const Design d = load_design(dir + "/design.json");
  ASSERT_TRUE(d.scenario.trajectory.has_value());
  EXPECT_EQ(d.scenario.trajectory->times.size(), 501u);
  EXPECT_TRUE(d.scenario.reference.empty());
  EXPECT_TRUE(d.reference_models.empty());
  const Json eff = Json::parse(d.effective_json);
  const std::string file = eff["scenario"]["trajectory"]["file"];
  EXPECT_TRUE(std::filesystem::path(file).is_absolute()) << file;
  EXPECT_TRUE(std::filesystem::equivalent(file, dir + "/excitation.csv")) << file;
  EXPECT_EQ(eff["scenario"]["trajectory"]["time_column"], "time");
  // The default time column is written out; the effective design loads again, to the same table.
  write_table(dir + "/excitation.csv", kPaperMotions, 0.0, 0.5, 1e-3);
  j["scenario"]["trajectory"].erase("time_column");
  testing::write_text(dir + "/design.json", j.dump());
  const Design d2 = load_design(dir + "/design.json");
  const Json eff2 = Json::parse(d2.effective_json);
  EXPECT_EQ(eff2["scenario"]["trajectory"]["time_column"], "t");
  const Design again = parse_design(d2.effective_json, "config.json", testing::temp_dir("trajectory_elsewhere"));
  EXPECT_EQ(again.scenario.trajectory->q, d2.scenario.trajectory->q);
  EXPECT_EQ(again.scenario.trajectory->qddot, d2.scenario.trajectory->qddot);
}

// A CSV reference's effective design names its file absolutely, as a trajectory's does: the
// config.json of an output folder reruns from there (it looked for the file beside itself).
TEST(Trajectory, ACsvReferencesEffectiveDesignRunsFromAnotherFolder) {
  const std::string dir = testing::temp_dir("csv_reference_effective");
  testing::write_text(dir + "/ref.csv", "t,r\n0,0\n1,0.5\n2,0.5\n");
  Json j = Json::parse(testing::read_text(testing::source_path("data/paper/mrac.json")));
  j["scenario"]["duration"] = 2;
  j["scenario"]["reference"] = {{"type", "csv"}, {"file", "ref.csv"}, {"column", "r"}};
  testing::write_text(dir + "/design.json", j.dump());
  const Design d = load_design(dir + "/design.json");
  const std::string file = Json::parse(d.effective_json)["scenario"]["reference"]["file"];
  EXPECT_TRUE(std::filesystem::path(file).is_absolute()) << file;
  EXPECT_TRUE(std::filesystem::equivalent(file, dir + "/ref.csv")) << file;
  const Design again = parse_design(d.effective_json, "config.json", testing::temp_dir("csv_reference_elsewhere"));
  ASSERT_EQ(again.scenario.reference.size(), d.scenario.reference.size());
  EXPECT_EQ(again.scenario.reference[0].values, d.scenario.reference[0].values);
  // The table reaches the run's end: no warning of it (the paper's bounds have their own). A run
  // past the table's end is warned: the reference holds its last value from 2 s on.
  const auto ends_early = [](const Design& design) {
    return std::count_if(design.warnings.begin(), design.warnings.end(), [](const std::string& w) {
      return w.find("scenario.reference: its samples end at 2 s, 3 s before the end of the run "
                    "(scenario.duration 5 s), which holds the last value") != std::string::npos;
    });
  };
  const auto any_early = [](const Design& design) {
    return std::count_if(design.warnings.begin(), design.warnings.end(),
                         [](const std::string& w) { return w.find("samples end at") != std::string::npos; });
  };
  EXPECT_EQ(any_early(d), 0);
  j["scenario"]["duration"] = 5;
  testing::write_text(dir + "/longer.json", j.dump());
  const Design longer = load_design(dir + "/longer.json");
  EXPECT_EQ(ends_early(longer), 1);
  EXPECT_EQ(any_early(longer), 1);
}

std::string refusal(const Json& j) {
  try {
    simtest::design_from(j);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(TrajectoryDesign, RefusesOtherControllersAReferenceTooAndBadTables) {
  const std::string dir = testing::temp_dir("trajectory_refusals");
  write_table(dir + "/traj.csv", kPaperMotions, 0.0, 0.5, 1e-3);
  const Json good = paper_trajectory_design(dir + "/traj.csv", 0.5);
  EXPECT_EQ(refusal(good), "(accepted)");

  Json mrac = good;
  mrac["controller"] = paper_json("mrac")["controller"];
  EXPECT_EQ(refusal(mrac).rfind("test.json: scenario.trajectory: only controller.type \"computed_torque\" can play a "
                                "trajectory (got \"mrac\"",
                                0),
            0u)
      << refusal(mrac);

  Json both = good;
  both["scenario"]["reference"] = {{"type", "step"}};
  EXPECT_EQ(refusal(both), "test.json: scenario.trajectory: give \"trajectory\" or \"reference\", not both");

  Json neither = good;
  neither["scenario"].erase("trajectory");
  EXPECT_EQ(refusal(neither), "test.json: scenario.reference: is required but missing (or give \"trajectory\")");

  // A missing column names the file and the column.
  testing::write_text(dir + "/short.csv", "t,q1,q2,qdot1,qdot2,qddot1\n0,0,0,0,0,0\n0.1,0,0,0,0,0\n");
  Json missing = good;
  missing["scenario"]["trajectory"]["file"] = dir + "/short.csv";
  EXPECT_EQ(refusal(missing).rfind("test.json: " + dir + "/short.csv: missing column \"qddot2\"", 0), 0u)
      << refusal(missing);

  testing::write_text(dir + "/repeat.csv", "t,q1,q2,qdot1,qdot2,qddot1,qddot2\n0,0,0,0,0,0,0\n0,0,0,0,0,0,0\n");
  Json repeat = good;
  repeat["scenario"]["trajectory"]["file"] = dir + "/repeat.csv";
  EXPECT_NE(refusal(repeat).find("repeat.csv:3:1: column \"t\" must be strictly increasing"), std::string::npos)
      << refusal(repeat);

  testing::write_text(dir + "/nan.csv", "t,q1,q2,qdot1,qdot2,qddot1,qddot2\n0,0,0,0,0,0,0\n1,nan,0,0,0,0,0\n");
  Json nan = good;
  nan["scenario"]["trajectory"]["file"] = dir + "/nan.csv";
  EXPECT_NE(refusal(nan).find("nan.csv:3:2: column \"q1\": value must be finite"), std::string::npos) << refusal(nan);

  Json absent = good;
  absent["scenario"]["trajectory"]["file"] = dir + "/no_such.csv";
  EXPECT_NE(refusal(absent).find("no_such.csv: cannot open file for reading"), std::string::npos) << refusal(absent);

  Json unknown = good;
  unknown["scenario"]["trajectory"]["time_colum"] = "t";
  EXPECT_NE(refusal(unknown).find("scenario.trajectory.time_colum: unknown key (did you mean \"time_column\"?)"),
            std::string::npos)
      << refusal(unknown);

  // A design changed in code is checked by the simulator too.
  Design d = simtest::design_from(good);
  d.controller.type = "hajjir_schwartz";
  try {
    simulate(d);
    ADD_FAILURE() << "simulated a trajectory with hajjir_schwartz";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("test.json: scenario.trajectory: only controller.type", 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace mrac
