#pragma once
#include <memory>
#include <string>

#include "pyoptc/model.hpp"

namespace pyoptc {

struct UrdfOptions {
  bool floating_base = false;     // add a free-flyer root joint
  Vec3 gravity{0.0, 0.0, -9.81};  // [m/s^2], world frame
  bool joint_friction = false;    // apply the URDF <dynamics damping= friction=> in rnea/aba
  bool repair_inertia = false;    // project non-physical inertias (ModelBuilder, checked_inertia)
  std::vector<std::string> passive_joints;  // joints without a motor (Model::actuated false)
  bool mimic = false;  // <mimic>: one coordinate per mimic pair (mimic.hpp); else independent, with a warning
  // Largest URDF file read [bytes] (a file: regular files only; XML text given as such is not capped).
  std::size_t max_bytes = std::size_t{64} << 20;
};

// Loads a URDF (a file path or the XML text itself) with urdfdom. A path must name a regular file
// of at most options.max_bytes.
// Throws ModelError naming the problem (urdfdom's own message included). Defects only in the
// geometry (<visual>, <collision>, <material>), which dynamics does not read, become warnings
// (one per refused element) in Model::warnings.
std::shared_ptr<const Model> model_from_urdf(const std::string& path_or_xml, const UrdfOptions& options);
std::shared_ptr<const Model> model_from_urdf(const std::string& path_or_xml, bool floating_base,
                                             const Vec3& gravity);

}  // namespace pyoptc
