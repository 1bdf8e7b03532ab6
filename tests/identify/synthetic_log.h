// Test helper: logs of the two-link arm synthesized analytically (q(t) a sum of sines, qd and
// qdd its exact derivatives, tau = Y theta + friction + armature), written as CSV.
#pragma once

#include <Eigen/Core>
#include <random>
#include <string>
#include <vector>

namespace mrac::testing {

struct Sine {
  double amplitude, frequency, phase;  // [rad], [Hz], [rad]
};

struct SyntheticArm {
  Eigen::VectorXd theta = (Eigen::VectorXd(5) << 8.3333, 1.6667, 2.5, 10.0, 2.5).finished();
  Eigen::Vector2d viscous = Eigen::Vector2d::Zero(), coulomb = Eigen::Vector2d::Zero(),
                  armature = Eigen::Vector2d::Zero();
  double velocity_scale = 0.05;  // tanh(v / v0)
  double gravity = 9.81;
  std::vector<Sine> joint1{{0.8, 0.3, 0.0}, {0.4, 0.7, 1.0}, {0.2, 1.1, 2.0}};
  std::vector<Sine> joint2{{0.9, 0.4, 0.5}, {0.3, 0.9, 1.5}, {0.2, 1.3, 0.0}};
};

struct SyntheticOptions {
  double dt = 0.01, duration = 20;
  double tau_noise = 0, q_noise = 0;      // Gaussian std [N m], [rad]
  double outlier_fraction = 0, outlier_size = 0;  // share of samples with +-outlier_size on tau
  unsigned seed = 1;
  double jitter = 0;                      // time stamps i dt + U(-jitter, jitter) dt
  Eigen::Vector2d sign = Eigen::Vector2d::Ones(), offset = Eigen::Vector2d::Zero();  // written: (q - offset) / sign
  bool derivatives = true;                // write vel*/acc* columns
};

// Writes the log to path; columns time, pos1, pos2, [vel1, vel2, acc1, acc2], tau1, tau2.
void write_synthetic_log(const std::string& path, const SyntheticArm& arm, const SyntheticOptions& options);

// A design text for those logs. identify_body is the inside of the "identify" object; the
// robot's theta (the initial guess) is robot_theta.
std::string synthetic_design(const Eigen::VectorXd& robot_theta, const std::string& identify_body);

// The arm of the identification tests: the paper's theta with viscous (0.8, 0.4), Coulomb
// (0.5, 0.3) friction and an armature of 0.2 on joint 2.
SyntheticArm arm_with_friction();
// The full true parameter vector phi = [theta, viscous, coulomb, armature[1]].
Eigen::VectorXd true_phi(const SyntheticArm& arm);

}  // namespace mrac::testing
