// Oracles for the DH front end: forward kinematics against the DH matrices multiplied out
// directly; D(q) and g(q) against the Jacobian form sum m Jv^T Jv + Jw^T I Jw built from the same
// DH frames (random 3-D tables, both conventions, prismatic joints and offsets); the paper's
// two-link arm written as a standard and as a modified table against TwoLinkPlanar's closed
// form; and the Puma 560 against the numbers the Robotics Toolbox for Python prints.
#include "robot/dh_table.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <nlohmann/json.hpp>
#include <random>

#include "common/error.h"
#include "config/design.h"
#include "robot/robot_model.h"
#include "robot/serial_chain.h"
#include "test_util.h"

namespace mrac {
namespace {

constexpr double kPi = 3.14159265358979323846;
// A product of at most 7 homogeneous matrices with O(1) entries: rounding ~10 eps per product.
constexpr double kKinematics = 1e-12;
// D and g of random tables: O(100) operations on numbers up to ~100 (m r^2 with r up to ~7);
// relative to the largest entry, rounding stays below ~1e-14.
constexpr double kRandomDynamicsRelative = 1e-12;
// Two-link arm: O(100) operations on numbers of size <= 25 (D up to 16, C up to ~30).
constexpr double kTwoLink = 1e-12;
// The Toolbox prints 4 decimals: the true value is within half a unit of the last digit; the
// margin covers only our own rounding (~1e-14).
constexpr double kPrinted4 = 0.5e-4 + 1e-12;

using Matrix4 = Eigen::Matrix4d;

// The DH link matrices written out entry by entry, independent of how dh_table.cpp composes them.
Matrix4 standard_link(double theta, double d, double a, double alpha) {
  const double ct = std::cos(theta), st = std::sin(theta), ca = std::cos(alpha), sa = std::sin(alpha);
  Matrix4 A;
  A << ct, -st * ca, st * sa, a * ct,
       st, ct * ca, -ct * sa, a * st,
       0, sa, ca, d,
       0, 0, 0, 1;
  return A;
}

Matrix4 modified_link(double alpha, double a, double theta, double d) {
  const double ct = std::cos(theta), st = std::sin(theta), ca = std::cos(alpha), sa = std::sin(alpha);
  Matrix4 A;
  A << ct, -st, 0, a,
       st * ca, ct * ca, -sa, -sa * d,
       st * sa, ct * sa, ca, ca * d,
       0, 0, 0, 1;
  return A;
}

// frames[i] = pose of DH frame i in the base frame (frames[0] = identity), at q.
std::vector<Matrix4> dh_frames(const std::vector<DhRow>& rows, DhConvention convention, const Eigen::VectorXd& q) {
  std::vector<Matrix4> frames{Matrix4::Identity()};
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const DhRow& r = rows[i];
    const bool revolute = r.type == JointType::revolute;
    const double theta = revolute ? q[i] + r.offset : r.theta;
    const double d = revolute ? r.d : q[i] + r.offset;
    const Matrix4 A = convention == DhConvention::standard ? standard_link(theta, d, r.a, r.alpha)
                                                           : modified_link(r.alpha, r.a, theta, d);
    frames.push_back(frames.back() * A);
  }
  return frames;
}

// D(q) and g(q) from the Jacobians of each body's centre of mass and angular velocity.
// Joint k moves about (along) the z axis of DH frame k-1 (standard) or of DH frame k (modified).
void jacobian_dynamics(const std::vector<DhRow>& rows, DhConvention convention, const Eigen::Vector3d& gravity,
                       const Eigen::VectorXd& q, Eigen::MatrixXd& D, Eigen::VectorXd& g) {
  const int n = static_cast<int>(rows.size());
  const std::vector<Matrix4> F = dh_frames(rows, convention, q);
  D = Eigen::MatrixXd::Zero(n, n);
  g = Eigen::VectorXd::Zero(n);
  for (int j = 0; j < n; ++j) {
    const Matrix4& Fj = F[j + 1];
    const Eigen::Matrix3d Rj = Fj.topLeftCorner<3, 3>();
    const Eigen::Vector3d c = Rj * rows[j].body.com + Fj.topRightCorner<3, 1>();
    const Eigen::Matrix3d I = Rj * rows[j].body.inertia * Rj.transpose();
    Eigen::MatrixXd Jv = Eigen::MatrixXd::Zero(3, n), Jw = Eigen::MatrixXd::Zero(3, n);
    for (int k = 0; k <= j; ++k) {
      const Matrix4& Fk = convention == DhConvention::standard ? F[k] : F[k + 1];
      const Eigen::Vector3d z = Fk.block<3, 1>(0, 2), o = Fk.topRightCorner<3, 1>();
      if (rows[k].type == JointType::revolute) {
        Jv.col(k) = z.cross(c - o);
        Jw.col(k) = z;
      } else {
        Jv.col(k) = z;
      }
    }
    D += rows[j].body.mass * Jv.transpose() * Jv + Jw.transpose() * I * Jw;
    g -= rows[j].body.mass * Jv.transpose() * gravity;
  }
  for (int k = 0; k < n; ++k) D(k, k) += rows[k].armature;
}

double uniform(std::mt19937& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

Eigen::VectorXd random_vector(std::mt19937& rng, int n, double scale) {
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = uniform(rng, -scale, scale);
  return v;
}

// A physical body: a solid box of random size and pose in the DH frame.
BodyInertia random_body(std::mt19937& rng) {
  BodyInertia b;
  b.mass = uniform(rng, 0.2, 3.0);
  const double x = uniform(rng, 0.05, 0.6), y = uniform(rng, 0.05, 0.6), z = uniform(rng, 0.05, 0.6);
  const Eigen::Vector3d principal(y * y + z * z, x * x + z * z, x * x + y * y);
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(uniform(rng, -kPi, kPi), Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(uniform(rng, -kPi, kPi), Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(uniform(rng, -kPi, kPi), Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  b.inertia = R * (b.mass / 12 * principal).asDiagonal() * R.transpose();
  b.com = random_vector(rng, 3, 0.5);
  return b;
}

std::vector<DhRow> random_table(std::mt19937& rng, int n) {
  std::vector<DhRow> rows(n);
  for (DhRow& r : rows) {
    r.type = std::uniform_int_distribution<int>(0, 2)(rng) == 0 ? JointType::prismatic : JointType::revolute;
    r.a = uniform(rng, -1, 1);
    r.alpha = uniform(rng, -kPi, kPi);
    r.d = uniform(rng, -1, 1);
    r.theta = uniform(rng, -kPi, kPi);
    r.offset = uniform(rng, -1, 1);
    r.body = random_body(rng);
    r.armature = uniform(rng, 0, 0.5);
  }
  return rows;
}

const char* name(DhConvention c) { return c == DhConvention::standard ? "standard" : "modified"; }

TEST(DhTable, TipPoseIsTheProductOfTheDhMatrices) {
  std::mt19937 rng(11);
  for (DhConvention convention : {DhConvention::standard, DhConvention::modified}) {
    for (int trial = 0; trial < 200; ++trial) {
      const int n = std::uniform_int_distribution<int>(1, 7)(rng);
      const std::vector<DhRow> rows = random_table(rng, n);
      const SerialChain model(chain_from_dh(rows, convention, Eigen::Vector3d(0, 0, -9.81), "random.json"));
      ASSERT_EQ(model.dof(), n);
      const Eigen::VectorXd q = random_vector(rng, n, kPi);
      Eigen::Matrix3d R;
      Eigen::Vector3d p;
      tip_pose(model, q, R, p);
      const Matrix4 T = dh_frames(rows, convention, q).back();
      ASSERT_TRUE(testing::matrices_near(R, T.topLeftCorner<3, 3>(), kKinematics))
          << name(convention) << ", trial " << trial;
      ASSERT_TRUE(testing::matrices_near(p, T.topRightCorner<3, 1>(), kKinematics))
          << name(convention) << ", trial " << trial;
    }
  }
}

// The mass properties moved into the joint frames (standard convention) must give the same D
// and g as the body kept in its DH frame; for the modified convention this checks the origins.
TEST(DhTable, MassMatrixAndGravityMatchTheJacobianFormOnRandomTables) {
  std::mt19937 rng(12);
  const Eigen::Vector3d gravity(1.2, -3.4, -8.9);
  for (DhConvention convention : {DhConvention::standard, DhConvention::modified}) {
    for (int trial = 0; trial < 100; ++trial) {
      const int n = std::uniform_int_distribution<int>(1, 7)(rng);
      const std::vector<DhRow> rows = random_table(rng, n);
      const SerialChain model(chain_from_dh(rows, convention, gravity, "random.json"));
      ChainData data(model);
      const Eigen::VectorXd pi = model.standard_parameters();
      const Eigen::VectorXd q = random_vector(rng, n, kPi);
      Eigen::MatrixXd D(n, n), D_ref;
      Eigen::VectorXd g(n), g_ref;
      crba(model, data, pi, q, D);
      gravity_torques(model, data, pi, q, g);
      jacobian_dynamics(rows, convention, gravity, q, D_ref, g_ref);
      const double scale = std::max({1.0, D_ref.cwiseAbs().maxCoeff(), g_ref.cwiseAbs().maxCoeff()});
      ASSERT_TRUE(testing::matrices_near(D, D_ref, kRandomDynamicsRelative * scale))
          << name(convention) << ", trial " << trial;
      ASSERT_TRUE(testing::matrices_near(g, g_ref, kRandomDynamicsRelative * scale))
          << name(convention) << ", trial " << trial;
    }
  }
}

TEST(DhTable, NamesJointsLinksAndEnds) {
  std::mt19937 rng(13);
  const ChainDescription chain =
      chain_from_dh(random_table(rng, 3), DhConvention::standard, Eigen::Vector3d(0, 0, -9.81), "arm.json");
  EXPECT_EQ(chain.source, "arm.json");
  EXPECT_EQ(chain.base_link, "base");
  EXPECT_EQ(chain.tip_link, "tip");
  ASSERT_EQ(chain.joints.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(chain.joints[i].name, "joint" + std::to_string(i + 1));
    EXPECT_EQ(chain.joints[i].link, "link" + std::to_string(i + 1));
  }
}

std::string refusal_where(const std::vector<DhRow>& rows) {
  try {
    chain_from_dh(rows, DhConvention::standard, Eigen::Vector3d(0, 0, -9.81), "arm.json");
  } catch (const InputError& e) {
    return e.where();
  }
  return "(accepted)";
}

TEST(DhTable, RefusesAnEmptyTableAndNonFiniteValuesNamingTheRow) {
  EXPECT_EQ(refusal_where({}), "arm.json: dh");
  std::vector<DhRow> rows(4);
  for (DhRow& r : rows) r.body.mass = 1;
  EXPECT_EQ(refusal_where(rows), "(accepted)");  // infinite limits mean "none"
  rows[2].a = std::nan("");
  EXPECT_EQ(refusal_where(rows), "arm.json: dh[2].a");
  rows[2].a = 0;
  rows[1].offset = std::numeric_limits<double>::infinity();
  EXPECT_EQ(refusal_where(rows), "arm.json: dh[1].offset");
  rows[1].offset = 0;
  rows[3].body.com[1] = std::nan("");
  EXPECT_EQ(refusal_where(rows), "arm.json: dh[3].com");
  rows[3].body.com[1] = 0;
  rows[0].position_max = std::nan("");
  EXPECT_EQ(refusal_where(rows), "arm.json: dh[0].position_max");
}

// --- The paper's two-link arm -------------------------------------------------------------

// theta through the design loader, the path every design takes (two_link_theta in design.cpp).
Eigen::VectorXd paper_theta() {
  const Design design = parse_design(R"({
    "robot": {"model": "two_link_planar", "physical": {"masses": [10, 5], "lengths": [1, 1]}},
    "reference_model": {"num": [25], "den": [1, 10, 25]},
    "controller": {"type": "mrac", "lambda": 10, "observer": {"L1": 200, "L2": 10000}}
  })", "two_link.json");
  return design.robot.theta;
}

// Uniform thin rods along each link's x axis (the defaults of robot.physical: lc = l/2,
// I = m l^2 / 12 about the com, about both axes across the rod).
constexpr double kM[2] = {10, 5}, kL[2] = {1, 1};

BodyInertia rod(int i, double com_x) {
  BodyInertia b;
  b.mass = kM[i];
  b.com = Eigen::Vector3d(com_x, 0, 0);
  const double I = kM[i] * kL[i] * kL[i] / 12;
  b.inertia = Eigen::Vector3d(0, I, I).asDiagonal();
  return b;
}

// Standard: DH frame i sits at the far end of link i, so the com is at lc - l on its x axis.
std::vector<DhRow> two_link_standard() {
  std::vector<DhRow> rows(2);
  for (int i = 0; i < 2; ++i) {
    rows[i].a = kL[i];
    rows[i].body = rod(i, kL[i] / 2 - kL[i]);
  }
  return rows;
}

// Modified: DH frame i sits at joint i, so the com is at +lc; a_{i-1} carries link 1's length.
std::vector<DhRow> two_link_modified() {
  std::vector<DhRow> rows(2);
  rows[1].a = kL[0];
  for (int i = 0; i < 2; ++i) rows[i].body = rod(i, kL[i] / 2);
  return rows;
}

void expect_two_link(const std::vector<DhRow>& rows, DhConvention convention) {
  // q1 from the horizontal x axis, y up: gravity is -y in the base frame.
  const SerialChain model(chain_from_dh(rows, convention, Eigen::Vector3d(0, -9.81, 0), "two_link.json"));
  ChainData data(model);
  const Eigen::VectorXd pi = model.standard_parameters();
  const TwoLinkPlanar paper(9.81, 0.0);
  const Eigen::VectorXd theta = paper_theta();
  std::mt19937 rng(21);
  Eigen::MatrixXd D(2, 2), C(2, 2), D_ref(2, 2), C_ref(2, 2);
  Eigen::VectorXd g(2), g_ref(2);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::VectorXd q = random_vector(rng, 2, kPi), qd = random_vector(rng, 2, 5.0);
    crba(model, data, pi, q, D);
    coriolis_matrix(model, data, pi, q, qd, C);
    gravity_torques(model, data, pi, q, g);
    paper.mass_matrix(theta, q, D_ref);
    paper.coriolis(theta, q, qd, C_ref);
    paper.gravity(theta, q, g_ref);
    ASSERT_TRUE(testing::matrices_near(D, D_ref, kTwoLink)) << name(convention) << ", trial " << trial;
    ASSERT_TRUE(testing::matrices_near(g, g_ref, kTwoLink)) << name(convention) << ", trial " << trial;
    ASSERT_TRUE(testing::matrices_near(C * qd, C_ref * qd, kTwoLink)) << name(convention) << ", trial " << trial;
    // The paper's C is the Christoffel matrix C_ij = sum_k Gamma_ijk qd_k (Gamma symmetric in
    // j, k), and so is coriolis_matrix: the full matrices must agree, not only C qd.
    ASSERT_TRUE(testing::matrices_near(C, C_ref, kTwoLink)) << name(convention) << ", trial " << trial;
  }
}

TEST(DhTwoLink, StandardTableGivesThePapersModel) { expect_two_link(two_link_standard(), DhConvention::standard); }

TEST(DhTwoLink, ModifiedTableGivesThePapersModel) { expect_two_link(two_link_modified(), DhConvention::modified); }

// --- Puma 560 ----------------------------------------------------------------------------------

// data/examples/arms/puma560_dh.json, read here with the schema documented in its README.
std::vector<DhRow> puma560_rows() {
  const auto doc = nlohmann::json::parse(testing::read_text(testing::source_path("data/examples/arms/puma560_dh.json")));
  const auto& dh = doc.at("dh");
  EXPECT_EQ(dh.at("convention").get<std::string>(), "standard");
  std::vector<DhRow> rows;
  for (const auto& link : dh.at("links")) {
    DhRow r;
    EXPECT_EQ(link.at("type").get<std::string>(), "revolute");
    r.a = link.at("a").get<double>();
    r.alpha = link.at("alpha").get<double>();
    r.d = link.at("d").get<double>();
    r.offset = link.at("offset").get<double>();
    r.body.mass = link.at("mass").get<double>();
    for (int k = 0; k < 3; ++k) r.body.com[k] = link.at("com").at(k).get<double>();
    const auto& I = link.at("inertia");  // [Ixx, Iyy, Izz, Ixy, Ixz, Iyz]
    r.body.inertia << I.at(0).get<double>(), I.at(3).get<double>(), I.at(4).get<double>(),
                      I.at(3).get<double>(), I.at(1).get<double>(), I.at(5).get<double>(),
                      I.at(4).get<double>(), I.at(5).get<double>(), I.at(2).get<double>();
    r.armature = link.at("armature").get<double>();
    rows.push_back(r);
  }
  return rows;
}

Eigen::MatrixXd rows_to_matrix(std::initializer_list<std::initializer_list<double>> rows) {
  Eigen::MatrixXd M(rows.size(), rows.begin()->size());
  int i = 0;
  for (const auto& row : rows) {
    int j = 0;
    for (double v : row) M(i, j++) = v;
    ++i;
  }
  return M;
}

// Expected values: Robotics Toolbox for Python (P. Corke, J. Haviland), tests/test_DHRobot.py,
// tests test_gravload, test_inertia, test_coriolis and test_itorque, for its
// roboticstoolbox.models.DH.Puma560 (the parameters of data/examples/arms/puma560_dh.json) at the
// nominal pose qn = (0, pi/4, pi, 0, pi/4, 0), printed to 4 decimals. The Toolbox's gravity
// [0, 0, 9.81] is the upward acceleration that stands for gravity (its gravload is the torque
// that holds the arm), i.e. (0, 0, -9.81) here. Its inertia includes the armature Jm G^2, and its
// coriolis is built from the RNE quadratic form, which is the Christoffel matrix.
SerialChain puma560() {
  return SerialChain(chain_from_dh(puma560_rows(), DhConvention::standard, Eigen::Vector3d(0, 0, -9.81),
                                   "puma560_dh.json"));
}

TEST(DhPuma560, MatchesTheRoboticsToolboxAtTheNominalPose) {
  const SerialChain model = puma560();
  ASSERT_EQ(model.dof(), 6);
  ChainData data(model);
  const Eigen::VectorXd pi = model.standard_parameters();
  Eigen::VectorXd qn(6), qd(6), qdd(6);
  qn << 0, kPi / 4, kPi, 0, kPi / 4, 0;
  qd << 1, 2, 3, 1, 2, 3;
  qdd << 1, 2, 3, 1, 2, 3;

  Eigen::VectorXd g(6), g_ref(6);
  gravity_torques(model, data, pi, qn, g);
  g_ref << -0.0000, 31.6399, 6.0351, 0.0000, 0.0283, 0;
  EXPECT_TRUE(testing::matrices_near(g, g_ref, kPrinted4));

  Eigen::MatrixXd D(6, 6);
  crba(model, data, pi, qn, D);
  const Eigen::MatrixXd D_ref = rows_to_matrix({{3.6594, -0.4044, 0.1006, -0.0025, 0.0000, -0.0000},
                                                {-0.4044, 4.4137, 0.3509, 0.0000, 0.0024, 0.0000},
                                                {0.1006, 0.3509, 0.9378, 0.0000, 0.0015, 0.0000},
                                                {-0.0025, 0.0000, 0.0000, 0.1925, 0.0000, 0.0000},
                                                {0.0000, 0.0024, 0.0015, 0.0000, 0.1713, 0.0000},
                                                {-0.0000, 0.0000, 0.0000, 0.0000, 0.0000, 0.1941}});
  EXPECT_TRUE(testing::matrices_near(D, D_ref, kPrinted4));
  Eigen::VectorXd itorque_ref(6);
  itorque_ref << 3.1500, 9.4805, 3.6189, 0.1901, 0.3519, 0.5823;
  EXPECT_TRUE(testing::matrices_near(D * qdd, itorque_ref, kPrinted4));

  Eigen::MatrixXd C(6, 6);
  coriolis_matrix(model, data, pi, qn, qd, C);
  const Eigen::MatrixXd C_ref = rows_to_matrix({{-0.1735, -2.0494, -0.1178, -0.0002, -0.0045, 0.0001},
                                                {0.6274, 1.1572, 1.9287, -0.0015, -0.0003, -0.0000},
                                                {-0.3608, -0.7734, -0.0018, -0.0009, -0.0064, -0.0000},
                                                {0.0011, 0.0005, -0.0001, 0.0002, 0.0002, -0.0001},
                                                {-0.0002, 0.0028, 0.0046, -0.0002, -0.0000, -0.0000},
                                                {0.0001, 0.0000, 0.0000, 0.0000, 0.0000, 0}});
  EXPECT_TRUE(testing::matrices_near(C, C_ref, kPrinted4));
}

// qn has many zero and right angles, at which some couplings vanish; a generic pose exercises
// every term. Expected values: the output of the MATLAB Toolbox's mdl_puma560 (the same inertial
// parameters, d1 = 0, which changes no torque) for p560.gravload([1 2 3 4 5 6]) and
// p560.inertia([1 2 3 4 5 6]), 4 decimals, as printed in a user's notes on the Toolbox,
// https://blog.csdn.net/zjh2883/article/details/136425141 (a secondary source: a transcript of a
// session, not the Toolbox's own documentation).
TEST(DhPuma560, MatchesTheMatlabToolboxAtAGenericPose) {
  const SerialChain model = puma560();
  ChainData data(model);
  const Eigen::VectorXd pi = model.standard_parameters();
  Eigen::VectorXd q(6);
  q << 1, 2, 3, 4, 5, 6;

  Eigen::VectorXd g(6), g_ref(6);
  gravity_torques(model, data, pi, q, g);
  g_ref << 0.0000, -7.9683, 8.4581, -0.0197, 0.0027, 0;
  EXPECT_TRUE(testing::matrices_near(g, g_ref, kPrinted4));

  Eigen::MatrixXd D(6, 6);
  crba(model, data, pi, q, D);
  const Eigen::MatrixXd D_ref = rows_to_matrix({{2.6152, -0.6550, -0.0363, 0.0001, 0.0010, 0.0000},
                                                {-0.6550, 4.3038, 0.2953, -0.0008, -0.0017, 0.0000},
                                                {-0.0363, 0.2953, 0.9366, -0.0009, -0.0006, 0.0000},
                                                {0.0001, -0.0008, -0.0009, 0.1926, 0.0000, 0.0000},
                                                {0.0010, -0.0017, -0.0006, 0.0000, 0.1713, 0.0000},
                                                {0.0000, 0.0000, 0.0000, 0.0000, 0.0000, 0.1941}});
  EXPECT_TRUE(testing::matrices_near(D, D_ref, kPrinted4));
}

// A chain's masses and lengths in SI: 2000 kg and 1000 m get the grams / millimetres warnings
// that robot.physical has; 1e300 kg is refused, naming the link.
TEST(DhDesign, MagnitudesInTheWrongUnitAreWarnedAndAbsurdOnesRefused) {
  const auto design = [](double a, double mass) {
    return R"({"robot": {"dh": {"convention": "standard", "links": [
      {"type": "revolute", "a": )" + format_number(a) + R"(, "alpha": 0, "d": 0, "mass": 2, "com": [-0.5, 0, 0],
       "inertia": [0.01, 0.1, 0.1, 0, 0, 0]},
      {"type": "revolute", "a": 1, "alpha": 0, "d": 0, "mass": )" + format_number(mass) + R"(, "com": [-0.5, 0, 0],
       "inertia": [0.01, 0.05, 0.05, 0, 0, 0]}]}}})";
  };
  {
    testing::WarningCapture warnings;
    parse_design(design(1000, 2000), "units.json");
    bool grams = false, millimetres = false;
    for (const auto& w : warnings.all()) {
      grams |= w.find("link 'link2': mass 2000 kg is beyond 1000 kg: grams?") != std::string::npos;
      millimetres |= w.find("joint 'joint2': origin 1000 m from its parent is beyond 10 m: millimetres?") != std::string::npos;
    }
    EXPECT_TRUE(grams);
    EXPECT_TRUE(millimetres);
  }
  {
    testing::WarningCapture warnings;
    parse_design(design(1, 2), "si.json");
    EXPECT_TRUE(warnings.all().empty()) << warnings.all().front();
  }
  try {
    parse_design(design(1, 1e300), "huge.json");
    ADD_FAILURE() << "1e300 kg accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("robot.dh: link 'link2': mass 1e+300 kg is beyond 1e+06 kg"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace mrac
