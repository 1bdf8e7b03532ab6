// The URDF loader against hand computations: forward kinematics of the example arms (the UR5-like
// arm against the product of its public DH table), the bodies merged from fixed joints in
// tests/data/urdf/prismatic_fixed.urdf (parallel-axis theorem written out element by element),
// and the message of every refusal (file, element, rule).
#include "robot/urdf_loader.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <random>

#include "common/error.h"
#include "test_util.h"

namespace mrac {
namespace {

// Sums and products of O(10) numbers of order 1: exact up to a few roundings.
constexpr double kRounding = 1e-12;
// Angles written with 16 digits in the files (pi / 2 = 1.570796326794897): error ~1e-16.
constexpr double kAngleDigits = 1e-14;
// The example arms' limits are written with 6 significant digits.
constexpr double kSixDigits = 1e-5;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.141592653589793;

std::string arm(const std::string& name) { return testing::source_path("data/examples/arms/" + name); }
std::string test_urdf(const std::string& name) { return testing::source_path("tests/data/urdf/" + name); }

UrdfOptions chain_options(const std::string& base, const std::string& tip) {
  UrdfOptions options;
  options.base_link = base;
  options.tip_link = tip;
  return options;
}

Eigen::Matrix3d rpy(double r, double p, double y) {
  return (Eigen::AngleAxisd(y, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(p, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(r, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// Pose of the tip link in the base link at joint positions q, from the description alone.
Eigen::Isometry3d forward_kinematics(const ChainDescription& chain, const Eigen::VectorXd& q) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (std::size_t i = 0; i < chain.joints.size(); ++i) {
    const ChainJoint& j = chain.joints[i];
    Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
    origin.linear() = j.origin_R;
    origin.translation() = j.origin_p;
    Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
    if (j.type == JointType::revolute)
      motion.linear() = Eigen::AngleAxisd(q[i], j.axis).toRotationMatrix();
    else
      motion.translation() = q[i] * j.axis;
    T = T * origin * motion;
  }
  Eigen::Isometry3d tip = Eigen::Isometry3d::Identity();
  tip.linear() = chain.tip_R;
  tip.translation() = chain.tip_p;
  return T * tip;
}

// A part of a merged body: mass, com and inertia about its com, in the body frame.
struct Part {
  double m;
  Eigen::Vector3d c;
  Eigen::Matrix3d I;
};

// Inertia of the parts about point o, the parallel-axis theorem written out per element.
Eigen::Matrix3d inertia_about(const std::vector<Part>& parts, const Eigen::Vector3d& o) {
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  for (const Part& part : parts) {
    const double x = part.c.x() - o.x(), y = part.c.y() - o.y(), z = part.c.z() - o.z();
    Eigen::Matrix3d shift;
    shift << y * y + z * z, -x * y, -x * z,  //
        -x * y, x * x + z * z, -y * z,       //
        -x * z, -y * z, x * x + y * y;
    sum += part.I + part.m * shift;
  }
  return sum;
}

void expect_merged(const BodyInertia& body, const std::vector<Part>& parts) {
  double m = 0;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (const Part& part : parts) {
    m += part.m;
    moment += part.m * part.c;
  }
  const Eigen::Vector3d com = moment / m;
  EXPECT_NEAR(body.mass, m, kRounding);
  EXPECT_TRUE(testing::matrices_near(body.com, com, kRounding));
  EXPECT_TRUE(testing::matrices_near(body.inertia, inertia_about(parts, com), kRounding));
}

Eigen::Matrix3d diagonal(double a, double b, double c) { return Eigen::Vector3d(a, b, c).asDiagonal(); }

// The message of the InputError that loading throws ("" and a failure when none is thrown).
std::string refusal(const std::string& path, const UrdfOptions& options) {
  try {
    load_urdf(path, options);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << path << " was accepted";
  return "";
}

void expect_contains(const std::string& text, const std::vector<std::string>& parts) {
  for (const std::string& part : parts) EXPECT_NE(text.find(part), std::string::npos) << "'" << part << "' not in: " << text;
}

// ---- The example arms -----------------------------------------------------------------------

TEST(UrdfLoader, Iiwa7LikeLoadsWithKukaKinematics) {
  const UrdfChain loaded = load_urdf(arm("iiwa7_like.urdf"), chain_options("base_link", "tool0"));
  const ChainDescription& chain = loaded.chain;
  EXPECT_TRUE(loaded.warnings.empty());
  ASSERT_EQ(chain.joints.size(), 7u);
  EXPECT_EQ(chain.source, arm("iiwa7_like.urdf"));
  for (std::size_t i = 0; i < 7; ++i) {
    const std::string number(1, static_cast<char>('1' + i));
    EXPECT_EQ(chain.joints[i].name, "a" + number);
    EXPECT_EQ(chain.joints[i].link, "link_" + number);
    EXPECT_EQ(chain.joints[i].type, JointType::revolute);
    EXPECT_FALSE(chain.joints[i].continuous);
    // Joint a6 writes its axis as "0 0 2".
    EXPECT_TRUE(testing::matrices_near(chain.joints[i].axis, Eigen::Vector3d::UnitZ(), kRounding));
  }
  const ChainJoint& a1 = chain.joints[0];
  EXPECT_NEAR(a1.position_min, -170 * kPi / 180, kSixDigits);
  EXPECT_NEAR(a1.position_max, 170 * kPi / 180, kSixDigits);
  EXPECT_NEAR(a1.velocity_limit, 85 * kPi / 180, kSixDigits);
  EXPECT_EQ(a1.effort_limit, 320);
  EXPECT_EQ(a1.viscous, 0.8);
  EXPECT_EQ(a1.coulomb, 0.5);
  // The mount plate's 0.03 m composes into a1's origin; link_0 (fixed to the base) is ignored.
  EXPECT_TRUE(testing::matrices_near(a1.origin_p, Eigen::Vector3d(0, 0, 0.1875), kRounding));
  double mass = 0;
  for (const ChainJoint& j : chain.joints) mass += j.body.mass;
  EXPECT_NEAR(mass, 5.8 + 6.2 + 3.1 + 3.6 + 2.1 + 1.9 + 0.45 + 0.25, kRounding);
  EXPECT_NEAR(chain.joints[6].body.mass, 0.45 + 0.25, kRounding);  // the flange merged into link 7

  // Stretched up: 0.03 (mount) + 0.36 + 0.42 + 0.4 + 0.126; tool0 turned half a turn about z.
  const Eigen::Isometry3d up = forward_kinematics(chain, Eigen::VectorXd::Zero(7));
  EXPECT_TRUE(testing::matrices_near(up.translation(), Eigen::Vector3d(0, 0, 1.336), kRounding));
  EXPECT_TRUE(testing::matrices_near(up.linear(), rpy(0, 0, kPi), kAngleDigits));
  // a2 turns about -y: +90 degrees lays the arm along -x at the height of a2's axis.
  Eigen::VectorXd q = Eigen::VectorXd::Zero(7);
  q[1] = kPi / 2;
  const Eigen::Isometry3d laid = forward_kinematics(chain, q);
  EXPECT_TRUE(testing::matrices_near(laid.translation(), Eigen::Vector3d(-0.946, 0, 0.39), kAngleDigits));
}

// Standard DH: Rz(theta) Tz(d) Tx(a) Rx(alpha) (Isometry3d::rotate and translate multiply on the right).
Eigen::Isometry3d dh(double theta, double d, double a, double alpha) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.rotate(Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()));
  T.translate(Eigen::Vector3d(a, 0, d));
  T.rotate(Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitX()));
  return T;
}

TEST(UrdfLoader, Ur5LikeMatchesThePublicDhTable) {
  const double d[6] = {0.089159, 0, 0, 0.10915, 0.09465, 0.0823};
  const double a[6] = {0, -0.425, -0.39225, 0, 0, 0};
  const double alpha[6] = {kPi / 2, 0, 0, kPi / 2, -kPi / 2, 0};
  const UrdfChain loaded = load_urdf(arm("ur5_like.urdf"), chain_options("ur_base", "flange"));
  const ChainDescription& chain = loaded.chain;
  ASSERT_EQ(chain.joints.size(), 6u);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::VectorXd q(6);
    Eigen::Isometry3d expected = Eigen::Isometry3d::Identity();
    for (int i = 0; i < 6; ++i) {
      q[i] = angle(rng);
      expected = expected * dh(q[i], d[i], a[i], alpha[i]);
    }
    const Eigen::Isometry3d got = forward_kinematics(chain, q);
    ASSERT_TRUE(testing::matrices_near(got.matrix(), expected.matrix(), kAngleDigits));
  }
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(chain.joints[i].position_min, -2 * kPi);
    EXPECT_EQ(chain.joints[i].position_max, 2 * kPi);
    EXPECT_EQ(chain.joints[i].velocity_limit, kPi);
    EXPECT_EQ(chain.joints[i].effort_limit, i < 3 ? 150 : 28);
  }
  EXPECT_EQ(chain.joints[2].viscous, 0.8);
  EXPECT_EQ(chain.joints[2].coulomb, 1.5);
  // The tool adapter is fixed below the flange, the tip: it still moves with wrist 3.
  EXPECT_NEAR(chain.joints[5].body.mass, 0.25 + 0.2, kRounding);
}

TEST(UrdfLoader, Ur5LikeMountComposesIntoTheFirstJoint) {
  const ChainDescription chain = load_urdf(arm("ur5_like.urdf"), chain_options("world_mount", "tool0")).chain;
  ASSERT_EQ(chain.joints.size(), 6u);
  EXPECT_TRUE(testing::matrices_near(chain.joints[0].origin_R, rpy(0, 0, kPi), kAngleDigits));
  EXPECT_TRUE(testing::matrices_near(chain.joints[0].origin_p, Eigen::Vector3d(0, 0, 0.01), kRounding));
  // flange (0.0823) then tool0 (0.02 further) along the last joint's axis.
  EXPECT_TRUE(testing::matrices_near(chain.tip_R, Eigen::Matrix3d::Identity(), kRounding));
  EXPECT_TRUE(testing::matrices_near(chain.tip_p, Eigen::Vector3d(0, 0, 0.1023), kRounding));
}

// ---- Fixed joints merged, by hand -----------------------------------------------------------

class UrdfPrismaticFixed : public ::testing::Test {
 protected:
  const UrdfChain loaded = load_urdf(test_urdf("prismatic_fixed.urdf"), chain_options("base_link", "tool_tip"));
  const ChainDescription& chain = loaded.chain;
};

TEST_F(UrdfPrismaticFixed, JointsTypesAxesAndLimits) {
  EXPECT_TRUE(loaded.warnings.empty());
  ASSERT_EQ(chain.joints.size(), 3u);
  const ChainJoint &turret = chain.joints[0], &slide = chain.joints[1], &wrist = chain.joints[2];
  EXPECT_EQ(turret.name, "turret");
  EXPECT_EQ(turret.link, "turret_link");
  EXPECT_EQ(turret.type, JointType::revolute);
  EXPECT_EQ(slide.name, "slide");
  EXPECT_EQ(slide.type, JointType::prismatic);
  EXPECT_EQ(wrist.type, JointType::revolute);
  EXPECT_TRUE(wrist.continuous);
  EXPECT_TRUE(testing::matrices_near(wrist.axis, Eigen::Vector3d(0, 0.6, 0.8), kRounding));  // "0 3 4"
  EXPECT_EQ(slide.position_min, 0);
  EXPECT_EQ(slide.position_max, 0.5);
  EXPECT_EQ(slide.velocity_limit, 0.5);
  EXPECT_EQ(slide.effort_limit, 200);
  EXPECT_EQ(slide.viscous, 20);
  EXPECT_EQ(slide.coulomb, 5);
  EXPECT_EQ(turret.coulomb, 1.5);
  // Continuous: no position limits; effort 0 means unspecified; no friction given.
  EXPECT_EQ(wrist.position_min, -kInf);
  EXPECT_EQ(wrist.position_max, kInf);
  EXPECT_EQ(wrist.velocity_limit, 3);
  EXPECT_EQ(wrist.effort_limit, kInf);
  EXPECT_EQ(wrist.viscous, 0.1);
  EXPECT_EQ(wrist.coulomb, 0);
  EXPECT_EQ(chain.base_link, "base_link");
  EXPECT_EQ(chain.tip_link, "tool_tip");
  EXPECT_TRUE(testing::matrices_near(chain.gravity, Eigen::Vector3d(0, 0, -9.81), 0));
}

TEST_F(UrdfPrismaticFixed, FixedJointsComposeIntoTheNextOrigin) {
  // pedestal_joint (0.1) then turret (0.2).
  EXPECT_TRUE(testing::matrices_near(chain.joints[0].origin_p, Eigen::Vector3d(0, 0, 0.3), kRounding));
  EXPECT_TRUE(testing::matrices_near(chain.joints[0].origin_R, Eigen::Matrix3d::Identity(), kRounding));
  // riser_joint (0, 0, 0.3) then slide (0.1, 0, 0).
  EXPECT_TRUE(testing::matrices_near(chain.joints[1].origin_p, Eigen::Vector3d(0.1, 0, 0.3), kRounding));
  // elbow_spacer (0.4, 0, 0) then wrist (0.05, 0, 0), turned 90 degrees about x.
  EXPECT_TRUE(testing::matrices_near(chain.joints[2].origin_p, Eigen::Vector3d(0.45, 0, 0), kRounding));
  EXPECT_TRUE(testing::matrices_near(chain.joints[2].origin_R, rpy(kPi / 2, 0, 0), kAngleDigits));
  // tool_joint (0, 0, 0.1), turned 90 degrees about y, then tool_tip_joint 0.05 along the new z (= x).
  EXPECT_TRUE(testing::matrices_near(chain.tip_R, rpy(0, kPi / 2, 0), kAngleDigits));
  EXPECT_TRUE(testing::matrices_near(chain.tip_p, Eigen::Vector3d(0.05, 0, 0.1), kAngleDigits));
}

TEST_F(UrdfPrismaticFixed, FixedLinksMergeIntoTheirBodyIncludingSideBranches) {
  // Turret body: turret_link, the riser (on the path) and the camera (a side branch, turned 90
  // degrees about z, so its x and y moments swap); base_camera and pedestal do not move.
  Eigen::Matrix3d riser;
  riser << 0.004, 0.0005, 0, 0.0005, 0.003, 0, 0, 0, 0.005;
  expect_merged(chain.joints[0].body, {{2, {0, 0, 0.1}, diagonal(0.02, 0.02, 0.01)},
                                       {0.5, {0.05, 0.01, 0.2}, diagonal(0.002, 0.001, 0.003)},
                                       {1, {0, 0, 0.35}, riser}});
  // Slide body: the carriage alone (the spacer's all-zero inertial is a massless frame).
  expect_merged(chain.joints[1].body, {{3, {0.2, 0, 0}, diagonal(0.01, 0.05, 0.05)}});
  // Wrist body: the hand (inertia frame turned by rpy 0.2 0.1 0) and the tool (turned 90 degrees
  // about y: its z moment goes to x).
  const Eigen::Matrix3d R = rpy(0.2, 0.1, 0);
  expect_merged(chain.joints[2].body, {{0.8, {0, 0, 0.05}, R * diagonal(0.002, 0.003, 0.004) * R.transpose()},
                                       {0.4, {0.02, 0, 0.1}, diagonal(0.0002, 0.0004, 0.0004)}});
}

TEST(UrdfLoader, GravityIsTakenFromTheOptions) {
  UrdfOptions options = chain_options("base_link", "tool_tip");
  options.gravity = Eigen::Vector3d(9.81, 0, 0);
  const ChainDescription chain = load_urdf(test_urdf("prismatic_fixed.urdf"), options).chain;
  EXPECT_TRUE(testing::matrices_near(chain.gravity, Eigen::Vector3d(9.81, 0, 0), 0));
}

// ---- Refusals -------------------------------------------------------------------------------

struct BadCase {
  std::string file;
  std::vector<std::string> message;  // besides the file name
};

TEST(UrdfLoader, EveryBadFileIsRefusedNamingFileElementAndRule) {
  const std::vector<BadCase> cases = {
      {"malformed_xml.urdf", {":13: malformed XML: an element is not closed by its end tag (in <inertial>)"}},
      {"floating_joint.urdf", {": joint 'j1': is floating between base and tip"}},
      {"planar_joint.urdf", {": joint 'j2': is planar between base and tip"}},
      {"missing_inertial.urdf", {": link 'l1': has no <inertial>", "joint 'j1'"}},
      {"zero_mass.urdf", {": link 'l2': mass must be > 0 (got 0)"}},
      {"not_positive_definite.urdf", {": link 'l1': inertia must be positive definite (principal moments -0.01, "}},
      {"triangle_inequality.urdf", {": link 'l2': inertia violates the triangle inequality (principal moments 0.01, 0.01, 0.05"}},
      {"moving_side_branch.urdf",
       {": joint 'finger_joint': branches off the chain at link 'l1': only serial chains are supported"}},
      {"nonphysical_fixed_link.urdf", {": link 'sensor': mass must be > 0 (got -0.1)"}},
      {"revolute_without_limits.urdf", {": not a valid URDF: Joint [j2] is of type REVOLUTE but it does not specify limits"}},
      {"mimic_joint.urdf", {": joint 'j2': mimics joint 'j1': mimic joints are not supported"}},
      {"reversed_limits.urdf", {": joint 'j2': limit lower must be <= upper", "lower = 1, upper = -1"}},
      {"zero_axis.urdf", {": joint 'j1': axis must be a non-zero vector (got 0 0 0)"}},
  };
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.file);
    const std::string path = test_urdf("bad/" + c.file);
    const std::string message = refusal(path, chain_options("base_link", "l2"));
    EXPECT_EQ(message.rfind(path, 0), 0u) << message;
    expect_contains(message, c.message);
  }
}

// Every refused link in one message, in the chain's order with its line: a file exported with
// several placeholder inertias is mended in one pass. Here zero_mass.urdf with l1's mass made
// negative too: before, the message named l1 alone.
TEST(UrdfLoader, EveryNonPhysicalLinkIsNamedInOneRefusal) {
  std::string text = testing::read_text(test_urdf("bad/zero_mass.urdf"));
  const std::string l1_mass = "<mass value=\"1\"/>";
  ASSERT_NE(text.find(l1_mass), std::string::npos);
  text.replace(text.find(l1_mass), l1_mass.size(), "<mass value=\"-1\"/>");
  const std::string path = testing::temp_dir("urdf_two_bad_links") + "/two_bad.urdf";
  testing::write_text(path, text);
  const std::string message = refusal(path, chain_options("base_link", "l2"));
  expect_contains(message, {path + ":12: link 'l1': mass must be > 0 (got -1)",
                            "; and link 'l2' (line 26): mass must be > 0 (got 0)", "(2 links)",
                            "set allow_nonphysical_inertia"});
  // One bad link: the same message without the list.
  const std::string one = refusal(test_urdf("bad/zero_mass.urdf"), chain_options("base_link", "l2"));
  EXPECT_EQ(one.find("; and "), std::string::npos) << one;
  EXPECT_EQ(one.find("links)"), std::string::npos) << one;
}

TEST(UrdfLoader, OptionsThatDoNotNameAChainAreRefused) {
  const std::string path = test_urdf("prismatic_fixed.urdf");
  expect_contains(refusal(path, chain_options("nope", "tool_tip")),
                  {path + ": link 'nope': is not a link of this robot (base_link)"});
  expect_contains(refusal(path, chain_options("base_link", "nope")),
                  {path + ": link 'nope': is not a link of this robot (tip_link)"});
  expect_contains(refusal(path, chain_options("carriage", "turret_link")),
                  {path + ":48: link 'turret_link': is not a descendant of the base link 'carriage'"});
  expect_contains(refusal(path, chain_options("camera", "pedestal")), {"link 'pedestal': is not a descendant"});
  expect_contains(refusal(path, chain_options("hand", "tool_tip")),
                  {path + ":150: link 'tool_tip': no moving joint between base link 'hand' and this tip link"});
  expect_contains(refusal(path, chain_options("", "tool_tip")), {path + ": base_link is required"});
}

TEST(UrdfLoader, MovingJointsOffTheChainAreRefused) {
  // With the camera as tip, the slide and everything after it would be dropped from the dynamics.
  expect_contains(refusal(test_urdf("prismatic_fixed.urdf"), chain_options("base_link", "camera")),
                  {": joint 'slide': branches off the chain at link 'riser': only serial chains are supported"});
  // A moving joint past the tip: wrist 3 would be ignored.
  expect_contains(refusal(arm("ur5_like.urdf"), chain_options("ur_base", "wrist_2_link")),
                  {": joint 'wrist_3_joint': continues past the tip link 'wrist_2_link': the bodies it moves would be ignored"});
  // The same from a link fixed below the tip.
  const std::string xml = R"(<robot name="gripper">
    <link name="base"/>
    <joint name="j" type="continuous"><parent link="base"/><child link="palm"/></joint>
    <link name="palm"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
    <joint name="mount" type="fixed"><parent link="palm"/><child link="finger_base"/></joint>
    <link name="finger_base"/>
    <joint name="finger" type="continuous"><parent link="finger_base"/><child link="finger_link"/></joint>
    <link name="finger_link"/>
  </robot>)";
  try {
    parse_urdf(xml, "gripper", chain_options("base", "palm"));
    FAIL() << "accepted";
  } catch (const InputError& e) {
    // The joint's line in the text: every rule a link or joint breaks is reported at its line.
    EXPECT_STREQ(e.what(), "gripper:7: joint 'finger': continues past the tip link 'palm' (from link 'finger_base', "
                           "fixed to it): the bodies it moves would be ignored (the tip must end the chain); to carry "
                           "them as a rigid load, lock the joint at a position: locked_joints {\"finger\": 0} [rad]");
  }
}

// ---- Locked joints ---------------------------------------------------------------------------

// An arm of two joints with a hand past its tip: a wrist (revolute) carrying a tool, and two
// fingers (prismatic, the second a mimic of the first). `wrist`, `finger_a`, `finger_b` and
// `j2` are the four joints' elements, so that a test can write any of them as a fixed joint.
struct Hand {
  std::string j2 = R"(<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
      <origin xyz="0 0 0.4" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="1"/></joint>)";
  std::string wrist = R"(<joint name="wrist" type="revolute"><parent link="hand"/><child link="tool"/>
      <origin xyz="0.05 0 0.1" rpy="0 0 0.2"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="5" velocity="1"/></joint>)";
  std::string finger_a = R"(<joint name="finger_a" type="prismatic"><parent link="hand"/><child link="fa"/>
      <origin xyz="0 0 0.06" rpy="0 0 0.5"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="20" velocity="0.2"/></joint>)";
  std::string finger_b = R"(<joint name="finger_b" type="prismatic"><parent link="hand"/><child link="fb"/>
      <origin xyz="0 0 0.06" rpy="0 0 0"/><axis xyz="0 -1 0"/><limit lower="0" upper="0.04" effort="20" velocity="0.2"/>
      <mimic joint="finger_a"/></joint>)";
  std::string text() const {
    const auto link = [](const char* name, const char* mass, const char* xyz) {
      return std::string(R"(<link name=")") + name + R"("><inertial><origin xyz=")" + xyz + R"(" rpy="0.1 0.2 0.3"/><mass value=")" +
             mass + R"("/><inertia ixx="0.02" ixy="0.001" ixz="0" iyy="0.03" iyz="0.002" izz="0.025"/></inertial></link>)";
    };
    return R"(<robot name="hand"><link name="base"/>
      <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.3" rpy="0 0 0"/>
        <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>)" +
           link("l1", "3", "0 0.02 0.15") + j2 + link("l2", "2", "0.01 0 0.2") +
           R"(<joint name="mount" type="fixed"><parent link="l2"/><child link="hand"/><origin xyz="0 0 0.45" rpy="0 0 -0.785398163397"/></joint>)" +
           link("hand", "0.8", "0 0 0.04") + wrist + link("tool", "0.5", "0.03 0 0.05") + finger_a + link("fa", "0.1", "0 0.01 0.02") +
           finger_b + link("fb", "0.1", "0 -0.01 0.02") + "</robot>";
  }
};

void expect_same_chain(const ChainDescription& a, const ChainDescription& b) {
  ASSERT_EQ(a.joints.size(), b.joints.size());
  for (std::size_t i = 0; i < a.joints.size(); ++i) {
    SCOPED_TRACE(a.joints[i].name);
    EXPECT_EQ(a.joints[i].name, b.joints[i].name);
    EXPECT_TRUE(testing::matrices_near(a.joints[i].origin_R, b.joints[i].origin_R, kRounding));
    EXPECT_TRUE(testing::matrices_near(a.joints[i].origin_p, b.joints[i].origin_p, kRounding));
    EXPECT_NEAR(a.joints[i].body.mass, b.joints[i].body.mass, kRounding);
    EXPECT_TRUE(testing::matrices_near(a.joints[i].body.com, b.joints[i].body.com, kRounding));
    EXPECT_TRUE(testing::matrices_near(a.joints[i].body.inertia, b.joints[i].body.inertia, kRounding));
  }
  EXPECT_TRUE(testing::matrices_near(a.tip_R, b.tip_R, kRounding));
  EXPECT_TRUE(testing::matrices_near(a.tip_p, b.tip_p, kRounding));
}

// A locked joint is the fixed joint at its position, written out by hand: a prismatic one's
// origin moved along its axis in the joint frame (rpy 0 0 0.5: 0.03 along y is (-0.03 sin 0.5,
// 0.03 cos 0.5, 0) in the parent's), a revolute one's turned about it (rpy 0 0 0.2 then 0.7 about z
// is rpy 0 0 0.9; 0.4 about y from rpy 0 is 0 0.4 0); a mimic finger follows its leader.
TEST(UrdfLoader, LockedJointsAreFixedJointsAtTheirPosition) {
  const Hand hand;
  UrdfOptions options = chain_options("base", "l2");
  options.locked = {{"finger_a", 0.03}, {"wrist", 0.7}};
  const UrdfChain locked = parse_urdf(hand.text(), "hand", options);
  Hand fixed;
  fixed.wrist = R"(<joint name="wrist" type="fixed"><parent link="hand"/><child link="tool"/><origin xyz="0.05 0 0.1" rpy="0 0 0.9"/></joint>)";
  char moved[200];
  std::snprintf(moved, sizeof moved, R"(<origin xyz="%.17g %.17g 0.06" rpy="0 0 0.5"/>)", -0.03 * std::sin(0.5),
                0.03 * std::cos(0.5));
  fixed.finger_a = R"(<joint name="finger_a" type="fixed"><parent link="hand"/><child link="fa"/>)" + std::string(moved) + "</joint>";
  fixed.finger_b = R"(<joint name="finger_b" type="fixed"><parent link="hand"/><child link="fb"/><origin xyz="0 -0.03 0.06" rpy="0 0 0"/></joint>)";
  const UrdfChain oracle = parse_urdf(fixed.text(), "hand fixed", chain_options("base", "l2"));
  expect_same_chain(locked.chain, oracle.chain);
  EXPECT_TRUE(locked.warnings.empty());
  // The locked fingers' bodies count: at another opening the hand's inertia differs.
  options.locked["finger_a"] = 0.0;
  EXPECT_GT((parse_urdf(hand.text(), "hand", options).chain.joints[1].body.inertia - oracle.chain.joints[1].body.inertia)
                .norm(),
            1e-5);

  // A joint of the arm locked: one joint fewer, the bodies it moved part of the one before.
  options = chain_options("base", "l2");
  options.locked = {{"finger_a", 0.03}, {"wrist", 0.7}, {"j2", 0.4}};
  fixed.j2 = R"(<joint name="j2" type="fixed"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.4" rpy="0 0.4 0"/></joint>)";
  const UrdfChain arm_locked = parse_urdf(hand.text(), "hand", options);
  ASSERT_EQ(arm_locked.chain.joints.size(), 1u);
  expect_same_chain(arm_locked.chain, parse_urdf(fixed.text(), "hand fixed", chain_options("base", "l2")).chain);

  // Mimics in a row: the wrist follows finger_b (10 x 0.03 = 0.3 rad, so rpy 0 0 0.5), which
  // follows finger_a: one lock holds all three.
  Hand relay;
  relay.wrist.replace(relay.wrist.find("</joint>"), 8, R"(<mimic joint="finger_b" multiplier="10"/></joint>)");
  options.locked = {{"finger_a", 0.03}, {"j2", 0.4}};
  fixed.wrist = R"(<joint name="wrist" type="fixed"><parent link="hand"/><child link="tool"/><origin xyz="0.05 0 0.1" rpy="0 0 0.5"/></joint>)";
  expect_same_chain(parse_urdf(relay.text(), "relay", options).chain,
                    parse_urdf(fixed.text(), "hand fixed", chain_options("base", "l2")).chain);
}

TEST(UrdfLoader, LocksThatCannotHoldAreRefused) {
  const Hand hand;
  const auto refused_in = [&](const Hand& h, std::map<std::string, double> locked) {
    UrdfOptions options = chain_options("base", "l2");
    options.locked_where = "robot.urdf.locked_joints";
    options.locked = std::move(locked);
    try {
      parse_urdf(h.text(), "hand", options);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  const auto refused = [&](std::map<std::string, double> locked) { return refused_in(hand, std::move(locked)); };
  // Unlocked, a finger past the tip is refused with the lock that would carry it.
  // The object offered is the whole one to write: the locks given, then the new ones.
  expect_contains(refused({{"wrist", 0}}), {"joint 'finger_a': continues past the tip link 'l2'",
                                            "so do joint 'finger_b' (line 6, past the tip); to carry all their bodies as a "
                                            "rigid load, lock the joints at a position: robot.urdf.locked_joints "
                                            "{\"wrist\": 0, \"finger_a\": 0} [rad, m]"});
  // All of them in one message, each once, a mimic left to its leader: one run to fix the file.
  expect_contains(refused({}), {"hand:4: joint 'wrist': continues past the tip link 'l2' (from link 'hand', fixed to it)",
                                "so do joints 'finger_a' (line 5, past the tip), 'finger_b' (line 6, past the tip)",
                                "robot.urdf.locked_joints {\"wrist\": 0, \"finger_a\": 0} [rad, m]"});
  // A joint under a loose one (a finger's tip joint) is listed with it, not in a second run.
  Hand tipped;
  tipped.finger_a += R"(<joint name="tip_a" type="revolute"><parent link="fa"/><child link="fa_tip"/><axis xyz="1 0 0"/>
      <limit lower="-1" upper="1" effort="1" velocity="1"/></joint><link name="fa_tip"/>)";
  expect_contains(refused_in(tipped, {{"wrist", 0}}), {"so do joints 'tip_a' (line 6, past the tip), 'finger_b' (line 7, past the tip)",
                                            "{\"wrist\": 0, \"finger_a\": 0, \"tip_a\": 0}"});
  expect_contains(refused({{"wrist", 0}, {"finger_a", 0}, {"fingr_b", 0}}),
                  {"robot.urdf.locked_joints.fingr_b: names no joint of hand (its movable joints: "});
  expect_contains(refused({{"wrist", 0}, {"finger_a", 0}, {"mount", 0}}),
                  {"robot.urdf.locked_joints.mount: hand:", "joint 'mount' is fixed: only a revolute, continuous or "
                                                            "prismatic joint can be locked"});
  expect_contains(refused({{"wrist", 0}, {"finger_a", 0.05}}),
                  {"robot.urdf.locked_joints.finger_a: 0.05 m is outside hand:", "joint 'finger_a''s limits [0, 0.04]"});
  // A mimic locked explicitly is checked as any lock; one that follows its leader out of its own
  // limits is named with the leader's lock and the rule it follows.
  expect_contains(refused({{"wrist", 0}, {"finger_a", 0.03}, {"finger_b", -0.01}}),
                  {"robot.urdf.locked_joints.finger_b: -0.01 m is outside"});
  Hand doubled;
  doubled.finger_b.replace(doubled.finger_b.find(R"(<mimic joint="finger_a"/>)"), 25,
                           R"(<mimic joint="finger_a" multiplier="2"/>)");
  UrdfOptions options = chain_options("base", "l2");
  options.locked_where = "robot.urdf.locked_joints";
  options.locked = {{"wrist", 0}, {"finger_a", 0.03}};
  try {
    parse_urdf(doubled.text(), "hand", options);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    expect_contains(e.what(), {"robot.urdf.locked_joints.finger_a (joint 'finger_b' mimics joint 'finger_a': 2 x 0.03 + 0 = "
                               "0.06): 0.06 m is outside hand:", "joint 'finger_b''s limits [0, 0.04]"});
  }
  // A follower locked too must agree with its leader.
  expect_contains(refused({{"wrist", 0}, {"finger_a", 0.03}, {"finger_b", 0.02}}),
                  {"robot.urdf.locked_joints.finger_b: is 0.02, but joint 'finger_b' mimics joint 'finger_a': 1 x 0.03 + 0 = "
                   "0.03: lock the leader alone"});
  EXPECT_EQ(refused({{"wrist", 0}, {"finger_a", 0.03}, {"finger_b", 0.03}}), "(accepted)");
  Hand coupled;  // finger_b follows a joint of the arm: refused, the hint says what its lock means
  coupled.finger_b.replace(coupled.finger_b.find(R"(<mimic joint="finger_a"/>)"), 25, R"(<mimic joint="j2"/>)");
  options.locked = {{"finger_a", 0.03}, {"wrist", 0}};
  try {
    parse_urdf(coupled.text(), "hand", options);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    expect_contains(e.what(), {"joint 'finger_b': continues past the tip link 'l2'",
                               "robot.urdf.locked_joints {\"finger_a\": 0.03, \"wrist\": 0, \"finger_b\": 0} [m, rad] "
                               "('finger_b' mimics joint 'j2', which it no longer follows locked)"});
  }
  // A floating or planar joint past the tip cannot be locked: refused as such, no lock offered.
  Hand planar;
  planar.wrist.replace(planar.wrist.find(R"(type="revolute")"), 15, R"(type="planar")");
  options.locked = {{"finger_a", 0.03}};
  try {
    parse_urdf(planar.text(), "hand", options);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("joint 'wrist': is planar, past the tip link 'l2': the bodies it moves would be "
                                         "ignored, and only revolute, continuous and prismatic joints can be locked"),
              std::string::npos)
        << e.what();
  }
  options.locked = {{"finger_a", 0.03}, {"wrist", 0}};
  try {
    parse_urdf(planar.text(), "hand", options);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    expect_contains(e.what(), {"robot.urdf.locked_joints.wrist: hand:", "joint 'wrist' is planar: only a revolute"});
  }
  // Every joint of the chain locked: nothing moves, and the message says why.
  UrdfOptions short_arm = chain_options("base", "l1");
  short_arm.locked_where = "robot.urdf.locked_joints";
  short_arm.locked = {{"j2", 0}, {"wrist", 0}, {"finger_a", 0}, {"j1", 0}};
  try {
    parse_urdf(hand.text(), "hand", short_arm);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    expect_contains(e.what(), {"no moving joint between base link 'base' and this tip link (every one is locked: "
                               "robot.urdf.locked_joints)"});
  }
  // A lock on a joint the chain never meets is a mistake, not a no-op: here a second arm on the
  // base, which does not move.
  Hand two_arms;
  two_arms.j2 += R"(<joint name="other" type="revolute"><parent link="base"/><child link="o"/><axis xyz="0 0 1"/>
      <limit lower="-1" upper="1" effort="1" velocity="1"/></joint><link name="o"/>)";
  UrdfOptions with_other = chain_options("base", "l2");
  with_other.locked = {{"wrist", 0}, {"finger_a", 0}, {"other", 0.5}};
  try {
    parse_urdf(two_arms.text(), "two arms", with_other);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    expect_contains(e.what(), {"locked_joints.other: two arms:", "joint 'other' is neither between base link 'base' and tip "
                                                                 "link 'l2' nor on the bodies they move: locking it changes nothing"});
  }
}

// A fixed link of zero mass with an inertia (a simulator's placeholder) is a frame: its inertia
// is ignored, and said; the bodies are those of the same file without that inertial.
TEST(UrdfLoader, AMasslessFixedLinkWithAnInertiaIsAFrame) {
  const Hand hand;
  std::string text = hand.text();
  const std::string frame = R"(<joint name="flange" type="fixed"><parent link="l2"/><child link="frame"/><origin xyz="0 0 0.5"/></joint>)";
  const std::string placeholder = R"(<link name="frame"><inertial><mass value="0"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>)";
  UrdfOptions options = chain_options("base", "l2");
  options.locked = {{"finger_a", 0.01}, {"wrist", 0}};
  const std::string end = "</robot>";
  const std::string with = text.substr(0, text.size() - end.size()) + frame + placeholder + end;
  const std::string without = text.substr(0, text.size() - end.size()) + frame + R"(<link name="frame"/>)" + end;
  const UrdfChain a = parse_urdf(with, "frame", options), b = parse_urdf(without, "no inertial", options);
  expect_same_chain(a.chain, b.chain);
  ASSERT_EQ(a.warnings.size(), 1u);
  expect_contains(a.warnings[0], {"link 'frame': mass 0 with a non-zero inertia", "taken as a massless frame"});
  EXPECT_TRUE(b.warnings.empty());
}

// A fixed helper link of 1e-8 kg with a rank-1 1e-8 tensor (as a robot maker's file has them)
// is not physical but cannot change a digit of the dynamics: left out and said, the chain that of
// the file without it. One of 0.1 kg is not negligible: refused as before
// (bad/nonphysical_fixed_link.urdf). A gram with 0.01 kg m^2 (a radius of gyration of 3.2 m, on
// an arm that reaches 1.3 m) is kept and warned.
TEST(UrdfLoader, NegligibleHelperLinksAreLeftOutAndPlaceholderInertiasWarned) {
  const Hand hand;
  UrdfOptions options = chain_options("base", "l2");
  options.locked = {{"finger_a", 0.01}, {"wrist", 0}};
  const std::string end = "</robot>";
  const auto with = [&](const std::string& extra) {
    const std::string text = hand.text();
    return text.substr(0, text.size() - end.size()) + extra + end;
  };
  const std::string helper = R"(<joint name="helper_joint" type="fixed"><parent link="l2"/><child link="helper"/></joint>
    <link name="helper"><inertial><mass value="1.0E-08"/><inertia ixx="1.0E-08" ixy="1.0E-08" ixz="1.0E-08" iyy="1.0E-08" iyz="1.0E-08" izz="1.0E-08"/></inertial></link>)";
  const UrdfChain a = parse_urdf(with(helper), "helper", options);
  const UrdfChain b = parse_urdf(hand.text(), "plain", options);
  expect_same_chain(a.chain, b.chain);
  ASSERT_EQ(a.warnings.size(), 1u);
  expect_contains(a.warnings[0], {"helper:", "link 'helper': inertia must be positive definite (principal moments 0, 0, 3e-08), "
                                  "but negligible beside the body of joint 'j2' (1e-08 of its 3.5 kg): left out"});
  std::string heavy = helper;
  heavy.replace(heavy.find(R"(<mass value="1.0E-08"/>)"), 23, R"(<mass value="0.1"/>)");
  try {
    parse_urdf(with(heavy), "heavy", options);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    expect_contains(e.what(), {"link 'helper': inertia must be positive definite"});
  }
  // The same milligrams 1 km off (an origin in mm read as m) weigh in through the parallel axis:
  // refused, not left out.
  std::string far = helper;
  far.replace(far.find(R"(<child link="helper"/>)"), 22, R"(<child link="helper"/><origin xyz="1000 0 0"/>)");
  try {
    parse_urdf(with(far), "far", options);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    expect_contains(e.what(), {"link 'helper': inertia must be positive definite"});
  }
  // A pendulum's rod past its only joint (tip: the rod itself): its radius of gyration, 0.29 m, is
  // within the 0.5 m its centre reaches: no warning.
  const UrdfChain rod = parse_urdf(R"(<robot name="p"><link name="base"/>
    <joint name="j" type="continuous"><parent link="base"/><child link="rod"/><axis xyz="0 1 0"/></joint>
    <link name="rod"><inertial><origin xyz="0 0 -0.5"/><mass value="1"/>
      <inertia ixx="0.08333" ixy="0" ixz="0" iyy="0.08333" iyz="0" izz="0.0001"/></inertial></link></robot>)",
                                   "pendulum", chain_options("base", "rod"));
  EXPECT_TRUE(rod.warnings.empty()) << rod.warnings.front();
  const std::string placeholder = R"(<joint name="pad_joint" type="fixed"><parent link="l2"/><child link="pad"/></joint>
    <link name="pad"><inertial><mass value="0.001"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>)";
  const UrdfChain c = parse_urdf(with(placeholder), "pad", options);
  ASSERT_EQ(c.warnings.size(), 1u);
  expect_contains(c.warnings[0], {"link 'pad': mass 0.001 kg with a principal moment of 0.01 kg m^2 is a radius of gyration of "
                                  "3.16 m, more than the arm's reach (", "a placeholder inertia? It counts in the body of joint 'j2'"});
  EXPECT_NEAR(c.chain.joints[1].body.mass, b.chain.joints[1].body.mass + 0.001, kRounding);
}

// urdfdom's own refusals name an element but no line: the line is added from the text.
TEST(UrdfLoader, UrdfdomsRefusalsGetTheElementsLine) {
  const std::string xml = R"(<robot name="no_base">
    <link name="arm"/>
    <joint name="mount" type="fixed"><parent link="base_link"/><child link="arm"/></joint>
  </robot>)";
  try {
    parse_urdf(xml, "no_base", chain_options("base_link", "arm"));
    FAIL() << "accepted";
  } catch (const InputError& e) {
    expect_contains(e.what(), {"no_base:3: joint 'mount': not a valid URDF: ", "parent link [base_link] of joint [mount] not found"});
  }
  const std::string no_limits = R"(<robot name="r"><link name="a"/><link name="b"/>
    <joint name="hinge" type="revolute"><parent link="a"/><child link="b"/></joint></robot>)";
  try {
    parse_urdf(no_limits, "no_limits", chain_options("a", "b"));
    FAIL() << "accepted";
  } catch (const InputError& e) {
    expect_contains(e.what(), {"no_limits:2: joint 'hinge': not a valid URDF"});
  }
}

TEST(UrdfLoader, MovingBranchesOffTheBaseAreIgnored) {
  // The base does not move, so a second arm on it does not load this one.
  const std::string xml = R"(<robot name="two_arms">
    <link name="base"/>
    <joint name="left" type="continuous"><parent link="base"/><child link="l"/></joint>
    <link name="l"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
    <joint name="right" type="continuous"><parent link="base"/><child link="r"/></joint>
    <link name="r"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  </robot>)";
  const ChainDescription chain = parse_urdf(xml, "two_arms", chain_options("base", "l")).chain;
  ASSERT_EQ(chain.joints.size(), 1u);
  EXPECT_EQ(chain.joints[0].name, "left");
  // No <axis>: URDF's default, x.
  EXPECT_TRUE(testing::matrices_near(chain.joints[0].axis, Eigen::Vector3d::UnitX(), 0));
}

TEST(UrdfLoader, AllowNonphysicalInertiaWarnsNamingTheLink) {
  const std::vector<BadCase> cases = {
      {"zero_mass.urdf", {": link 'l2': mass must be > 0 (got 0)"}},
      {"not_positive_definite.urdf", {": link 'l1': inertia must be positive definite"}},
      {"triangle_inequality.urdf", {": link 'l2': inertia violates the triangle inequality"}},
      {"nonphysical_fixed_link.urdf", {": link 'sensor': mass must be > 0 (got -0.1)"}},
  };
  UrdfOptions options = chain_options("base_link", "l2");
  options.allow_nonphysical_inertia = true;
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.file);
    const std::string path = test_urdf("bad/" + c.file);
    const UrdfChain loaded = load_urdf(path, options);
    EXPECT_EQ(loaded.chain.joints.size(), 2u);
    ASSERT_EQ(loaded.warnings.size(), 1u);
    EXPECT_EQ(loaded.warnings[0].rfind(path, 0), 0u) << loaded.warnings[0];
    expect_contains(loaded.warnings[0], c.message);
    expect_contains(loaded.warnings[0], {"allow_nonphysical_inertia"});
  }
  // The negative mass is merged as given.
  EXPECT_NEAR(load_urdf(test_urdf("bad/nonphysical_fixed_link.urdf"), options).chain.joints[1].body.mass, 0.9,
              kRounding);
  // A body without any mass properties (a DH-derived URDF's dummy link) is massless, as a zero
  // <mass> is: accepted under the allowance, and said.
  const UrdfChain massless = load_urdf(test_urdf("bad/missing_inertial.urdf"), options);
  ASSERT_EQ(massless.warnings.size(), 1u);
  expect_contains(massless.warnings[0], {": link 'l1': has no <inertial>", "taken as massless", "allow_nonphysical_inertia"});
  EXPECT_EQ(massless.chain.joints[0].body.mass, 0);
  EXPECT_TRUE(testing::matrices_near(massless.chain.joints[0].body.inertia, Eigen::Matrix3d::Zero(), 0));
}

TEST(UrdfLoader, UnreadableFileIsRefused) {
  const std::string path = testing::temp_dir("urdf_unreadable") + "/missing.urdf";
  expect_contains(refusal(path, chain_options("base_link", "l2")), {path + ": cannot be read ("});
}

TEST(UrdfLoader, UrdfdomPrintsNothingOfItsOwn) {
  ::testing::internal::CaptureStderr();
  ::testing::internal::CaptureStdout();
  refusal(test_urdf("bad/revolute_without_limits.urdf"), chain_options("base_link", "l2"));
  const std::string out = ::testing::internal::GetCapturedStdout();
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(err, "");
  EXPECT_EQ(out, "");
}

// ---- From text ------------------------------------------------------------------------------

const char* kPendulum = R"(<?xml version="1.0"?>
<robot name="pendulum">
  <link name="world"/>
  <joint name="hinge" type="revolute">
    <parent link="world"/><child link="rod"/>
    <origin xyz="0 0 1" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1" upper="1" velocity="0" effort="7"/>
  </joint>
  <link name="rod">
    <inertial>
      <origin xyz="0 0 -0.5" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.17" ixy="0" ixz="0" iyy="0.17" iyz="0" izz="0.01"/>
    </inertial>
  </link>
</robot>
)";

TEST(UrdfLoader, ParsesText) {
  const UrdfChain loaded = parse_urdf(kPendulum, "pendulum text", chain_options("world", "rod"));
  const ChainDescription& chain = loaded.chain;
  EXPECT_EQ(chain.source, "pendulum text");
  ASSERT_EQ(chain.joints.size(), 1u);
  const ChainJoint& hinge = chain.joints[0];
  EXPECT_TRUE(testing::matrices_near(hinge.axis, Eigen::Vector3d(0, -1, 0), 0));
  EXPECT_TRUE(testing::matrices_near(hinge.origin_p, Eigen::Vector3d(0, 0, 1), 0));
  EXPECT_EQ(hinge.position_min, -1);
  EXPECT_EQ(hinge.position_max, 1);
  EXPECT_EQ(hinge.velocity_limit, kInf);  // 0: unspecified
  EXPECT_EQ(hinge.effort_limit, 7);
  EXPECT_EQ(hinge.viscous, 0);  // no <dynamics>
  EXPECT_EQ(hinge.body.mass, 2);
  EXPECT_TRUE(testing::matrices_near(hinge.body.com, Eigen::Vector3d(0, 0, -0.5), 0));
  EXPECT_TRUE(testing::matrices_near(hinge.body.inertia, diagonal(0.17, 0.17, 0.01), 0));
  EXPECT_TRUE(testing::matrices_near(chain.tip_p, Eigen::Vector3d::Zero(), 0));
}

TEST(UrdfLoader, TextErrorsNameTheSource) {
  std::string broken = kPendulum;
  broken.erase(broken.find("</joint>"), 8);
  try {
    parse_urdf(broken, "pendulum text", chain_options("world", "rod"));
    FAIL() << "accepted";
  } catch (const InputError& e) {
    expect_contains(e.what(), {"pendulum text:", ": malformed XML"});
  }
  try {
    parse_urdf(kPendulum, "pendulum text", chain_options("world", "stick"));
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "pendulum text: link 'stick': is not a link of this robot (tip_link)");
  }
}

// What urdfdom takes silently: a malformed number in <inertial> (read as 0, so that the error
// blamed the physics) and xacro (an included part's mass would vanish). Each named with its line.
TEST(UrdfLoader, MalformedInertialNumbersAndXacroAreNamedWithTheirLine) {
  struct Case {
    std::string from, to;
    std::vector<std::string> message;
  };
  const std::vector<Case> cases = {
      {R"(<mass value="2"/>)", R"(<mass value="1,5"/>)", {"pendulum text:13: link 'rod': <mass> value=\"1,5\" is not a finite number"}},
      {R"(<mass value="2"/>)", R"(<mass value="nan"/>)", {":13: link 'rod': <mass> value=\"nan\""}},
      {R"(iyy="0.17")", R"(iyy="0.17kg")", {":14: link 'rod': <inertia> iyy=\"0.17kg\" is not a finite number"}},
      {R"(<origin xyz="0 0 -0.5" rpy="0 0 0"/>)", R"(<origin xyz="0 nan -0.5" rpy="0 0 0"/>)",
       {":12: link 'rod': <origin> xyz=\"0 nan -0.5\" is not 3 finite numbers"}},
      {R"(<link name="world"/>)", R"(<link name="world"/><xacro:include filename="$(find arm)/hand.xacro"/>)",
       {":3: <xacro:include> is xacro", "expand it first"}},
      {R"(<origin xyz="0 0 1" rpy="0 0 0"/>)", R"(<origin xyz="0 0 1" rpy="0 0 ${pi/2}"/>)",
       {":6: <origin> rpy=\"0 0 ${pi/2}\" is a xacro expression"}},
  };
  for (const Case& c : cases) {
    std::string text = kPendulum;
    ASSERT_NE(text.find(c.from), std::string::npos) << c.from;
    text.replace(text.find(c.from), c.from.size(), c.to);
    SCOPED_TRACE(c.to);
    try {
      parse_urdf(text, "pendulum text", chain_options("world", "rod"));
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      expect_contains(e.what(), c.message);
    }
  }
  // As urdfdom reads numbers: leading blanks and '+' are part of one.
  std::string text = kPendulum;
  text.replace(text.find(R"(<mass value="2"/>)"), 17, R"(<mass value=" +2"/>)");
  EXPECT_EQ(parse_urdf(text, "pendulum text", chain_options("world", "rod")).chain.joints[0].body.mass, 2);
}

// A link with two parent joints is not a tree: named with both joints. A transmission's motor
// inertia is not read from the URDF: its reflected inertia N^2 Im is named for robot.armature.
TEST(UrdfLoader, TwoParentsAreRefusedAndATransmissionsMotorInertiaIsNamed) {
  std::string text = kPendulum;
  const std::string second = R"(<joint name="again" type="fixed"><parent link="world"/><child link="rod"/></joint>
</robot>)";
  text.replace(text.find("</robot>"), 8, second);
  try {
    parse_urdf(text, "pendulum text", chain_options("world", "rod"));
    ADD_FAILURE() << "two parents accepted";
  } catch (const InputError& e) {
    expect_contains(e.what(), {"pendulum text:17: link 'rod' is the child of joints 'hinge' and 'again'"});
  }
  text = kPendulum;
  const std::string transmission = R"(<transmission name="t1"><type>transmission_interface/SimpleTransmission</type>
  <joint name="hinge"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
  <actuator name="m1"><mechanicalReduction>100</mechanicalReduction><motorInertia>0.0001</motorInertia></actuator>
</transmission>
</robot>)";
  text.replace(text.find("</robot>"), 8, transmission);
  const UrdfChain loaded = parse_urdf(text, "pendulum text", chain_options("world", "rod"));
  ASSERT_EQ(loaded.warnings.size(), 1u);
  expect_contains(loaded.warnings[0], {"pendulum text:17: transmission 't1'", "reflected inertia, 1 kg m^2", "robot.armature"});
}

// ---- The physical-inertia rule --------------------------------------------------------------

BodyInertia body_with(double mass, const Eigen::Matrix3d& inertia) {
  BodyInertia b;
  b.mass = mass;
  b.inertia = inertia;
  return b;
}

TEST(UrdfPhysicalInertia, NamesTheBrokenRule) {
  EXPECT_EQ(physical_inertia_violation(body_with(1, diagonal(1, 2, 2.5))), "");
  EXPECT_EQ(physical_inertia_violation(body_with(0, diagonal(1, 1, 1))), "mass must be > 0 (got 0)");
  EXPECT_EQ(physical_inertia_violation(body_with(-2, diagonal(1, 1, 1))), "mass must be > 0 (got -2)");
  EXPECT_EQ(physical_inertia_violation(body_with(std::nan(""), diagonal(1, 1, 1))), "mass must be finite (got nan)");
  Eigen::Matrix3d asymmetric = diagonal(1, 1, 1);
  asymmetric(0, 2) = 0.1;
  EXPECT_EQ(physical_inertia_violation(body_with(1, asymmetric)), "inertia must be symmetric (Ixz = 0.1, Izx = 0)");
  EXPECT_EQ(physical_inertia_violation(body_with(1, diagonal(1, 0, 1))),
            "inertia must be positive definite (principal moments 0, 1, 1)");
  EXPECT_EQ(physical_inertia_violation(body_with(1, diagonal(1, 1, 3))),
            "inertia violates the triangle inequality (principal moments 1, 1, 3: the largest exceeds the sum of "
            "the other two)");
}

TEST(UrdfPhysicalInertia, TriangleInequalityHasRelativeSlack) {
  // A thin disc is at the limit: Izz = Ixx + Iyy.
  EXPECT_EQ(physical_inertia_violation(body_with(1, diagonal(1, 1, 2 * (1 + 1e-10)))), "");
  EXPECT_NE(physical_inertia_violation(body_with(1, diagonal(1, 1, 2 * (1 + 1e-8)))), "");
  EXPECT_EQ(physical_inertia_violation(body_with(1, diagonal(1, 1, 2 * (1 + 1e-8))), 1e-6), "");
  // Rotated off the principal axes, the same rule holds.
  const Eigen::Matrix3d R = rpy(0.3, -0.2, 1.1);
  EXPECT_NE(physical_inertia_violation(body_with(1, R * diagonal(1, 1, 2.1) * R.transpose())), "");
  EXPECT_EQ(physical_inertia_violation(body_with(1, R * diagonal(1, 1, 1.9) * R.transpose())), "");
}

}  // namespace
}  // namespace mrac
