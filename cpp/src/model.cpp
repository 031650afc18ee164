#include "pyoptc/model.hpp"

#include <algorithm>
#include <cmath>

#include "pyoptc/errors.hpp"
#include "pyoptc/mimic.hpp"

namespace pyoptc {

int Model::frame_id(const std::string& name) const {
  const auto it = frame_index.find(name);
  if (it == frame_index.end()) throw InvalidArgument("unknown frame '" + name + "' (not a link of this model)");
  return it->second;
}

void set_derived_fields(Model& model) {
  const int nb = model.n_bodies();
  model.rotation_axis.assign(nb, -1);
  for (int i = 0; i < nb; ++i)
    if (model.joint_type[i] == JointType::revolute && model.Xtree[i].E == Mat3::Identity())
      model.rotation_axis[i] = model.axis_index[i];
  model.quaternion_q.clear();
  for (int i = 0; i < nb; ++i)
    if (model.joint_type[i] == JointType::free_flyer || model.joint_type[i] == JointType::spherical)
      model.quaternion_q.push_back(model.idx_q[i] + (model.joint_type[i] == JointType::free_flyer ? 3 : 0));
  model.S_unit.clear();
  for (const Motion& S : model.S) model.S_unit.push_back(unit_column(S));
  model.subtree_extent.assign(nb, SubtreeExtent());
  for (int i = nb - 1; i >= 0; --i) {  // children before parents (parent[i] < i)
    SubtreeExtent& e = model.subtree_extent[i];
    const Inertia& I = model.I[i];
    e.mass += I.m;
    e.trace += I.Io.trace();
    if (I.m > 0.0) e.radius = std::max(e.radius, I.h.norm() / I.m);
    const int p = model.parent[i];
    if (p < 0) continue;
    SubtreeExtent& ep = model.subtree_extent[p];
    ep.mass += e.mass;
    ep.trace += e.trace;
    ep.radius = std::max(ep.radius, model.Xtree[i].r.norm() + e.radius);
  }
}

const std::string& Model::dof_joint_name(int k) const {
  const Model& t = kinematic_tree();
  const int tree_dof = tree ? independent_v[k] : k;
  int body = 0;
  while (body + 1 < t.n_bodies() && t.idx_v[body + 1] <= tree_dof) ++body;
  return t.joint_name[body];
}

double Model::total_mass() const {
  double m = root_inertia.m;
  for (const Inertia& Ii : I) m += Ii.m;
  return m;
}

namespace {

// The changes of a model with mimic joints, made to its tree: each (nv,) or (nq,) vector of the
// independent coordinates written into the tree's at theirs (the mimic joints keep their own).
ModelChanges tree_changes(const Model& model, const ModelChanges& changes) {
  const Model& tree = *model.tree;
  ModelChanges out = changes;
  const auto map = [&](const std::optional<Eigen::VectorXd>& x, const Eigen::VectorXd& tree_value,
                       const std::vector<int>& at, long n, const char* name, std::optional<Eigen::VectorXd>& dst) {
    if (!x) return;
    if (x->size() != n)
      throw InvalidArgument(std::string(name) + " has " + std::to_string(x->size()) + " entries, expected " +
                            std::to_string(n));
    Eigen::VectorXd y = tree_value;
    for (size_t r = 0; r < at.size(); ++r) y[at[r]] = (*x)[r];
    dst = y;
  };
  map(changes.damping, tree.damping, model.independent_v, model.nv, "damping", out.damping);
  map(changes.friction, tree.friction, model.independent_v, model.nv, "friction", out.friction);
  map(changes.armature, tree.armature, model.independent_v, model.nv, "armature", out.armature);
  map(changes.effort_limit, tree.effort_limit, model.independent_v, model.nv, "effort_limit", out.effort_limit);
  map(changes.velocity_limit, tree.velocity_limit, model.independent_v, model.nv, "velocity_limit", out.velocity_limit);
  map(changes.lower_position_limit, tree.lower_position_limit, model.independent_q, model.nq, "lower_position_limit",
      out.lower_position_limit);
  map(changes.upper_position_limit, tree.upper_position_limit, model.independent_q, model.nq, "upper_position_limit",
      out.upper_position_limit);
  return out;
}

}  // namespace

std::shared_ptr<const Model> with_parameters(const Model& model, const ModelChanges& changes) {
  if (model.tree) return with_mimic(*with_parameters(*model.tree, tree_changes(model, changes)), model.mimic);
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
  // Limits: a floating base's coordinates keep their own (the first 6 of v, 7 of q).
  const int base_v = model.floating_base ? 6 : 0, base_q = model.floating_base ? 7 : 0;
  const auto limit = [&](const std::optional<Eigen::VectorXd>& x, const char* name, long n, int base, bool positive,
                         Eigen::VectorXd& out) {
    if (!x) return;
    if (x->size() != n)
      throw InvalidArgument(std::string(name) + " has " + std::to_string(x->size()) + " entries, expected " +
                            std::to_string(n));
    if (x->hasNaN()) throw InvalidArgument(std::string(name) + " contains NaN (use inf for no limit)");
    if (positive && (x->array() < 0.0).any()) throw InvalidArgument(std::string(name) + " must be >= 0 (inf: no limit)");
    out.tail(n - base) = x->tail(n - base);
    copy->limits_source = "copy_with";
  };
  limit(changes.effort_limit, "effort_limit", model.nv, base_v, true, copy->effort_limit);
  limit(changes.velocity_limit, "velocity_limit", model.nv, base_v, true, copy->velocity_limit);
  limit(changes.lower_position_limit, "lower_position_limit", model.nq, base_q, false, copy->lower_position_limit);
  limit(changes.upper_position_limit, "upper_position_limit", model.nq, base_q, false, copy->upper_position_limit);
  for (int i = 0; i < model.n_bodies(); ++i) {
    const int k = model.idx_q[i];
    if (joint_nq(model.joint_type[i]) == 1 && copy->lower_position_limit[k] > copy->upper_position_limit[k])
      throw InvalidArgument("joint '" + model.joint_name[i] + "': lower position limit " +
                            std::to_string(copy->lower_position_limit[k]) + " is above the upper limit " +
                            std::to_string(copy->upper_position_limit[k]));
  }
  if (changes.passive_joints) {
    for (int i = 0; i < model.n_bodies(); ++i)
      if (model.joint_type[i] != JointType::free_flyer)
        for (int k = model.idx_v[i]; k < model.idx_v[i] + model.nv_joint[i]; ++k) copy->actuated[k] = true;
    for (const std::string& name : *changes.passive_joints) {
      int found = -1;
      for (int i = 0; i < model.n_bodies() && found < 0; ++i)
        if (model.joint_name[i] == name && model.joint_type[i] != JointType::free_flyer) found = i;
      if (found < 0) {
        std::string known;
        for (int i = 0; i < model.n_bodies(); ++i)
          if (model.joint_type[i] != JointType::free_flyer) known += (known.empty() ? "" : ", ") + model.joint_name[i];
        throw InvalidArgument("passive joint '" + name + "' is not a movable joint of the model (joints: " + known + ")");
      }
      for (int k = model.idx_v[found]; k < model.idx_v[found] + model.nv_joint[found]; ++k) copy->actuated[k] = false;
    }
  }
  return copy;
}

std::shared_ptr<const Model> with_frame(const Model& model, const std::string& name, const std::string& parent,
                                        const Transform& placement) {
  if (name.empty()) throw InvalidArgument("add_frame: the frame needs a name");
  if (model.frame_index.count(name)) throw InvalidArgument("add_frame: the model already has a frame '" + name + "'");
  if (model.tree) return with_mimic(*with_frame(*model.tree, name, parent, placement), model.mimic);
  const Frame& P = model.frames[model.frame_id(parent)];
  const Transform& X = placement;
  if (!X.E.allFinite() || !X.r.allFinite() || X.r.cwiseAbs().maxCoeff() > max_magnitude)
    throw InvalidArgument("add_frame '" + name + "': the placement must be finite (translation at most 1e50 m)");
  if ((X.E * X.E.transpose() - Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-9 || X.E.determinant() < 0.0)
    throw InvalidArgument("add_frame '" + name + "': the placement's rotation is not a rotation matrix "
                          "(orthonormal, determinant +1)");
  auto copy = std::make_shared<Model>(model);
  copy->frame_index[name] = static_cast<int>(copy->frames.size());
  copy->frames.push_back(Frame{name, P.body, X * P.X, 0.0});  // body -> parent frame -> new frame
  return copy;
}

}  // namespace pyoptc
