#include "runtime/runtime.h"

#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>
#include <stdexcept>

#include "control/controller.h"
#include "control/discrete_mrac.h"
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
  put(out, "gravity", p.gravity);
  put(out, "q1_offset", p.q1_offset);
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
  out.precision(precision);
}

RuntimeParameters read_runtime_parameters(const std::string& path) {
  const Fields f(path);
  RuntimeParameters p;
  p.robot = f.word("robot");
  if (p.robot != "two_link_planar")
    throw std::runtime_error(path + ": robot: \"" + p.robot + "\" is not a model the runtime has (two_link_planar)");
  p.gravity = f.number("gravity");
  p.q1_offset = f.number("q1_offset");
  p.sample_period = f.number("sample_period");
  if (!(p.sample_period > 0)) throw std::runtime_error(path + ": sample_period: must be > 0 [s]");
  const std::string method = f.word("method");
  if (method != "zoh" && method != "tustin") throw std::runtime_error(path + ": method: must be zoh or tustin");
  p.method = method == "zoh" ? Discretization::zoh : Discretization::tustin;
  const int n = static_cast<int>(f.number("joints"));
  if (n != 2) throw std::runtime_error(path + ": joints: the two-link arm has 2");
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
  const long np = 5;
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
  return p;
}

struct MracRuntime::Input {
  ControlInput in;
};

MracRuntime::MracRuntime(const RuntimeParameters& parameters)
    : parameters_(parameters),
      model_(std::make_unique<TwoLinkPlanar>(parameters.gravity, parameters.q1_offset)),
      controller_(std::make_unique<DiscreteMracController>(*model_, parameters_.mrac, parameters_.gains,
                                                           parameters_.theta_hat0, parameters_.torque_limit,
                                                           parameters_.sample_period, parameters_.method)),
      n_(model_->dof()), p_(model_->num_parameters()), in_(std::make_unique<Input>()) {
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
const double* MracRuntime::theta_hat() const noexcept { return state_.data() + state_.size() - static_cast<std::size_t>(p_); }

}  // namespace mrac
