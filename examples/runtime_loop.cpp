// A control loop with the embeddable runtime (docs/runtime.md): reads the runtime.txt that
// `mrac export` wrote, and runs the controller once per sample against a simulated two-link arm
// (the runtime's own model with the design's robot.theta, integrated by RK4 between samples with
// the torque held). Links mrac::runtime only (Eigen).
//   runtime_loop runtime.txt [duration_s] [r1] [r2]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>

#include <Eigen/Cholesky>

#include "robot/robot_model.h"
#include "runtime/runtime.h"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s runtime.txt [duration_s] [r1] [r2]\n", argv[0]);
    return 2;
  }
  try {
    const mrac::RuntimeParameters p = mrac::read_runtime_parameters(argv[1]);
    if (p.plant_theta.size() != 5) {
      std::fprintf(stderr, "%s: no plant_theta to simulate the arm with\n", argv[1]);
      return 2;
    }
    const double duration = argc > 2 ? std::atof(argv[2]) : 10.0;
    const double r[2] = {argc > 3 ? std::atof(argv[3]) : 1.0, argc > 4 ? std::atof(argv[4]) : 1.0};
    mrac::MracRuntime controller(p);  // everything is allocated here; step() allocates nothing
    const mrac::TwoLinkPlanar plant(p.gravity, p.q1_offset);
    const double T = controller.sample_period();
    constexpr int kSubsteps = 10;  // RK4 steps of the plant per sample
    Eigen::Vector4d x = Eigen::Vector4d::Zero();  // q1, q2, q1', q2'
    Eigen::VectorXd q(2), qd(2), tau(2), g(2);
    Eigen::MatrixXd D(2, 2), C(2, 2);
    double u[2] = {0, 0};
    auto f = [&](const Eigen::Vector4d& s) {
      q = s.head(2);
      qd = s.tail(2);
      plant.mass_matrix(p.plant_theta, q, D);
      plant.coriolis(p.plant_theta, q, qd, C);
      plant.gravity(p.plant_theta, q, g);
      tau << u[0], u[1];
      for (int i = 0; i < 2; ++i)
        if (p.torque_limit[i] > 0) tau[i] = std::clamp(tau[i], -p.torque_limit[i], p.torque_limit[i]);
      Eigen::Vector4d dx;
      dx.head(2) = qd;
      dx.tail(2) = D.llt().solve(tau - C * qd - g);
      return dx;
    };
    const long samples = std::lround(duration / T);
    double peak[2] = {0, 0};
    for (long k = 0; k < samples; ++k) {
      const double measured[2] = {x[0], x[1]};
      controller.step(measured, r, u);
      const double h = T / kSubsteps;
      for (int s = 0; s < kSubsteps; ++s) {
        const Eigen::Vector4d k1 = f(x), k2 = f(x + 0.5 * h * k1), k3 = f(x + 0.5 * h * k2), k4 = f(x + h * k3);
        x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      }
      for (int i = 0; i < 2; ++i) peak[i] = std::max(peak[i], std::abs(x[i]));
    }
    const double* th = controller.theta_hat();
    std::printf("%ld samples of %.6g s: q = (%.6f, %.6f) rad (peak %.4f, %.4f), theta_hat = (%.4f, %.4f, %.4f, %.4f, %.4f)\n",
                samples, T, x[0], x[1], peak[0], peak[1], th[0], th[1], th[2], th[3], th[4]);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "runtime_loop: %s\n", e.what());
    return 2;
  }
}
