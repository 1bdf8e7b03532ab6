#include "runtime/runtime.h"

#include <Eigen/LU>  // a rotation's determinant

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include <Eigen/LU>  // determinant

#include "common/number_text.h"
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

// The file's lines by key; numbers parsed on demand with the line named in errors. Numbers are
// read as the C locale writes them, whatever the process's locale (a GUI sets its own), and must
// be finite. Every key must be read: an unknown one (a typo) is refused by finish().
class Fields {
 public:
  Fields(const std::string& path) : path_(path) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) fail(0, "is a directory, not a runtime file");
    std::ifstream in(path, std::ios::binary);
    if (!in) fail(0, "cannot open for reading");
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
      ++number;
      if (!line.empty() && line.back() == '\r') line.pop_back();  // CRLF
      if (number == 1) {
        if (line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // a byte-order mark
        while (!line.empty() && (line.back() == ' ' || line.back() == '\t')) line.pop_back();
        if (line != kMagic) {
          const std::string prefix = "mrac-runtime ";
          if (line.rfind(prefix, 0) == 0)
            fail(1, "format version " + line.substr(prefix.size()) + "; this library reads " +
                        std::string(kMagic).substr(prefix.size()) + ": export the design again with this mrac");
          fail(1, std::string("is not a runtime file of mrac export (first line must be \"") + kMagic + "\")");
        }
        continue;
      }
      const auto first = line.find_first_not_of(" \t");
      if (first == std::string::npos || line[first] == '#') continue;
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
      const std::string& text = l.values[i];
      double x = 0;
      if (!parse_number(text, x)) fail(l.number, key + ": \"" + text + "\" is not a number");
      if (!std::isfinite(x)) fail(l.number, key + ": \"" + text + "\" is not finite");
      v[static_cast<Eigen::Index>(i)] = x;
    }
    return v;
  }
  double number(const std::string& key) const { return vector(key, 1)[0]; }
  // A count: a whole number in [lo, hi].
  int integer(const std::string& key, int lo, int hi) const {
    const double x = number(key);
    if (!(x >= lo && x <= hi) || x != std::floor(x))
      fail(at(key).number, key + ": must be a whole number from " + std::to_string(lo) + " to " + std::to_string(hi));
    return static_cast<int>(x);
  }
  bool has(const std::string& key) const {
    if (lines_.count(key) == 0) return false;
    used_.insert(key);
    return true;
  }
  // A rule about a key's values, broken: named at its line.
  [[noreturn]] void refuse(const std::string& key, const std::string& rule) const {
    const auto it = lines_.find(key);
    fail(it == lines_.end() ? 0 : it->second.number, key + ": " + rule);
  }
  // After reading: a key nothing read is a typo or a field of another version.
  void finish() const {
    for (const auto& [key, line] : lines_)
      if (!used_.count(key)) fail(line.number, key + ": unknown key (misspelt, or of another version of the format)");
  }

 private:
  struct Line {
    int number;
    std::vector<std::string> values;
  };
  const Line& at(const std::string& key) const {
    const auto it = lines_.find(key);
    if (it == lines_.end()) fail(0, "\"" + key + "\" is missing");
    used_.insert(key);
    return it->second;
  }
  [[noreturn]] void fail(int line, const std::string& rule) const {
    throw std::runtime_error(path_ + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + rule);
  }
  std::string path_;
  std::map<std::string, Line> lines_;
  mutable std::set<std::string> used_;
};

// A transfer function's denominator: given, leading coefficient non-zero, of the order the
// controller takes; its numerator of lower degree.
void check_transfer(const Fields& f, const std::string& key, const TransferFunction& tf, int min_order, int max_order) {
  const long order = static_cast<long>(tf.den.size()) - 1;
  if (order < min_order || order > max_order)
    f.refuse(key + ".den", "needs order " + std::to_string(min_order) +
                               (max_order > min_order ? " to " + std::to_string(max_order) : std::string()) + " (got " +
                               std::to_string(order) + ")");
  if (tf.den[0] == 0) f.refuse(key + ".den", "its leading coefficient must not be 0");
  if (tf.num.size() == 0 || static_cast<long>(tf.num.size()) > order)
    f.refuse(key + ".num", "needs 1 to " + std::to_string(order) + " coefficients (strictly proper)");
}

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
    f.refuse("robot", "\"" + p.robot + "\" is not a model the runtime has (two_link_planar, serial_chain)");
  const bool chain = p.robot == "serial_chain";
  if (!chain) {
    p.gravity = f.number("gravity");
    p.q1_offset = f.number("q1_offset");
  }
  p.sample_period = f.number("sample_period");
  if (!(p.sample_period > 0)) f.refuse("sample_period", "must be > 0 [s]");
  const std::string method = f.word("method");
  if (method != "zoh" && method != "tustin") f.refuse("method", "must be zoh or tustin");
  p.method = method == "zoh" ? Discretization::zoh : Discretization::tustin;
  const int n = f.integer("joints", 1, 64);
  if (!chain && n != 2) f.refuse("joints", "the two-link arm has 2");
  for (int i = 0; i < n; ++i) {
    const std::string j = "joint" + std::to_string(i + 1) + ".";
    const Eigen::VectorXd g = f.vector(j + "lambda_d0_d1_d2_k_l", 6);
    JointGains jg;
    jg.lambda = g[0], jg.d0 = g[1], jg.d1 = g[2], jg.d2 = g[3], jg.k = g[4], jg.l = g[5];
    jg.W_m = {f.vector(j + "W_m.num"), f.vector(j + "W_m.den")};
    jg.W_phi = {f.vector(j + "W_phi.num"), f.vector(j + "W_phi.den", 4)};
    check_transfer(f, j + "W_m", jg.W_m, 2, 3);  // relative degree 2: the discrete update's orders
    check_transfer(f, j + "W_phi", jg.W_phi, 3, 3);
    if (!(jg.lambda > 0 && jg.l != 0)) f.refuse(j + "lambda_d0_d1_d2_k_l", "needs lambda > 0 and l != 0");
    p.gains.joints.push_back(jg);
  }
  MracSpec& m = p.mrac;
  m.L1 = f.vector("observer.L1", n);
  m.L2 = f.vector("observer.L2", n);
  if (!(m.L1.minCoeff() > 0 && m.L2.minCoeff() > 0)) f.refuse("observer.L1", "L1 and L2 must be > 0 (a stable observer)");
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
        f.refuse(k + "type", "must be revolute or prismatic");
      j.type = type == "revolute" ? JointType::revolute : JointType::prismatic;
      j.origin_R = rows(f.vector(k + "origin_R", 9), 3, 3);
      j.origin_p = f.vector(k + "origin_p", 3);
      j.axis = f.vector(k + "axis", 3);
      if (!(j.axis.norm() > 0)) f.refuse(k + "axis", "must not be zero");
      const Eigen::VectorXd body = f.vector(k + "mass_com_inertia", 13);
      j.body.mass = body[0];
      j.body.com = body.segment<3>(1);
      j.body.inertia = rows(body.tail(9), 3, 3);
      if (!(j.body.mass >= 0)) f.refuse(k + "mass_com_inertia", "the mass must be >= 0 [kg]");
      if (!((j.origin_R.transpose() * j.origin_R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-9 &&
            j.origin_R.determinant() > 0))
        f.refuse(k + "origin_R", "must be a rotation (orthonormal, determinant 1)");
      j.armature = f.number(k + "armature");
      if (!(j.armature >= 0)) f.refuse(k + "armature", "must be >= 0 [kg m^2]");
      c.joints.push_back(j);
    }
    c.tip_R = rows(f.vector("chain.tip_R", 9), 3, 3);
    c.tip_p = f.vector("chain.tip_p", 3);
    const Eigen::VectorXd independent = f.vector("base.independent");
    np = independent.size();
    if (np < 1 || np > 11 * n) f.refuse("base.independent", "needs 1 to 11 n indices");
    for (Eigen::Index k = 0; k < np; ++k) {
      const double x = independent[k];
      if (!(x >= 0 && x < 11 * n) || x != static_cast<int>(x))
        f.refuse("base.independent", "indices must be integers in [0, 11 n)");
      if (std::find(p.base_independent.begin(), p.base_independent.end(), static_cast<int>(x)) != p.base_independent.end())
        f.refuse("base.independent", "index " + std::to_string(static_cast<int>(x)) + " is given twice");
      p.base_independent.push_back(static_cast<int>(x));
    }
    p.base_K = rows(f.vector("base.K", np * 11 * n), np, 11 * n);
    const Eigen::VectorXd pc = f.vector("projection.physically_consistent_margin", 2);
    p.mrac.projection.physically_consistent = pc[0] != 0;
    p.mrac.projection.consistency_margin = pc[1];
    if (p.mrac.projection.physically_consistent) {
      if (!(pc[1] > 0 && pc[1] < 1))
        f.refuse("projection.physically_consistent_margin", "the margin must be in (0, 1)");
      p.pi_hat0 = f.vector("pi_hat0", 11 * n);
    }
  }
  m.gamma = f.vector("gamma", np);
  if (!(m.gamma.minCoeff() >= 0)) f.refuse("gamma", "must be >= 0");
  m.adaptation_sign = f.number("adaptation_sign");
  if (m.adaptation_sign != 1 && m.adaptation_sign != -1) f.refuse("adaptation_sign", "must be 1 or -1");
  m.projection.lower = f.vector("projection.lower", np);
  m.projection.upper = f.vector("projection.upper", np);
  m.projection.delta = f.vector("projection.delta", np);
  for (long j = 0; j < np; ++j) {
    if (!(m.projection.lower[j] <= m.projection.upper[j]))
      f.refuse("projection.lower", "must be <= projection.upper (parameter " + std::to_string(j) + ")");
    if (!(m.projection.delta[j] > 0)) f.refuse("projection.delta", "must be > 0 (parameter " + std::to_string(j) + ")");
  }
  const Eigen::VectorXd pd = f.vector("projection.inertia_on_min_start", 3);
  m.projection.positive_definite_inertia = pd[0] != 0;
  m.projection.inertia_det_min = pd[1];
  m.projection.inertia_det_start = pd[2];
  if (f.has("friction_compensation.viscous") || f.has("friction_compensation.coulomb") ||
      f.has("friction_compensation.velocity_tanh")) {  // all three, or none
    m.comp_viscous = f.vector("friction_compensation.viscous", n);
    m.comp_coulomb = f.vector("friction_compensation.coulomb", n);
    const Eigen::VectorXd vt = f.vector("friction_compensation.velocity_tanh", 2);
    m.comp_velocity = vt[0];
    m.comp_tanh = vt[1] != 0;
  }
  const std::string sat = f.word("saturation_adaptation");
  if (sat != "computed" && sat != "stop" && sat != "applied")
    f.refuse("saturation_adaptation", "must be computed, stop or applied");
  m.saturation = sat == "stop" ? SaturationAdaptation::stop
                               : sat == "applied" ? SaturationAdaptation::applied : SaturationAdaptation::computed;
  p.theta_hat0 = f.vector("theta_hat0", np);
  for (long j = 0; j < np; ++j)
    if (!(p.theta_hat0[j] >= m.projection.lower[j] - m.projection.delta[j] &&
          p.theta_hat0[j] <= m.projection.upper[j] + m.projection.delta[j]))
      f.refuse("theta_hat0", "parameter " + std::to_string(j) + " is outside the projection's reach [lower - delta, "
                             "upper + delta]");
  p.torque_limit = f.vector("torque_limit", n);
  if (!(p.torque_limit.minCoeff() >= 0)) f.refuse("torque_limit", "must be >= 0 [N m] (0: none)");
  if (f.has("plant_theta")) p.plant_theta = f.vector("plant_theta", np);
  if (f.has("plant_friction.viscous")) {
    p.plant_viscous = f.vector("plant_friction.viscous", n);
    p.plant_coulomb = f.vector("plant_friction.coulomb", n);
    p.plant_coulomb_velocity = f.number("plant_friction.coulomb_velocity");
  }
  if (chain && p.mrac.projection.physically_consistent && (p.base_K * p.pi_hat0 - p.theta_hat0).norm() >
                                                                1e-9 * std::max(1.0, p.theta_hat0.norm()))
    f.refuse("pi_hat0", "K pi_hat0 must equal theta_hat0");
  f.finish();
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

namespace {

// The sizes a RuntimeParameters built in code must have (read_runtime_parameters checks its file's
// more strictly): named, instead of an out-of-bounds read at the first step.
void check_sizes(const RuntimeParameters& p, int n, int np) {
  const auto need = [](bool ok, const std::string& field, const std::string& rule) {
    if (!ok) throw std::invalid_argument("RuntimeParameters: " + field + ": " + rule);
  };
  const auto sized = [&](const Eigen::VectorXd& v, int size, const std::string& field) {
    need(v.size() == size, field, "needs " + std::to_string(size) + " values (got " + std::to_string(v.size()) + ")");
    need(v.allFinite(), field, "must be finite");
  };
  need(std::isfinite(p.sample_period) && p.sample_period > 0, "sample_period", "must be > 0 [s]");
  need(static_cast<int>(p.gains.joints.size()) == n, "gains.joints", "needs one entry per joint (" + std::to_string(n) + ")");
  sized(p.mrac.L1, n, "mrac.L1");
  sized(p.mrac.L2, n, "mrac.L2");
  sized(p.mrac.gamma, np, "mrac.gamma");
  sized(p.mrac.projection.lower, np, "mrac.projection.lower");
  sized(p.mrac.projection.upper, np, "mrac.projection.upper");
  sized(p.mrac.projection.delta, np, "mrac.projection.delta");
  sized(p.theta_hat0, np, "theta_hat0");
  sized(p.torque_limit, n, "torque_limit");
  if (p.mrac.comp_viscous.size() != 0) {
    sized(p.mrac.comp_viscous, n, "mrac.comp_viscous");
    sized(p.mrac.comp_coulomb, n, "mrac.comp_coulomb");
  }
  for (const JointGains& g : p.gains.joints)
    need(g.W_m.den.size() >= 3 && g.W_m.den.size() <= 4 && g.W_phi.den.size() == 4, "gains.joints",
         "W_m needs order 2 or 3 and W_phi order 3");
}

}  // namespace

MracRuntime::MracRuntime(const RuntimeParameters& parameters)
    : parameters_(parameters), model_(make_runtime_model(parameters)), n_(model_->dof()), p_(model_->num_parameters()),
      in_(std::make_unique<Input>()) {
  check_sizes(parameters_, n_, p_);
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

bool MracRuntime::step(std::span<const double> q, std::span<const double> r, std::span<double> u) noexcept {
  const auto n = static_cast<std::size_t>(n_);
  if (q.size() != n || r.size() != n || u.size() != n) return false;
  return step(q.data(), r.data(), u.data());
}

bool MracRuntime::step(const double* q, const double* r, double* u) noexcept {
  bool finite = true;
  for (int i = 0; i < n_; ++i) finite = finite && std::isfinite(q[i]) && std::isfinite(r[i]);
  if (!finite) {  // a bad sample: the last torque held, the state untouched
    for (int i = 0; i < n_; ++i) u[i] = u_[i];
    return false;
  }
  for (int i = 0; i < n_; ++i) {
    in_->in.q[i] = q[i];
    in_->in.r[i] = r[i];
  }
  controller_->update(in_->in, state_.data(), u_);
  for (int i = 0; i < n_; ++i) u[i] = u_[i];
  return true;
}

void MracRuntime::reset() noexcept {
  std::copy(initial_.begin(), initial_.end(), state_.begin());
  u_.setZero();
}
void MracRuntime::save_state(double* out) const noexcept { std::copy(state_.begin(), state_.end(), out); }
bool MracRuntime::restore_state(const double* in, int size) noexcept {
  if (size != state_size()) return false;
  for (int k = 0; k < size; ++k)
    if (!std::isfinite(in[k])) return false;
  std::copy(in, in + size, state_.begin());
  return true;
}
const double* MracRuntime::theta_hat() const noexcept {
  controller_->theta_hat(state_.data(), theta_);  // sized p_: no allocation
  return theta_.data();
}

long MracRuntime::projection_fallbacks() const noexcept { return projection_work().fallbacks; }
ProjectionWork MracRuntime::projection_work() const noexcept {
  return controller_->projection_work().value_or(ProjectionWork{});
}

}  // namespace mrac
