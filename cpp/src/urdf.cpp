// The only file that includes urdfdom: URDF -> LinkSpecs -> ModelBuilder.
#include "pyoptc/urdf.hpp"

#include "pyoptc/mimic.hpp"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <mutex>
#include <thread>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include "pyoptc/builder.hpp"
#include "pyoptc/errors.hpp"

namespace pyoptc {
namespace {

// Collects urdfdom's error messages so they reach the exception instead of stderr.
// console_bridge has one handler for the whole process: messages logged by other threads
// meanwhile (e.g. Pinocchio's own urdfdom) are not this parse's, and go to the handler that
// was active before.
struct CapturingHandler : console_bridge::OutputHandler {
  std::thread::id parser = std::this_thread::get_id();
  console_bridge::OutputHandler* previous = console_bridge::getOutputHandler();
  std::string errors;
  int count = 0;  // errors seen; the first 10 are kept (a broken file may have thousands)
  void log(const std::string& text, console_bridge::LogLevel level, const char* file, int line) override {
    if (std::this_thread::get_id() != parser) {
      if (previous) previous->log(text, level, file, line);
    } else if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && ++count <= 10) {
      errors += (errors.empty() ? "" : "; ") + text;
    }
  }
};

// urdfdom's Link holds shared pointers to its children: releasing the root of a long chain
// recurses once per link (a stack overflow at 5000 links on a 256 KiB thread stack). Cut the
// tree first, so that each link is released on its own.
void release_iteratively(urdf::ModelInterfaceSharedPtr& robot) {
  if (!robot) return;
  for (auto& entry : robot->links_) {
    entry.second->child_links.clear();
    entry.second->child_joints.clear();
    entry.second->parent_joint.reset();
  }
  robot->root_link_.reset();
  robot.reset();
}

struct ReleaseIteratively {
  urdf::ModelInterfaceSharedPtr& robot;
  ~ReleaseIteratively() { release_iteratively(robot); }
};

std::mutex parser_mutex;  // one handler installed at a time

// urdfdom's result, or the empty pointer and its messages in `errors`.
urdf::ModelInterfaceSharedPtr try_parse(const std::string& xml, std::string& errors) {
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
  if (handler.count > 10) handler.errors += "; ... (" + std::to_string(handler.count - 10) + " more)";
  errors = handler.errors.empty() && !robot ? "urdfdom could not parse it" : handler.errors;
  // urdfdom drops some malformed elements (e.g. a NaN <mass>) with only an error message.
  if (!errors.empty()) release_iteratively(robot);
  return robot;
}

constexpr int max_xml_depth = 100;  // a URDF nests about 6 levels (robot/link/visual/geometry/mesh)

// A geometry element of the URDF text: xml[begin, end) is a <visual> or <collision> of the link
// whose name attribute is `link` (raw, with its quotes), or a <material> of the robot (link empty).
struct GeometryElement {
  size_t begin, end;
  std::string kind, link;
};

// The name attribute of the start tag xml[begin, end), with its quotes ("" when there is none).
std::string raw_name_attribute(const std::string& xml, size_t begin, size_t end) {
  for (size_t at = xml.find("name", begin); at != std::string::npos && at < end; at = xml.find("name", at + 4)) {
    size_t k = at + 4;
    while (k < end && std::isspace(static_cast<unsigned char>(xml[k]))) ++k;
    if (k >= end || xml[k] != '=' || !std::isspace(static_cast<unsigned char>(xml[at - 1]))) continue;
    ++k;
    while (k < end && std::isspace(static_cast<unsigned char>(xml[k]))) ++k;
    if (k >= end || (xml[k] != '"' && xml[k] != '\'')) continue;
    const size_t close = xml.find(xml[k], k + 1);
    if (close == std::string::npos || close >= end) return "";
    return xml.substr(k, close + 1 - k);
  }
  return "";
}

// A linear scan of the XML text before TinyXML sees it: bounds the nesting depth (TinyXML's
// cost grows with the square of it) and finds the geometry, which dynamics never reads: the
// <visual> and <collision> elements of links and the <material>s of the robot. Malformed XML is
// left to urdfdom to report.
std::vector<GeometryElement> scan_xml(const std::string& xml) {
  std::vector<GeometryElement> geometry;
  std::vector<std::string> open;  // names of the enclosing elements
  std::string link;               // name attribute of the enclosing <link>
  size_t geometry_depth = 0;      // depth of the open geometry element (0: none)
  const auto skip_past = [&](size_t from, const char* end) {
    const size_t at = xml.find(end, from);
    return at == std::string::npos ? xml.size() : at + std::strlen(end);
  };
  const auto line_of = [&](size_t at) { return std::to_string(1 + std::count(xml.begin(), xml.begin() + at, '\n')); };
  size_t i = 0;
  while ((i = xml.find('<', i)) != std::string::npos) {
    const size_t tag = i;
    if (xml.compare(i, 4, "<!--") == 0) { i = skip_past(i + 4, "-->"); continue; }
    if (xml.compare(i, 9, "<![CDATA[") == 0) { i = skip_past(i + 9, "]]>"); continue; }
    if (xml.compare(i, 2, "<?") == 0) { i = skip_past(i + 2, "?>"); continue; }
    if (xml.compare(i, 2, "<!") == 0) { i = skip_past(i + 2, ">"); continue; }
    const bool closing = xml.compare(i, 2, "</") == 0;
    size_t j = i + (closing ? 2 : 1);
    const size_t name_begin = j;
    while (j < xml.size() && !std::isspace(static_cast<unsigned char>(xml[j])) && xml[j] != '>' && xml[j] != '/') ++j;
    const std::string name = xml.substr(name_begin, j - name_begin);
    char quote = 0;  // the end of the tag, outside quoted attribute values
    for (; j < xml.size(); ++j) {
      if (quote) { if (xml[j] == quote) quote = 0; }
      else if (xml[j] == '"' || xml[j] == '\'') quote = xml[j];
      else if (xml[j] == '>') break;
    }
    if (j >= xml.size()) break;
    i = j + 1;
    const bool in_link = open.size() == 2 && open[0] == "robot" && open[1] == "link";
    const bool geometry_tag = (in_link && (name == "visual" || name == "collision")) ||
                              (open.size() == 1 && open[0] == "robot" && name == "material");
    if (!closing && open.size() == 1 && name == "link") link = raw_name_attribute(xml, tag, i);
    if (closing) {
      if (open.empty()) continue;
      open.pop_back();
      if (geometry_depth && open.size() + 1 == geometry_depth) geometry.back().end = i, geometry_depth = 0;
    } else if (xml[j - 1] == '/') {  // <empty/>
      if (geometry_tag && !geometry_depth) geometry.push_back({tag, i, name, in_link ? link : ""});
    } else {
      if (geometry_tag && !geometry_depth) {
        geometry.push_back({tag, xml.size(), name, in_link ? link : ""});
        geometry_depth = open.size() + 1;
      }
      open.push_back(name);
      if (static_cast<int>(open.size()) > max_xml_depth)
        throw ModelError("invalid URDF: XML elements nested deeper than " + std::to_string(max_xml_depth) +
                         " levels (at line " + line_of(tag) + ", <" + name + ">); a URDF needs about 6");
    }
  }
  if (geometry_depth) geometry.pop_back();  // unclosed: left to urdfdom
  return geometry;
}

// One warning per geometry element urdfdom refuses, each parsed alone in a minimal robot (after
// the robot's materials that parse, which its visuals may name).
void warn_ignored_geometry(const std::string& xml, const std::vector<GeometryElement>& geometry,
                           std::vector<std::string>& warnings) {
  const std::string head = "<robot name=\"geometry_check\">";
  std::string materials, errors;
  for (const GeometryElement& g : geometry) {
    if (!g.link.empty() || g.kind != "material") continue;
    const std::string element = xml.substr(g.begin, g.end - g.begin);
    if (!try_parse(head + materials + element + "<link name=\"l\"/></robot>", errors)) {
      const std::string name = raw_name_attribute(xml, g.begin, g.end);
      warnings.push_back("robot <material" + (name.empty() ? "" : " name=" + name) +
                         "> ignored (dynamics does not use geometry): urdfdom refused it: " + errors);
    } else {
      materials += element;
    }
  }
  for (const GeometryElement& g : geometry) {
    if (g.link.empty()) continue;
    const std::string element = xml.substr(g.begin, g.end - g.begin);
    if (!try_parse(head + materials + "<link name=" + g.link + ">" + element + "</link></robot>", errors))
      warnings.push_back("link " + g.link + ": <" + g.kind + "> ignored (dynamics does not use geometry): "
                         "urdfdom refused it: " + errors);
  }
}

// Parses the URDF. Defects only in the geometry (an unknown geometry type, a mesh scale of 4
// numbers, an undefined material) do not stop loading: the file is parsed again without its
// geometry, with a warning for each element urdfdom refuses.
urdf::ModelInterfaceSharedPtr parse(const std::string& xml, std::vector<std::string>& warnings) {
  const auto geometry = scan_xml(xml);
  std::string errors;
  urdf::ModelInterfaceSharedPtr robot = try_parse(xml, errors);
  if (robot) return robot;
  if (geometry.empty()) throw ModelError("invalid URDF: " + errors);
  std::string dynamics_only;
  size_t from = 0;
  for (const GeometryElement& g : geometry) dynamics_only.append(xml, from, g.begin - from), from = g.end;
  dynamics_only.append(xml, from, std::string::npos);
  std::string errors_without_geometry;
  robot = try_parse(dynamics_only, errors_without_geometry);
  if (!robot) throw ModelError("invalid URDF: " + errors_without_geometry);
  const size_t before = warnings.size();
  warn_ignored_geometry(xml, geometry, warnings);
  if (warnings.size() == before)  // refused only in combination (e.g. a material defined twice)
    warnings.push_back("URDF geometry ignored (<visual>, <collision>, <material>: dynamics does not use them): "
                       "urdfdom refused " + errors);
  return robot;
}

// The file's text: a regular file (not a device, FIFO or folder, which could be read forever or
// block) of at most max_bytes, opened once (O_NONBLOCK: opening a FIFO does not wait for a writer)
// and checked on the open descriptor.
std::string read_file(const std::string& path, std::size_t max_bytes) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw ModelError("URDF file not found or not readable: '" + path + "'");
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat info {};
  if (::fstat(fd, &info) != 0 || !S_ISREG(info.st_mode))
    throw ModelError("'" + path + "' is not a regular file (a URDF is a file or XML text; devices, FIFOs and "
                     "folders are refused)");
  if (static_cast<unsigned long long>(info.st_size) > max_bytes)
    throw ModelError("URDF file '" + path + "' has " + std::to_string(info.st_size) + " bytes, more than the limit of " +
                     std::to_string(max_bytes) + " (max_bytes= raises it)");
  std::string text;
  char buffer[1 << 16];
  for (ssize_t got; (got = ::read(fd, buffer, sizeof buffer)) != 0;) {
    if (got < 0) throw ModelError("cannot read the URDF file '" + path + "'");
    text.append(buffer, static_cast<std::size_t>(got));
    if (text.size() > max_bytes)  // (a file that grows while it is read)
      throw ModelError("URDF file '" + path + "' is longer than the limit of " + std::to_string(max_bytes) + " bytes");
  }
  return text;
}

std::string read_source(const std::string& path_or_xml, std::size_t max_bytes) {
  if (path_or_xml.find('<') != std::string::npos) return path_or_xml;
  if (path_or_xml.find_first_not_of(" \t\r\n") == std::string::npos) throw ModelError("invalid URDF: empty input");
  if (path_or_xml.find('\0') != std::string::npos) throw ModelError("invalid URDF path: it contains a NUL byte");
  return read_file(path_or_xml, max_bytes);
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

std::shared_ptr<const Model> model_from_urdf(const std::string& path_or_xml, const UrdfOptions& options) {
  std::vector<std::string> warnings;
  urdf::ModelInterfaceSharedPtr robot = parse(read_source(path_or_xml, options.max_bytes), warnings);
  const ReleaseIteratively release{robot};
  const urdf::LinkConstSharedPtr root = robot->getRoot();
  if (!root) throw ModelError("invalid URDF: no root link");

  double mass;
  Vec3 com;
  Mat3 inertia;
  read_inertial(*root, mass, com, inertia);
  ModelBuilder builder(root->name, mass, com, inertia, options.repair_inertia);
  builder.set_limits_source("URDF");
  for (std::string& w : warnings) builder.warn(std::move(w));
  std::unordered_set<std::string> passive(options.passive_joints.begin(), options.passive_joints.end());
  std::vector<MimicJoint> mimic;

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
    if (spec.joint != LinkJoint::fixed && passive.erase(joint->name)) spec.actuated = false;
    if (joint->mimic && spec.joint != LinkJoint::fixed) {
      mimic.push_back({joint->name, joint->mimic->joint_name, joint->mimic->multiplier, joint->mimic->offset});
      if (!options.mimic)
        builder.warn("joint '" + joint->name + "' mimics '" + joint->mimic->joint_name +
                     "' (URDF <mimic>): loaded as an independent joint; Model.from_urdf(..., mimic=True) gives "
                     "the pair one coordinate");
    }
    read_inertial(*link, spec.mass, spec.com, spec.inertia);
    builder.add_link(std::move(spec));
    stack.insert(stack.end(), link->child_joints.rbegin(), link->child_joints.rend());
  }
  for (const auto& [name, link] : robot->links_)
    if (!visited.count(name))
      throw ModelError("invalid URDF: link '" + name + "' is not connected to the root link '" + root->name +
                       "' (a cycle or a second tree)");
  if (!passive.empty())
    throw ModelError("passive joint '" + *passive.begin() + "' is not a movable joint of this URDF");
  std::shared_ptr<const Model> model = builder.build(options.floating_base, options.gravity);
  if (options.joint_friction) {
    ModelChanges changes;
    changes.joint_friction = true;
    model = with_parameters(*model, changes);
  }
  return options.mimic && !mimic.empty() ? with_mimic(*model, mimic) : model;
}

std::shared_ptr<const Model> model_from_urdf(const std::string& path_or_xml, bool floating_base,
                                             const Vec3& gravity) {
  UrdfOptions options;
  options.floating_base = floating_base;
  options.gravity = gravity;
  return model_from_urdf(path_or_xml, options);
}

}  // namespace pyoptc
