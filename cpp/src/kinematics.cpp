#include "pyoptc/kinematics.hpp"

namespace pyoptc {

void forward_kinematics(const Model& model, Data& data, const ConstVec& q) {
  assert(fits(model, data, {{q.size(), model.nq}}));
  set_joint_placements(model, q, data.axis_angle, data.Xup);
  world_placements(model, data);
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

void frame_jacobian(const Model& model, const Data& data, int frame, Reference reference,
                    Eigen::Ref<Eigen::Matrix<double, 6, Eigen::Dynamic>> J) {
  assert(fits(model, data, {{J.cols(), model.nv}}) && frame >= 0 && frame < int(model.frames.size()));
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
