// mrac excite: the criterion against mrac identify's own excitation analysis (QR + SVD, no
// normal equations), the predicted std against Monte Carlo least squares, feasibility of the
// final trajectory, reproducibility, and the command's outputs.
#include "excite/excite.h"

#include <gtest/gtest.h>

#include <Eigen/QR>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>

#include "common/error.h"
#include "config/design.h"
#include "io/csv.h"
#include "identify/log_data.h"
#include "robot/robot_model.h"
#include "test_util.h"

namespace mrac::testing {
namespace {

using excite::ExcitationProblem;
using excite::ExcitationWorkspace;

// The paper's arm hanging down with friction; identify estimates theta, viscous and Coulomb
// friction of both joints and an armature on joint 2 (10 parameters, as for the real arm).
std::string two_link_design(const std::string& excite_extra = "", const std::string& limits_extra = "") {
  return R"({
    "robot": {"model": "two_link_planar", "physical": {"masses": [2, 1], "lengths": [0.5, 0.4]},
              "q1_offset": -1.5707963267948966,
              "friction": {"viscous": [0.05, 0.03], "coulomb": [0.2, 0.1], "coulomb_velocity": 0.01}},
    "identify": {"friction": {"viscous": true, "coulomb": true, "smooth_sign": "tanh", "velocity_scale": 0.01},
                 "armature": [false, true], "initial": "ols"},
    "excite": {"harmonics": 4, "period": 5, "q0": [0, 0], "sample_rate": 200, "grid_points": 500,
               "torque_noise": [0.05, 0.02], "random_candidates": 20,
               "limits": {"q_min": [-1, -1.5], "q_max": [1, 1.5], "qdot": [3, 4], "qddot": [20, 30])" +
         limits_extra + R"(},
               "optimizer": {"global": {"max_evaluations": 300}, "local": {"max_evaluations": 300}})" +
         excite_extra + R"(}
  })";
}

struct Case {
  Design design;
  excite::ExciteSpec spec;
  identify::IdentifySpec id;
  explicit Case(const std::string& text) : design(parse_design(text, "test.json")) {
    spec = excite::read_excite_spec(design);
    id = identify::read_identify_spec(design, false);
  }
};

Eigen::VectorXd random_z(const ExcitationProblem& p, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::VectorXd z(p.dimension());
  for (auto& x : z) x = u(rng);
  return z;
}

TEST(Excite, CriterionOnTheGridMatchesIdentifysExcitationAnalysis) {
  Case s(two_link_design());
  const ExcitationProblem p(s.design, s.spec, s.id);
  ExcitationWorkspace ws(p);
  ASSERT_EQ(p.parameters(), 10);
  for (unsigned seed : {1u, 2u, 3u}) {
    const Eigen::MatrixXd C = p.kinematic_scaled(p.coefficients(random_z(p, seed)), p.grid());
    const excite::CandidateValue v = p.evaluate_coefficients(C, ws);
    const excite::Information info =
        p.information(excite::sample(p.series(), s.spec.q0, C, p.grid()), static_cast<double>(p.grid().size()));
    // Normal equations square the condition number: for cond ~ 1e2 the eigenvalue path keeps
    // ~1e-12 relative; 1e-8 leaves room for less well-conditioned draws.
    EXPECT_NEAR(v.condition_number / info.condition_number, 1, 1e-8) << "seed " << seed;
    EXPECT_NEAR(v.log_det, info.log_det, 1e-8 * std::abs(info.log_det)) << "seed " << seed;
  }
}

TEST(Excite, CriterionMatchesIdentifyOnTheSevenJointArm) {
  // The chain path: base parameters, and the accumulation on each joint's structurally nonzero
  // columns only (excitation_problem.cpp), against identify's full regression.
  Design design = load_design(source_path("data/examples/excitation/excite_iiwa7.json"));
  excite::ExciteSpec spec = excite::read_excite_spec(design);
  spec.harmonics = 3;
  spec.grid_points = 200;
  const identify::IdentifySpec id = identify::read_identify_spec(design, false);
  const ExcitationProblem p(design, spec, id);
  ExcitationWorkspace ws(p);
  EXPECT_EQ(p.joints(), 7);
  for (unsigned seed : {1u, 2u}) {
    const Eigen::MatrixXd C = p.kinematic_scaled(p.coefficients(random_z(p, seed)), p.grid());
    const excite::CandidateValue v = p.evaluate_coefficients(C, ws);
    const excite::Information info =
        p.information(excite::sample(p.series(), spec.q0, C, p.grid()), static_cast<double>(p.grid().size()));
    ASSERT_TRUE(std::isfinite(info.condition_number));
    // cond ~ 1e2..1e3 here: the normal equations lose cond^2 eps ~ 1e-10 relative.
    EXPECT_NEAR(v.condition_number / info.condition_number, 1, 1e-7) << "seed " << seed;
    EXPECT_NEAR(v.log_det, info.log_det, 1e-7 * std::abs(info.log_det)) << "seed " << seed;
  }
}

TEST(Excite, PredictedStdMatchesMonteCarloWeightedLeastSquares) {
  Case s(two_link_design());
  const ExcitationProblem p(s.design, s.spec, s.id);
  const Eigen::MatrixXd C = p.kinematic_scaled(p.coefficients(random_z(p, 5)), p.grid());
  const excite::SampledTrajectory traj = excite::sample(p.series(), s.spec.q0, C, p.grid());
  const double samples = 3.0 * static_cast<double>(traj.t.size());  // as if the log had 3 periods
  const excite::Information info = p.information(traj, samples);
  // The same regression rows built by identify, three periods stacked, torque noise
  // N(0, sigma_j) per joint, weighted least squares (rows divided by sigma_j): the estimator
  // whose covariance (W^T S^-1 W)^-1 the prediction states.
  identify::ProcessedLog log;
  log.t = traj.t;
  log.q = traj.q;
  log.qd = traj.qd;
  log.qdd = traj.qdd;
  log.tau = Eigen::MatrixXd::Zero(traj.t.size(), 2);
  const auto model = make_robot_model(s.design.robot);
  identify::Regression one = identify::build_regression(*model, p.layout(), p.friction(), log);
  identify::RowMatrix W(3 * one.W.rows(), one.W.cols());
  for (int k = 0; k < 3; ++k) W.middleRows(k * one.W.rows(), one.W.rows()) = one.W;
  for (Eigen::Index i = 0; i < W.rows(); ++i) W.row(i) /= s.spec.torque_noise[i % 2];
  const Eigen::ColPivHouseholderQR<identify::RowMatrix> qr(W);
  std::mt19937_64 rng(42);
  std::normal_distribution<double> g;
  const int trials = 400;
  Eigen::MatrixXd estimates(p.parameters(), trials);
  for (int k = 0; k < trials; ++k) {
    Eigen::VectorXd y(W.rows());
    for (auto& x : y) x = g(rng);  // noise / sigma_j: unit variance after weighting
    estimates.col(k) = qr.solve(y);
  }
  for (int i = 0; i < p.parameters(); ++i) {
    const double mean = estimates.row(i).mean();
    const double sd = std::sqrt((estimates.row(i).array() - mean).square().sum() / (trials - 1));
    // The std of a sample std from 400 Gaussian draws is 1/sqrt(2 x 399) = 3.5 %: 4 sigma = 14 %.
    EXPECT_NEAR(sd / info.predicted_std[i], 1, 0.14) << p.layout().names[static_cast<std::size_t>(i)];
  }
}

// The floor under the viscous std (docs/theory.md, "A floor under the viscous friction's std").
// It is a bound: no trajectory within the qdot limits goes below it, here 50 random feasible
// ones. It is tight: a motion whose |qdot| is V on half the samples and eps << V on the other
// half, in random directions, with random q and qdd for the other columns, comes within
// V / (V - eps) of it (the best multiple of the Coulomb column is then (V + eps) / 2, not V / 2),
// plus the p / N that ten random columns take from the residual.
excite::SampledTrajectory two_speed_motion(const Eigen::Vector2d& V, double eps, bool always_fast, int rows) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  excite::SampledTrajectory s;
  s.t = Eigen::VectorXd::LinSpaced(rows, 0, 0.005 * (rows - 1));
  s.q.resize(rows, 2);
  s.qd.resize(rows, 2);
  s.qdd.resize(rows, 2);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < 2; ++j) {
      s.q(i, j) = u(rng);
      s.qd(i, j) = (u(rng) < 0 ? -1 : 1) * (always_fast || i % 2 == 0 ? V[j] : eps);
      s.qdd(i, j) = 20 * u(rng);
    }
  return s;
}

TEST(Excite, NoTrajectoryGoesBelowTheViscousStdFloorAndTwoSpeedsReachIt) {
  Case s(two_link_design());
  const ExcitationProblem p(s.design, s.spec, s.id);
  const Eigen::Vector2d V = s.spec.limits.qdot;
  const double samples = 1000;
  const Eigen::VectorXd floor = p.viscous_std_floor(samples);
  for (int j = 0; j < 2; ++j)  // tanh(V / 0.01) is 1 in double: B = V / 2 exactly
    EXPECT_DOUBLE_EQ(floor[j], s.spec.torque_noise[j] / (std::sqrt(samples) * V[j] / 2));
  for (unsigned seed = 0; seed < 50; ++seed) {
    const Eigen::MatrixXd C = p.kinematic_scaled(p.coefficients(random_z(p, seed)), p.grid());
    const excite::Information info = p.information(excite::sample(p.series(), s.spec.q0, C, p.grid()), samples);
    for (int j = 0; j < 2; ++j) EXPECT_GE(info.predicted_std[p.layout().viscous[j]], floor[j]) << "seed " << seed;
  }
  const double eps = 0.05;  // rad/s: 5 velocity scales, tanh(5) = 1 - 9e-5
  const excite::Information two = p.information(two_speed_motion(V, eps, false, 4000), samples);
  for (int j = 0; j < 2; ++j) {
    const double ratio = two.predicted_std[p.layout().viscous[j]] / floor[j];
    EXPECT_GE(ratio, 1);
    EXPECT_LT(ratio, V[j] / (V[j] - eps) * (1 + 0.01)) << "joint " << j + 1;  // 10 columns / 4000 rows: 0.25 %
  }
  // Without Coulomb friction the floor is sigma / (sqrt(N) V), reached by |qdot| = V throughout.
  Case nc(two_link_design());
  nc.id.friction.coulomb = {false, false};
  const ExcitationProblem q(nc.design, nc.spec, nc.id);
  const Eigen::VectorXd plain = q.viscous_std_floor(samples);
  const excite::Information fast = q.information(two_speed_motion(V, eps, true, 4000), samples);
  for (int j = 0; j < 2; ++j) {
    EXPECT_DOUBLE_EQ(plain[j], s.spec.torque_noise[j] / (std::sqrt(samples) * V[j]));
    const double ratio = fast.predicted_std[q.layout().viscous[j]] / plain[j];
    EXPECT_GE(ratio, 1);
    EXPECT_LT(ratio, 1.01) << "joint " << j + 1;
  }
}

TEST(Excite, DesignedTrajectoryIsFeasibleRestsAtBothEndsAndBeatsRandom) {
  Case s(two_link_design("", R"(, "torque": [9, 3])"));
  const excite::ExcitationResult r = excite::design_excitation(s.design, s.spec, s.id);
  ASSERT_TRUE(r.limits.feasible);
  const auto& L = s.spec.limits;
  const auto& T = r.trajectory;
  // Every row of the written trajectory within every limit (exact: the final scaling is
  // checked on these very rows).
  for (int j = 0; j < 2; ++j) {
    EXPECT_GE(T.q.col(j).minCoeff(), L.q_min[j]);
    EXPECT_LE(T.q.col(j).maxCoeff(), L.q_max[j]);
    EXPECT_LE(T.qd.col(j).cwiseAbs().maxCoeff(), L.qdot[j]);
    EXPECT_LE(T.qdd.col(j).cwiseAbs().maxCoeff(), L.qddot[j]);
    EXPECT_LE(r.torque.col(j).cwiseAbs().maxCoeff(), L.torque[j]);
  }
  // Rest at q0 at the first and last rows, which are t = 0 and t = periods x period.
  EXPECT_DOUBLE_EQ(T.t[T.t.size() - 1], s.spec.period * s.spec.periods);
  for (Eigen::Index i : {Eigen::Index{0}, T.t.size() - 1}) {
    EXPECT_TRUE(matrices_near(T.q.row(i).transpose(), s.spec.q0, 1e-12));
    EXPECT_TRUE(matrices_near(T.qd.row(i).transpose(), Eigen::Vector2d::Zero(), 1e-12));
    EXPECT_TRUE(matrices_near(T.qdd.row(i).transpose(), Eigen::Vector2d::Zero(), 1e-10));
  }
  // The optimizer must improve on the best random candidate it started from by a clear margin
  // (it gives about 2x here); a broken stage would leave the start.
  EXPECT_LT(r.designed.condition_number, 0.8 * r.start.condition_number);
  EXPECT_LE(r.designed.condition_number, r.random.best_condition * 1.0001);
}

TEST(Excite, FinalScalingMeetsABindingTorqueLimitExactly) {
  Case s(two_link_design());
  Eigen::MatrixXd C;
  double peak = 0;
  {
    const ExcitationProblem free(s.design, s.spec, s.id);
    C = free.kinematic_scaled(free.coefficients(random_z(free, 9)), free.grid());
    peak = free.torque(excite::sample(free.series(), s.spec.q0, C, free.grid())).col(0).cwiseAbs().maxCoeff();
  }
  s.spec.limits.torque << 0.7 * peak, 100;  // joint 1 must give up 30 % of its peak torque
  const ExcitationProblem p(s.design, s.spec, s.id);
  const Eigen::MatrixXd F = p.finalize(C, p.grid());
  const double after = p.torque(excite::sample(p.series(), s.spec.q0, F, p.grid())).col(0).cwiseAbs().maxCoeff();
  // Bisection on the amplitude to 2^-30: at the limit from below, to ~1e-8 relative.
  EXPECT_LE(after, s.spec.limits.torque[0]);
  EXPECT_GT(after, s.spec.limits.torque[0] * (1 - 1e-6));
  // A common factor: the shape is kept (every joint scaled alike).
  const double alpha = F.norm() / C.norm();
  EXPECT_TRUE(matrices_near(F, alpha * C, 1e-12 * C.norm()));
  EXPECT_LT(alpha, 1);
}

TEST(Excite, SameSeedSameTrajectoryWhateverTheThreadCount) {
  Case a(two_link_design());
  Case b(two_link_design());
  a.spec.seed = b.spec.seed = 3;
  a.spec.threads = 1;
  b.spec.threads = 2;
  a.spec.global.max_evaluations = b.spec.global.max_evaluations = 100;
  a.spec.local.max_evaluations = b.spec.local.max_evaluations = 100;
  const auto ra = excite::design_excitation(a.design, a.spec, a.id);
  const auto rb = excite::design_excitation(b.design, b.spec, b.id);
  // Bitwise: the grid is cut into the same chunks and summed in the same order.
  EXPECT_EQ((ra.coefficients - rb.coefficients).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(ra.optimization.evaluations, rb.optimization.evaluations);
}

TEST(Excite, RefusesAHoldingTorqueBeyondTheLimit) {
  // Link 1 horizontal at q0 = pi/2 (hanging-down convention): gravity (2 x 0.25 + 1 x 0.5) 9.81 ~ 10 N m.
  Case s(two_link_design("", R"(, "torque": [5, 5])"));
  s.spec.q0 << 0.9, 0;
  try {
    ExcitationProblem p(s.design, s.spec, s.id);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("excite.q0[0]"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("holding the arm at rest at q0"), std::string::npos) << e.what();
  }
}

TEST(Excite, CommandWritesAPlayableTrajectoryAndItsReport) {
  const std::string dir = temp_dir("excite_command");
  // q1_offset -pi/2 + 4 pi: the same arm, with the design's warning (beyond one turn: degrees?),
  // which excitation.json lists as metrics.json does.
  std::string design = two_link_design(R"(, "plots": false)");
  design.replace(design.find("-1.5707963267948966"), 19, "10.995574287564276");
  write_text(dir + "/design.json", design);
  const CommandResult r = run_mrac("excite " + dir + "/design.json --out " + dir + "/out");
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* f : {"trajectory.csv", "excitation.json", "report.md", "config.json"})
    EXPECT_TRUE(std::filesystem::exists(dir + "/out/" + f)) << f;
  const std::string csv = read_text(dir + "/out/trajectory.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "t,q1,q2,qdot1,qdot2,qddot1,qddot2,tau1,tau2");
  const auto j = nlohmann::json::parse(read_text(dir + "/out/excitation.json"));
  ASSERT_EQ(j.at("warnings").size(), 1u);
  EXPECT_NE(j["warnings"][0].get<std::string>().find("robot.q1_offset"), std::string::npos) << j["warnings"];
  EXPECT_EQ(j.at("joints").size(), 2u);
  EXPECT_EQ(j.at("joints")[0].at("a").size(), 4u);
  EXPECT_TRUE(j.at("limits").at("feasible").get<bool>());
  EXPECT_EQ(j.at("parameters").size(), 10u);
  // The coefficients reproduce the CSV: the JSON is a complete description of the motion.
  const excite::FourierSeries f(4, 5.0);
  Eigen::MatrixXd C(8, 2);
  for (int jn = 0; jn < 2; ++jn)
    for (int k = 0; k < 4; ++k) {
      C(k, jn) = j["joints"][jn]["a"][k].get<double>();
      C(4 + k, jn) = j["joints"][jn]["b"][k].get<double>();
    }
  // The effective design states every default and reproduces the trajectory byte for byte.
  const auto effective = nlohmann::json::parse(read_text(dir + "/out/config.json"));
  EXPECT_EQ(effective["excite"]["optimizer"]["local"]["algorithm"], "LN_SBPLX");
  EXPECT_EQ(effective["excite"]["periods"], 1);
  const CommandResult again = run_mrac("excite " + dir + "/out/config.json --out " + dir + "/again");
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_EQ(read_text(dir + "/again/trajectory.csv"), csv);
  const CsvTable table = read_csv(dir + "/out/trajectory.csv");
  const std::vector<double> t = table.column("t");
  ASSERT_EQ(t.size(), 1001u);  // 200 Hz x 5 s, and the final row at rest
  const auto s = excite::sample(f, Eigen::Vector2d::Zero(), C, Eigen::Map<const Eigen::VectorXd>(t.data(), 1001));
  // The CSV and the JSON both write the shortest text that reads back as the same double.
  const std::pair<const char*, const Eigen::MatrixXd*> columns[] = {{"q", &s.q}, {"qdot", &s.qd}, {"qddot", &s.qdd}};
  for (const auto& [name, m] : columns)
    for (int joint = 0; joint < 2; ++joint) {
      const std::vector<double>& v = table.column(name + std::to_string(joint + 1));
      for (std::size_t i = 0; i < v.size(); i += 50)
        EXPECT_NEAR(v[i], (*m)(static_cast<Eigen::Index>(i), joint), 1e-12) << name << joint + 1 << " row " << i;
    }
}

// A log that holds still identifies nothing: the report says so in words (not "inf"), and the
// command notes it.
TEST(Excite, AStillLogIsReportedAsNotExciting) {
  const std::string dir = temp_dir("excite_still_log");
  std::string log = "time,pos1,pos2,tau1,tau2\n";
  for (int i = 0; i <= 1000; ++i) log += std::to_string(i * 0.005) + ",0.1,0.2,1.0,0.5\n";
  write_text(dir + "/still.csv", log);
  std::string text = two_link_design(R"(, "plots": false)");
  const std::string from = R"("identify": {)";
  text.replace(text.find(from), from.size(),
               from + R"("log": {"file": "still.csv", "columns": {"t": "time", "q": ["pos1", "pos2"], "tau": ["tau1", "tau2"]}}, )");
  write_text(dir + "/design.json", text);
  const CommandResult r = run_mrac("excite " + dir + "/design.json --out " + dir + "/out");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("its regressor is singular"), std::string::npos) << r.err;
  const std::string md = read_text(dir + "/out/report.md");
  EXPECT_NE(md.find("| log still | singular: not exciting |"), std::string::npos) << md.substr(0, 1500);
  EXPECT_NE(md.find("not identifiable"), std::string::npos);
  EXPECT_EQ(md.find("infx"), std::string::npos);
  EXPECT_EQ(md.find("| inf |"), std::string::npos);
}

}  // namespace
}  // namespace mrac::testing
