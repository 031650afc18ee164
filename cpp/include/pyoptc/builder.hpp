#pragma once
// Builds an immutable Model from links and joints (the URDF parser and the Python
// ModelBuilder both use it). Validates everything once, here, at the boundary.
#include <memory>
#include <string>
#include <vector>

#include "pyoptc/model.hpp"

namespace pyoptc {

enum class LinkJoint { fixed, revolute, continuous, prismatic };

struct LinkSpec {
  std::string name;
  std::string parent;        // empty for the root link
  std::string joint_name;
  LinkJoint joint = LinkJoint::fixed;
  Vec3 axis{1.0, 0.0, 0.0};  // joint axis in the link frame (normalized by the builder)
  Transform origin;          // parent link frame -> this link frame at q = 0
  double mass = 0.0;         // [kg]
  Vec3 com = Vec3::Zero();   // center of mass in the link frame [m]
  Mat3 inertia = Mat3::Zero();  // rotational inertia about the com, link axes [kg m^2]
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
  double velocity = std::numeric_limits<double>::infinity();
  double effort = std::numeric_limits<double>::infinity();
  double damping = 0.0, friction = 0.0;
  bool actuated = true;      // false: a passive joint (no motor)
};

class ModelBuilder {
 public:
  explicit ModelBuilder(const std::string& root = "base", double mass = 0.0,
                        const Vec3& com = Vec3::Zero(), const Mat3& inertia = Mat3::Zero());
  // Adds a link and the joint to its (already added) parent; throws on bad input.
  void add_link(LinkSpec link);
  std::shared_ptr<const Model> build(bool floating_base, const Vec3& gravity) const;
  const std::vector<LinkSpec>& links() const { return links_; }

 private:
  std::vector<LinkSpec> links_;  // links_[0] is the root
  std::unordered_map<std::string, int> index_;
  std::unordered_map<std::string, int> joint_names_;
  std::vector<std::string> warnings_;
};

// R = Rz(yaw) Ry(pitch) Rx(roll), the URDF convention.
Mat3 rotation_from_rpy(const Vec3& rpy);

// Checks mass >= 0, inertia symmetric positive semi-definite, everything finite (throws
// ModelError), and the triangle inequality I1 + I2 >= I3 of physical bodies: its violation
// (common in CAD-exported URDFs, harmless to the algorithms) goes to `warnings`.
// `what` names the link in messages.
void validate_inertial(const std::string& what, double mass, const Vec3& com, const Mat3& inertia,
                       std::vector<std::string>& warnings);

}  // namespace pyoptc
