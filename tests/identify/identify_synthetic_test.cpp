// Oracles for the estimator: logs synthesized from a known theta (q(t) a sum of sines with exact
// derivatives, tau = Y theta + friction + armature), so that the truth is known exactly.
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <limits>
#include <random>

#include <cmath>

#include "config/design.h"
#include "identify/estimator.h"
#include "identify/identify.h"
#include "identify/synthetic_log.h"
#include "io/csv.h"
#include "test_util.h"

namespace mrac::testing {
namespace {

using identify::IdentificationResult;

const char* kAnalyticColumns =
    R"("columns": {"t": "time", "q": ["pos1", "pos2"], "qdot": ["vel1", "vel2"], "qddot": ["acc1", "acc2"], "tau": ["tau1", "tau2"]})";
const char* kPositionColumns = R"("columns": {"t": "time", "q": ["pos1", "pos2"], "tau": ["tau1", "tau2"]})";

IdentificationResult run(const std::string& dir, const Eigen::VectorXd& robot_theta, const std::string& body) {
  const Design design = parse_design(synthetic_design(robot_theta, body), dir + "/design.json", dir);
  return identify::identify(design, identify::read_identify_spec(design));
}

double max_relative_error(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return ((a - b).cwiseAbs().array() / b.cwiseAbs().array()).maxCoeff();
}


const char* kFullModel =
    R"("friction": {"viscous": true, "coulomb": true, "smooth_sign": "tanh", "velocity_scale": 0.05},
       "armature": [false, true], "plots": false)";

// Exact data (17 significant digits in the CSV): the least-squares solution is the truth up to
// rounding, amplified by the condition number (~1e2): far below the issue's 1e-6 relative.
TEST(IdentifySynthetic, NoiselessAnalyticDerivativesGiveThetaFrictionArmatureTo1e6) {
  const std::string dir = temp_dir("identify_noiseless");
  const SyntheticArm arm = arm_with_friction();
  write_synthetic_log(dir + "/arm.csv", arm, {});
  // Start from the design's theta, 30 % off, so that the solver (not only OLS) does the work.
  const auto r = run(dir, 0.7 * arm.theta,
                     std::string(R"("log": {"file": "arm.csv", )") + kAnalyticColumns + "}, " + kFullModel);
  EXPECT_EQ(r.estimate.termination, "CONVERGENCE");
  EXPECT_LT(max_relative_error(r.estimate.phi, true_phi(arm)), 1e-6) << r.estimate.phi.transpose();
  EXPECT_EQ(r.excitation.rank, 10);
  EXPECT_LT(r.excitation.condition_number, identify::kConditionWarning);
  EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
  EXPECT_LT(r.identification_stacked.relative_error, 1e-9);
}

// Only q is logged: qd and qdd come from central differences (applied twice for qdd) on a 1 ms
// grid. Their truncation error for a sine of angular frequency w is (w h)^2 / 6 (qd) and
// (w h)^2 / 3 (qdd) relative; at the fastest component (1.3 Hz) that is 1.1e-5 and 2.2e-5.
// Tolerance 1e-4 on theta and armature: five times that, leaving room for its amplification by
// the regression. Friction 1e-3: the Coulomb column tanh(qd / 0.05) has slope 20 s/rad at rest, so
// the absolute velocity error (~2e-5 rad/s) weighs more on it.
TEST(IdentifySynthetic, NoiselessPositionsOnlyThroughCentralDifferences) {
  const std::string dir = temp_dir("identify_differences");
  const SyntheticArm arm = arm_with_friction();
  SyntheticOptions o;
  o.dt = 1e-3;
  o.duration = 12;
  o.derivatives = false;
  write_synthetic_log(dir + "/arm.csv", arm, o);
  const auto r = run(dir, arm.theta, std::string(R"("log": {"file": "arm.csv", )") + kPositionColumns +
                                         R"(}, "preprocess": {"trim": 0.01}, "initial": "ols", )" + kFullModel);
  const Eigen::VectorXd truth = true_phi(arm);
  EXPECT_LT(max_relative_error(r.estimate.phi.head(5), arm.theta), 1e-4) << r.estimate.phi.transpose();
  EXPECT_LT(std::abs(r.estimate.phi[9] - truth[9]), 1e-4 * truth[9]);
  EXPECT_LT(max_relative_error(r.estimate.phi.segment(5, 4), truth.segment(5, 4)), 1e-3) << r.estimate.phi.transpose();
}

// White Gaussian noise of 0.05 N m on each torque, exact states: the regression model is then
// exactly true, so theta_hat - theta is Gaussian with the covariance Ceres reports (scaled by
// the residual variance). Over 20 seeds x 10 parameters the share of |error| <= 1 std should be
// 68.3 % and <= 2 std 95.4 %. The 200 draws are correlated within a seed, so the bounds are wide:
// [55 %, 82 %] for 1 std and >= 88 % for 2 std (binomial 3-sigma bands for ~60 effective draws).
TEST(IdentifySynthetic, NoisyTorqueEstimatesFallInsideReportedStdAtTheExpectedRate) {
  const std::string dir = temp_dir("identify_noisy");
  const SyntheticArm arm = arm_with_friction();
  const Eigen::VectorXd truth = true_phi(arm);
  int within1 = 0, within2 = 0, total = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    SyntheticOptions o;
    o.tau_noise = 0.05;
    o.seed = seed;
    o.duration = 10;
    write_synthetic_log(dir + "/arm.csv", arm, o);
    const auto r = run(dir, arm.theta, std::string(R"("log": {"file": "arm.csv", )") + kAnalyticColumns + "}, " + kFullModel);
    ASSERT_TRUE(r.estimate.covariance_ok);
    // The residual std estimates the noise: within 10 % for 2002 samples x 2 joints.
    EXPECT_NEAR(r.estimate.residual_sigma, 0.05, 0.005);
    for (int k = 0; k < 10; ++k) {
      const double z = std::abs(r.estimate.phi[k] - truth[k]) / r.estimate.phi_std[k];
      within1 += z <= 1;
      within2 += z <= 2;
      ++total;
      // Stated tolerance: the rigid-body parameters within 2 % of the truth at this noise.
      if (k < 5) {
        EXPECT_LT(std::abs(r.estimate.phi[k] - truth[k]), 0.02 * std::abs(truth[k])) << "seed " << seed;
      }
    }
  }
  const double share1 = static_cast<double>(within1) / total, share2 = static_cast<double>(within2) / total;
  EXPECT_GT(share1, 0.55);
  EXPECT_LT(share1, 0.82);
  EXPECT_GT(share2, 0.88);
}

// Noise on q (1e-4 rad, about an encoder step) and tau (0.05 N m), 2 ms samples, everything
// through the chain: 5 Hz Butterworth filtfilt, central differences, trim. The filter's own
// attenuation of the signal (components <= 1.3 Hz: |H|^2 >= 1 - 1e-5) and the noise left in qdd
// (about 3e-3 rad/s^2 after filtering) bound the error: 1 % on theta is the stated tolerance.
// Friction is checked with the torque left unfiltered: filtering tau smears the Coulomb steps
// (tanh(qd / 0.05) switches within a few ms, far above 5 Hz) while the model evaluates the sign
// on the smooth filtered qd, which biases the Coulomb estimate by 10-20 % (docs/identification.md).
TEST(IdentifySynthetic, NoisyPositionsThroughTheFullPreprocessingChain) {
  const std::string dir = temp_dir("identify_chain");
  const SyntheticArm arm = arm_with_friction();
  SyntheticOptions o;
  o.dt = 2e-3;
  o.duration = 20;
  o.derivatives = false;
  o.q_noise = 1e-4;
  o.tau_noise = 0.05;
  write_synthetic_log(dir + "/arm.csv", arm, o);
  const auto r = run(dir, arm.theta,
                     std::string(R"("log": {"file": "arm.csv", )") + kPositionColumns +
                         R"(}, "preprocess": {"filter": {"order": 4, "cutoff": 5}, "trim": 0.5}, )" + kFullModel);
  EXPECT_LT(max_relative_error(r.estimate.phi.head(5), arm.theta), 0.01) << r.estimate.phi.transpose();
  const auto raw = run(dir, arm.theta,
                       std::string(R"("log": {"file": "arm.csv", )") + kPositionColumns +
                           R"(}, "preprocess": {"filter": {"order": 4, "cutoff": 5, "torque": false}, "trim": 0.5}, )" +
                           kFullModel);
  EXPECT_LT(max_relative_error(raw.estimate.phi.head(5), arm.theta), 0.01) << raw.estimate.phi.transpose();
  // Friction within 5 % (its columns are smaller than the inertial ones, so less well determined).
  EXPECT_LT(max_relative_error(raw.estimate.phi.segment(5, 4), true_phi(arm).segment(5, 4)), 0.05)
      << raw.estimate.phi.transpose();
}

// 3 % of the torque samples carry +-30 N m spikes (about a fifth of the torque RMS) on top of
// 0.02 N m noise. Least squares is pulled by them; Huber and Cauchy (scale 0.1 N m, five noise
// std) are not. Measured: least squares 7e-3 relative error on theta, Huber and Cauchy 2e-5 (the
// noise-limited level). Stated: robust losses within 2e-4 (10 times their measured error), least
// squares above 2e-3 and at least 10 times worse.
TEST(IdentifySynthetic, RobustLossRejectsOutliersThatPullLeastSquares) {
  const std::string dir = temp_dir("identify_outliers");
  const SyntheticArm arm = arm_with_friction();
  SyntheticOptions o;
  o.tau_noise = 0.02;
  o.outlier_fraction = 0.03;
  o.outlier_size = 30;
  o.seed = 7;
  write_synthetic_log(dir + "/arm.csv", arm, o);
  const std::string log = std::string(R"("log": {"file": "arm.csv", )") + kAnalyticColumns + "}, " + kFullModel;
  const auto plain = run(dir, arm.theta, log);
  const auto huber = run(dir, arm.theta, log + R"(, "loss": {"type": "huber", "scale": 0.1})");
  const auto cauchy = run(dir, arm.theta, log + R"(, "loss": {"type": "cauchy", "scale": 0.1})");
  const double e_plain = max_relative_error(plain.estimate.phi.head(5), arm.theta);
  const double e_huber = max_relative_error(huber.estimate.phi.head(5), arm.theta);
  const double e_cauchy = max_relative_error(cauchy.estimate.phi.head(5), arm.theta);
  EXPECT_LT(e_huber, 2e-4);
  EXPECT_LT(e_cauchy, 2e-4);
  EXPECT_GT(e_plain, 2e-3);
  EXPECT_GT(e_plain, 10 * e_huber) << "plain " << e_plain << " huber " << e_huber;
}

// A single low-amplitude sine (0.02 rad), the same on both joints: cos q2 ~ 1 and q2''
// proportional to q1'', so the inertial columns are nearly collinear (so are the gravity
// columns). The condition number (measured 1.5e4, growing as 1/amplitude^2) must exceed the
// warning threshold 1e3, and the run must say so.
TEST(IdentifySynthetic, PoorlyExcitingLogIsFlagged) {
  const std::string dir = temp_dir("identify_poor");
  SyntheticArm arm;
  arm.joint1 = {{0.02, 0.5, 0.0}};
  arm.joint2 = {{0.02, 0.5, 0.0}};
  write_synthetic_log(dir + "/arm.csv", arm, {});
  const auto r = run(dir, arm.theta, std::string(R"("log": {"file": "arm.csv", )") + kAnalyticColumns + R"(}, "plots": false)");
  EXPECT_GT(r.excitation.condition_number, identify::kConditionWarning);
  bool flagged = false;
  for (const auto& w : r.warnings) flagged |= w.find("poorly exciting") != std::string::npos || w.find("not identifiable") != std::string::npos;
  EXPECT_TRUE(flagged);
}

// Armature on joint 1 has the same regressor column as theta1: rank 9 of 10, both flagged, no std.
TEST(IdentifySynthetic, ArmatureOfJointOneIsReportedNotIdentifiable) {
  const std::string dir = temp_dir("identify_rank");
  const SyntheticArm arm = arm_with_friction();
  write_synthetic_log(dir + "/arm.csv", arm, {});
  const auto r = run(dir, arm.theta,
                     std::string(R"("log": {"file": "arm.csv", )") + kAnalyticColumns +
                         R"(}, "friction": {"viscous": true, "coulomb": true, "smooth_sign": "tanh", "velocity_scale": 0.05},
                            "armature": true, "plots": false)");
  EXPECT_EQ(r.layout.size, 11);
  EXPECT_EQ(r.excitation.rank, 10);
  EXPECT_FALSE(std::isfinite(r.excitation.condition_number));
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings.front().find("theta1"), std::string::npos) << r.warnings.front();
  EXPECT_NE(r.warnings.front().find("armature[0]"), std::string::npos) << r.warnings.front();
  EXPECT_TRUE(std::isnan(r.estimate.phi_std[0]));
  EXPECT_TRUE(std::isnan(r.estimate.phi_std[9]));
  EXPECT_TRUE(std::isfinite(r.estimate.phi_std[1]));
  // Their sum is determined: theta1 + Ia1 = true theta1 (true Ia1 = 0).
  EXPECT_NEAR(r.estimate.phi[0] + r.estimate.phi[9], arm.theta[0], 1e-6 * arm.theta[0]);
}

// The physical constraint: data from a theta with theta1 theta2 < theta3^2 (not a physical arm)
// cannot be fitted exactly; the estimate stays physical and a warning says it is on the boundary.
// A noiseless log of the arm with `theta` (an unphysical one), fitted from `start`.
struct UnphysicalFit {
  std::string dir, body;
  IdentificationResult result;
  UnphysicalFit(const std::string& name, const Eigen::VectorXd& theta, const Eigen::VectorXd& start)
      : dir(temp_dir(name)), body(std::string(R"("log": {"file": "arm.csv", )") + kAnalyticColumns + R"(}, "plots": false)") {
    SyntheticArm arm;
    arm.theta = theta;
    write_synthetic_log(dir + "/arm.csv", arm, {});
    result = run(dir, start, body);
  }
  bool warned(const std::string& text) const {
    for (const auto& w : result.warnings)
      if (w.find(text) != std::string::npos) return true;
    return false;
  }
};

TEST(IdentifySynthetic, PhysicalConstraintKeepsMassMatrixPositiveDefinite) {
  // theta1 theta2 = 1 < theta3^2 = 2.25
  const Eigen::VectorXd theta = (Eigen::VectorXd(5) << 1.0, 1.0, 1.5, 10.0, 2.5).finished();
  const Eigen::VectorXd start = (Eigen::VectorXd(5) << 2, 2, 1, 10, 2.5).finished();
  const UnphysicalFit fit("identify_constraint", theta, start);
  const auto& r = fit.result;
  const std::string& dir = fit.dir;
  const std::string& body = fit.body;
  const auto& t = r.estimate.phi;
  EXPECT_GT(t[0], 0);
  EXPECT_GT(t[1], 0);
  // On the boundary, t1 t2 - t3^2 evaluated in floating point is 0 up to the rounding of its two
  // products (an ulp each of t1 t2 ~ 1): a few eps of t1 t2 below 0 is still on it.
  const double rounding = 4 * std::numeric_limits<double>::epsilon() * t[0] * t[1];
  EXPECT_GE(t[0] * t[1] - t[2] * t[2], -rounding);
  EXPECT_LT(t[0] * t[1] - t[2] * t[2], 1e-3 * t[0] * t[1]);  // it sits on the boundary
  EXPECT_TRUE(fit.warned("boundary"));
  // Without the constraint the fit is exact (and unphysical).
  const auto free = run(dir, start, body + R"(, "physical_constraints": false)");
  EXPECT_LT(max_relative_error(free.estimate.phi, theta), 1e-6);
}

// A log whose best fit has theta1 < 0 drives theta1 = e^{2 u0} to 0: on the boundary too, and
// the std that the vanishing Jacobian would map (0: "exact") is null instead.
TEST(IdentifySynthetic, AnEstimateDrivenToZeroIsOnTheBoundaryWithNullStd) {
  const UnphysicalFit fit("identify_theta1_zero", (Eigen::VectorXd(5) << -2.0, 1.6667, 0.1, 10.0, 2.5).finished(),
                          (Eigen::VectorXd(5) << 2, 2, 0.1, 10, 2.5).finished());
  const auto& r = fit.result;
  const auto& t = r.estimate.phi;
  EXPECT_TRUE(fit.warned("on the boundary of the physical set")) << "theta = " << t.head(3).transpose();
  EXPECT_LT(t[0], 1e-6 * t[1]) << t.head(3).transpose();
  for (int k = 0; k < 3; ++k) EXPECT_FALSE(r.estimate.phi_std[k] == 0) << k << ": a std of 0 claims an exact estimate";
}

// A log in another convention (joint 2 reversed, joint 1 shifted by 0.3 rad) mapped back by
// sign and offset gives the same exact fit: 1e-6 as for the noiseless case.
TEST(IdentifySynthetic, SignAndOffsetMapALogInAnotherConvention) {
  const std::string dir = temp_dir("identify_sign");
  const SyntheticArm arm = arm_with_friction();
  SyntheticOptions o;
  o.sign << 1, -1;
  o.offset << 0.3, 0;
  write_synthetic_log(dir + "/arm.csv", arm, o);
  const auto r = run(dir, arm.theta,
                     std::string(R"("log": {"file": "arm.csv", "sign": [1, -1], "offset": [0.3, 0], )") + kAnalyticColumns +
                         "}, " + kFullModel);
  EXPECT_LT(max_relative_error(r.estimate.phi, true_phi(arm)), 1e-6) << r.estimate.phi.transpose();
  // Without the mapping the fit is visibly wrong.
  const auto wrong = run(dir, arm.theta, std::string(R"("log": {"file": "arm.csv", )") + kAnalyticColumns + "}, " + kFullModel);
  EXPECT_GT(wrong.identification_stacked.relative_error, 0.01);
}

// Uneven time stamps (+-30 % jitter on 2 ms) resampled onto the 2 ms grid by linear
// interpolation, then decimated by 4. Interpolation errs by at most h^2/8 |x''|, relative
// (w h)^2 / 8 = 3e-5 at the fastest component (1.3 Hz); tolerance 2e-4 on theta (about 7 times
// that) and 3e-3 on friction and armature, whose columns are 10 to 50 times smaller and whose
// Coulomb column has slope 1/v0 = 20 s/rad near rest (measured: 4e-4 and 1.3e-3).
TEST(IdentifySynthetic, ResamplingUnevenStampsAndDecimation) {
  const std::string dir = temp_dir("identify_resample");
  const SyntheticArm arm = arm_with_friction();
  SyntheticOptions o;
  o.dt = 2e-3;
  o.duration = 10;
  o.jitter = 0.3;
  write_synthetic_log(dir + "/arm.csv", arm, o);
  const std::string log = std::string(R"("log": {"file": "arm.csv", )") + kAnalyticColumns + "}, " + kFullModel;
  // Analytic qdot, qddot and no filter: uneven stamps are fine as they are.
  EXPECT_LT(max_relative_error(run(dir, arm.theta, log).estimate.phi, true_phi(arm)), 1e-6);
  const auto r = run(dir, arm.theta, log + R"(, "preprocess": {"resample_dt": 0.002, "decimate": 4})");
  ASSERT_EQ(r.identification.size(), 1u);
  EXPECT_NEAR(static_cast<double>(r.identification[0].log.t.size()), 5000 / 4.0, 1.0);
  EXPECT_NEAR(r.identification[0].log.t[1] - r.identification[0].log.t[0], 0.008, 1e-12);
  EXPECT_LT(max_relative_error(r.estimate.phi.head(5), arm.theta), 2e-4) << r.estimate.phi.transpose();
  EXPECT_LT(max_relative_error(r.estimate.phi.tail(5), true_phi(arm).tail(5)), 3e-3) << r.estimate.phi.transpose();
}

}  // namespace
}  // namespace mrac::testing

namespace mrac::testing {
namespace {

// A log in degrees with torques as motor currents (0.5 N m per unit) and a 0.3 N m bias on joint
// 1's torque sensor: log.q_scale, log.tau_scale and identify.offset bring it back to the exact
// fit (1e-6, as for the noiseless SI log).
TEST(IdentifySynthetic, UnitScalesAndATorqueOffsetGiveTheExactFit) {
  const std::string dir = temp_dir("identify_units");
  const SyntheticArm arm;
  write_synthetic_log(dir + "/si.csv", arm, {});
  const CsvTable si = read_csv(dir + "/si.csv");
  CsvWriter out(dir + "/arm.csv", si.header);
  constexpr double kDegree = M_PI / 180, kAmp = 0.5, kBias = 0.3;
  std::vector<double> row(si.header.size());
  for (std::size_t i = 0; i < si.rows(); ++i) {
    for (std::size_t c = 0; c < si.header.size(); ++c) {
      const std::string& h = si.header[c];
      double v = si.columns[c][i];
      if (h.rfind("pos", 0) == 0 || h.rfind("vel", 0) == 0 || h.rfind("acc", 0) == 0) v /= kDegree;
      if (h == "tau1") v = (v + kBias) / kAmp;
      if (h == "tau2") v /= kAmp;
      row[c] = v;
    }
    out.row(row.data(), row.size());
  }
  out.close();
  const std::string log = std::string(R"("log": {"file": "arm.csv", "q_scale": 0.017453292519943295, "tau_scale": 0.5, )") +
                          kAnalyticColumns + R"(}, "offset": [true, false], "plots": false)";
  const auto r = run(dir, arm.theta, log);
  EXPECT_LT(max_relative_error(r.estimate.phi.head(5), arm.theta), 1e-6);
  ASSERT_GE(r.layout.offset[0], 0);
  EXPECT_EQ(r.layout.offset[1], -1);
  EXPECT_NEAR(r.estimate.phi[r.layout.offset[0]], kBias, 1e-6);
}

}  // namespace
}  // namespace mrac::testing

namespace mrac::testing {
namespace {

// The least-squares reduction of a regression longer than one QR block (three blocks and a
// part) against one Householder QR of the whole column-scaled W: the same normal matrix R^T R and
// the same solution R^-1 Q^T y, and the same ||y||^2. The columns have scales from 1e-2 to 1e2
// (cond(W S^-1) about 10): 1e-12 relative leaves room for the blocks' other order of rounding.
// The held-out check against closed forms: with white noise of std sigma and every column
// excited, the held-out error is the noise's to 1 + O(p / N) (about 1.0015 here, p = 10 columns of
// 8000 rows, 3 of them held out per 1 of them), so not warned; with exact torques and the last
// column unexcited in the first 3/4, the full fit is exact (in_fit 0 to rounding), the first
// 3/4's fit sets that column's parameter to 0 and misses the quarter by exactly its share.
TEST(HoldoutCheck, AFitThatDoesNotCarryOverWithinTheLogsIsTold) {
  const int n = 2, samples = 4000, m = 10;
  std::mt19937 rng(3);
  std::normal_distribution<double> gauss(0, 1);
  Eigen::VectorXd phi = Eigen::VectorXd::LinSpaced(m, 1, 2);
  identify::LogFit f;
  f.regression.W = identify::RowMatrix(n * samples, m);
  for (Eigen::Index i = 0; i < f.regression.W.rows(); ++i)
    for (Eigen::Index j = 0; j < m; ++j) f.regression.W(i, j) = gauss(rng);
  const Eigen::VectorXd noise = Eigen::VectorXd::NullaryExpr(n * samples, [&] { return 0.1 * gauss(rng); });
  f.regression.y = f.regression.W * phi + noise;
  const Eigen::VectorXd full = f.regression.W.colPivHouseholderQr().solve(f.regression.y);
  const identify::HoldoutCheck noisy = identify::holdout_check({f}, n, full);
  EXPECT_NEAR(noisy.error / noisy.in_fit, 1.0, 0.01);
  EXPECT_FALSE(noisy.warned);

  const Eigen::Index head = n * (samples - samples / 4);
  f.regression.W.col(m - 1).head(head).setZero();
  f.regression.y = f.regression.W * phi;
  const identify::HoldoutCheck unexcited = identify::holdout_check({f}, n, phi);
  const auto tail = f.regression.W.bottomRows(n * samples - head);
  const double expected = (tail.col(m - 1) * phi[m - 1]).norm() / (tail * phi).norm();
  EXPECT_NEAR(unexcited.error, expected, 1e-9) << expected;
  EXPECT_NEAR(unexcited.in_fit, 0, 1e-12);
  EXPECT_TRUE(unexcited.warned);
}

TEST(LeastSquares, BlocksFoldIntoTheFactorOfTheWholeRegression) {
  constexpr double kSameFactor = 1e-12;
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::Index rows = 3 * identify::kQrBlockRows + 1234, cols = 9;
  identify::Regression r;
  r.W.resize(rows, cols);
  r.y.resize(rows);
  for (Eigen::Index i = 0; i < rows; ++i) {
    for (Eigen::Index k = 0; k < cols; ++k) r.W(i, k) = std::pow(10.0, static_cast<double>(k % 5) - 2) * (g(rng) + (k == 0 ? 1 : 0));
    r.y[i] = r.W.row(i).sum() + 0.01 * g(rng);
  }
  const identify::LeastSquares ls = identify::least_squares(r);
  const Eigen::MatrixXd scaled = r.W * ls.scales.cwiseInverse().asDiagonal();
  const Eigen::HouseholderQR<Eigen::MatrixXd> whole(scaled);
  const Eigen::MatrixXd R = whole.matrixQR().topRows(cols).triangularView<Eigen::Upper>();
  const Eigen::VectorXd qty = (whole.householderQ().transpose() * r.y).head(cols);
  const Eigen::MatrixXd normal = R.transpose() * R, blocked = ls.R.transpose() * ls.R;
  EXPECT_LE((blocked - normal).norm(), kSameFactor * normal.norm());
  const Eigen::VectorXd x = R.triangularView<Eigen::Upper>().solve(qty);
  const Eigen::VectorXd xb = ls.R.triangularView<Eigen::Upper>().solve(ls.qty);
  EXPECT_LE((xb - x).norm(), kSameFactor * x.norm()) << "whole: " << x.transpose() << "\nblocks: " << xb.transpose();
  EXPECT_EQ(ls.rows, rows);
  EXPECT_NEAR(ls.y_squared, r.y.squaredNorm(), 1e-12 * r.y.squaredNorm());
  // One block: the single QR itself, bit for bit.
  identify::Regression small;
  small.W = r.W.topRows(1000);
  small.y = r.y.head(1000);
  const identify::LeastSquares one = identify::least_squares(small);
  const Eigen::MatrixXd small_scaled = small.W * one.scales.cwiseInverse().asDiagonal();
  const Eigen::HouseholderQR<Eigen::MatrixXd> direct(small_scaled);
  EXPECT_EQ(Eigen::MatrixXd(one.R), Eigen::MatrixXd(direct.matrixQR().topRows(cols).triangularView<Eigen::Upper>()));
}

}  // namespace
}  // namespace mrac::testing
