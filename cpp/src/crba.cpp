// Composite-rigid-body algorithm (Featherstone 2008, sec. 6.2). One inward pass: body i's
// composite inertia IC_i is complete when i is reached (children have larger indices); the force
// columns F = IC S of every dof in i's subtree (a contiguous range) are then projected on S_i and
// carried to the parent frame.
//
// Everything is in body coordinates, so a root body's own placement is never used (M does not
// depend on a root joint's position, a floating base's pose included), and a joint whose S is a
// unit vector, or its negative (a revolute or prismatic joint along a coordinate axis, a
// free-flyer's six columns), projects a column by reading one of its entries.
#include "pyoptc/crba.hpp"

namespace pyoptc {

void crba(const Model& model, Data& data, const ConstVec& q, OutMat M) {
  assert(fits(model, data, {{q.size(), model.nq}, {M.rows(), model.nv}, {M.cols(), model.nv}}));
  const int nb = model.n_bodies();
  set_zero(M);  // entries of bodies on different branches stay zero
  for (int i = 0; i < nb; ++i) {
    if (model.parent[i] >= 0) data.Xup[i] = joint_placement(model, i, q);
    data.IC[i] = model.I[i];
  }
  auto& F = data.F;
  for (int i = nb - 1; i >= 0; --i) {
    const int k0 = model.idx_v[i], nj = model.nv_joint[i], ns = model.subtree_nv[i];
    // F_k = IC_i S_k for the dofs of joint i
    for (int k = k0; k < k0 + nj; ++k) {
      const Force f = data.IC[i] * model.S[k];
      F.col(k) << f.n, f.f;
    }
    // M_kj = S_k^T F_j for j in the subtree of i
    for (int k = k0; k < k0 + nj; ++k) {
      const auto [e, sign] = unit_column(model.S[k]);
      if (e >= 0) {
        for (int j = k0; j < k0 + ns; ++j) M(j, k) = M(k, j) = sign * F(e, j);
      } else {
        Vec6 s;
        s << model.S[k].w, model.S[k].v;
        for (int j = k0; j < k0 + ns; ++j) M(j, k) = M(k, j) = s.dot(F.col(j));
      }
    }
    const int p = model.parent[i];
    if (p < 0) continue;
    // IC_p += Xup^T IC_i Xup;  F <- Xup^T F  (to the parent frame: f' = E^T f, n' = E^T n + r x f')
    const Transform& X = data.Xup[i];
    data.IC[p] += transform_to_parent(X, data.IC[i]);
    const Mat3 Et = X.E.transpose();
    for (int j = k0; j < k0 + ns; ++j) {
      const Vec3 fj = Et * F.col(j).tail<3>();
      F.col(j).head<3>() = Et * F.col(j).head<3>() + X.r.cross(fj);
      F.col(j).tail<3>() = fj;
    }
  }
  M.diagonal() += model.armature;  // rotor inertia
}

}  // namespace pyoptc
