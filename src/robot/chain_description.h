// A serial chain of rigid bodies as a robot description gives it (URDF or DH table), before any
// dynamics is computed. Loaders (robot/urdf_loader.h, robot/dh_table.h) produce it; SerialChain
// (robot/serial_chain.h) is built from it.
//
// Frames and conventions (docs/theory.md, "Serial chains"):
// - Body i is the body that joint i moves (with every link fixed to it merged in). Its frame is
//   the joint frame after the joint's motion, as in URDF: the frame of the joint's child link.
// - origin_R, origin_p: pose of joint i's frame, at q_i = 0, in the frame of body i-1 (of the base
//   link for i = 0). origin_R maps joint-frame coordinates to parent-frame coordinates.
// - axis: unit vector in the joint frame. Revolute: q_i is the angle [rad] about it (right hand);
//   prismatic: q_i is the displacement [m] along it.
// - gravity: the gravity acceleration in the base-link frame [m/s^2] (e.g. (0, 0, -9.81) for a
//   base whose z axis points up).
// SI units throughout: m, kg, kg m^2, rad, N m (N for prismatic joints).
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

namespace mrac {

enum class JointType { revolute, prismatic };

// Mass properties of one body in its own frame.
struct BodyInertia {
  double mass = 0;                                        // [kg]
  Eigen::Vector3d com = Eigen::Vector3d::Zero();          // centre of mass in the body frame [m]
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();      // about the com, body-frame axes [kg m^2]
};

struct ChainJoint {
  std::string name;            // the joint's name (URDF joint name, or "joint<i>" for DH)
  std::string link;            // the body's name (URDF child link, or "link<i>" for DH)
  JointType type = JointType::revolute;
  bool continuous = false;     // URDF "continuous": revolute without position limits
  Eigen::Matrix3d origin_R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d origin_p = Eigen::Vector3d::Zero();    // [m]
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();       // unit
  BodyInertia body;
  // Drive properties of the joint (plant side). Armature: rotor inertia reflected to the joint,
  // G^2 J_m [kg m^2] (kg for prismatic); viscous [N m s/rad]; Coulomb [N m].
  double armature = 0, viscous = 0, coulomb = 0;
  double position_min = -std::numeric_limits<double>::infinity();  // [rad] or [m]
  double position_max = std::numeric_limits<double>::infinity();
  double velocity_limit = std::numeric_limits<double>::infinity(); // [rad/s] or [m/s]
  double effort_limit = std::numeric_limits<double>::infinity();   // [N m] or [N]
  // The unit of its position: "m" for a prismatic joint, else "rad".
  const char* position_unit() const { return type == JointType::prismatic ? "m" : "rad"; }
};

struct ChainDescription {
  std::string source;          // the file it came from, for messages
  std::string base_link, tip_link;
  Eigen::Vector3d gravity = Eigen::Vector3d(0, 0, -9.81);  // in the base frame [m/s^2]
  std::vector<ChainJoint> joints;                          // from the base to the tip
  // Pose of the tip link's frame in the frame of the last body (fixed joints after the last
  // moving joint), for kinematics.
  Eigen::Matrix3d tip_R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d tip_p = Eigen::Vector3d::Zero();
};

// A body's 10 standard parameters [m, m c, Ixx, Ixy, Ixz, Iyy, Iyz, Izz] (inertia about the body
// origin, in which the dynamics are linear) and back; the way back needs mass > 0.
Eigen::Matrix<double, 10, 1> body_parameters(const BodyInertia& body);
BodyInertia body_from_parameters(const Eigen::Matrix<double, 10, 1>& p);

// Why a body's mass properties are not those of a physical rigid body, or "" when they are:
// mass > 0, the inertia about the com symmetric positive definite and satisfying the triangle
// inequalities (each principal moment at most the sum of the other two). tolerance: relative
// slack on those inequalities (published tables print few digits).
std::string physical_inertia_violation(const BodyInertia& body, double tolerance = 1e-9);

}  // namespace mrac
