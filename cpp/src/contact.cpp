// Contact geometry (contact.hpp): the ground as spheres at frames on the half-space z >= height.
#include "pyoptc/contact.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "pyoptc/contact_dynamics.hpp"  // (mimic_not_supported)
#include "pyoptc/errors.hpp"

namespace pyoptc {

static std::string number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

GroundContact::GroundContact(std::vector<std::string> frames, double radius_, double friction_, double restitution_,
                             double height_)
    : frame_names(std::move(frames)), radius(radius_), friction(friction_), restitution(restitution_), height(height_) {
  if (frame_names.empty()) throw InvalidArgument("GroundContact: no frames; give the frames that may touch the ground");
  for (auto it = frame_names.begin(); it != frame_names.end(); ++it)
    if (std::find(frame_names.begin(), it, *it) != it)
      throw InvalidArgument("GroundContact: frame '" + *it + "' is listed twice");
  if (!(radius >= 0.0) || !std::isfinite(radius))
    throw InvalidArgument("GroundContact: radius must be a finite number >= 0 [m], got " + number(radius));
  if (!(friction >= 0.0) || !std::isfinite(friction))
    throw InvalidArgument("GroundContact: friction must be a finite coefficient >= 0, got " + number(friction));
  if (!(restitution >= 0.0 && restitution <= 1.0))
    throw InvalidArgument("GroundContact: restitution must be in [0, 1], got " + number(restitution));
  if (!std::isfinite(height)) throw InvalidArgument("GroundContact: height must be a finite number [m]");
}

void GroundContact::points(const Model& model, const Data& data, const std::vector<int>& frame_ids,
                           std::vector<ContactPoint>& out) const {
  out.resize(frame_ids.size());
  for (size_t k = 0; k < frame_ids.size(); ++k) {
    const Frame& F = model.frames[size_t(frame_ids[k])];
    const Transform& X0 = data.X0[size_t(F.body)];
    const Vec3 centre = X0.r + X0.E.transpose() * F.X.r;  // the frame origin in the world
    ContactPoint& c = out[k];
    c.normal = Vec3::UnitZ();
    c.point = centre - radius * c.normal;  // the sphere's lowest point
    c.gap = c.point.z() - height;
    c.friction = friction, c.restitution = restitution;
  }
}

std::vector<int> contact_frame_ids(const Model& model, const ContactGeometry& geometry) {
  std::vector<int> ids;
  for (const std::string& name : geometry.frames()) {
    const int f = model.frame_id(name);
    if (model.frames[size_t(f)].body < 0)
      throw InvalidArgument("contact frame '" + name + "' is fixed to the world (no joint moves it): it cannot "
                            "touch anything; give frames of moving links");
    ids.push_back(f);
  }
  return ids;
}

void check_start(const Model& model, const Data& data, const ContactGeometry& geometry,
                 const std::vector<int>& frame_ids, std::vector<ContactPoint>& scratch) {
  if (model.tree) throw InvalidArgument(mimic_not_supported);
  geometry.points(model, data, frame_ids, scratch);
  for (size_t k = 0; k < scratch.size(); ++k)
    if (!(scratch[k].gap >= -start_penetration_tolerance))
      throw InvalidArgument("contact frame '" + geometry.frames()[k] + "' starts " + number(-scratch[k].gap) +
                            " m inside the ground (its contact point is at z = " + number(scratch[k].point.z()) +
                            "); start the simulation with every contact at or above the ground");
}

}  // namespace pyoptc
