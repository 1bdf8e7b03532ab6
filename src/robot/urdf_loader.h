// Reads a serial chain from a URDF file with urdfdom (urdfdom stays out of this header).
#pragma once

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "robot/chain_description.h"

namespace mrac {

struct UrdfOptions {
  std::string base_link;       // required: the chain starts at this link (fixed to the world)
  std::string tip_link;        // required: and ends at this one
  Eigen::Vector3d gravity = Eigen::Vector3d(0, 0, -9.81);  // in the base-link frame [m/s^2]
  // Accept bodies whose mass properties are not physical (zero mass, triangle inequality
  // broken), as published tables sometimes have them; each is reported in warnings.
  bool allow_nonphysical_inertia = false;
  // Joints held at a position [rad, or m for a prismatic one], as fixed joints there: a gripper's
  // fingers past the tip, a joint of the arm to leave out. A mimic joint whose leader is locked
  // follows it (multiplier x position + offset) unless locked itself. locked_where names the
  // option in messages (the design's "robot.urdf.locked_joints").
  std::map<std::string, double> locked;
  std::string locked_where = "locked_joints";
};

struct UrdfChain {
  ChainDescription chain;
  std::vector<std::string> warnings;  // one line each, naming the file and the element
};

// Parses path and extracts the chain base_link -> tip_link:
// - revolute, continuous and prismatic joints become chain joints (axis normalized; limits and
//   <dynamics damping friction> copied into the joint's limits, viscous and coulomb);
// - fixed joints are merged: a fixed child's mass properties are added to its parent body, and
//   its transform composes into the next joint's origin (or into tip_R, tip_p);
// - links fixed to the base link do not move and are ignored;
// - a locked joint is a fixed joint at its position (its motion composed into its origin); a
//   fixed link of zero mass is a massless frame, its inertia (a placeholder: a body without mass
//   has none) ignored with a warning.
// Throws InputError naming the file and the element ("<file>: joint 'elbow': ...") when the file
// cannot be read or parsed (with the parser's line when it gives one), a link does not exist,
// the chain does not connect base_link to tip_link, a joint between them is floating or planar,
// a moving body has no inertial, or a body's inertia is not physical (unless allowed), a moving
// joint branches off the chain or continues past the tip (unless locked), or a lock names no
// joint, a joint that cannot move, one outside its limits, or one the chain never meets.
UrdfChain load_urdf(const std::string& path, const UrdfOptions& options);
// The same from text; source names it in messages.
UrdfChain parse_urdf(const std::string& xml, const std::string& source, const UrdfOptions& options);

}  // namespace mrac
