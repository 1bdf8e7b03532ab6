// The robot model a design describes: the two-link closed form (also in the runtime) or a serial
// chain (toolkit only, for now).
#include "common/error.h"
#include "robot/chain_model.h"
#include "robot/robot_model.h"

namespace mrac {

std::unique_ptr<RobotModel> make_robot_model(const RobotSpec& spec) {
  if (spec.model == "two_link_planar") return std::make_unique<TwoLinkPlanar>(spec.gravity, spec.q1_offset);
  if (spec.model == "serial_chain" && spec.chain && spec.chain_base)
    return std::make_unique<ChainRobotModel>(spec.chain, spec.chain_base);
  fail("robot.model", "a robot model is required here (known: \"two_link_planar\", a \"urdf\" or a \"dh\" table)");
}

}  // namespace mrac
