#include "identify/synthetic_log.h"

#include <cmath>
#include <numbers>
#include <sstream>

#include "io/csv.h"
#include "robot/robot_model.h"

namespace mrac::testing {

namespace {
void evaluate(const std::vector<Sine>& sines, double t, double& q, double& qd, double& qdd) {
  q = qd = qdd = 0;
  for (const auto& s : sines) {
    const double w = 2 * std::numbers::pi * s.frequency;
    q += s.amplitude * std::sin(w * t + s.phase);
    qd += s.amplitude * w * std::cos(w * t + s.phase);
    qdd -= s.amplitude * w * w * std::sin(w * t + s.phase);
  }
}
}  // namespace

void write_synthetic_log(const std::string& path, const SyntheticArm& arm, const SyntheticOptions& o) {
  const TwoLinkPlanar model(arm.gravity, 0.0);
  std::vector<std::string> header{"time", "pos1", "pos2"};
  if (o.derivatives) header.insert(header.end(), {"vel1", "vel2", "acc1", "acc2"});
  header.insert(header.end(), {"tau1", "tau2"});
  CsvWriter out(path, header);
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> gauss(0, 1);
  std::uniform_real_distribution<double> uniform(0, 1);
  const long n = std::lround(o.duration / o.dt) + 1;
  Eigen::VectorXd q(2), qd(2), qdd(2), tau(2);
  Eigen::MatrixXd Y(2, 5);
  std::vector<double> row;
  for (long i = 0; i < n; ++i) {
    const double t = (static_cast<double>(i) + (o.jitter > 0 ? o.jitter * (2 * uniform(rng) - 1) : 0.0)) * o.dt;
    evaluate(arm.joint1, t, q[0], qd[0], qdd[0]);
    evaluate(arm.joint2, t, q[1], qd[1], qdd[1]);
    model.regressor(q, qd, qdd, Y);
    tau = Y * arm.theta;
    for (int j = 0; j < 2; ++j) {
      tau[j] += arm.viscous[j] * qd[j] + arm.coulomb[j] * std::tanh(qd[j] / arm.velocity_scale) + arm.armature[j] * qdd[j];
      if (o.tau_noise > 0) tau[j] += o.tau_noise * gauss(rng);
      if (o.outlier_fraction > 0 && uniform(rng) < o.outlier_fraction)
        tau[j] += (uniform(rng) < 0.5 ? -1 : 1) * o.outlier_size;
    }
    // The log's convention: q_log = (q_model - offset) / sign; derivatives and torque / sign.
    const Eigen::Vector2d s = o.sign;
    row = {t, (q[0] + o.q_noise * gauss(rng) - o.offset[0]) / s[0], (q[1] + o.q_noise * gauss(rng) - o.offset[1]) / s[1]};
    if (o.derivatives) row.insert(row.end(), {qd[0] / s[0], qd[1] / s[1], qdd[0] / s[0], qdd[1] / s[1]});
    row.insert(row.end(), {tau[0] / s[0], tau[1] / s[1]});
    out.row(row.data(), row.size());
  }
  out.close();
}

std::string synthetic_design(const Eigen::VectorXd& robot_theta, const std::string& identify_body) {
  std::ostringstream os;
  os.precision(17);
  os << R"({"robot": {"model": "two_link_planar", "theta": [)";
  for (Eigen::Index i = 0; i < robot_theta.size(); ++i) os << (i ? ", " : "") << robot_theta[i];
  os << R"(], "gravity": 9.81}, "identify": {)" << identify_body << "}}";
  return os.str();
}

SyntheticArm arm_with_friction() {
  SyntheticArm arm;
  arm.viscous << 0.8, 0.4;
  arm.coulomb << 0.5, 0.3;
  arm.armature << 0, 0.2;
  return arm;
}

Eigen::VectorXd true_phi(const SyntheticArm& arm) {
  Eigen::VectorXd phi(10);
  phi << arm.theta, arm.viscous, arm.coulomb, arm.armature[1];
  return phi;
}

}  // namespace mrac::testing
