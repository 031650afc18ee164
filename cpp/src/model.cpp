#include "pyoptc/model.hpp"

#include <cmath>

#include "pyoptc/errors.hpp"

namespace pyoptc {

int Model::frame_id(const std::string& name) const {
  const auto it = frame_index.find(name);
  if (it == frame_index.end()) throw InvalidArgument("unknown frame '" + name + "' (not a link of this model)");
  return it->second;
}

double Model::total_mass() const {
  double m = root_inertia.m;
  for (const Inertia& Ii : I) m += Ii.m;
  return m;
}

std::shared_ptr<const Model> with_parameters(const Model& model, const ModelChanges& changes) {
  auto copy = std::make_shared<Model>(model);
  if (changes.gravity) {
    if (!changes.gravity->allFinite() || changes.gravity->cwiseAbs().maxCoeff() > max_magnitude)
      throw InvalidArgument("gravity must be finite, at most 1e50 m/s^2 in each component");
    copy->gravity = *changes.gravity;
  }
  const auto set = [&](const std::optional<Eigen::VectorXd>& x, const char* name, Eigen::VectorXd& out) {
    if (!x) return;
    if (x->size() != model.nv)
      throw InvalidArgument(std::string(name) + " has " + std::to_string(x->size()) + " entries, expected nv = " +
                            std::to_string(model.nv));
    if (!x->allFinite() || (x->array() < 0.0).any() || (x->array() > max_magnitude).any())  // (nv may be 0)
      throw InvalidArgument(std::string(name) + " must be finite and >= 0 (at most 1e50)");
    out = *x;
    if (model.floating_base) out.head<6>().setZero();  // the free-flyer has no motor
  };
  set(changes.damping, "damping", copy->damping);
  set(changes.friction, "friction", copy->friction);
  set(changes.armature, "armature", copy->armature);
  if (changes.joint_friction) copy->joint_friction = *changes.joint_friction;
  if (changes.coulomb_smoothing) {
    const double eps = *changes.coulomb_smoothing;
    if (!(eps >= 0 && eps <= max_magnitude)) throw InvalidArgument("coulomb_smoothing must be finite and >= 0");
    copy->coulomb_smoothing = eps;
  }
  return copy;
}

}  // namespace pyoptc
