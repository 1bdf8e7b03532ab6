#include "runtime/runtime.h"

#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>
#include <stdexcept>

#include "control/controller.h"
#include "control/discrete_mrac.h"
#include "control/physical_projection.h"
#include "robot/chain_model.h"
#include "robot/robot_model.h"

namespace mrac {

namespace {

constexpr const char* kMagic = "mrac-runtime 1";

// One line: key, then its values (numbers with 17 significant digits: exact round trip).
void put(std::ostream& out, const std::string& key, const Eigen::VectorXd& v) {
  out << key;
  for (Eigen::Index i = 0; i < v.size(); ++i) out << ' ' << v[i];
  out << '\n';
}
void put(std::ostream& out, const std::string& key, double x) { put(out, key, Eigen::VectorXd::Constant(1, x)); }
// A matrix row by row.
void put_rows(std::ostream& out, const std::string& key, const Eigen::MatrixXd& m) {
  Eigen::VectorXd v(m.size());
  for (Eigen::Index i = 0, k = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) v[k++] = m(i, j);
  put(out, key, v);
}
Eigen::MatrixXd rows(const Eigen::VectorXd& v, Eigen::Index r, Eigen::Index c) {
  Eigen::MatrixXd m(r, c);
  for (Eigen::Index i = 0, k = 0; i < r; ++i)
    for (Eigen::Index j = 0; j < c; ++j) m(i, j) = v[k++];
  return m;
}

void put_chain(std::ostream& out, const RuntimeParameters& p) {
  const ChainDescription& c = p.chain;
  put(out, "chain.gravity", Eigen::VectorXd(c.gravity));
  for (std::size_t i = 0; i < c.joints.size(); ++i) {
    const ChainJoint& j = c.joints[i];
    const std::string k = "chain" + std::to_string(i + 1) + ".";
    out << k << "type " << (j.type == JointType::revolute ? "revolute" : "prismatic") << "\n";
    put_rows(out, k + "origin_R", Eigen::MatrixXd(j.origin_R));
    put(out, k + "origin_p", Eigen::VectorXd(j.origin_p));
    put(out, k + "axis", Eigen::VectorXd(j.axis));
    Eigen::VectorXd body(13);
    body << j.body.mass, j.body.com, j.body.inertia.reshaped<Eigen::RowMajor>();
    put(out, k + "mass_com_inertia", body);
    put(out, k + "armature", j.armature);
  }
  put_rows(out, "chain.tip_R", Eigen::MatrixXd(c.tip_R));
  put(out, "chain.tip_p", Eigen::VectorXd(c.tip_p));
  Eigen::VectorXd independent(static_cast<Eigen::Index>(p.base_independent.size()));
  for (std::size_t k = 0; k < p.base_independent.size(); ++k)
    independent[static_cast<Eigen::Index>(k)] = p.base_independent[k];
  put(out, "base.independent", independent);
  put_rows(out, "base.K", p.base_K);
  put(out, "projection.physically_consistent_margin",
      Eigen::VectorXd(Eigen::Vector2d(p.mrac.projection.physically_consistent ? 1 : 0, p.mrac.projection.consistency_margin)));
  if (p.mrac.projection.physically_consistent) put(out, "pi_hat0", p.pi_hat0);
}

const char* method_name(Discretization m) { return m == Discretization::zoh ? "zoh" : "tustin"; }
const char* saturation_name(SaturationAdaptation s) {
  return s == SaturationAdaptation::stop ? "stop" : s == SaturationAdaptation::applied ? "applied" : "computed";
}

// The file's lines by key; numbers parsed on demand with the line named in errors.
class Fields {
 public:
  Fields(const std::string& path) : path_(path) {
    std::ifstream in(path);
    if (!in) fail(0, "cannot open for reading");
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
      ++number;
      if (number == 1) {
        if (line != kMagic) fail(1, std::string("is not a runtime file of mrac export (first line must be \"") + kMagic + "\")");
        continue;
      }
      if (line.empty() || line[0] == '#') continue;
      std::istringstream words(line);
      std::string key, word;
      words >> key;
      std::vector<std::string> values;
      while (words >> word) values.push_back(word);
      if (!lines_.emplace(key, Line{number, values}).second) fail(number, "duplicate key \"" + key + "\"");
    }
    if (number == 0) fail(0, "is empty");
  }
  std::string word(const std::string& key) const {
    const Line& l = at(key);
    if (l.values.size() != 1) fail(l.number, key + ": needs one word");
    return l.values[0];
  }
  Eigen::VectorXd vector(const std::string& key, long size = -1) const {
    const Line& l = at(key);
    if (size >= 0 && static_cast<long>(l.values.size()) != size)
      fail(l.number, key + ": needs " + std::to_string(size) + " numbers, got " + std::to_string(l.values.size()));
    Eigen::VectorXd v(static_cast<Eigen::Index>(l.values.size()));
    for (std::size_t i = 0; i < l.values.size(); ++i) {
      std::size_t used = 0;
      double x = 0;
      try {
        x = std::stod(l.values[i], &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != l.values[i].size()) fail(l.number, key + ": \"" + l.values[i] + "\" is not a number");
      v[static_cast<Eigen::Index>(i)] = x;
    }
    return v;
  }
  double number(const std::string& key) const { return vector(key, 1)[0]; }
  bool has(const std::string& key) const { return lines_.count(key) > 0; }

 private:
  struct Line {
    int number;
    std::vector<std::string> values;
  };
  const Line& at(const std::string& key) const {
    const auto it = lines_.find(key);
    if (it == lines_.end()) fail(0, "\"" + key + "\" is missing");
    return it->second;
  }
  [[noreturn]] void fail(int line, const std::string& rule) const {
    throw std::runtime_error(path_ + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + rule);
  }
  std::string path_;
  std::map<std::string, Line> lines_;
};

}  // namespace

void write_runtime_parameters(const RuntimeParameters& p, std::ostream& out) {
  const auto precision = out.precision(17);
  const int n = static_cast<int>(p.gains.joints.size());
  out << kMagic << "\n# Written by mrac export; read by mrac::read_runtime_parameters (docs/runtime.md).\n";
  out << "robot " << p.robot << "\n";
  if (p.robot == "serial_chain") {
    put_chain(out, p);
  } else {
    put(out, "gravity", p.gravity);
    put(out, "q1_offset", p.q1_offset);
  }
  put(out, "sample_period", p.sample_period);
  out << "method " << method_name(p.method) << "\n";
  put(out, "joints", n);
  for (int i = 0; i < n; ++i) {
    const JointGains& g = p.gains.joints[static_cast<std::size_t>(i)];
    const std::string j = "joint" + std::to_string(i + 1) + ".";
    Eigen::VectorXd gains(6);
    gains << g.lambda, g.d0, g.d1, g.d2, g.k, g.l;
    put(out, j + "lambda_d0_d1_d2_k_l", gains);
    put(out, j + "W_m.num", g.W_m.num);
    put(out, j + "W_m.den", g.W_m.den);
    put(out, j + "W_phi.num", g.W_phi.num);
    put(out, j + "W_phi.den", g.W_phi.den);
  }
  const MracSpec& m = p.mrac;
  put(out, "observer.L1", m.L1);
  put(out, "observer.L2", m.L2);
  put(out, "gamma", m.gamma);
  put(out, "adaptation_sign", m.adaptation_sign);
  put(out, "projection.lower", m.projection.lower);
  put(out, "projection.upper", m.projection.upper);
  put(out, "projection.delta", m.projection.delta);
  Eigen::Vector3d pd(m.projection.positive_definite_inertia ? 1 : 0, m.projection.inertia_det_min,
                     m.projection.inertia_det_start);
  put(out, "projection.inertia_on_min_start", pd);
  if (m.comp_viscous.size() == n) {
    put(out, "friction_compensation.viscous", m.comp_viscous);
    put(out, "friction_compensation.coulomb", m.comp_coulomb);
    put(out, "friction_compensation.velocity_tanh", Eigen::Vector2d(m.comp_velocity, m.comp_tanh ? 1 : 0));
  }
  out << "saturation_adaptation " << saturation_name(m.saturation) << "\n";
  put(out, "theta_hat0", p.theta_hat0);
  put(out, "torque_limit", p.torque_limit);
  if (p.plant_theta.size() > 0) put(out, "plant_theta", p.plant_theta);
  if (p.plant_viscous.size() == n && p.plant_coulomb.size() == n) {
    put(out, "plant_friction.viscous", p.plant_viscous);
    put(out, "plant_friction.coulomb", p.plant_coulomb);
    put(out, "plant_friction.coulomb_velocity", p.plant_coulomb_velocity);
  }
  out.precision(precision);
}

RuntimeParameters read_runtime_parameters(const std::string& path) {
  const Fields f(path);
  RuntimeParameters p;
  p.robot = f.word("robot");
  if (p.robot != "two_link_planar" && p.robot != "serial_chain")
    throw std::runtime_error(path + ": robot: \"" + p.robot +
                             "\" is not a model the runtime has (two_link_planar, serial_chain)");
  const bool chain = p.robot == "serial_chain";
  if (!chain) {
    p.gravity = f.number("gravity");
    p.q1_offset = f.number("q1_offset");
  }
  p.sample_period = f.number("sample_period");
  if (!(p.sample_period > 0)) throw std::runtime_error(path + ": sample_period: must be > 0 [s]");
  const std::string method = f.word("method");
  if (method != "zoh" && method != "tustin") throw std::runtime_error(path + ": method: must be zoh or tustin");
  p.method = method == "zoh" ? Discretization::zoh : Discretization::tustin;
  const int n = static_cast<int>(f.number("joints"));
  if (!chain && n != 2) throw std::runtime_error(path + ": joints: the two-link arm has 2");
  if (chain && !(n >= 1 && n <= 64)) throw std::runtime_error(path + ": joints: must be 1 to 64");
  for (int i = 0; i < n; ++i) {
    const std::string j = "joint" + std::to_string(i + 1) + ".";
    const Eigen::VectorXd g = f.vector(j + "lambda_d0_d1_d2_k_l", 6);
    JointGains jg;
    jg.lambda = g[0], jg.d0 = g[1], jg.d1 = g[2], jg.d2 = g[3], jg.k = g[4], jg.l = g[5];
    jg.W_m = {f.vector(j + "W_m.num"), f.vector(j + "W_m.den")};
    jg.W_phi = {f.vector(j + "W_phi.num"), f.vector(j + "W_phi.den", 4)};
    p.gains.joints.push_back(jg);
  }
  MracSpec& m = p.mrac;
  m.L1 = f.vector("observer.L1", n);
  m.L2 = f.vector("observer.L2", n);
  long np = 5;
  if (chain) {
    ChainDescription& c = p.chain;
    c.source = path;
    c.gravity = f.vector("chain.gravity", 3);
    for (int i = 0; i < n; ++i) {
      const std::string k = "chain" + std::to_string(i + 1) + ".";
      ChainJoint j;
      j.name = "joint" + std::to_string(i + 1);
      j.link = "link" + std::to_string(i + 1);
      const std::string type = f.word(k + "type");
      if (type != "revolute" && type != "prismatic")
        throw std::runtime_error(path + ": " + k + "type: must be revolute or prismatic");
      j.type = type == "revolute" ? JointType::revolute : JointType::prismatic;
      j.origin_R = rows(f.vector(k + "origin_R", 9), 3, 3);
      j.origin_p = f.vector(k + "origin_p", 3);
      j.axis = f.vector(k + "axis", 3);
      if (!(j.axis.norm() > 0)) throw std::runtime_error(path + ": " + k + "axis: must not be zero");
      const Eigen::VectorXd body = f.vector(k + "mass_com_inertia", 13);
      j.body.mass = body[0];
      j.body.com = body.segment<3>(1);
      j.body.inertia = rows(body.tail(9), 3, 3);
      j.armature = f.number(k + "armature");
      c.joints.push_back(j);
    }
    c.tip_R = rows(f.vector("chain.tip_R", 9), 3, 3);
    c.tip_p = f.vector("chain.tip_p", 3);
    const Eigen::VectorXd independent = f.vector("base.independent");
    np = independent.size();
    if (np < 1 || np > 11 * n) throw std::runtime_error(path + ": base.independent: needs 1 to 11 n indices");
    for (Eigen::Index k = 0; k < np; ++k) {
      const double x = independent[k];
      if (!(x >= 0 && x < 11 * n) || x != static_cast<int>(x))
        throw std::runtime_error(path + ": base.independent: indices must be integers in [0, 11 n)");
      p.base_independent.push_back(static_cast<int>(x));
    }
    p.base_K = rows(f.vector("base.K", np * 11 * n), np, 11 * n);
    const Eigen::VectorXd pc = f.vector("projection.physically_consistent_margin", 2);
    p.mrac.projection.physically_consistent = pc[0] != 0;
    p.mrac.projection.consistency_margin = pc[1];
    if (p.mrac.projection.physically_consistent) {
      if (!(pc[1] > 0 && pc[1] < 1))
        throw std::runtime_error(path + ": projection.physically_consistent_margin: the margin must be in (0, 1)");
      p.pi_hat0 = f.vector("pi_hat0", 11 * n);
    }
  }
  m.gamma = f.vector("gamma", np);
  m.adaptation_sign = f.number("adaptation_sign");
  m.projection.lower = f.vector("projection.lower", np);
  m.projection.upper = f.vector("projection.upper", np);
  m.projection.delta = f.vector("projection.delta", np);
  const Eigen::VectorXd pd = f.vector("projection.inertia_on_min_start", 3);
  m.projection.positive_definite_inertia = pd[0] != 0;
  m.projection.inertia_det_min = pd[1];
  m.projection.inertia_det_start = pd[2];
  if (f.has("friction_compensation.viscous")) {
    m.comp_viscous = f.vector("friction_compensation.viscous", n);
    m.comp_coulomb = f.vector("friction_compensation.coulomb", n);
    const Eigen::VectorXd vt = f.vector("friction_compensation.velocity_tanh", 2);
    m.comp_velocity = vt[0];
    m.comp_tanh = vt[1] != 0;
  }
  const std::string sat = f.word("saturation_adaptation");
  if (sat != "computed" && sat != "stop" && sat != "applied")
    throw std::runtime_error(path + ": saturation_adaptation: must be computed, stop or applied");
  m.saturation = sat == "stop" ? SaturationAdaptation::stop
                               : sat == "applied" ? SaturationAdaptation::applied : SaturationAdaptation::computed;
  p.theta_hat0 = f.vector("theta_hat0", np);
  p.torque_limit = f.vector("torque_limit", n);
  if (f.has("plant_theta")) p.plant_theta = f.vector("plant_theta", np);
  if (f.has("plant_friction.viscous")) {
    p.plant_viscous = f.vector("plant_friction.viscous", n);
    p.plant_coulomb = f.vector("plant_friction.coulomb", n);
    p.plant_coulomb_velocity = f.number("plant_friction.coulomb_velocity");
  }
  if (chain && p.mrac.projection.physically_consistent && (p.base_K * p.pi_hat0 - p.theta_hat0).norm() >
                                                                1e-9 * std::max(1.0, p.theta_hat0.norm()))
    throw std::runtime_error(path + ": pi_hat0: K pi_hat0 must equal theta_hat0");
  return p;
}

struct MracRuntime::Input {
  ControlInput in;
};

std::unique_ptr<RobotModel> make_runtime_model(const RuntimeParameters& p) {
  if (p.robot != "serial_chain") return std::make_unique<TwoLinkPlanar>(p.gravity, p.q1_offset);
  auto base = std::make_shared<BaseParameters>();
  base->rank = static_cast<int>(p.base_independent.size());
  base->independent = p.base_independent;
  base->K = p.base_K;
  return std::make_unique<ChainRobotModel>(std::make_shared<const SerialChain>(p.chain), std::move(base));
}

MracRuntime::MracRuntime(const RuntimeParameters& parameters)
    : parameters_(parameters), model_(make_runtime_model(parameters)), n_(model_->dof()), p_(model_->num_parameters()),
      in_(std::make_unique<Input>()) {
  PhysicalEstimate physical;
  if (parameters_.mrac.projection.physically_consistent)
    physical = physical_estimate(*model_, parameters_.mrac, parameters_.theta_hat0, parameters_.pi_hat0);
  controller_ = std::make_unique<DiscreteMracController>(*model_, parameters_.mrac, parameters_.gains,
                                                         parameters_.theta_hat0, parameters_.torque_limit,
                                                         parameters_.sample_period, parameters_.method, &physical);
  theta_.setZero(p_);
  state_.assign(static_cast<std::size_t>(controller_->num_states()), 0.0);
  controller_->initial_state(state_.data());
  initial_ = state_;
  u_.setZero(n_);
  for (auto* v : {&in_->in.q, &in_->in.qdot, &in_->in.r, &in_->in.qd, &in_->in.qd_dot, &in_->in.qd_ddot}) v->setZero(n_);
}

MracRuntime::~MracRuntime() = default;

void MracRuntime::step(const double* q, const double* r, double* u) noexcept {
  for (int i = 0; i < n_; ++i) {
    in_->in.q[i] = q[i];
    in_->in.r[i] = r[i];
  }
  controller_->update(in_->in, state_.data(), u_);
  for (int i = 0; i < n_; ++i) u[i] = u_[i];
}

void MracRuntime::reset() noexcept { std::copy(initial_.begin(), initial_.end(), state_.begin()); }
void MracRuntime::save_state(double* out) const noexcept { std::copy(state_.begin(), state_.end(), out); }
void MracRuntime::restore_state(const double* in) noexcept { std::copy(in, in + state_.size(), state_.begin()); }
const double* MracRuntime::theta_hat() const noexcept {
  controller_->theta_hat(state_.data(), theta_);  // sized p_: no allocation
  return theta_.data();
}

}  // namespace mrac
