#include "robot/urdf_loader.h"

#include <console_bridge/console.h>
#include <tinyxml2.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <regex>
#include <set>
#include <sstream>
#include <string_view>

#include "common/error.h"
#include "common/number_text.h"

namespace mrac {
namespace {

// URDF files print 6 or more significant digits; a triangle inequality broken by less than that
// is rounding of a body at the limit (a thin plate), not an unphysical body.
constexpr double kInertiaTolerance = 1e-6;
// A lock at a joint's limit computed through a mimic's multiplier (1/3 x 0.03) may land beyond it
// by rounding: relative to the limits' size, far below any printed digit.
constexpr double kLockTolerance = 1e-12;
// A fixed link that is not physical is left out when its mass and inertia are below this share
// of its body's: a millionth, below the 6 digits URDF files print.
constexpr double kNegligible = 1e-6;

struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Pose operator*(const Pose& b) const { return {R * b.R, R * b.p + p}; }
};

Pose to_pose(const urdf::Pose& u) {
  const Eigen::Quaterniond q(u.rotation.w, u.rotation.x, u.rotation.y, u.rotation.z);
  return {q.normalized().toRotationMatrix(), Eigen::Vector3d(u.position.x, u.position.y, u.position.z)};
}

// The line of each <link> and <joint> by name (from the tinyxml2 pass), so that a rule broken
// by one is reported at its line: set for the duration of one parse_urdf on this thread.
struct ElementLines {
  std::map<std::string, int> link, joint;
};
thread_local const ElementLines* t_lines = nullptr;

// The element's line in the file being loaded, 0 when not known.
int element_line(const std::map<std::string, int>* lines, const std::string& name) {
  if (!lines) return 0;
  const auto it = lines->find(name);
  return it == lines->end() ? 0 : it->second;
}
int joint_line(const std::string& name) { return element_line(t_lines ? &t_lines->joint : nullptr, name); }
int link_line(const std::string& name) { return element_line(t_lines ? &t_lines->link : nullptr, name); }

std::string element_where(const std::string& source, const char* kind, int line, const std::string& name) {
  return source + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + kind + " '" + name + "'";
}
std::string joint_where(const std::string& source, const std::string& name) {
  return element_where(source, "joint", joint_line(name), name);
}
std::string link_where(const std::string& source, const std::string& name) {
  return element_where(source, "link", link_line(name), name);
}

// ---- Parsing -------------------------------------------------------------------------------

std::string describe_xml_error(tinyxml2::XMLError error) {
  switch (error) {
    case tinyxml2::XML_ERROR_EMPTY_DOCUMENT: return "the document is empty";
    case tinyxml2::XML_ERROR_MISMATCHED_ELEMENT: return "an element is not closed by its end tag";
    case tinyxml2::XML_ERROR_PARSING_ATTRIBUTE: return "an attribute cannot be parsed";
    case tinyxml2::XML_ERROR_PARSING_ELEMENT: return "an element cannot be parsed";
    case tinyxml2::XML_ERROR_PARSING: return "the document ends inside an element, or has text outside one";
    default: return "malformed";
  }
}

// tinyxml2's "XMLElement name=inertial" as "in <inertial>"; other details as they are.
std::string element_of(const std::string& detail) {
  const std::string prefix = "XMLElement name=";
  return detail.rfind(prefix, 0) == 0 ? "in <" + detail.substr(prefix.size()) + ">" : detail;
}

std::string at_line(const std::string& source, const tinyxml2::XMLElement& e) {
  return e.GetLineNum() > 0 ? source + ":" + std::to_string(e.GetLineNum()) : source;
}

// One finite number, all of the text, as urdfdom reads one: leading blanks and '+' allowed.
bool finite_number(std::string_view text) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.front()))) text.remove_prefix(1);
  double value = 0;
  return parse_number(text, value) && std::isfinite(value);
}

// Numbers separated by blanks, `count` of them, each finite.
bool finite_numbers(std::string_view text, int count) {
  int found = 0;
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
    if (i == text.size()) break;
    std::size_t j = i;
    while (j < text.size() && !std::isspace(static_cast<unsigned char>(text[j]))) ++j;
    if (!finite_number(text.substr(i, j - i))) return false;
    ++found;
    i = j;
  }
  return found == count;
}

// What urdfdom would take silently: an element of xacro (a template, not a URDF: an included
// gripper's mass would vanish), and a malformed number in <inertial>, which urdfdom reads as 0
// (the error would then blame the physics, "mass must be > 0 (got 0)", not the text).
void check_elements(const tinyxml2::XMLElement& e, const std::string& source) {
  const std::string name = e.Name();
  if (name.rfind("xacro:", 0) == 0)
    fail(at_line(source, e), "<" + name + "> is xacro: the file is a template, not a URDF; expand it first "
                             "(xacro robot.urdf.xacro > robot.urdf)");
  for (const tinyxml2::XMLAttribute* a = e.FirstAttribute(); a; a = a->Next()) {
    const std::string value = a->Value();
    if (value.find("${") != std::string::npos || value.find("$(") != std::string::npos)
      fail(at_line(source, e), "<" + name + "> " + a->Name() + "=\"" + value.substr(0, 60) +
                                   "\" is a xacro expression: expand the file with xacro first");
  }
  if (name == "inertial") {
    const auto require_numbers = [&](const char* element, const char* attribute, int count) {
      const tinyxml2::XMLElement* child = e.FirstChildElement(element);
      if (!child) return;
      const char* text = child->Attribute(attribute);
      if (text && !finite_numbers(text, count)) {
        const tinyxml2::XMLElement* link = e.Parent() ? e.Parent()->ToElement() : nullptr;
        const char* link_name = link && link->Attribute("name") ? link->Attribute("name") : "?";
        fail(at_line(source, *child), "link '" + std::string(link_name) + "': <" + element + "> " + attribute +
                                          "=\"" + std::string(text).substr(0, 60) + "\" is not " +
                                          (count == 1 ? "a finite number" : std::to_string(count) + " finite numbers"));
      }
    };
    require_numbers("mass", "value", 1);
    require_numbers("origin", "xyz", 3);
    require_numbers("origin", "rpy", 3);
    for (const char* c : {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"}) require_numbers("inertia", c, 1);
  }
  for (const tinyxml2::XMLElement* c = e.FirstChildElement(); c; c = c->NextSiblingElement()) check_elements(*c, source);
}

// A link that is the child of two joints: not a tree (urdfdom keeps one of the two silently, and
// the message it leads to blames a missing joint).
void check_one_parent(const tinyxml2::XMLElement& root, const std::string& source) {
  std::map<std::string, std::string> parent_joint;
  for (const tinyxml2::XMLElement* j = root.FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    const tinyxml2::XMLElement* child = j->FirstChildElement("child");
    const char* link = child ? child->Attribute("link") : nullptr;
    const char* name = j->Attribute("name");
    if (!link) continue;
    const auto [it, fresh] = parent_joint.emplace(link, name ? name : "?");
    if (!fresh)
      fail(at_line(source, *j), "link '" + std::string(link) + "' is the child of joints '" + it->second + "' and '" +
                                    (name ? name : "?") + "': a URDF is a tree, each link has one parent joint");
  }
}

// A number below `e` in any <name> element, or `fallback` when there is none.
double number_below(const tinyxml2::XMLElement& e, const char* name, double fallback) {
  for (const tinyxml2::XMLElement* c = e.FirstChildElement(); c; c = c->NextSiblingElement()) {
    if (std::string(c->Name()) == name && c->GetText()) {
      const std::string text = c->GetText();
      if (finite_number(text)) return std::stod(text);
    }
    const double below = number_below(*c, name, std::numeric_limits<double>::quiet_NaN());
    if (!std::isnan(below)) return below;
  }
  return fallback;
}

// A <transmission>'s gear ratio and motor inertia are ROS control's, not urdfdom's: the reflected
// inertia they imply is a physical fact the model would miss, so it is named (robot.armature).
void note_transmissions(const tinyxml2::XMLElement& root, const std::string& source, std::vector<std::string>& notes) {
  for (const tinyxml2::XMLElement* t = root.FirstChildElement("transmission"); t;
       t = t->NextSiblingElement("transmission")) {
    const double ratio = number_below(*t, "mechanicalReduction", 1.0), motor = number_below(*t, "motorInertia", 0.0);
    if (!(motor > 0)) continue;
    const char* name = t->Attribute("name");
    notes.push_back(at_line(source, *t) + ": transmission '" + (name ? name : "?") + "': motorInertia " +
                    format_number(motor) + " kg m^2 through mechanicalReduction " + format_number(ratio) +
                    " is not read from the URDF: its reflected inertia, " + format_number(ratio * ratio * motor) +
                    " kg m^2, belongs in robot.armature");
  }
}

// urdfdom's own parser reports no line, so the XML is checked first by one that does.
void check_xml(const std::string& xml, const std::string& source, std::vector<std::string>& notes,
               ElementLines& lines) {
  tinyxml2::XMLDocument doc;
  const tinyxml2::XMLError error = doc.Parse(xml.data(), xml.size());
  if (error == tinyxml2::XML_SUCCESS) {
    if (const tinyxml2::XMLElement* root = doc.RootElement()) {
      for (const tinyxml2::XMLElement* e = root->FirstChildElement(); e; e = e->NextSiblingElement()) {
        const char* name = e->Attribute("name");
        if (!name) continue;
        if (std::string(e->Name()) == "link") lines.link.emplace(name, e->GetLineNum());
        if (std::string(e->Name()) == "joint") lines.joint.emplace(name, e->GetLineNum());
      }
      check_elements(*root, source);
      check_one_parent(*root, source);
      note_transmissions(*root, source, notes);
    }
    return;
  }
  const int line = doc.ErrorLineNum();
  std::string rule = "malformed XML: " + describe_xml_error(error);
  // tinyxml2 names the element it was in after "Line number=N: ".
  const std::string str = doc.ErrorStr() ? doc.ErrorStr() : "";
  if (const auto number = str.find("Line number="); number != std::string::npos)
    if (const auto at = str.find(": ", number); at != std::string::npos)
      rule += " (" + element_of(str.substr(at + 2)) + ")";
  fail(line > 0 ? source + ":" + std::to_string(line) : source, rule);
}

// Collects what urdfdom logs while it parses, instead of letting console_bridge print it: the
// toolkit reports one error line, and urdfdom's message is the precise part of it.
class CapturedLog : public console_bridge::OutputHandler {
 public:
  CapturedLog() { console_bridge::useOutputHandler(this); }
  ~CapturedLog() override { console_bridge::restorePreviousOutputHandler(); }
  CapturedLog(const CapturedLog&) = delete;
  CapturedLog& operator=(const CapturedLog&) = delete;
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level < console_bridge::CONSOLE_BRIDGE_LOG_ERROR) return;
    text_ += (text_.empty() ? "" : "; ") + text;
  }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

// urdfdom names the element it refuses ("... of joint [arm_joint] not found") but not its line:
// the line from the tinyxml2 pass, when the text names a joint or a link of the file.
std::string where_urdfdom_points(const std::string& source, const std::string& text, const ElementLines& lines) {
  // "joint [j]", "Joint [j]", "joint  [j]", "for Link [l]": the first element named, either kind.
  static const std::regex named(R"((joint|link)\s*\[([^\]]+)\])", std::regex::icase);
  for (auto it = std::sregex_iterator(text.begin(), text.end(), named); it != std::sregex_iterator(); ++it) {
    std::string kind = (*it)[1];
    std::transform(kind.begin(), kind.end(), kind.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    const std::map<std::string, int>& table = kind == "joint" ? lines.joint : lines.link;
    const std::string name = (*it)[2];
    if (const auto at = table.find(name); at != table.end())
      return source + ":" + std::to_string(at->second) + ": " + kind + " '" + name + "'";
  }
  return source;
}

urdf::ModelInterfaceSharedPtr parse_model(const std::string& xml, const std::string& source,
                                          std::vector<std::string>& notes, ElementLines& lines) {
  check_xml(xml, source, notes, lines);
  // console_bridge's output handler is process-wide.
  static std::mutex mutex;
  const std::lock_guard<std::mutex> lock(mutex);
  CapturedLog log;
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(xml);
  if (!model) fail(where_urdfdom_points(source, log.text(), lines),
                   "not a valid URDF: " + (log.text().empty() ? "urdfdom refused it" : log.text()));
  return model;
}

// ---- Mass properties -----------------------------------------------------------------------

// Inertia of a point mass m at offset d about the origin (parallel-axis term).
Eigen::Matrix3d steiner(double m, const Eigen::Vector3d& d) {
  return m * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
}

// Mass properties of both bodies together, both given in the same frame.
BodyInertia combined(const BodyInertia& a, const BodyInertia& b) {
  BodyInertia sum;
  sum.mass = a.mass + b.mass;
  // A massless sum (allowed non-physical bodies) has no centre of mass; keep a's.
  sum.com = sum.mass != 0 ? Eigen::Vector3d((a.mass * a.com + b.mass * b.com) / sum.mass) : a.com;
  sum.inertia = a.inertia + steiner(a.mass, a.com - sum.com) + b.inertia + steiner(b.mass, b.com - sum.com);
  return sum;
}

// The link's <inertial> in the frame `pose` places the link in.
BodyInertia link_inertia(const urdf::Inertial& in, const Pose& pose) {
  Eigen::Matrix3d I;
  I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  const Pose frame = pose * to_pose(in.origin);
  BodyInertia body;
  body.mass = in.mass;
  body.com = frame.p;
  body.inertia = frame.R * I * frame.R.transpose();
  return body;
}

std::string three_digits(double x) {
  std::ostringstream os;
  os.precision(3);
  os << x;
  return os.str();
}

bool all_zero(const urdf::Inertial& in) {
  return in.mass == 0 && in.ixx == 0 && in.ixy == 0 && in.ixz == 0 && in.iyy == 0 && in.iyz == 0 &&
         in.izz == 0;
}

// ---- Joints --------------------------------------------------------------------------------

bool is_moving(int type) {
  return type == urdf::Joint::REVOLUTE || type == urdf::Joint::CONTINUOUS || type == urdf::Joint::PRISMATIC;
}

std::string type_name(int type) {
  switch (type) {
    case urdf::Joint::FLOATING: return "floating";
    case urdf::Joint::PLANAR: return "planar";
    default: return "of unknown type";
  }
}

double limit_or_infinity(double value) {
  return value == 0 ? std::numeric_limits<double>::infinity() : value;
}

void copy_limits(const urdf::Joint& j, const std::string& where, ChainJoint& out) {
  if (j.limits) {
    const urdf::JointLimits& l = *j.limits;
    if (!(l.velocity >= 0)) fail(where, "limit velocity must be >= 0 (got " + format_number(l.velocity) + ")");
    if (!(l.effort >= 0)) fail(where, "limit effort must be >= 0 (got " + format_number(l.effort) + ")");
    // URDF writes 0 for "not specified".
    out.velocity_limit = limit_or_infinity(l.velocity);
    out.effort_limit = limit_or_infinity(l.effort);
    if (!out.continuous) {
      if (!std::isfinite(l.lower) || !std::isfinite(l.upper) || l.lower > l.upper)
        fail(where, "limit lower must be <= upper, both finite (got lower = " + format_number(l.lower) +
                        ", upper = " + format_number(l.upper) + ")");
      out.position_min = l.lower;
      out.position_max = l.upper;
    }
  }
  if (j.dynamics) {
    if (!(j.dynamics->damping >= 0))
      fail(where, "dynamics damping must be >= 0 (got " + format_number(j.dynamics->damping) + ")");
    if (!(j.dynamics->friction >= 0))
      fail(where, "dynamics friction must be >= 0 (got " + format_number(j.dynamics->friction) + ")");
    out.viscous = j.dynamics->damping;
    out.coulomb = j.dynamics->friction;
  }
}

ChainJoint make_joint(const urdf::Joint& j, const std::string& source) {
  const std::string where = joint_where(source, j.name);
  if (j.mimic)
    fail(where, "mimics joint '" + j.mimic->joint_name +
                    "': mimic joints are not supported on the chain (a chain's joints move independently); to hold it "
                    "fixed, lock it in robot.urdf.locked_joints");
  ChainJoint out;
  out.name = j.name;
  out.link = j.child_link_name;
  out.type = j.type == urdf::Joint::PRISMATIC ? JointType::prismatic : JointType::revolute;
  out.continuous = j.type == urdf::Joint::CONTINUOUS;
  const Eigen::Vector3d axis(j.axis.x, j.axis.y, j.axis.z);
  if (!axis.allFinite() || !(axis.norm() > 0))
    fail(where, "axis must be a non-zero vector (got " + format_number(axis.x()) + " " + format_number(axis.y()) +
                    " " + format_number(axis.z()) + ")");
  out.axis = axis.normalized();
  copy_limits(j, where, out);
  return out;
}

// ---- The chain -----------------------------------------------------------------------------

// One moving body: the child link of a moving joint and every link fixed to it.
struct Body {
  BodyInertia inertia;
  bool has_inertial = false;
  std::map<std::string, Pose> poses;  // of each of its links, in the body frame
  struct Part {
    std::string link;
    BodyInertia inertia;  // in the body frame
    bool moved;           // the moving joint's child link, not one fixed to it
  };
  std::vector<Part> parts;  // its links' inertials, in the order met
};

class Extractor {
 public:
  Extractor(const urdf::ModelInterface& model, const std::string& source, const UrdfOptions& options)
      : model_(model), source_(source), options_(options) {}

  UrdfChain run() {
    resolve_locks();
    const std::vector<urdf::JointConstSharedPtr> path = path_to_tip();
    std::vector<std::size_t> moving;
    for (std::size_t k = 0; k < path.size(); ++k) {
      met_.insert(path[k]->name);
      if (moves(*path[k])) moving.push_back(k);
    }
    if (moving.empty())
      fail(link_where(source_, options_.tip_link),
           "no moving joint between base link '" + options_.base_link + "' and this tip link" +
               (std::any_of(path.begin(), path.end(), [&](const auto& j) { return position_.count(j->name) > 0; })
                    ? std::string(" (every one is locked: ") + options_.locked_where + ")"
                    : std::string()));
    find_loose(path, moving);
    refuse_loose();  // before any body's rules: the lock to write comes first
    UrdfChain result;
    ChainDescription& chain = result.chain;
    chain.source = source_;
    chain.base_link = options_.base_link;
    chain.tip_link = options_.tip_link;
    chain.gravity = options_.gravity;
    // Links fixed to the base do not move: only their transform matters.
    Pose before = fixed_transform(path, 0, moving[0]);
    for (std::size_t i = 0; i < moving.size(); ++i) {
      const urdf::Joint& j = *path[moving[i]];
      ChainJoint joint = make_joint(j, source_);
      const Pose origin = before * to_pose(j.parent_to_joint_origin_transform);
      joint.origin_R = origin.R;
      joint.origin_p = origin.p;
      const urdf::Joint* next = i + 1 < moving.size() ? path[moving[i + 1]].get() : nullptr;
      const Body body = collect_body(j, next);
      joint.body = body.inertia;
      chain.joints.push_back(std::move(joint));
      const std::string& end = next ? next->parent_link_name : options_.tip_link;
      before = body.poses.at(end);
    }
    refuse_nonphysical();
    chain.tip_R = before.R;
    chain.tip_p = before.p;
    warn_implausible(chain);
    for (const auto& [name, position] : options_.locked)
      if (!met_.count(name))
        fail(options_.locked_where + "." + name,
             joint_where(source_, name) + " is neither between base link '" + options_.base_link +
                 "' and tip link '" + options_.tip_link + "' nor on the bodies they move: locking it changes nothing");
    result.warnings = std::move(warnings_);
    return result;
  }

 private:
  urdf::LinkConstSharedPtr find_link(const std::string& name, const char* option) const {
    if (name.empty()) fail(source_, std::string(option) + " is required");
    urdf::LinkConstSharedPtr link = model_.getLink(name);
    if (!link) fail(link_where(source_, name), std::string("is not a link of this robot (") + option + ")");
    return link;
  }

  // The joints from base_link down to tip_link, checked to be ones a serial chain can have.
  std::vector<urdf::JointConstSharedPtr> path_to_tip() const {
    const urdf::LinkConstSharedPtr base = find_link(options_.base_link, "base_link");
    urdf::LinkConstSharedPtr link = find_link(options_.tip_link, "tip_link");
    std::vector<urdf::JointConstSharedPtr> path;
    while (link != base) {
      if (!link->parent_joint)
        fail(link_where(source_, options_.tip_link),
             "is not a descendant of the base link '" + options_.base_link + "' (tip_link must be below base_link)");
      path.push_back(link->parent_joint);
      link = model_.getLink(link->parent_joint->parent_link_name);
    }
    std::reverse(path.begin(), path.end());
    for (const auto& j : path)
      if (!is_moving(j->type) && j->type != urdf::Joint::FIXED)
        fail(joint_where(source_, j->name), "is " + type_name(j->type) +
                                                " between base and tip: only revolute, continuous, prismatic and fixed "
                                                "joints make a serial chain");
    return path;
  }

  Pose fixed_transform(const std::vector<urdf::JointConstSharedPtr>& path, std::size_t from, std::size_t to) const {
    Pose pose;
    for (std::size_t k = from; k < to; ++k) pose = pose * fixed_pose(*path[k]);
    return pose;
  }

  bool moves(const urdf::Joint& j) const { return is_moving(j.type) && !position_.count(j.name); }

  // A fixed joint's transform, parent link to child link: its origin, then a locked joint's motion.
  Pose fixed_pose(const urdf::Joint& j) const {
    Pose pose = to_pose(j.parent_to_joint_origin_transform);
    const auto at = position_.find(j.name);
    if (at == position_.end()) return pose;
    const Eigen::Vector3d axis = Eigen::Vector3d(j.axis.x, j.axis.y, j.axis.z).normalized();
    Pose motion;
    if (j.type == urdf::Joint::PRISMATIC) motion.p = at->second * axis;
    else motion.R = Eigen::AngleAxisd(at->second, axis).toRotationMatrix();
    return pose * motion;
  }

  // The locks given, checked, and the mimic joints that follow a locked leader (and theirs, in
  // turn). A follower locked too must agree with its leader.
  void resolve_locks() {
    for (const auto& [name, position] : options_.locked) {
      const std::string where = options_.locked_where + "." + name;
      const urdf::JointConstSharedPtr j = model_.getJoint(name);
      if (!j) fail(where, "names no joint of " + source_ + known_joints());
      check_lock(*j, position, where);
      position_[name] = position;
    }
    for (bool grew = true; grew;) {
      grew = false;
      for (const auto& [name, j] : model_.joints_) {
        if (!j->mimic) continue;
        const auto leader = position_.find(j->mimic->joint_name);
        if (leader == position_.end()) continue;
        const double position = j->mimic->multiplier * leader->second + j->mimic->offset;
        const std::string rule = "joint '" + name + "' mimics joint '" + leader->first + "': " +
                                 format_number(j->mimic->multiplier) + " x " + format_number(leader->second) + " + " +
                                 format_number(j->mimic->offset) + " = " + format_number(position);
        if (const auto own = position_.find(name); own != position_.end()) {
          if (std::abs(own->second - position) > kLockTolerance * std::max(1.0, std::abs(position)))
            fail(options_.locked_where + "." + name,
                 "is " + format_number(own->second) + ", but " + rule + ": lock the leader alone");
          continue;
        }
        check_lock(*j, position, options_.locked_where + "." + leader->first + " (" + rule + ")");
        position_[name] = position;
        grew = true;
      }
    }
  }

  void check_lock(const urdf::Joint& j, double position, const std::string& where) const {
    if (!is_moving(j.type))
      fail(where, joint_where(source_, j.name) + " is " + (j.type == urdf::Joint::FIXED ? "fixed" : type_name(j.type)) +
                      ": only a revolute, continuous or prismatic joint can be locked");
    if (!std::isfinite(position)) fail(where, "must be a finite position (got " + format_number(position) + ")");
    if (!j.axis.x && !j.axis.y && !j.axis.z) fail(where, joint_where(source_, j.name) + " has a zero axis");
    if (j.type == urdf::Joint::CONTINUOUS || !j.limits) return;
    const double lower = j.limits->lower, upper = j.limits->upper;
    if (!(lower <= upper))
      fail(joint_where(source_, j.name), "limit lower must be <= upper, both finite (got lower = " + format_number(lower) +
                                             ", upper = " + format_number(upper) + ")");
    const double slack = kLockTolerance * std::max({1.0, std::abs(lower), std::abs(upper)});
    if (position < lower - slack || position > upper + slack)
      fail(where, format_number(position) + (j.type == urdf::Joint::PRISMATIC ? " m" : " rad") + " is outside " +
                      joint_where(source_, j.name) + "'s limits [" + format_number(j.limits->lower) + ", " +
                      format_number(j.limits->upper) + "]");
  }

  std::string known_joints() const {
    std::string names;
    int listed = 0;
    for (const auto& [name, j] : model_.joints_)
      if (is_moving(j->type) && listed++ < 12) names += (names.empty() ? "" : ", ") + name;
    return names.empty() ? " (it has no movable joint)" : " (its movable joints: " + names + (listed > 12 ? ", ..." : "") + ")";
  }

  Body collect_body(const urdf::Joint& joint, const urdf::Joint* next) {
    Body body;
    const urdf::LinkConstSharedPtr link = model_.getLink(joint.child_link_name);
    add_link(*link, Pose(), next, true, body);
    const std::size_t refused_before = refused_.size();
    merge_parts(joint, body);
    if (!body.has_inertial && refused_.size() == refused_before) {  // (a refused part is not a missing one)
      const std::string why = "has no <inertial>: the body that joint '" + joint.name +
                              "' moves needs mass properties (none on it or on links fixed to it with a mass)";
      if (!options_.allow_nonphysical_inertia) {
        refused_.push_back({link->name, why});
        return body;
      }
      // A massless frame between two joints (a DH-derived URDF's dummy link), as if its mass
      // were 0: accepted, and said, as a zero <mass> is.
      warnings_.push_back(link_where(source_, link->name) + ": " + why +
                          "; taken as massless (accepted: allow_nonphysical_inertia)");
      body.has_inertial = true;
    }
    return body;
  }

  void add_link(const urdf::Link& link, const Pose& pose, const urdf::Joint* next, bool moved_link, Body& body) {
    body.poses[link.name] = pose;
    add_inertial(link, pose, moved_link, body);
    for (const urdf::JointSharedPtr& child : link.child_joints) {
      if (child.get() == next) continue;  // (find_loose() refused every joint that moves here)
      add_link(*model_.getLink(child->child_link_name), pose * fixed_pose(*child), next, false, body);
    }
  }

  // Every unlocked moving joint on the bodies the chain moves, and below them (a finger's tip
  // joint under its finger joint): all of them go into one refusal. Floating and planar joints
  // there are refused at once.
  void find_loose(const std::vector<urdf::JointConstSharedPtr>& path, const std::vector<std::size_t>& moving) {
    for (std::size_t i = 0; i < moving.size(); ++i) {
      const urdf::Joint* next = i + 1 < moving.size() ? path[moving[i + 1]].get() : nullptr;
      find_loose_below(*model_.getLink(path[moving[i]]->child_link_name), next);
    }
  }
  void find_loose_below(const urdf::Link& link, const urdf::Joint* next) {
    for (const urdf::JointSharedPtr& child : link.child_joints) {
      if (child.get() == next) continue;
      met_.insert(child->name);
      const bool loose = child->type != urdf::Joint::FIXED && !position_.count(child->name);
      if (loose && !is_moving(child->type)) refuse_unlockable(*child, link);
      if (loose) loose_.push_back({child.get(), link.name});
      find_loose_below(*model_.getLink(child->child_link_name), next);
    }
  }

  // A fixed link with an all-zero <inertial> is a massless frame (tool0, flange), as if it had
  // none; one of zero mass with an inertia too (a simulator's placeholder, 0.1 kg m^2 on a frame)
  // is one as well, said: a body without mass has no rotational inertia.
  void add_inertial(const urdf::Link& link, const Pose& pose, bool moved_link, Body& body) {
    if (!link.inertial || (!moved_link && all_zero(*link.inertial))) return;
    if (!moved_link && link.inertial->mass == 0) {
      warnings_.push_back(link_where(source_, link.name) +
                          ": mass 0 with a non-zero inertia (a body without mass has none): taken as a massless frame, "
                          "its inertia ignored");
      return;
    }
    body.parts.push_back({link.name, link_inertia(*link.inertial, pose), moved_link});
  }

  // The body's inertia from its parts, each checked: one that is not physical is refused (or,
  // allowed, merged and said), unless it is fixed to the body and negligible beside it (a
  // 1e-8 kg helper link with a rank-1 1e-8 tensor: no digit of the dynamics changes), which is
  // left out and said. A part's radius of gyration is kept for the plausibility check.
  void merge_parts(const urdf::Joint& joint, Body& body) {
    BodyInertia total;
    for (std::size_t k = 0; k < body.parts.size(); ++k)
      total = k ? combined(total, body.parts[k].inertia) : body.parts[k].inertia;
    for (const Body::Part& part : body.parts) {
      if (const std::string why = physical_inertia_violation(part.inertia, kInertiaTolerance); !why.empty()) {
        // Its share of the body's inertia about the body's centre (the parallel-axis term
        // included: a milligram 10 m off is not negligible).
        const Eigen::Vector3d d = part.inertia.com - total.com;
        const Eigen::Matrix3d share =
            part.inertia.inertia + part.inertia.mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
        const double scale = total.inertia.trace();
        if (!part.moved && total.mass > 0 && scale > 0 && std::abs(part.inertia.mass) <= kNegligible * total.mass &&
            share.allFinite() && share.cwiseAbs().maxCoeff() <= kNegligible * scale) {
          warnings_.push_back(link_where(source_, part.link) + ": " + why + ", but negligible beside the body of joint '" +
                              joint.name + "' (" + format_number(part.inertia.mass) + " of its " +
                              three_digits(total.mass) + " kg): left out");
          continue;
        }
        if (!options_.allow_nonphysical_inertia) {
          refused_.push_back({part.link, why});
          continue;
        }
        warnings_.push_back(link_where(source_, part.link) + ": " + why + " (accepted: allow_nonphysical_inertia)");
      }
      body.inertia = body.has_inertial ? combined(body.inertia, part.inertia) : part.inertia;
      body.has_inertial = true;
      if (part.inertia.mass > 0) {
        const double largest = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(part.inertia.inertia, Eigen::EigenvaluesOnly)
                                   .eigenvalues()
                                   .maxCoeff();
        gyration_.push_back({part.link, joint.name, part.inertia.mass, largest});
      }
    }
  }

  // Every link whose mass properties are refused, in one message: a file exported with several
  // placeholder inertias is mended in one pass, not one run per link.
  void refuse_nonphysical() const {
    if (refused_.empty()) return;
    std::string text = refused_.front().second;
    for (std::size_t k = 1; k < refused_.size(); ++k) {
      const int line = link_line(refused_[k].first);
      text += std::string(k + 1 == refused_.size() ? "; and " : "; ") + "link '" + refused_[k].first + "'" +
              (line > 0 ? " (line " + std::to_string(line) + ")" : "") + ": " + refused_[k].second;
    }
    fail(link_where(source_, refused_.front().first),
         text + (refused_.size() > 1 ? " (" + std::to_string(refused_.size()) + " links)" : std::string()) +
             "; mend the file, or set allow_nonphysical_inertia to load it as it is");
  }

  // A moving joint off the chain carries bodies whose dynamics the chain would silently drop.
  [[noreturn]] void refuse_unlockable(const urdf::Joint& joint, const urdf::Link& at) const {
    fail(joint_where(source_, joint.name),
         "is " + type_name(joint.type) + (past_tip(at) ? ", past the tip link '" + options_.tip_link + "'"
                                                        : ", off the chain at link '" + at.name + "'") +
             ": the bodies it moves would be ignored, and only revolute, continuous and prismatic joints can be locked");
  }

  // Every unlocked moving joint met off the chain (a gripper has several), in one message: the
  // first one's line and rule, the others', and the lock that carries them all, to paste.
  void refuse_loose() {
    if (loose_.empty()) return;
    std::stable_sort(loose_.begin(), loose_.end(), [&](const auto& a, const auto& b) {  // the file's order, not urdfdom's
      return joint_line(a.first->name) < joint_line(b.first->name);
    });
    const auto [first, at] = loose_.front();
    const urdf::Link& link = *model_.getLink(at);
    std::string text;
    if (past_tip(link))
      text = "continues past the tip link '" + options_.tip_link + "'" +
             (at == options_.tip_link ? "" : " (from link '" + at + "', fixed to it)") +
             ": the bodies it moves would be ignored (the tip must end the chain)";
    else
      text = "branches off the chain at link '" + at + "': only serial chains are supported";
    std::string others;
    for (std::size_t k = 1; k < loose_.size(); ++k) {
      const std::string& from = loose_[k].second;
      const std::string where = past_tip(*model_.getLink(from)) ? "past the tip" : "off the chain at link '" + from + "'";
      const int line = joint_line(loose_[k].first->name);
      others += std::string(k > 1 ? ", " : "") + "'" + loose_[k].first->name + "' (" +
                (line > 0 ? "line " + std::to_string(line) + ", " : "") + where + ")";
    }
    if (!others.empty()) text += "; so do joint" + std::string(loose_.size() > 2 ? "s " : " ") + others;
    fail(joint_where(source_, first->name),
         text + "; to carry " + (loose_.size() > 1 ? "all their bodies" : "them") +
             " as a rigid load, lock " + (loose_.size() > 1 ? "the joints" : "the joint") + " at a position: " + lock_hint());
  }

  // A part whose radius of gyration sqrt(I_max / m) exceeds the arm's whole reach (the sum of
  // its joints' and tip's offsets) cannot be a link of it: a placeholder inertia (0.01 kg m^2 on
  // 1 g), which still counts in its body. Warned, not refused: the numbers may be meant.
  void warn_implausible(const ChainDescription& chain) {
    double reach = chain.tip_p.norm(), farthest = 0;
    for (const ChainJoint& j : chain.joints) reach += j.origin_p.norm(), farthest = std::max(farthest, j.body.com.norm());
    reach += farthest;  // a body past the last joint reaches beyond the tip frame (a pendulum's rod)
    for (const Gyration& g : gyration_) {
      const double radius = std::sqrt(g.moment / g.mass);
      if (radius > std::max(reach, 0.1))
        warnings_.push_back(link_where(source_, g.link) + ": mass " + format_number(g.mass) + " kg with a principal moment of " +
                            format_number(g.moment) + " kg m^2 is a radius of gyration of " + three_digits(radius) +
                            " m, more than the arm's reach (" + three_digits(reach) +
                            " m): a placeholder inertia? It counts in the body of joint '" + g.joint + "'");
    }
  }


  // The whole locked_joints object to write: the locks given, then every loose joint at 0 (or its
  // limit nearest 0), a mimic left out when its leader is locked with them (it follows), one of a
  // joint the chain moves (or never meets) locked itself, said.
  std::string lock_hint() const {
    std::set<std::string> held;
    for (const auto& l : loose_) held.insert(l.first->name);
    std::string entries, notes, units;
    const auto add = [&](const std::string& name, double value) {
      entries += std::string(entries.empty() ? "" : ", ") + "\"" + name + "\": " + format_number(value);
      const urdf::JointConstSharedPtr j = model_.getJoint(name);
      const std::string unit = j && j->type == urdf::Joint::PRISMATIC ? "m" : "rad";
      if (units.find(unit) == std::string::npos) units += (units.empty() ? "" : ", ") + unit;
    };
    for (const auto& [name, value] : options_.locked) add(name, value);
    for (const auto& [joint, at] : loose_) {
      if (joint->mimic && (held.count(joint->mimic->joint_name) || position_.count(joint->mimic->joint_name))) continue;
      if (joint->mimic)
        notes += " ('" + joint->name + "' mimics joint '" + joint->mimic->joint_name + "', which it no longer follows locked)";
      add(joint->name, joint->limits && joint->limits->lower <= 0 && joint->limits->upper >= 0 ? 0.0
                       : joint->limits ? joint->limits->lower : 0.0);
    }
    return options_.locked_where + " {" + entries + "}" + (units.empty() ? "" : " [" + units + "]") + notes;
  }

  bool past_tip(const urdf::Link& link) const {
    for (urdf::LinkConstSharedPtr l = model_.getLink(link.name); l; l = l->getParent())
      if (l->name == options_.tip_link) return true;
    return false;
  }

  const urdf::ModelInterface& model_;
  const std::string& source_;
  const UrdfOptions& options_;
  std::vector<std::string> warnings_;
  std::map<std::string, double> position_;  // every locked joint's position, mimic followers too
  std::set<std::string> met_;               // the joints of the path and of the bodies it moves
  std::vector<std::pair<const urdf::Joint*, std::string>> loose_;  // unlocked moving joints off the chain, and where
  std::vector<std::pair<std::string, std::string>> refused_;       // links whose mass properties are refused, and why
  struct Gyration {
    std::string link, joint;
    double mass, moment;  // [kg], its largest principal moment [kg m^2]
  };
  std::vector<Gyration> gyration_;  // every part merged, for warn_implausible()
};

}  // namespace

UrdfChain parse_urdf(const std::string& xml, const std::string& source, const UrdfOptions& options) {
  std::vector<std::string> notes;
  ElementLines lines;
  const urdf::ModelInterfaceSharedPtr model = parse_model(xml, source, notes, lines);
  struct Scope {  // t_lines for this parse only, also when it throws
    explicit Scope(const ElementLines& l) : previous(t_lines) { t_lines = &l; }
    ~Scope() { t_lines = previous; }
    const ElementLines* previous;
  } scope(lines);
  UrdfChain chain = Extractor(*model, source, options).run();
  chain.warnings.insert(chain.warnings.end(), notes.begin(), notes.end());
  return chain;
}

UrdfChain load_urdf(const std::string& path, const UrdfOptions& options) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) fail(path, "is a directory, not a URDF file");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, std::string("cannot be read (") + std::strerror(errno) + ")");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) fail(path, "cannot be read");
  return parse_urdf(text.str(), path, options);
}

}  // namespace mrac
