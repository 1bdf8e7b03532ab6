#include "config/chain_section.h"

#include <cmath>
#include <filesystem>

#include "common/error.h"
#include "robot/dh_table.h"
#include "robot/serial_chain.h"
#include "robot/urdf_loader.h"

namespace mrac::config {

namespace {

Eigen::Vector3d read_gravity(ObjectReader& r) {
  auto node = r.find("gravity");
  if (!node) {
    r.record("gravity", Json::array({0.0, 0.0, -9.81}));
    return Eigen::Vector3d(0, 0, -9.81);
  }
  // A number g stands for (0, 0, -g): a base whose z axis points up.
  if (node->json().is_number()) return Eigen::Vector3d(0, 0, -non_negative(*node));
  return node->vector(3);
}

ChainDescription read_urdf(const Node& node, const Eigen::Vector3d& gravity, const std::string& directory,
                           std::vector<std::string>& warnings) {
  ObjectReader r(node);
  const std::filesystem::path file(resolve_path(r.string("file"), r.child_path("file"), directory));
  UrdfOptions options;
  options.base_link = r.string("base_link");
  options.tip_link = r.string("tip_link");
  options.gravity = gravity;
  if (auto a = r.find("allow_nonphysical_inertia")) options.allow_nonphysical_inertia = a->boolean();
  options.locked_where = r.child_path("locked_joints");  // also in a refusal's hint to lock a joint
  if (auto locked = r.find("locked_joints")) {  // {"joint name": position [rad or m], ...}
    require(locked->json().is_object(), locked->path(), "must be an object of joint names and positions (got " +
                                                            locked->type_name() + ")");
    for (const auto& [name, value] : locked->json().items())
      options.locked[name] = Node(value, locked->path() + "." + name).number();
  }
  r.finish();
  // The effective design names the file absolutely, so that it loads from any output folder.
  if (Json* twin = node.twin()) (*twin)["file"] = std::filesystem::absolute(file).lexically_normal().string();
  UrdfChain loaded = load_urdf(file.string(), options);
  for (auto& w : loaded.warnings) warnings.push_back(std::move(w));
  return std::move(loaded.chain);
}

BodyInertia read_body(ObjectReader& r) {
  BodyInertia b;
  b.mass = r.number("mass");
  if (auto c = r.find("com")) b.com = c->vector(3);
  if (auto i = r.find("inertia")) {
    // [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] about the com, in the DH frame of the link [kg m^2].
    const Eigen::VectorXd v = i->vector(6);
    b.inertia << v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2];
  }
  return b;
}

ChainDescription read_dh(const Node& node, const Eigen::Vector3d& gravity, const std::string& source, bool& allow) {
  ObjectReader r(node);
  const std::string convention = r.string("convention");
  require(convention == "standard" || convention == "modified", r.child_path("convention"),
          "must be \"standard\" (Rz Tz Tx Rx) or \"modified\" (Craig: Rx Tx Rz Tz)");
  if (auto a = r.find("allow_nonphysical_inertia")) allow = a->boolean();
  std::vector<DhRow> rows;
  for (const Node& link : r.at("links").elements()) {
    ObjectReader lr(link);
    DhRow row;
    const std::string type = lr.string("type", "revolute");
    require(type == "revolute" || type == "prismatic", lr.child_path("type"), "must be \"revolute\" or \"prismatic\"");
    row.type = type == "revolute" ? JointType::revolute : JointType::prismatic;
    row.a = lr.number("a", 0.0);
    row.alpha = lr.number("alpha", 0.0);
    row.d = lr.number("d", 0.0);
    row.theta = lr.number("theta", 0.0);
    row.offset = lr.number("offset", 0.0);
    row.body = read_body(lr);
    row.armature = lr.number("armature", 0.0);  // [kg m^2] reflected rotor inertia
    row.viscous = lr.number("viscous", 0.0);    // [N m s/rad]
    row.coulomb = lr.number("coulomb", 0.0);    // [N m]
    require(row.armature >= 0 && row.viscous >= 0 && row.coulomb >= 0, lr.path(),
            "armature, viscous and coulomb must be >= 0");
    if (auto lim = lr.find("limits")) {
      ObjectReader li(*lim);
      if (auto x = li.find("position")) {
        const Eigen::VectorXd v = x->vector(2);
        require(v[0] < v[1], x->path(), "must be [lower, upper] with lower < upper");
        row.position_min = v[0], row.position_max = v[1];
      }
      if (auto x = li.find("velocity")) row.velocity_limit = positive(*x);
      if (auto x = li.find("effort")) row.effort_limit = positive(*x);
      li.finish();
    }
    lr.finish();
    rows.push_back(row);
  }
  require(!rows.empty(), r.child_path("links"), "must list at least one link");
  r.finish();
  return chain_from_dh(rows, convention == "standard" ? DhConvention::standard : DhConvention::modified, gravity,
                       source);
}

void check_inertias(const ChainDescription& c, bool allow, const std::string& where, std::vector<std::string>& warnings) {
  for (const ChainJoint& j : c.joints) {
    const std::string why = physical_inertia_violation(j.body);
    if (why.empty()) continue;
    const std::string text = where + ": link '" + j.link + "': " + why;
    if (!allow) fail(where + ": link '" + j.link + "'", why + " (set allow_nonphysical_inertia to accept a published table as it is)");
    warnings.push_back(text + " (accepted: allow_nonphysical_inertia)");
  }
}

// Magnitudes in SI: a mass beyond 1000 kg or a joint offset beyond 10 m is almost certainly in
// grams or millimetres (warned, as robot.physical is); beyond 1e6 kg or 1e3 m no arm is meant,
// and the dynamics would lose every digit against gravity (refused).
constexpr double kChainMassWarning = 1000, kChainLengthWarning = 10;  // [kg], [m]
constexpr double kChainMassLimit = 1e6, kChainLengthLimit = 1e3;      // [kg], [m]

void check_magnitudes(const ChainDescription& c, const std::string& where, std::vector<std::string>& warnings) {
  bool mass_warned = false, length_warned = false;
  for (const ChainJoint& j : c.joints) {
    const double m = j.body.mass, d = j.origin_p.norm();
    require(std::abs(m) <= kChainMassLimit, where + ": link '" + j.link + "'",
            "mass " + format_number(m) + " kg is beyond " + format_number(kChainMassLimit) + " kg: not an arm's (SI units: kg)");
    require(d <= kChainLengthLimit, where + ": joint '" + j.name + "'",
            "origin " + format_number(d) + " m from its parent is beyond " + format_number(kChainLengthLimit) +
                " m: not an arm's (SI units: m)");
    if (!mass_warned && std::abs(m) > kChainMassWarning) {
      warnings.push_back(where + ": link '" + j.link + "': mass " + format_number(m) + " kg is beyond " +
                         format_number(kChainMassWarning) + " kg: grams? (masses are in kg)");
      mass_warned = true;
    }
    if (!length_warned && d > kChainLengthWarning) {
      warnings.push_back(where + ": joint '" + j.name + "': origin " + format_number(d) + " m from its parent is beyond " +
                         format_number(kChainLengthWarning) + " m: millimetres? (lengths are in m)");
      length_warned = true;
    }
  }
}

// Per-joint drive properties: the design's values override the description's.
void read_drives(ObjectReader& r, ChainDescription& c) {
  const int n = static_cast<int>(c.joints.size());
  const bool motor = r.has("motor_inertia") || r.has("gear_ratio");
  require(!(motor && r.has("armature")), r.child_path("armature"),
          "give \"armature\" or \"motor_inertia\" with \"gear_ratio\", not both");
  if (auto a = r.find("armature")) {
    const Eigen::VectorXd v = a->vector_or_scalar(n);
    for (int i = 0; i < n; ++i) {
      require(v[i] >= 0, a->path(), "must be >= 0 [kg m^2]");
      c.joints[i].armature = v[i];
    }
  } else if (motor) {
    // Rotor inertia reflected through the gear: G^2 J_m.
    const Eigen::VectorXd jm = r.at("motor_inertia").vector_or_scalar(n), g = r.at("gear_ratio").vector_or_scalar(n);
    for (int i = 0; i < n; ++i) {
      require(jm[i] >= 0, r.child_path("motor_inertia"), "must be >= 0 [kg m^2]");
      require(g[i] > 0, r.child_path("gear_ratio"), "must be > 0");
      c.joints[i].armature = g[i] * g[i] * jm[i];
    }
  }
}

// Replaces the bodies' mass properties and the armatures by those of a physically consistent fit
// (`mrac identify` of a chain writes them under "physically_consistent").
void read_inertial_parameters(ObjectReader& r, ChainDescription& c, const std::string& directory) {
  auto node = r.find("inertial_parameters");
  if (!node) return;
  ObjectReader ir(*node);
  const Node file_node = ir.at("identified");
  ir.finish();
  const std::string name = resolve_path(file_node.string(), file_node.path(), directory);
  const Json doc = read_json_file(name);
  require(doc.contains("physically_consistent"), name + ": physically_consistent",
          "is missing: not an identified.json of mrac identify on a serial chain (with physical_constraints on)");
  const Node links(doc.at("physically_consistent").at("links"), name + ": physically_consistent.links");
  const std::vector<Node> items = links.elements();
  require(items.size() == c.joints.size(), links.path(),
          "has " + std::to_string(items.size()) + " links; the chain has " + std::to_string(c.joints.size()));
  for (std::size_t i = 0; i < items.size(); ++i) {
    ObjectReader lr(items[i]);
    require(lr.string("link") == c.joints[i].link, lr.child_path("link"),
            "is not the chain's link " + std::to_string(i + 1) + " ('" + c.joints[i].link + "')");
    c.joints[i].body = read_body(lr);
    c.joints[i].armature = lr.number("armature");
    lr.finish();
  }
  if (Json* twin = node->twin()) (*twin)["identified"] = std::filesystem::absolute(name).lexically_normal().string();
}

}  // namespace

bool is_chain_section(ObjectReader& r) { return r.has("urdf") || r.has("dh"); }

void read_chain_robot(ObjectReader& r, RobotSpec& robot, const std::string& directory) {
  require(!(r.has("urdf") && r.has("dh")), r.child_path("dh"), "give \"urdf\" or \"dh\", not both");
  require(!r.has("physical") && !r.has("q1_offset"), r.child_path(r.has("physical") ? "physical" : "q1_offset"),
          "applies to model two_link_planar only");
  robot.model = "serial_chain";
  const Eigen::Vector3d gravity = read_gravity(r);
  std::vector<std::string> warnings;
  ChainDescription chain;
  bool allow = false;
  if (auto u = r.find("urdf")) {
    chain = read_urdf(*u, gravity, directory, warnings);
  } else {
    const std::string where = r.child_path("dh");
    chain = read_dh(r.at("dh"), gravity, where, allow);
    check_inertias(chain, allow, where, warnings);
  }
  // Base parameters need a dense regressor of 11 n columns over ~44 n rows: bounded so that no
  // description can ask for gigabytes (a 7-joint arm has 77 columns).
  constexpr std::size_t kMaxJoints = 32;
  require(chain.joints.size() <= kMaxJoints, r.child_path(r.has("urdf") ? "urdf" : "dh"),
          "has " + std::to_string(chain.joints.size()) + " moving joints; at most 32 are supported");
  read_inertial_parameters(r, chain, directory);
  check_magnitudes(chain, r.child_path(r.has("urdf") ? "urdf" : "dh"), warnings);
  read_drives(r, chain);
  robot.joints = static_cast<int>(chain.joints.size());
  if (auto j = r.find("joints"))
    require(j->integer() == robot.joints, j->path(),
            "disagrees with the description's " + std::to_string(robot.joints) + " moving joints");
  robot.viscous.resize(robot.joints);
  robot.coulomb.resize(robot.joints);
  for (int i = 0; i < robot.joints; ++i) robot.viscous[i] = chain.joints[i].viscous, robot.coulomb[i] = chain.joints[i].coulomb;
  auto model = std::make_shared<SerialChain>(std::move(chain));
  auto base = std::make_shared<BaseParameters>(base_parameters(*model));
  robot.theta = base->K * model->standard_parameters();
  if (auto t = r.find("theta")) {  // an effective design states theta: it must be this chain's
    const Eigen::VectorXd given = t->vector(base->rank);
    require((given - robot.theta).cwiseAbs().maxCoeff() <= 1e-9 * (1 + robot.theta.cwiseAbs().maxCoeff()), t->path(),
            "disagrees with the base parameters of the chain described");
  }
  r.record("theta", to_json(robot.theta));
  robot.chain = std::move(model);
  robot.chain_base = std::move(base);
  for (const std::string& w : warnings) warn(w);
}

}  // namespace mrac::config
