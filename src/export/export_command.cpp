#include "export/export_command.h"

#include <fstream>
#include <iostream>

#include "common/error.h"
#include "control/controller.h"
#include "control/physical_projection.h"
#include "io/output_dir.h"
#include "robot/robot_model.h"
#include "robot/serial_chain.h"
#include "synth/design_synthesis.h"

namespace mrac {

RuntimeParameters runtime_parameters(const Design& design) {
  const std::string& src = design.source;
  if (!design.has_controller || design.controller.type != "mrac")
    fail(src + ": controller.type", "mrac export writes the MRAC's runtime (got \"" +
                                        (design.has_controller ? design.controller.type : std::string()) + "\")");
  if (design.robot.model != "two_link_planar" && !design.robot.chain)
    fail(src + ": robot", "the runtime has the two-link arm's closed form and serial chains (URDF, DH)");
  if (!design.has_scenario || !(design.scenario.sampling_period > 0))
    fail(src + ": scenario.sampling_period", "is required: the runtime runs once per sample period [s]");
  const MracSpec& m = design.controller.mrac;
  if (m.L1.size() != design.robot.joints)
    fail(src + ": controller.observer", "is required: the runtime runs the observer");
  RuntimeParameters p;
  if (design.robot.chain) {
    p.robot = "serial_chain";
    p.chain = design.robot.chain->description();
    p.base_independent = design.robot.chain_base->independent;
    p.base_K = design.robot.chain_base->K;
    if (m.projection.physically_consistent)
      p.pi_hat0 = physical_estimate(*make_robot_model(design.robot), m, design.scenario.theta_hat0,
                                    design.scenario.pi_hat0)
                      .pi_hat0;
  } else {
    p.robot = design.robot.model;
    p.gravity = design.robot.gravity;
    p.q1_offset = design.robot.q1_offset;
  }
  p.sample_period = design.scenario.sampling_period;
  p.method = design.scenario.discretization.value_or(Discretization::zoh);
  // The design simulates the continuous controller between samples (hybrid): the runtime is the
  // discrete one, which is not what that design's simulate runs (its torques will differ).
  if (!design.scenario.discretization)
    warn("scenario.discretization is \"none\" (the hybrid controller): the runtime is discrete and exported with "
         "\"zoh\"; set scenario.discretization to \"zoh\" or \"tustin\" so that mrac simulate runs what the robot will");
  p.mrac = m;
  p.gains = synthesize_design(design);
  p.theta_hat0 = design.scenario.theta_hat0;
  p.torque_limit = design.scenario.torque_limit;
  p.plant_theta = design.robot.theta;
  p.plant_viscous = design.robot.viscous;
  p.plant_coulomb = design.robot.coulomb;
  p.plant_coulomb_velocity = design.robot.coulomb_velocity;
  return p;
}

int run_export_command(const std::string& design_path, const std::string& out_dir) {
  const Design design = load_design(design_path);
  const RuntimeParameters p = runtime_parameters(design);
  StagedDirectory dir(out_dir);
  {
    std::ofstream out(dir.file("runtime.txt"));
    write_runtime_parameters(p, out);
    if (!out) fail(out_dir, "cannot write runtime.txt");
  }
  std::ofstream(dir.file("config.json")) << design.effective_json << "\n";
  dir.commit();
  std::cerr << "runtime for " << design.robot.joints << " joints, " << p.mrac.gamma.size() << " parameters, T = "
            << p.sample_period << " s (" << (p.method == Discretization::zoh ? "zoh" : "tustin") << "): " << out_dir
            << "/runtime.txt\n";
  return 0;
}

}  // namespace mrac
