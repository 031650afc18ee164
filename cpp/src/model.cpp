#include "pyoptc/model.hpp"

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

}  // namespace pyoptc
