// Forward kinematics (placements; velocities and accelerations), frame poses, Jacobians, velocities and
// accelerations, the center of mass. Kinematics only: no inertia enters except the center of mass's
// masses, and nothing here solves the dynamics. The CasADi twin is pyoptc/symbolic/kinematics.py.
#include "pyoptc/kinematics.hpp"

#include "pyoptc/mimic.hpp"

namespace pyoptc {

void forward_kinematics(const Model& model, Data& data, const ConstVec& q) {
  assert(fits(model, data, {{q.size(), model.nq}}));
  if (model.tree) {  // mimic joints: the tree at q_tree (mimic.hpp)
    expand_configuration(model, q, data.q_tree);
    forward_kinematics(*model.tree, data, data.q_tree);
    return;
  }
  set_joint_placements(model, q, data.axis_angle, data.Xup);
  world_placements(model, data);
}

void forward_kinematics(const Model& model, Data& data, const ConstVec& q, const ConstVec& v, const ConstVec& a) {
  assert(fits(model, data, {{q.size(), model.nq}, {v.size(), model.nv}, {a.size(), model.nv}}));
  if (model.tree) {
    expand_configuration(model, q, data.q_tree), expand_velocity(model, v, data.v_tree), expand_velocity(model, a, data.a_tree);
    forward_kinematics(*model.tree, data, data.q_tree, data.v_tree, data.a_tree);
    return;
  }
  set_joint_placements(model, q, data.axis_angle, data.Xup);
  for (int i = 0; i < model.n_bodies(); ++i) {
    const int p = model.parent[i];
    const Transform& Xup = data.Xup[i];
    const Motion vJ = joint_velocity(model, i, v);
    // v_i = Xup v_p + vJ,  a_i = Xup a_p + S qdd + v_i x vJ
    data.v[i] = p < 0 ? vJ : Xup.apply(data.v[p]) + vJ;
    data.a[i] = (p < 0 ? Motion() : Xup.apply(data.a[p])) + joint_velocity(model, i, a) + cross(data.v[i], vJ);
    if (p < 0)
      data.X0[i] = Xup;
    else
      compose(Xup, data.X0[p], data.X0[i]);
  }
}

void world_placements(const Model& model, Data& data) {
  assert(data.fits(model));
  for (int i = 0; i < model.n_bodies(); ++i) {
    const int p = model.parent[i];
    if (p < 0)
      data.X0[i] = data.Xup[i];
    else
      compose(data.Xup[i], data.X0[p], data.X0[i]);
  }
}

// world -> frame
static Transform frame_placement(const Model& model, const Data& data, int frame) {
  assert(data.fits(model) && frame >= 0 && frame < int(model.frames.size()));
  const Frame& F = model.frames[frame];
  return F.body < 0 ? F.X : F.X * data.X0[F.body];
}

Eigen::Matrix4d frame_pose(const Model& model, const Data& data, int frame) {
  assert(data.fits(model) && frame >= 0 && frame < int(model.frames.size()));
  return frame_placement(model, data, frame).pose();
}

void frame_jacobian(const Model& model, Data& data, int frame, Reference reference,
                    Eigen::Ref<Eigen::Matrix<double, 6, Eigen::Dynamic>> J) {
  assert(fits(model, data, {{J.cols(), model.nv}}) && frame >= 0 && frame < int(model.frames.size()));
  if (model.tree) {  // J = J_tree G
    frame_jacobian(*model.tree, data, frame, reference, data.J_tree);
    reduce_columns(model, data.J_tree, J);
    return;
  }
  J.setZero();
  const Transform X0f = frame_placement(model, data, frame);
  const Vec3& p = X0f.r;           // frame origin in the world
  const Mat3 R = X0f.rotation();   // frame orientation in the world
  for (int j = model.frames[frame].body; j >= 0; j = model.parent[j]) {
    for (int k = model.idx_v[j]; k < model.idx_v[j] + model.nv_joint[j]; ++k) {
      const Motion s = data.X0[j].apply_inverse(model.S[k]);  // column of S in world coordinates
      Vec3 lin = s.v, ang = s.w;
      if (reference != Reference::world) lin += s.w.cross(p);  // velocity of the point p: v_O + w x p
      if (reference == Reference::local) lin = R.transpose() * lin, ang = R.transpose() * ang;
      J.col(k) << lin, ang;
    }
  }
}

namespace {

// A frame's motion m (its body's, moved to the frame: frame axes, at its origin) in `reference`, as
// [linear; angular]; X0f: world -> frame.
Vec6 in_reference(const Motion& m, const Transform& X0f, Reference reference) {
  switch (reference) {
    case Reference::local: return m.to_vector();
    case Reference::world_aligned: {
      const Mat3 R = X0f.rotation();
      Vec6 out;
      out << R * m.v, R * m.w;
      return out;
    }
    case Reference::world: return X0f.apply_inverse(m).to_vector();
  }
  return Vec6::Zero();
}

}  // namespace

Vec6 frame_velocity(const Model& model, const Data& data, int frame, Reference reference) {
  assert(data.fits(model) && frame >= 0 && frame < int(model.frames.size()));
  const Frame& F = model.frames[frame];
  if (F.body < 0) return Vec6::Zero();  // fixed to the world
  return in_reference(F.X.apply(data.v[F.body]), frame_placement(model, data, frame), reference);
}

Vec6 frame_acceleration(const Model& model, const Data& data, int frame, Reference reference, bool classical) {
  assert(data.fits(model) && frame >= 0 && frame < int(model.frames.size()));
  const Frame& F = model.frames[frame];
  if (F.body < 0) return Vec6::Zero();
  const Transform X0f = frame_placement(model, data, frame);
  Vec6 a = in_reference(F.X.apply(data.a[F.body]), X0f, reference);
  if (classical) {  // + w x v, both in this reference
    const Vec6 v = in_reference(F.X.apply(data.v[F.body]), X0f, reference);
    a.head<3>() += v.tail<3>().cross(v.head<3>());
  }
  return a;
}

Vec3 center_of_mass(const Model& model, const Data& data) {
  assert(data.fits(model));
  double mass = model.root_inertia.m;
  Vec3 moment = model.root_inertia.h;  // root frame = world
  for (int i = 0; i < model.n_bodies(); ++i) {
    mass += model.I[i].m;
    const Mat3 Et = data.X0[i].E.transpose();  // the first moment in the world, m c = E^T h + m r
    moment += Et * model.I[i].h + model.I[i].m * data.X0[i].r;  // (as transform_to_parent(X0, I).h)
  }
  return mass > 0 ? Vec3(moment / mass) : Vec3::Zero();
}

}  // namespace pyoptc
