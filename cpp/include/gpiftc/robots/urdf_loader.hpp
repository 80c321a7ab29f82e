// gpiftc/robots/urdf_loader.hpp: a URDF robot as a Pinocchio model with the chosen joints actuated
// and the others locked, and the joint and link data a controller needs (limits, damping, friction,
// masses). Host-only (files, strings, exceptions); every invalid input throws gpiftc::ConfigError
// naming the field (urdf.path, urdf.joints, urdf.locked, urdf.gravity) and the value.
#pragma once

#include <gpiftc/core.hpp>

#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/model.hpp>
#include <pinocchio/multibody/model.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace gpiftc {

/// How an actuated joint moves. A continuous joint is a revolute joint without position limits;
/// Pinocchio stores its angle θ as (cos θ, sin θ) (nq = 2, nv = 1).
enum class UrdfJointKind { revolute, continuous, prismatic };

inline const char* urdf_joint_kind_name(UrdfJointKind k) {
  switch (k) {
    case UrdfJointKind::revolute:
      return "revolute";
    case UrdfJointKind::continuous:
      return "continuous";
    case UrdfJointKind::prismatic:
      return "prismatic";
  }
  return "";
}

/// One actuated joint: its place in the reduced model's configuration (idx_q, nq) and velocity
/// (idx_v, nv = 1) and its URDF <limit> and <dynamics> values.
struct UrdfJoint {
  std::string name;
  UrdfJointKind kind = UrdfJointKind::revolute;
  int idx_q = 0, idx_v = 0, nq = 1;
  double lower = -std::numeric_limits<double>::infinity();  // position limits [rad or m]; ±inf
  double upper = std::numeric_limits<double>::infinity();   // for a continuous joint
  double effort = 0, velocity = 0;                          // <limit effort velocity> [N m or N, rad/s or m/s]
  double damping = 0, friction = 0;                         // <dynamics damping friction> (viscous, Coulomb)
};

/// One URDF link: its own <inertial> mass and the actuated joint it moves with in the reduced
/// model ("universe" for the links fixed to the base).
struct UrdfLink {
  std::string name;
  double mass = 0;  // [kg]; 0 for a link without <inertial>
  std::string joint;
  int frame = -1;                                           // its BODY frame in the reduced model
  pinocchio::Inertia inertia = pinocchio::Inertia::Zero();  // its <inertial>, in the link frame
};

/// The robot: the reduced Pinocchio model (locked joints removed, their links welded at the locked
/// configuration), its actuated joints in model order (q, q̇ and τ follow this order) and its links
/// in the URDF's tree order.
struct UrdfRobot {
  pinocchio::Model model;
  std::vector<UrdfJoint> joints;
  std::vector<UrdfLink> links;
  std::string path;
  int payload_frame = -1;  // the BODY frame of the last actuated joint's child link (payload.mass)
  int dof() const { return int(joints.size()); }
};

/// A vector argument of Pinocchio's algorithms as the type libpinocchio_default instantiates them
/// for (PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION: crba, aba, rnea, ... over Eigen::Ref<const
/// VectorXd>): a call with it links to the library's compiled algorithm instead of compiling the
/// algorithm again. It refers to the vector's storage (no copy, no allocation).
using PinocchioVector = Eigen::Ref<const Eigen::VectorXd>;

/// Gravity in the URDF's base frame [m/s²], unless the caller gives another.
inline constexpr std::array<double, 3> urdf_default_gravity{0.0, 0.0, -9.81};

namespace detail {

[[noreturn]] inline void urdf_error(const std::string& message) { throw ConfigError(message); }

inline std::string show_number(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

inline std::string join_names(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out.empty() ? "(none)" : out;
}

/// Collects urdfdom's log messages (console_bridge) while it parses, so a parse failure can say why.
class UrdfParserLog : public console_bridge::OutputHandler {
 public:
  UrdfParserLog() { console_bridge::useOutputHandler(this); }
  ~UrdfParserLog() override { console_bridge::restorePreviousOutputHandler(); }
  UrdfParserLog(const UrdfParserLog&) = delete;
  UrdfParserLog& operator=(const UrdfParserLog&) = delete;
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) messages += (messages.empty() ? "" : "; ") + text;
  }
  std::string messages;
};

inline std::shared_ptr<urdf::ModelInterface> parse_urdf_file(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) urdf_error("urdf.path: no such file '" + path + "'");
  std::stringstream text;
  text << file.rdbuf();
  if (file.bad()) urdf_error("urdf.path: cannot read '" + path + "'");
  UrdfParserLog log;
  auto tree = urdf::parseURDF(text.str());
  if (!tree)
    urdf_error("urdf.path: '" + path + "' is not a valid URDF: " +
               (log.messages.empty() ? std::string("the parser rejected it") : log.messages));
  return tree;
}

inline UrdfJointKind joint_kind(const std::string& path, const urdf::Joint& j) {
  switch (j.type) {
    case urdf::Joint::REVOLUTE:
      return UrdfJointKind::revolute;
    case urdf::Joint::CONTINUOUS:
      return UrdfJointKind::continuous;
    case urdf::Joint::PRISMATIC:
      return UrdfJointKind::prismatic;
    default:
      urdf_error("urdf.joints: joint '" + j.name + "' of '" + path +
                 "' is a floating or planar joint; only revolute, continuous and prismatic joints can be actuated");
  }
}

/// Sets the locked joint `id` of the full model at `value` in the reference configuration.
inline void set_locked_value(const pinocchio::Model& full, const urdf::Joint& uj, pinocchio::JointIndex id,
                             double value, Eigen::VectorXd& q_ref) {
  const std::string field = "urdf.locked." + uj.name;
  if (!std::isfinite(value)) urdf_error(field + " must be finite, got " + show_number(value));
  const auto& jm = full.joints[id];
  if (jm.nv() != 1) urdf_error(field + ": only a revolute, continuous or prismatic joint takes a locked value");
  if (jm.nq() == 2) {  // continuous: (cos θ, sin θ)
    q_ref[jm.idx_q()] = std::cos(value);
    q_ref[jm.idx_q() + 1] = std::sin(value);
    return;
  }
  const double lo = full.lowerPositionLimit[jm.idx_q()], hi = full.upperPositionLimit[jm.idx_q()];
  if (!(value >= lo && value <= hi))
    urdf_error(field + " = " + show_number(value) + " is outside the joint's limits [" + show_number(lo) + ", " +
               show_number(hi) + "]" + " (an unlisted locked joint is locked at 0)");
  q_ref[jm.idx_q()] = value;
}

/// A URDF <inertial> (mass, centre of mass and inertia tensor in the inertial frame) as a spatial
/// inertia in the link frame.
inline pinocchio::Inertia link_inertia(const urdf::Inertial& in) {
  const auto& o = in.origin;
  const Eigen::Quaterniond rotation(o.rotation.w, o.rotation.x, o.rotation.y, o.rotation.z);
  const Eigen::Matrix3d R = rotation.toRotationMatrix();
  Eigen::Matrix3d I;
  I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  const Eigen::Matrix3d I_link = R * I * R.transpose();
  return pinocchio::Inertia(in.mass, Eigen::Vector3d(o.position.x, o.position.y, o.position.z),
                            pinocchio::Symmetric3(I_link));
}

}  // namespace detail

/// Loads the URDF at `path`.
/// - `joints`: the actuated joints, in the model's order (parent before child, as Pinocchio
///   numbers them); empty = every non-fixed joint. The other non-fixed joints are locked.
/// - `locked`: joint name → value [rad or m] of a locked joint; a locked joint not listed is locked
///   at 0 (an error if 0 is outside its position limits). A continuous joint takes its angle.
/// - `gravity`: the gravity vector in the base frame [m/s²].
/// Mimic tags are not applied: an actuated joint with <mimic> is refused, a locked one takes its
/// own value.
inline UrdfRobot load_urdf(const std::string& path, const std::vector<std::string>& joints = {},
                           const std::map<std::string, double>& locked = {},
                           const std::array<double, 3>& gravity = urdf_default_gravity) {
  using detail::urdf_error;
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(gravity[size_t(i)]))
      urdf_error("urdf.gravity[" + std::to_string(i) + "] must be finite, got " +
                 detail::show_number(gravity[size_t(i)]));
  const auto tree = detail::parse_urdf_file(path);
  pinocchio::Model full;
  try {
    pinocchio::urdf::buildModel(tree, full);
  } catch (const std::exception& e) {
    urdf_error("urdf.path: '" + path + "' is not a valid URDF: " + e.what());
  }

  // The movable joints in model order; which are actuated.
  std::vector<std::string> movable;
  for (pinocchio::JointIndex id = 1; id < pinocchio::JointIndex(full.njoints); ++id) movable.push_back(full.names[id]);
  if (movable.empty()) urdf_error("urdf.path: '" + path + "' has no movable joint");
  std::vector<std::string> actuated = joints.empty() ? movable : joints;
  for (size_t i = 0; i < actuated.size(); ++i) {
    const std::string& name = actuated[i];
    const auto uj = tree->getJoint(name);
    if (!uj)
      urdf_error("urdf.joints: '" + path + "' has no joint '" + name +
                 "'; its movable joints are: " + detail::join_names(movable));
    if (uj->type == urdf::Joint::FIXED)
      urdf_error("urdf.joints: joint '" + name +
                 "' is fixed and cannot be actuated; the movable joints are: " + detail::join_names(movable));
    if (std::find(actuated.begin(), actuated.begin() + long(i), name) != actuated.begin() + long(i))
      urdf_error("urdf.joints: joint '" + name + "' is listed twice");
    if (uj->mimic)
      urdf_error("urdf.joints: joint '" + name + "' mimics '" + uj->mimic->joint_name +
                 "'; a mimic joint cannot be actuated (lock it)");
    detail::joint_kind(path, *uj);
  }
  {
    std::vector<std::string> in_model_order;
    for (const auto& n : movable)
      if (std::find(actuated.begin(), actuated.end(), n) != actuated.end()) in_model_order.push_back(n);
    if (in_model_order != actuated)
      urdf_error("urdf.joints: list the joints in the model's order (parent before child): " +
                 detail::join_names(in_model_order) + "; got " + detail::join_names(actuated));
  }

  // The locked joints and the configuration they are locked at.
  Eigen::VectorXd q_ref = pinocchio::neutral(full);
  std::vector<pinocchio::JointIndex> lock_ids;
  std::vector<std::string> lockable;
  for (const auto& n : movable)
    if (std::find(actuated.begin(), actuated.end(), n) == actuated.end()) lockable.push_back(n);
  for (const auto& [name, value] : locked) {
    if (std::find(lockable.begin(), lockable.end(), name) != lockable.end()) continue;
    if (std::find(actuated.begin(), actuated.end(), name) != actuated.end())
      urdf_error("urdf.locked: joint '" + name + "' is actuated (urdf.joints) and cannot also be locked");
    urdf_error("urdf.locked: '" + path + "' has no lockable joint '" + name +
               "'; the joints not actuated are: " + detail::join_names(lockable));
  }
  for (const auto& name : lockable) {
    const auto id = full.getJointId(name);
    const auto it = locked.find(name);
    if (it != locked.end() || full.joints[id].nv() == 1)  // a floating or planar joint stays at its neutral
      detail::set_locked_value(full, *tree->getJoint(name), id, it == locked.end() ? 0.0 : it->second, q_ref);
    lock_ids.push_back(id);
  }

  UrdfRobot robot;
  robot.path = path;
  pinocchio::buildReducedModel(full, lock_ids, q_ref, robot.model);
  robot.model.gravity.linear(Eigen::Vector3d(gravity[0], gravity[1], gravity[2]));

  const auto& m = robot.model;
  for (pinocchio::JointIndex id = 1; id < pinocchio::JointIndex(m.njoints); ++id) {
    UrdfJoint j;
    j.name = m.names[id];
    j.kind = detail::joint_kind(path, *tree->getJoint(j.name));
    j.idx_q = m.joints[id].idx_q();
    j.idx_v = m.joints[id].idx_v();
    j.nq = m.joints[id].nq();
    if (j.kind != UrdfJointKind::continuous) {
      j.lower = m.lowerPositionLimit[j.idx_q];
      j.upper = m.upperPositionLimit[j.idx_q];
    }
    j.effort = m.upperEffortLimit[j.idx_v];
    j.velocity = m.upperVelocityLimit[j.idx_v];
    j.damping = m.damping[j.idx_v];
    j.friction = m.upperDryFrictionLimit[j.idx_v];
    robot.joints.push_back(j);
  }
  for (const auto& frame : full.frames) {
    if (frame.type != pinocchio::BODY) continue;
    const auto link = tree->getLink(frame.name);
    if (!link) continue;
    UrdfLink l;
    l.name = frame.name;
    l.mass = link->inertial ? link->inertial->mass : 0.0;
    const auto reduced_id = m.getFrameId(frame.name, pinocchio::BODY);
    l.joint = reduced_id < m.frames.size() ? m.names[m.frames[reduced_id].parentJoint] : std::string("universe");
    l.frame = reduced_id < m.frames.size() ? int(reduced_id) : -1;
    if (link->inertial) l.inertia = detail::link_inertia(*link->inertial);
    robot.links.push_back(l);
  }
  {
    const std::string child = tree->getJoint(robot.joints.back().name)->child_link_name;
    const auto id = m.getFrameId(child, pinocchio::BODY);
    robot.payload_frame = id < m.frames.size() ? int(id) : -1;
  }
  return robot;
}

/// Pinocchio's configuration (nq) of the actuated joint positions q (nv, in joint order): a
/// continuous joint's angle θ becomes (cos θ, sin θ). q_full must have robot.model.nq rows; no
/// allocation.
template <class Q, class QFull>
void to_pinocchio_configuration(const UrdfRobot& robot, const Eigen::MatrixBase<Q>& q,
                                const Eigen::MatrixBase<QFull>& q_full_out) {
  auto& q_full = const_cast<Eigen::MatrixBase<QFull>&>(q_full_out).derived();
  for (const auto& j : robot.joints) {
    const double x = q[j.idx_v];
    if (j.nq == 2) {
      q_full[j.idx_q] = std::cos(x);
      q_full[j.idx_q + 1] = std::sin(x);
    } else {
      q_full[j.idx_q] = x;
    }
  }
}

}  // namespace gpiftc
