// What a design's robot section describes: the robot stage's own types, which the config stage
// fills from JSON (so that robot/ depends on nothing above it).
// Units: SI throughout (rad, rad/s, s, N m, kg, m).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>

#include "common/smooth_sign.h"

namespace mrac {

class SerialChain;
struct BaseParameters;

// Physical description of the two-link planar arm (paper, section 4).
struct TwoLinkPhysical {
  double m1 = 0, m2 = 0;    // link masses [kg]
  double l1 = 0, l2 = 0;    // link lengths [m]
  double lc1 = 0, lc2 = 0;  // joint-to-centre-of-mass distances [m]
  double I1 = 0, I2 = 0;    // link inertias about their centres of mass [kg m^2]
};

struct RobotSpec {
  // "two_link_planar", "serial_chain" (a URDF or DH table), or "" when the section gives only
  // "joints"
  std::string model;
  int joints = 0;
  // True (plant) parameters. Two-link: [kg m^2, kg m^2, kg m^2, kg m, kg m]; serial chain: the
  // base parameters (chain_base below), mixed units as their descriptions say.
  Eigen::VectorXd theta;
  std::optional<TwoLinkPhysical> physical;
  double gravity = 9.81;    // [m/s^2] two-link arm
  double q1_offset = 0;     // [rad] model angle of joint 1 = q1 + q1_offset (gravity direction)
  Eigen::VectorXd viscous;  // plant viscous friction per joint [N m s/rad]
  Eigen::VectorXd coulomb;  // plant Coulomb friction per joint [N m]
  double coulomb_velocity = 0.01;  // [rad/s] smooth sign tanh(qdot / coulomb_velocity)
  // Serial chains: the constant model and its base parameters, shared by every stage and thread.
  std::shared_ptr<const SerialChain> chain;
  std::shared_ptr<const BaseParameters> chain_base;
};

// The plant's friction torque at joint j [N m]: viscous qdot + Coulomb tanh(qdot / v0), the model
// the simulator's plant, its torque demand and mrac excite's torque prediction share.
inline double plant_friction(const RobotSpec& r, int j, double qdot) {
  double f = r.viscous[j] * qdot;
  if (r.coulomb[j] != 0) f += r.coulomb[j] * smooth_sign(qdot, r.coulomb_velocity, true);
  return f;
}

}  // namespace mrac
