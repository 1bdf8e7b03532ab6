// A control loop with the embeddable runtime (docs/runtime.md): reads the runtime.txt that
// `mrac export` wrote, and runs the controller once per sample against a simulated arm (the
// runtime's own model, the two-link arm or the chain, with the design's robot.theta and joint
// friction, integrated by RK4 between samples with the torque held). Links mrac::runtime only
// (Eigen).
//   runtime_loop runtime.txt [duration_s] [r]   (r: the reference of every joint [rad], 1)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <vector>

#include <Eigen/Cholesky>

#include "common/smooth_sign.h"
#include "robot/robot_model.h"
#include "runtime/runtime.h"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s runtime.txt [duration_s] [r]\n", argv[0]);
    return 2;
  }
  try {
    const mrac::RuntimeParameters p = mrac::read_runtime_parameters(argv[1]);
    mrac::MracRuntime controller(p);  // everything is allocated here; step() allocates nothing
    const auto plant = mrac::make_runtime_model(p);
    const int n = plant->dof();
    if (p.plant_theta.size() != plant->num_parameters()) {
      std::fprintf(stderr, "%s: no plant_theta to simulate the arm with\n", argv[1]);
      return 2;
    }
    const double duration = argc > 2 ? std::atof(argv[2]) : 10.0;
    const std::vector<double> r(static_cast<std::size_t>(n), argc > 3 ? std::atof(argv[3]) : 1.0);
    const double T = controller.sample_period();
    constexpr int kSubsteps = 10;  // RK4 steps of the plant per sample
    Eigen::VectorXd x = Eigen::VectorXd::Zero(2 * n);  // q, q'
    Eigen::VectorXd q(n), qd(n), tau(n), g(n), dx(2 * n);
    Eigen::MatrixXd D(n, n), C(n, n);
    std::vector<double> u(static_cast<std::size_t>(n), 0.0), measured(static_cast<std::size_t>(n));
    auto f = [&](const Eigen::VectorXd& s) {
      q = s.head(n);
      qd = s.tail(n);
      plant->mass_matrix(p.plant_theta, q, D);
      plant->coriolis(p.plant_theta, q, qd, C);
      plant->gravity(p.plant_theta, q, g);
      for (int i = 0; i < n; ++i) {
        const double limit = p.torque_limit[i];
        tau[i] = limit > 0 ? std::clamp(u[static_cast<std::size_t>(i)], -limit, limit) : u[static_cast<std::size_t>(i)];
        if (p.plant_viscous.size() == n)  // the plant's friction, as mrac simulate's
          tau[i] -= p.plant_viscous[i] * qd[i] + p.plant_coulomb[i] * mrac::smooth_sign(qd[i], p.plant_coulomb_velocity, true);
      }
      dx.head(n) = qd;
      dx.tail(n) = D.llt().solve(tau - C * qd - g);
      return dx;
    };
    const long samples = std::lround(duration / T);
    std::vector<double> peak(static_cast<std::size_t>(n), 0.0);
    for (long k = 0; k < samples; ++k) {
      for (int i = 0; i < n; ++i) measured[static_cast<std::size_t>(i)] = x[i];
      controller.step(measured.data(), r.data(), u.data());
      const double h = T / kSubsteps;
      for (int s = 0; s < kSubsteps; ++s) {
        const Eigen::VectorXd k1 = f(x), k2 = f(x + 0.5 * h * k1), k3 = f(x + 0.5 * h * k2), k4 = f(x + h * k3);
        x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      }
      for (int i = 0; i < n; ++i) peak[static_cast<std::size_t>(i)] = std::max(peak[static_cast<std::size_t>(i)], std::abs(x[i]));
    }
    std::printf("%ld samples of %.6g s: q = (", samples, T);
    for (int i = 0; i < n; ++i) std::printf(i ? ", %.6f" : "%.6f", x[i]);
    std::printf(") rad (peak");
    for (int i = 0; i < n; ++i) std::printf(i ? ", %.4f" : " %.4f", peak[static_cast<std::size_t>(i)]);
    std::printf("), theta_hat = (");
    const double* th = controller.theta_hat();
    for (int j = 0; j < controller.num_parameters(); ++j) std::printf(j ? ", %.4f" : "%.4f", th[j]);
    std::printf(")\n");
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "runtime_loop: %s\n", e.what());
    return 2;
  }
}
