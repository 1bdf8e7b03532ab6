// Closed-loop oracles for the simulator (issue 3, "Tests"): exact-parameter MRAC equals W_m r,
// observer convergence, integrator agreement, the paper's numbers, divergence, sampling, noise,
// payload, saturation and computed torque against the closed-form error dynamics.
#include "sim/simulator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "sim_test_util.h"

namespace mrac {
namespace {

using simtest::Json;
using simtest::Log;
using simtest::max_abs_diff;
using simtest::paper_json;
using simtest::paper_step_response;
using simtest::run;

// Tight integration tolerances for the exactness tests: dopri5's local error per step is kept
// below atol + rtol |x| ~ 1e-9 for O(1) states.
constexpr double kTightRtol = 1e-9, kTightAtol = 1e-11;
// The closed loops of these tests are exponentially stable (slowest pole -5/s), so local errors
// are damped instead of accumulated and the global error on q stays a small multiple of the
// local tolerance: 10 x rtol on O(1) rad (measured: 1e-12 to 1e-10). Any modelling error (a gain
// off by 1e-4, a wrong sign, an observer offset) gives deviations of 1e-5 or more.
constexpr double kIntegrationTolerance = 10 * kTightRtol;

Json tight(Json j) {
  j["scenario"]["integrator"] = {{"method", "dopri5"}, {"rtol", kTightRtol}, {"atol", kTightAtol}};
  return j;
}

// The paper's MRAC with exact parameters and no adaptation.
Json exact_mrac(double duration) {
  Json j = tight(paper_json("mrac"));
  j["controller"]["gamma"] = 0;
  j["scenario"]["theta_hat0_scale"] = 1;
  j["scenario"]["duration"] = duration;
  j["scenario"]["output_interval"] = 0.01;
  return j;
}

bool all_finite(const Log& log) {
  for (const auto& r : log.rows)
    for (double v : r)
      if (!std::isfinite(v)) return false;
  return true;
}

// ---- 2. exact parameters: q = W_m r ------------------------------------------------------

// An output interval that does not divide the duration (7 ms into 0.5 s): the run's end is still
// a row, so that end_time and final_error are at the end, not at the last multiple of 7 ms.
TEST(SimOutputs, TheRunsEndIsARowWhateverTheInterval) {
  Json j = simtest::paper_json("mrac");
  j["scenario"]["duration"] = 0.5;
  j["scenario"]["output_interval"] = 0.007;
  const auto r = simtest::run(j);
  ASSERT_FALSE(r.log.rows.empty());
  EXPECT_EQ(r.log.rows.back()[0], 0.5);
  EXPECT_NEAR(r.log.rows[r.log.rows.size() - 2][0], 0.497, 1e-12);
  EXPECT_EQ(r.result.end_time, 0.5);
  EXPECT_EQ(r.result.output_rows, r.log.rows.size());
}

TEST(SimMrac, ExactParametersGiveTheReferenceModelOutput) {
  const simtest::Run r = run(exact_mrac(5.0));
  ASSERT_FALSE(r.result.diverged);
  ASSERT_EQ(r.log.rows.size(), 501u);
  double worst_q = 0, worst_ref = 0, worst_obs = 0;
  for (int i = 1; i <= 2; ++i) {
    const auto t = r.log.column("t"), q = r.log.column(simtest::col("q", i)),
               qref = r.log.column(simtest::col("q_ref", i)), e = r.log.column(simtest::col("e", i)),
               qd = r.log.column(simtest::col("qdot", i)), qh = r.log.column(simtest::col("qhat_dot", i));
    for (std::size_t k = 0; k < t.size(); ++k) {
      const double expected = paper_step_response(t[k]);  // 1 - (1 + 5t) e^{-5t}
      worst_q = std::max(worst_q, std::abs(q[k] - expected));
      worst_ref = std::max(worst_ref, std::abs(qref[k] - expected));
      worst_obs = std::max(worst_obs, std::abs(qh[k] - qd[k]));
      ASSERT_NEAR(q[k], expected, kIntegrationTolerance) << "q" << i << " at t = " << t[k];
      ASSERT_NEAR(qref[k], expected, kIntegrationTolerance) << "q_ref" << i << " at t = " << t[k];
      ASSERT_NEAR(e[k], 0.0, kIntegrationTolerance) << "e" << i << " at t = " << t[k];
      // Observer and plant start equal and eta = 0: the observer error stays 0.
      ASSERT_NEAR(qh[k], qd[k], kIntegrationTolerance) << "qhat_dot" << i << " at t = " << t[k];
    }
  }
  EXPECT_LE(r.result.joints[0].max_abs_error, kIntegrationTolerance);
  EXPECT_LE(r.result.joints[1].max_abs_error, kIntegrationTolerance);
  RecordProperty("max_q_minus_Wm_r", std::to_string(worst_q));
  std::printf("exact MRAC: max |q - W_m r| = %.3g, max |q_ref - W_m r| = %.3g, max |qhat_dot - qdot| = %.3g\n",
              worst_q, worst_ref, worst_obs);
}

// ---- 3. the observer converges -----------------------------------------------------------

// Observer error polynomial s^2 + L1 s + L2 = s^2 + 200 s + 1e4 = (s + 100)^2 for both the MRAC
// observer (31) and the Hajjir-Schwartz one (G L1 = 200, G^2 L2 = 1e4): time constant 10 ms.
constexpr double kObserverTau = 0.01;
// Unforced (eta = 0 in eq. 32), with qhat(0) = q(0) and an initial velocity error c, the
// velocity-estimate error is c (s + L1) / (s + 100)^2 in Laplace terms, i.e.
// c (1 + t / tau) e^{-t / tau}: 11 e^{-10} c = 5e-4 c after 10 tau. The forcing eta (here the
// velocity-estimate error in C(q, qhat') qhat', eq. 27; for Hajjir-Schwartz the C, g mismatch
// at q_bar) is proportional to the observer error, with a gain O(|theta3| |qdot| / det D) ~ 1/s
// against the observer's 100/s, so it perturbs the closed form by ~1 % of c at most
// (measured: 2e-4 of c for both observers).
constexpr double kObserverSettle = 10 * kObserverTau;
constexpr double kObserverForcing = 0.01;  // |error - closed form| <= 1 % of |c|
constexpr double kObserverResidual = 2 * 11 * 4.5399929762484854e-05;  // 2 x 11 e^{-10}: after 10 tau, relative to |c|

void expect_observer_converges(const Json& j, const std::string& label) {
  const simtest::Run r = run(j);
  ASSERT_FALSE(r.result.diverged) << label;
  const double eps = 0.5;  // initial velocity error: qdot(0) = +-0.5, estimate 0
  double worst_late = 0, worst_shape = 0;
  for (int i = 1; i <= 2; ++i) {
    const auto t = r.log.column("t"), qd = r.log.column(simtest::col("qdot", i)),
               qh = r.log.column(simtest::col("qhat_dot", i));
    const double c = qh[0] - qd[0];
    EXPECT_NEAR(std::abs(c), eps, 1e-12) << label << ": the observer starts wrong";
    for (std::size_t k = 0; k < t.size(); ++k) {
      const double err = qh[k] - qd[k];
      const double closed = c * (1 + t[k] / kObserverTau) * std::exp(-t[k] / kObserverTau);
      worst_shape = std::max(worst_shape, std::abs(err - closed));
      ASSERT_LE(std::abs(err - closed), kObserverForcing * eps) << label << " joint " << i << " at t = " << t[k];
      if (t[k] >= kObserverSettle) {
        worst_late = std::max(worst_late, std::abs(err));
        ASSERT_LE(std::abs(err), kObserverResidual * eps) << label << " joint " << i << " at t = " << t[k];
      }
    }
  }
  std::printf("%s: max |error - closed form| = %.3g, max |qhat_dot - qdot| after %.2f s = %.3g (initial %.2f)\n",
              label.c_str(), worst_shape, kObserverSettle, worst_late, eps);
}

TEST(SimMrac, ObserverConvergesFromAWrongInitialVelocity) {
  Json j = exact_mrac(0.5);
  j["scenario"]["output_interval"] = 0.001;
  j["scenario"]["initial_state"] = {{"qdot", {0.5, -0.5}}};
  expect_observer_converges(j, "MRAC observer");
}

TEST(SimHajjirSchwartz, ObserverConvergesFromAWrongInitialVelocity) {
  Json j = tight(paper_json("hajjir_schwartz"));
  j["controller"]["c1"] = 0;  // no adaptation: exact parameters stay exact
  j["scenario"]["theta_hat0_scale"] = 1;
  j["scenario"]["duration"] = 0.5;
  j["scenario"]["output_interval"] = 0.001;
  j["scenario"]["initial_state"] = {{"qdot", {0.5, -0.5}}};
  expect_observer_converges(j, "Hajjir-Schwartz observer");
}

// ---- 4. fixed-step rk4 and adaptive dopri5 agree ------------------------------------------

TEST(SimIntegrators, Rk4AndDopri5AgreeOnThePaperMracRun) {
  Json a = paper_json("mrac");
  a["scenario"]["output_interval"] = 0.01;
  Json b = a;
  b["scenario"]["integrator"] = {{"method", "rk4"}, {"dt", 1e-3}};
  const simtest::Run ra = run(a), rb = run(b);
  ASSERT_FALSE(ra.result.diverged);
  ASSERT_FALSE(rb.result.diverged);
  ASSERT_EQ(ra.log.rows.size(), rb.log.rows.size());
  // rk4 really stepped at dt: 4 evaluations per step over 10 s, plus at most one short extra
  // step per output interval where rounding leaves the grid a hair short of an output time.
  EXPECT_GE(rb.result.rhs_evaluations, 4 * 10000);
  EXPECT_LE(rb.result.rhs_evaluations, 4 * (10000 + 1000));
  // dopri5 at the paper's rtol 1e-6 (adaptive, ~3e3 evaluations) vs rk4 at h = 1e-3 (local
  // error ~ (h / 10 ms)^5 / 120 ~ 1e-7 on the fastest, observer mode, far less on q): in an
  // exponentially stable loop the global error stays a small multiple of the local one, so
  // both are within a few x 1e-6 rad (rtol x |q| ~ 1 rad) of the exact solution; 1e-5 rad
  // allows a factor 10 (measured: 2e-7).
  constexpr double kAgreement = 1e-5;
  double worst = 0;
  for (const char* c : {"q1", "q2"}) worst = std::max(worst, max_abs_diff(ra.log.column(c), rb.log.column(c)));
  EXPECT_LE(worst, kAgreement);
  std::printf("rk4 (dt 1e-3, %ld evals) vs dopri5 (rtol 1e-6, %ld evals): max |dq| = %.3g\n",
              rb.result.rhs_evaluations, ra.result.rhs_evaluations, worst);
}

// ---- 5. the paper's numbers ---------------------------------------------------------------

TEST(SimPaper, MracMaxErrorsWithinTenPercentOfThePaper) {
  const simtest::Run r = run(paper_json("mrac"));
  ASSERT_FALSE(r.result.diverged);
  const double e1 = r.result.joints[0].max_abs_error, e2 = r.result.joints[1].max_abs_error;
  std::printf("paper MRAC: max |e| = %.4f, %.4f rad\n", e1, e2);
  // The acceptance criterion: the paper reports 0.32 (joint 1) and 0.5 rad (joint 2).
  constexpr double kPaperTolerance = 0.10;
  EXPECT_NEAR(e1, 0.32, kPaperTolerance * 0.32);
  EXPECT_NEAR(e2, 0.5, kPaperTolerance * 0.5);
  // An independent implementation of the same equations gives 0.305 / 0.519 rad (issue 3),
  // quoted to 3 digits: 2 % covers the rounding and integrator differences, not a changed law.
  constexpr double kIndependentTolerance = 0.02;
  EXPECT_NEAR(e1, 0.305, kIndependentTolerance * 0.305);
  EXPECT_NEAR(e2, 0.519, kIndependentTolerance * 0.519);
  // The estimates stay inside the projection's [a - delta, b + delta] = [0.5 theta - 0.1, 1.5 theta + 0.1].
  const Eigen::VectorXd theta = simtest::design_from(paper_json("mrac")).robot.theta;
  for (Eigen::Index j = 0; j < 5; ++j) {
    EXPECT_GE(r.result.final_theta_hat[j], 0.5 * theta[j] - 0.1);
    EXPECT_LE(r.result.final_theta_hat[j], 1.5 * theta[j] + 0.1);
  }
}

TEST(SimPaper, HajjirSchwartzRegressionGuard) {
  // Regression guard, not a reproduction: with the printed gains the paper's 0.05 / 0.26 rad are
  // not reproduced (see docs/reproduction.md); an independent implementation gets about
  // 0.019 / 0.015 rad, and 10 % around those catches a change of the baseline's equations.
  const simtest::Run r = run(paper_json("hajjir_schwartz"));
  ASSERT_FALSE(r.result.diverged);
  const double e1 = r.result.joints[0].max_abs_error, e2 = r.result.joints[1].max_abs_error;
  std::printf("paper Hajjir-Schwartz: max |e| = %.4f, %.4f rad\n", e1, e2);
  constexpr double kRegression = 0.10;
  EXPECT_NEAR(e1, 0.019, kRegression * 0.019);
  EXPECT_NEAR(e2, 0.015, kRegression * 0.015);
}

TEST(SimMrac, ProjectionKeepsEstimatesInTheInflatedBox) {
  // A large adaptation gain and a tight box [0.9 theta, 1.1 theta], delta 0.05, started at
  // 0.9 theta: the estimates are driven against the bounds. In continuous time eq. (16) keeps
  // theta_hat in [a - delta, b + delta] exactly; the integration adds at most its tolerance.
  Json j = tight(paper_json("mrac"));
  j["controller"]["gamma"] = 50;
  j["controller"]["projection"] = {{"bounds_scale", {0.9, 1.1}}, {"delta", 0.05}};
  j["scenario"]["theta_hat0_scale"] = 0.9;
  j["scenario"]["duration"] = 3;
  j["scenario"]["output_interval"] = 0.001;
  const Design d = simtest::design_from(j);
  const simtest::Run r = run(d);
  ASSERT_FALSE(r.result.diverged);
  // odeint's dopri5 accepts a step when its error is below atol + rtol (|x| + dt |x'|), and
  // theta_hat' is large here (gamma 50); the overshoot measured is ~1e-8 at rtol 1e-9 and scales
  // with rtol (~1e-5 at rtol 1e-6): 1e-6 is 100 x (rtol |theta| + atol) for theta ~ 10, while the
  // adaptation would carry theta_hat beyond the band by O(0.1) without the projection.
  constexpr double kIntegration = 1e-6;
  int in_band = 0;
  for (int jj = 0; jj < 5; ++jj) {
    const auto th = r.log.column(simtest::col("theta_hat", jj + 1));
    const double a = 0.9 * d.robot.theta[jj], b = 1.1 * d.robot.theta[jj];
    bool reached = false;
    double excess = -1e9;
    for (double v : th) excess = std::max({excess, v - (b + 0.05), (a - 0.05) - v});
    std::printf("theta_hat%d: max excess over [a - delta, b + delta] = %.3g\n", jj + 1, excess);
    for (double v : th) {
      ASSERT_GE(v, a - 0.05 - kIntegration) << "theta_hat" << jj + 1;
      ASSERT_LE(v, b + 0.05 + kIntegration) << "theta_hat" << jj + 1;
      reached = reached || v < a - 0.025 || v > b + 0.025;
    }
    in_band += reached;
  }
  EXPECT_GE(in_band, 1) << "no estimate entered the outer half of a projection band: the test is vacuous";
}

// ---- 6. divergence is detected, not a crash -----------------------------------------------

// theta_hat(0) = -theta with no adaptation: D_hat = -D reverses the sign of the input gain, so
// q'' = -v + ... and the MRAC loop has positive feedback: exponentially unstable.
Json unstable_mrac() {
  Json j = paper_json("mrac");
  j["controller"]["gamma"] = 0;
  j["scenario"]["theta_hat0_scale"] = -1;
  j["scenario"]["duration"] = 2;
  j["scenario"]["output_interval"] = 0.01;
  return j;
}

void expect_clean_divergence(const simtest::Run& r, double duration) {
  EXPECT_TRUE(r.result.diverged);
  EXPECT_TRUE(std::isfinite(r.result.diverged_at));
  EXPECT_GT(r.result.diverged_at, 0.0);
  EXPECT_LT(r.result.diverged_at, duration);
  EXPECT_LE(r.result.end_time, r.result.diverged_at);
  EXPECT_FALSE(r.result.divergence_reason.empty());
  for (const JointMetrics& m : r.result.joints)
    for (double v : {m.max_abs_error, m.rms_error, m.settling_time, m.final_error, m.max_abs_torque, m.rms_torque,
                     m.rms_torque_rate, m.saturated_fraction})
      EXPECT_TRUE(std::isfinite(v));
  EXPECT_TRUE(r.result.final_theta_hat.allFinite());
  EXPECT_TRUE(all_finite(r.log));
  EXPECT_GT(r.log.rows.size(), 1u);
}

TEST(SimDivergence, StateBeyondTheBoundIsReported) {
  const simtest::Run r = run(unstable_mrac());  // default divergence_bound 1e3
  expect_clean_divergence(r, 2.0);
  std::printf("divergence: at t = %.4f s: %s\n", r.result.diverged_at, r.result.divergence_reason.c_str());
  // The last logged state is within the bound, and the state at divergence is beyond it.
  ASSERT_EQ(r.result.diverged_state.size(), 4);
  EXPECT_GT(r.result.diverged_state.cwiseAbs().maxCoeff(), 1e3);
}

TEST(SimDivergence, RunawayWithoutABoundIsReportedAsStalledOrNonFinite) {
  Json j = unstable_mrac();
  j["scenario"]["divergence_bound"] = 1e300;  // only the non-finite / step-collapse checks remain
  expect_clean_divergence(run(j), 2.0);
}

// Estimates of 1e200 theta: the first output's torque is near 1e202 N m, whose square, in the RMS
// torque, overflows. The run must end there, at t = 0 with the state it had, and leave every
// metric finite (it left an infinite RMS torque in metrics.json before).
TEST(SimDivergence, ATorqueWhoseSquareWouldOverflowEndsTheRun) {
  Json j = paper_json("mrac");
  j["scenario"]["theta_hat0_scale"] = 1e200;
  j["scenario"]["divergence_bound"] = 1e300;
  j["scenario"]["duration"] = 1;
  const simtest::Run r = run(j);
  ASSERT_TRUE(r.result.diverged);
  EXPECT_EQ(r.result.divergence_reason.find("|e| or |u| beyond 1e100"), 0u) << r.result.divergence_reason;
  EXPECT_EQ(r.result.diverged_at, 0.0);
  EXPECT_EQ(r.result.end_time, 0.0);
  EXPECT_EQ(r.result.output_rows, 0u);  // the row at t = 0 is the one refused
  ASSERT_EQ(r.result.diverged_state.size(), 4);
  EXPECT_TRUE(testing::matrices_near(r.result.diverged_state, Eigen::VectorXd::Zero(4), 0.0));
  EXPECT_TRUE(all_finite(r.log));
  for (const JointMetrics& m : r.result.joints)
    for (double v : {m.max_abs_error, m.rms_error, m.settling_time, m.final_error, m.max_abs_torque, m.rms_torque,
                     m.rms_torque_rate, m.saturated_fraction, m.ise, m.itae, m.effort})
      EXPECT_TRUE(std::isfinite(v));
  EXPECT_TRUE(r.result.final_theta_hat.allFinite());
}

TEST(SimDivergence, CliExitsWithStatus3AndWritesMetrics) {
  const std::string dir = testing::temp_dir("sim_divergence_cli");
  testing::write_text(dir + "/design.json", unstable_mrac().dump(2));
  const testing::CommandResult c = testing::run_mrac("simulate '" + dir + "/design.json' --out '" + dir + "/out'");
  EXPECT_EQ(c.status, 3) << c.err;
  ASSERT_TRUE(std::filesystem::exists(dir + "/out/metrics.json")) << c.err;
  const Json m = Json::parse(testing::read_text(dir + "/out/metrics.json"));
  EXPECT_EQ(m.at("diverged"), true);
  ASSERT_TRUE(m.at("diverged_at").is_number());
  EXPECT_GT(m.at("diverged_at").get<double>(), 0.0);
  EXPECT_LT(m.at("diverged_at").get<double>(), 2.0);
  EXPECT_TRUE(std::filesystem::exists(dir + "/out/log.csv"));
}

// ---- 7. sampled controller ----------------------------------------------------------------

// max over the log of |e_a(t) - e_b(t)|, both joints.
double error_deviation(const simtest::Run& a, const simtest::Run& b) {
  double d = 0;
  for (const char* c : {"e1", "e2"}) d = std::max(d, max_abs_diff(a.log.column(c), b.log.column(c)));
  return d;
}

TEST(SimSampled, SmallSamplingPeriodApproachesTheContinuousRun) {
  Json base = paper_json("mrac");
  base["scenario"]["duration"] = 3;  // both peak errors occur in the first second
  base["scenario"]["output_interval"] = 0.005;
  const simtest::Run cont = run(base);
  ASSERT_FALSE(cont.result.diverged);
  std::vector<double> dev;
  for (double Ts : {1e-4, 1e-3, 5e-3}) {
    Json j = base;
    j["scenario"]["sampling_period"] = Ts;
    const simtest::Run r = run(j);
    ASSERT_FALSE(r.result.diverged) << Ts;
    ASSERT_EQ(r.log.rows.size(), cont.log.rows.size());
    dev.push_back(error_deviation(r, cont));
    std::printf("Ts = %g: max |e_Ts - e_cont| = %.3g rad, max |e| = %.4f, %.4f\n", Ts, dev.back(),
                r.result.joints[0].max_abs_error, r.result.joints[1].max_abs_error);
  }
  // A zero-order hold acts, to first order, like a delay of Ts / 2 on a smooth, exponentially
  // stable closed loop: the deviation is O(Ts) and so grows with Ts.
  EXPECT_LT(dev[0], dev[1]);
  EXPECT_LT(dev[1], dev[2]);
  // At Ts = 1e-4 (1 % of the fastest time constant, 10 ms) the deviation is a small fraction of
  // the tracking error itself (~0.5 rad): 1 % of it.
  constexpr double kSmallTs = 0.01 * 0.5;
  EXPECT_LT(dev[0], kSmallTs);
  // First order in Ts: a tenfold smaller Ts gives a ~tenfold smaller deviation; require at
  // least threefold to leave room for the higher-order terms.
  EXPECT_LT(dev[0], dev[1] / 3);
}

TEST(SimSampled, SquareWaveEqualsTheSameSignalGivenAsSteps) {
  // A square wave (1 Hz, amplitude 1) and the steps that describe the same r(t) must give the
  // same sampled run: the sample at each edge (0.5, 1, 1.5 s are multiples of Ts) has to see
  // the new value of r, as it does for steps.
  Json sq = paper_json("mrac");
  sq["scenario"]["duration"] = 2;
  sq["scenario"]["output_interval"] = 0.01;
  sq["scenario"]["sampling_period"] = 0.01;
  sq["scenario"]["reference"] = {{"type", "square"}, {"amplitude", 1}, {"frequency", 1}};
  Json st = sq;
  st["scenario"]["reference"] = {{"type", "steps"}, {"times", {0, 0.5, 1.0, 1.5}}, {"values", {1, -1, 1, -1}}};
  const simtest::Run a = run(sq), b = run(st);
  ASSERT_EQ(a.log.rows.size(), b.log.rows.size());
  const double dr = max_abs_diff(a.log.column("r1"), b.log.column("r1"));
  const double du = max_abs_diff(a.log.column("u1"), b.log.column("u1"));
  const double de = error_deviation(a, b);
  std::printf("square vs steps, sampled: max |dr| = %.3g, max |du| = %.3g N m, max |de| = %.3g rad\n", dr, du, de);
  // Same r(t) except on a set of measure zero: the runs agree to integration tolerance
  // (dopri5 at rtol 1e-6 on e ~ 0.5 rad, restarted at each sample).
  constexpr double kSameRun = 1e-5;
  EXPECT_EQ(dr, 0.0);
  EXPECT_LE(de, kSameRun);
}

// ---- 8. seeded noise is deterministic -----------------------------------------------------

Json noisy(unsigned seed) {
  Json j = paper_json("mrac");
  j["scenario"]["duration"] = 1;
  j["scenario"]["output_interval"] = 0.01;
  j["scenario"]["sampling_period"] = 1e-3;
  j["scenario"]["position_noise"] = {{"std", 1e-4}, {"seed", seed}};
  return j;
}

TEST(SimNoise, SameSeedGivesIdenticalLogsAndAnotherSeedDoesNot) {
  const simtest::Run a = run(noisy(7)), b = run(noisy(7)), c = run(noisy(8));
  ASSERT_EQ(a.log.rows.size(), b.log.rows.size());
  EXPECT_TRUE(a.log.rows == b.log.rows);  // bitwise
  ASSERT_EQ(a.log.rows.size(), c.log.rows.size());
  EXPECT_FALSE(a.log.rows == c.log.rows);
  // The noise enters through the controller, so the torques differ substantially (noise 1e-4
  // rad through d0 = -125 and d2 = 1000 (per s) and L2 = 1e4: well above 1e-3 N m).
  EXPECT_GT(max_abs_diff(a.log.column("u1"), c.log.column("u1")), 1e-3);
  Json quiet = noisy(7);
  quiet["scenario"]["position_noise"]["std"] = 0;
  EXPECT_FALSE(run(quiet).log.rows == a.log.rows);
}

// ---- 9. payload change ----------------------------------------------------------------------

TEST(SimPayload, ChangesThePlantOnlyFromItsTime) {
  Json base = paper_json("mrac");
  base["scenario"]["duration"] = 6;
  base["scenario"]["output_interval"] = 0.01;
  // rk4 on a fixed grid: both runs take the very same steps before t = 5, so the logs there are
  // bitwise equal (dopri5 would shorten its last step before the payload boundary).
  base["scenario"]["integrator"] = {{"method", "rk4"}, {"dt", 1e-3}};
  Json with = base;
  with["scenario"]["payload"] = {{"time", 5}, {"mass", 2}};
  const simtest::Run a = run(base), b = run(with);
  ASSERT_EQ(a.log.rows.size(), b.log.rows.size());
  const std::size_t ti = a.log.index("t");
  double after = 0;
  for (std::size_t k = 0; k < a.log.rows.size(); ++k) {
    const double t = a.log.rows[k][ti];
    if (t < 5 - 1e-9) {
      ASSERT_TRUE(a.log.rows[k] == b.log.rows[k]) << "logs differ before the payload, at t = " << t;
    } else {
      for (const char* c : {"q1", "q2"})
        after = std::max(after, std::abs(a.log.rows[k][a.log.index(c)] - b.log.rows[k][b.log.index(c)]));
    }
  }
  // 2 kg at the tip adds ~8 N m of gravity torque on joint 2 (2 x 9.81 x |cos(q1 + q2)| at
  // q = (1, 1)); against D ~ 2-4 kg m^2 it moves q by far more than 1e-3 rad in 1 s.
  constexpr double kPayloadEffect = 1e-3;
  EXPECT_GT(after, kPayloadEffect);
  std::printf("payload 2 kg at t = 5: max |dq| over [5, 6] = %.3g rad\n", after);
}

// ---- 10. torque saturation ----------------------------------------------------------------

TEST(SimSaturation, TorqueNeverExceedsTheLimit) {
  Json j = paper_json("mrac");
  // The unsaturated run peaks at ~451 N m on joint 1; 50 N m barely exceeds the ~43 N m of
  // gravity at q = (1, 1): the arm cannot track (a large error, but no divergence claimed).
  j["scenario"]["torque_limit"] = 50;
  j["scenario"]["duration"] = 5;
  j["scenario"]["output_interval"] = 0.005;
  const simtest::Run r = run(j);
  double umax = 0;
  std::size_t at_limit = 0;
  const auto u1 = r.log.column("u1"), u2 = r.log.column("u2");
  for (std::size_t k = 0; k < u1.size(); ++k) {
    umax = std::max({umax, std::abs(u1[k]), std::abs(u2[k])});
    at_limit += std::abs(u1[k]) == 50.0;
  }
  EXPECT_LE(umax, 50.0);  // a clamp: exact
  EXPECT_LE(r.result.joints[0].max_abs_torque, 50.0);
  EXPECT_GT(r.result.joints[0].saturated_fraction, 0.0);
  EXPECT_NEAR(r.result.joints[0].saturated_fraction, static_cast<double>(at_limit) / u1.size(), 1e-12);
  std::printf("torque limit 50: saturated fraction joint 1 = %.3f, max |e| = %.3f, %.3f, diverged = %d\n",
              r.result.joints[0].saturated_fraction, r.result.joints[0].max_abs_error,
              r.result.joints[1].max_abs_error, r.result.diverged);
}

TEST(SimSaturation, InactiveLimitChangesNothingAndAnActiveOneClampsPartOfTheTime) {
  Json base = paper_json("mrac");
  base["scenario"]["duration"] = 5;
  base["scenario"]["output_interval"] = 0.005;
  Json loose = base, tight_limit = base;
  loose["scenario"]["torque_limit"] = 1000;  // above the unsaturated peaks (~451 and ~128 N m)
  tight_limit["scenario"]["torque_limit"] = 200;
  const simtest::Run a = run(base), b = run(loose), c = run(tight_limit);
  EXPECT_TRUE(a.log.rows == b.log.rows) << "a limit that is never reached must not change the run";
  EXPECT_EQ(b.result.joints[0].saturated_fraction, 0.0);
  double umax = 0;
  for (double v : c.log.column("u1")) umax = std::max(umax, std::abs(v));
  EXPECT_EQ(umax, 200.0);  // reached, never exceeded
  EXPECT_GT(c.result.joints[0].saturated_fraction, 0.0);
  EXPECT_LT(c.result.joints[0].saturated_fraction, 1.0);
  EXPECT_FALSE(c.log.rows == a.log.rows);
  std::printf("torque limit 200: saturated fraction joint 1 = %.4f, max |e| = %.3f, %.3f\n",
              c.result.joints[0].saturated_fraction, c.result.joints[0].max_abs_error,
              c.result.joints[1].max_abs_error);
}

// ---- 11. computed torque: exact error dynamics (eq. 6) --------------------------------------

TEST(SimComputedTorque, ErrorFollowsTheClosedFormOfEquation6) {
  // With exact parameters and measured velocity, e'' + KD e' + KP e = 0 exactly; KP = 100,
  // KD = 20: double pole at -10, e(t) = (e0 + (e0' + 10 e0) t) e^{-10 t}. The reference model
  // starts at rest, so e0 = q0 and e0' = qdot0. Joint 1 follows a sequence of steps, joint 2 a
  // delayed step: q_d is a sum of shifted step responses of W_m.
  Json j = tight(paper_json("mrac"));
  j["controller"] = {{"type", "computed_torque"}, {"KP", 100}, {"KD", 20}};
  j["scenario"].erase("theta_hat0_scale");
  j["scenario"]["duration"] = 2;
  j["scenario"]["output_interval"] = 0.005;
  j["scenario"]["reference"] = Json::array({{{"type", "steps"}, {"times", {0.2, 0.6}}, {"values", {1.0, -0.5}}},
                                            {{"type", "step"}, {"amplitude", -0.5}, {"time", 0.3}}});
  const Eigen::Vector2d e0(0.1, -0.05), ed0(0.0, 0.2);
  j["scenario"]["initial_state"] = {{"q", {e0[0], e0[1]}}, {"qdot", {ed0[0], ed0[1]}}};
  const simtest::Run r = run(j);
  ASSERT_FALSE(r.result.diverged);
  const auto t = r.log.column("t");
  double worst_e = 0, worst_ref = 0;
  for (int i = 0; i < 2; ++i) {
    const auto e = r.log.column(simtest::col("e", i + 1)), qref = r.log.column(simtest::col("q_ref", i + 1));
    for (std::size_t k = 0; k < t.size(); ++k) {
      const double expected = (e0[i] + (ed0[i] + 10 * e0[i]) * t[k]) * std::exp(-10 * t[k]);
      const double ref = i == 0 ? paper_step_response(t[k] - 0.2) - 1.5 * paper_step_response(t[k] - 0.6)
                                : -0.5 * paper_step_response(t[k] - 0.3);
      worst_e = std::max(worst_e, std::abs(e[k] - expected));
      worst_ref = std::max(worst_ref, std::abs(qref[k] - ref));
      ASSERT_NEAR(e[k], expected, kIntegrationTolerance) << "e" << i + 1 << " at t = " << t[k];
      ASSERT_NEAR(qref[k], ref, kIntegrationTolerance) << "q_ref" << i + 1 << " at t = " << t[k];
    }
  }
  std::printf("computed torque: max |e - closed form| = %.3g, max |q_ref - closed form| = %.3g\n", worst_e,
              worst_ref);
}

TEST(SimComputedTorque, ZeroInitialErrorTracksExactly) {
  Json j = tight(paper_json("mrac"));
  j["controller"] = {{"type", "computed_torque"}};
  j["scenario"].erase("theta_hat0_scale");
  j["scenario"]["duration"] = 3;
  j["scenario"]["output_interval"] = 0.01;
  j["scenario"]["reference"] = {{"type", "sine"}, {"amplitude", 0.8}, {"frequency", 0.5}};
  const simtest::Run r = run(j);
  ASSERT_FALSE(r.result.diverged);
  EXPECT_LE(r.result.joints[0].max_abs_error, kIntegrationTolerance);
  EXPECT_LE(r.result.joints[1].max_abs_error, kIntegrationTolerance);
  // Non-vacuous: the reference does move.
  EXPECT_GT(r.result.joints[0].max_abs_torque, 1.0);
  double qmax = 0;
  for (double v : r.log.column("q1")) qmax = std::max(qmax, std::abs(v));
  EXPECT_GT(qmax, 0.3);
}

TEST(SimReferenceModel, SquareWaveResponseIsASumOfStepResponses) {
  // r = square wave, 1 Hz, amplitude 1: +1 on [0, 0.5), -1 on [0.5, 1), ... so
  // q_d = s(t) - 2 s(t - 0.5) + 2 s(t - 1) - ... with s the step response of W_m.
  Json j = tight(paper_json("mrac"));
  j["controller"] = {{"type", "computed_torque"}};
  j["scenario"].erase("theta_hat0_scale");
  j["scenario"]["duration"] = 2.2;
  j["scenario"]["output_interval"] = 0.005;
  j["scenario"]["reference"] = {{"type", "square"}, {"amplitude", 1}, {"frequency", 1}};
  const simtest::Run r = run(j);
  ASSERT_FALSE(r.result.diverged);
  const auto t = r.log.column("t"), qref = r.log.column("q_ref1");
  double worst = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    double ref = paper_step_response(t[k]);
    for (int m = 1; m <= 4; ++m) ref += (m % 2 ? -2.0 : 2.0) * paper_step_response(t[k] - 0.5 * m);
    worst = std::max(worst, std::abs(qref[k] - ref));
  }
  std::printf("square wave: max |q_ref - closed form| = %.3g\n", worst);
  EXPECT_LE(worst, kIntegrationTolerance);
}

}  // namespace
}  // namespace mrac
