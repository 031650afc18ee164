#pragma once
// Builds an immutable Model from links and joints (the URDF parser and the Python
// ModelBuilder both use it). Validates everything once, here, at the boundary.
#include <memory>
#include <string>
#include <vector>

#include "pyoptc/model.hpp"

namespace pyoptc {

enum class LinkJoint { fixed, revolute, continuous, prismatic, spherical };

struct LinkSpec {
  std::string name;
  std::string parent;        // empty for the root link
  std::string joint_name;
  LinkJoint joint = LinkJoint::fixed;
  Vec3 axis{1.0, 0.0, 0.0};  // joint axis in the link frame (normalized by the builder; not for spherical)
  Transform origin;          // parent link frame -> this link frame at q = 0
  double mass = 0.0;         // [kg]
  Vec3 com = Vec3::Zero();   // center of mass in the link frame [m]
  Mat3 inertia = Mat3::Zero();  // rotational inertia about the com, link axes [kg m^2]
  // Limits and friction: of the coordinate, or of each of the 3 of a spherical joint (no position limit).
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
  double velocity = std::numeric_limits<double>::infinity();
  double effort = std::numeric_limits<double>::infinity();
  double damping = 0.0, friction = 0.0;
  bool actuated = true;      // false: a passive joint (no motor)
};

class ModelBuilder {
 public:
  // repair_inertia: replace each non-physical link inertia by the nearest physical one (see
  // checked_inertia) instead of throwing, with a warning per link.
  explicit ModelBuilder(const std::string& root = "base", double mass = 0.0,
                        const Vec3& com = Vec3::Zero(), const Mat3& inertia = Mat3::Zero(),
                        bool repair_inertia = false);
  // Adds a link and the joint to its (already added) parent; throws on bad input.
  void add_link(LinkSpec link);
  std::shared_ptr<const Model> build(bool floating_base, const Vec3& gravity) const;
  // A note for Model::warnings (e.g. an ignored URDF element).
  void warn(std::string message) { warnings_.push_back(std::move(message)); }
  // Where the limits come from, for messages (Model::limits_source).
  void set_limits_source(std::string source) { limits_source_ = std::move(source); }

 private:
  std::vector<LinkSpec> links_;  // links_[0] is the root
  std::unordered_map<std::string, int> index_;
  std::unordered_map<std::string, int> joint_names_;
  std::vector<std::string> warnings_;
  bool repair_inertia_ = false;
  std::string limits_source_ = "ModelBuilder";
};

// R = Rz(yaw) Ry(pitch) Rx(roll), the URDF convention.
Mat3 rotation_from_rpy(const Vec3& rpy);

// Tolerance of the inertia checks [kg m^2]: 1e-9 of the largest entry plus an absolute floor of
// 1e-12 (the inertia of a 1 mg, 1 mm part), so that round-off (an inertia of zero with a 1e-20
// product, Io - m c c^T of a point mass) is never an error.
double inertia_tolerance(const Mat3& inertia);

// Checks mass >= 0, everything finite and below 1e50 (SI), the inertia symmetric and positive
// semi-definite (throws ModelError naming `what`). Principal moments violating the triangle
// inequality I1 + I2 >= I3 of physical bodies (common in CAD-exported URDFs, harmless to the
// algorithms) only add to `warnings`. Returns the inertia; with `repair`, a non-physical one
// (either defect) is replaced, with a warning, by its projection R diag(l') R^T: the same
// principal axes R, and l' the Euclidean projection of the principal moments onto the cone of
// physical moments {l_i + l_j >= l_k} (which implies l' >= 0), i.e. the nearest physical inertia
// in the Frobenius norm.
Mat3 checked_inertia(const std::string& what, double mass, const Vec3& com, const Mat3& inertia, bool repair,
                     std::vector<std::string>& warnings);

// Per body: whether the bodies its joint moves (its subtree) have no mass and no inertia (its column of
// M is then zero). The load warns about the topmost such joints, each with a text that starts with
// massless_warning_start(joint name) (with_mimic drops it for a mimic joint whose source has mass).
std::vector<char> massless_subtrees(const Model& m);
std::string massless_warning_start(const std::string& joint);

}  // namespace pyoptc
