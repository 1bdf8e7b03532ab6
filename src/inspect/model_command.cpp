#include "inspect/model_command.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "common/error.h"
#include "config/design.h"
#include "io/csv.h"
#include "robot/chain_model.h"
#include "robot/robot_model.h"

namespace mrac {

namespace {

std::string number(double v) {
  if (!std::isfinite(v)) return "-";
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

void chain_summary(const SerialChain& chain, const BaseParameters& base, const Eigen::VectorXd& theta,
                   std::ostringstream& os) {
  const ChainDescription& d = chain.description();
  os << "Serial chain " << d.base_link << " -> " << d.tip_link << " (" << d.source << "), " << chain.dof()
     << " joints, gravity [" << number(d.gravity.x()) << ", " << number(d.gravity.y()) << ", " << number(d.gravity.z())
     << "] m/s^2 in the base frame. Units: rad, m, kg, kg m^2, N m, s.\n\n"
     << "| joint | link | type | axis | position limits | velocity limit | effort limit | armature | viscous | coulomb |\n"
     << "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const ChainJoint& j : d.joints) {
    os << "| " << j.name << " | " << j.link << " | "
       << (j.type == JointType::prismatic ? "prismatic" : (j.continuous ? "continuous" : "revolute")) << " | "
       << number(j.axis.x()) << ", " << number(j.axis.y()) << ", " << number(j.axis.z()) << " | " << number(j.position_min) << " .. " << number(j.position_max) << " | "
       << number(j.velocity_limit) << " | " << number(j.effort_limit) << " | " << number(j.armature) << " | "
       << number(j.viscous) << " | " << number(j.coulomb) << " |\n";
  }
  const Eigen::VectorXd pi = chain.standard_parameters();
  const std::vector<std::string> names = chain.standard_parameter_names();
  os << "\nStandard parameters (per link: mass [kg], first moment [kg m] and inertia about the link "
        "origin [kg m^2] in link axes; armature [kg m^2]):\n\n| parameter | value |\n|---|---|\n";
  for (std::size_t i = 0; i < names.size(); ++i) os << "| " << names[i] << " | " << number(pi[static_cast<Eigen::Index>(i)]) << " |\n";
  os << "\nBase parameters: " << base.rank << " of " << pi.size() << " (condition number of the column-scaled "
     << "regressor over random states: " << number(base.condition) << ").\n\n| base | value | combines |\n|---|---|---|\n";
  for (int k = 0; k < base.rank; ++k)
    os << "| " << base.names[k] << " | " << number(theta[k]) << " | " << base.descriptions[k] << " |\n";
  if (!base.unidentifiable.empty()) {
    os << "\nNo effect on the joint torques (not identifiable at all):";
    for (int c : base.unidentifiable) os << " " << names[c];
    os << "\n";
  }
}

}  // namespace

std::string model_summary(const std::string& design_path) {
  const Design d = load_design(design_path);
  std::ostringstream os;
  os << "# Robot model of " << design_path << "\n\n";
  if (d.robot.chain) {
    chain_summary(*d.robot.chain, *d.robot.chain_base, d.robot.theta, os);
  } else {
    os << "Model " << d.robot.model << ", " << d.robot.joints << " joints, theta =";
    for (Eigen::Index i = 0; i < d.robot.theta.size(); ++i) os << " " << number(d.robot.theta[i]);
    if (d.robot.theta.size() == 0) os << " (not given: to be identified)";
    os << "\n";
  }
  return os.str();
}

void evaluate_model(const std::string& design_path, const std::string& states_csv, const std::string& out_csv) {
  const Design d = load_design(design_path);
  const std::unique_ptr<RobotModel> model = make_robot_model(d.robot);
  const int n = model->dof();
  if (d.robot.theta.size() != model->num_parameters())
    fail(design_path + ": robot", "needs \"physical\" or \"theta\" to evaluate the dynamics (none given)");
  const CsvTable states = read_csv(states_csv);
  // qd/qdd, or qdot/qddot as excite's trajectory.csv and scenario.trajectory name them.
  const auto either = [&states](const std::string& a, const std::string& b) {
    return &states.column(states.has(b) && !states.has(a) ? b : a);
  };
  std::vector<const std::vector<double>*> q, qd, qdd;
  for (int i = 1; i <= n; ++i) {
    const std::string k = std::to_string(i);
    q.push_back(&states.column("q" + k));
    qd.push_back(either("qd" + k, "qdot" + k));
    qdd.push_back(either("qdd" + k, "qddot" + k));
  }
  std::vector<std::string> header;
  for (int i = 1; i <= n; ++i) header.push_back("tau" + std::to_string(i));
  for (int i = 1; i <= n; ++i) header.push_back("g" + std::to_string(i));
  for (int i = 1; i <= n; ++i)
    for (int j = 1; j <= n; ++j) header.push_back("D" + std::to_string(i) + "_" + std::to_string(j));
  const std::filesystem::path target(out_csv);
  std::error_code ec;
  if (std::filesystem::is_directory(target, ec)) fail(out_csv, "is a directory: --out names the CSV file to write");
  if (!target.parent_path().empty()) {
    std::filesystem::create_directories(target.parent_path(), ec);
    if (ec) fail(out_csv, "cannot create its folder: " + ec.message());
  }
  const std::filesystem::path staging = target.parent_path() / ("." + target.filename().string() + ".partial");
  // Written aside, then renamed: a failed run leaves neither a partial file nor a changed one.
  struct Staged {
    const std::filesystem::path& path;
    bool done = false;
    ~Staged() {
      std::error_code ignored;
      if (!done) std::filesystem::remove(path, ignored);
    }
  } staged{staging};
  {
    std::optional<CsvWriter> writer;
    try {
      writer.emplace(staging.string(), header);
    } catch (const std::runtime_error&) {
      fail(out_csv, std::string("cannot open for writing: ") + std::strerror(errno));
    }
    CsvWriter& out = *writer;
    Eigen::VectorXd vq(n), vqd(n), vqdd(n), g(n);
    Eigen::MatrixXd D(n, n), C(n, n);
    std::vector<double> row(header.size());
    for (std::size_t r = 0; r < states.rows(); ++r) {
      for (int i = 0; i < n; ++i) vq[i] = (*q[i])[r], vqd[i] = (*qd[i])[r], vqdd[i] = (*qdd[i])[r];
      model->mass_matrix(d.robot.theta, vq, D);
      model->coriolis(d.robot.theta, vq, vqd, C);
      model->gravity(d.robot.theta, vq, g);
      const Eigen::VectorXd tau = D * vqdd + C * vqd + g;
      for (int i = 0; i < n; ++i) row[i] = tau[i], row[n + i] = g[i];
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) row[2 * n + i * n + j] = D(i, j);
      out.row(row.data(), row.size());
    }
    out.close();
  }
  std::filesystem::rename(staging, target, ec);
  if (ec) fail(out_csv, "cannot write: " + ec.message());
  staged.done = true;
}

}  // namespace mrac
