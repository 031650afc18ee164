// The only file that includes urdfdom: URDF -> LinkSpecs -> ModelBuilder.
#include "pyoptc/urdf.hpp"

#include <fstream>
#include <mutex>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include "pyoptc/builder.hpp"
#include "pyoptc/errors.hpp"

namespace pyoptc {
namespace {

// Collects urdfdom's error messages so they reach the exception instead of stderr.
struct CapturingHandler : console_bridge::OutputHandler {
  std::string errors;
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) errors += (errors.empty() ? "" : "; ") + text;
  }
};

std::mutex parser_mutex;  // console_bridge's handler is global

urdf::ModelInterfaceSharedPtr parse(const std::string& xml) {
  std::lock_guard<std::mutex> lock(parser_mutex);
  CapturingHandler handler;
  console_bridge::useOutputHandler(&handler);
  urdf::ModelInterfaceSharedPtr robot;
  try {
    robot = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    handler.errors += std::string(handler.errors.empty() ? "" : "; ") + e.what();
  }
  console_bridge::restorePreviousOutputHandler();
  // urdfdom drops some malformed elements (e.g. a NaN <mass>) with only an error message.
  if (!handler.errors.empty()) throw ModelError("invalid URDF: " + handler.errors);
  if (!robot) throw ModelError("invalid URDF: " + (handler.errors.empty() ? "urdfdom could not parse it" : handler.errors));
  return robot;
}

std::string read_source(const std::string& path_or_xml) {
  if (path_or_xml.find('<') != std::string::npos) return path_or_xml;
  if (path_or_xml.find_first_not_of(" \t\r\n") == std::string::npos) throw ModelError("invalid URDF: empty input");
  std::ifstream file(path_or_xml);
  if (!file) throw ModelError("URDF file not found or not readable: '" + path_or_xml + "'");
  std::stringstream text;
  text << file.rdbuf();
  return text.str();
}

Transform to_transform(const urdf::Pose& pose) {  // parent -> child
  const Eigen::Quaterniond quat(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z);
  return Transform::from_pose(quat.normalized().toRotationMatrix(),
                              Vec3(pose.position.x, pose.position.y, pose.position.z));
}

// mass, com, inertia about the com in link axes (validated by the builder)
void read_inertial(const urdf::Link& link, double& mass, Vec3& com, Mat3& inertia) {
  mass = 0.0, com.setZero(), inertia.setZero();
  if (!link.inertial) return;
  const urdf::Inertial& in = *link.inertial;
  const Transform X = to_transform(in.origin);
  Mat3 Ic;
  Ic << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  if (!X.E.allFinite() || !X.r.allFinite()) throw ModelError("link '" + link.name + "': inertial origin is not finite");
  mass = in.mass;
  com = X.r;
  inertia = X.rotation() * Ic * X.rotation().transpose();
}

LinkJoint joint_kind(const urdf::Joint& joint) {
  switch (joint.type) {
    case urdf::Joint::FIXED: return LinkJoint::fixed;
    case urdf::Joint::REVOLUTE: return LinkJoint::revolute;
    case urdf::Joint::CONTINUOUS: return LinkJoint::continuous;
    case urdf::Joint::PRISMATIC: return LinkJoint::prismatic;
    case urdf::Joint::PLANAR:
      throw ModelError("joint '" + joint.name + "': planar joints are not supported");
    case urdf::Joint::FLOATING:
      throw ModelError("joint '" + joint.name + "': floating joints inside the tree are not supported "
                       "(use floating_base=True for a free-flying root)");
    default:
      throw ModelError("joint '" + joint.name + "': unknown joint type");
  }
}

}  // namespace

std::shared_ptr<const Model> model_from_urdf(const std::string& path_or_xml, bool floating_base,
                                             const Vec3& gravity) {
  const urdf::ModelInterfaceSharedPtr robot = parse(read_source(path_or_xml));
  const urdf::LinkConstSharedPtr root = robot->getRoot();
  if (!root) throw ModelError("invalid URDF: no root link");

  double mass;
  Vec3 com;
  Mat3 inertia;
  read_inertial(*root, mass, com, inertia);
  ModelBuilder builder(root->name, mass, com, inertia);

  // Every link has at most one parent joint (else the graph has a loop or a shared child).
  std::unordered_map<std::string, std::string> parent_joint_of;
  for (const auto& [name, joint] : robot->joints_) {
    const auto [it, fresh] = parent_joint_of.emplace(joint->child_link_name, name);
    if (!fresh)
      throw ModelError("invalid URDF: link '" + joint->child_link_name + "' has two parent joints ('" + it->second +
                       "' and '" + name + "'): a kinematic loop, not a tree");
  }

  // Depth-first from the root, children in urdfdom's order (sorted by joint name, as in Pinocchio).
  std::vector<urdf::JointConstSharedPtr> stack(root->child_joints.rbegin(), root->child_joints.rend());
  std::unordered_set<std::string> visited{root->name};
  while (!stack.empty()) {
    const urdf::JointConstSharedPtr joint = stack.back();
    stack.pop_back();
    const urdf::LinkConstSharedPtr link = robot->getLink(joint->child_link_name);
    if (!link) throw ModelError("joint '" + joint->name + "': child link '" + joint->child_link_name + "' not found");
    if (!visited.insert(link->name).second)
      throw ModelError("invalid URDF: link '" + link->name + "' is its own ancestor (a cycle through joint '" +
                       joint->name + "')");
    LinkSpec spec;
    spec.name = link->name;
    spec.parent = joint->parent_link_name;
    spec.joint_name = joint->name;
    spec.joint = joint_kind(*joint);
    spec.axis = Vec3(joint->axis.x, joint->axis.y, joint->axis.z);
    spec.origin = to_transform(joint->parent_to_joint_origin_transform);
    if (joint->limits && spec.joint != LinkJoint::fixed) {
      if (spec.joint != LinkJoint::continuous) spec.lower = joint->limits->lower, spec.upper = joint->limits->upper;
      spec.velocity = joint->limits->velocity;
      spec.effort = joint->limits->effort;
    }
    if (joint->dynamics) spec.damping = joint->dynamics->damping, spec.friction = joint->dynamics->friction;
    read_inertial(*link, spec.mass, spec.com, spec.inertia);
    builder.add_link(std::move(spec));
    stack.insert(stack.end(), link->child_joints.rbegin(), link->child_joints.rend());
  }
  for (const auto& [name, link] : robot->links_)
    if (!visited.count(name))
      throw ModelError("invalid URDF: link '" + name + "' is not connected to the root link '" + root->name +
                       "' (a cycle or a second tree)");
  return builder.build(floating_base, gravity);
}

}  // namespace pyoptc
