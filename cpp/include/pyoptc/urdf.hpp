#pragma once
#include <memory>
#include <string>

#include "pyoptc/model.hpp"

namespace pyoptc {

// Loads a URDF (a file path or the XML text itself) with urdfdom.
// Throws ModelError naming the problem (urdfdom's own message included).
std::shared_ptr<const Model> model_from_urdf(const std::string& path_or_xml, bool floating_base,
                                             const Vec3& gravity);

}  // namespace pyoptc
