// Articulated-body algorithm (Featherstone), with the classical accelerations of rnea.cpp.
// The CasADi twin (pyoptc/symbolic/aba.py) is the same code.
#include "pyoptc/aba.hpp"

#include <Eigen/Core>

#include "pyoptc/errors.hpp"
#include "pyoptc/crba.hpp"
#include "pyoptc/friction.hpp"
#include "pyoptc/mimic.hpp"
#include "pyoptc/rnea.hpp"

namespace pyoptc {

// IC_i, the composite inertia of body i's subtree (bodies i .. last, depth-first) in i's frame, from
// the placements Xup of pass 1; data.IC of the subtree is its scratch.
static Inertia subtree_inertia(const Model& model, Data& data, int i) {
  const int end_v = model.idx_v[i] + model.subtree_nv[i];
  int last = i;
  while (last + 1 < model.n_bodies() && model.idx_v[last + 1] < end_v) ++last;
  for (int b = i; b <= last; ++b) data.IC[b] = model.I[b];
  for (int b = last; b > i; --b) add_to_parent(data.Xup[b], data.IC[b], data.IC[model.parent[b]]);
  return data.IC[i];
}

void aba(const Model& model, Data& data, const ConstVec& q, const ConstVec& v, const ConstVec& tau,
         OutVec a, const Force* fext) {
  assert(fits(model, data, {{q.size(), model.nq}, {v.size(), model.nv}, {tau.size(), model.nv}, {a.size(), model.nv}}));
  if (model.tree) {  // mimic joints: a = M^-1 (tau - rnea(q, v, 0)), M = G^T M_tree G (dense; mimic.hpp)
    crba(model, data, q, data.M_mimic);
    factor_mass_matrix(model, data.M_mimic);
    rnea(model, data, q, v, data.zero.head(model.nv), a, fext);  // (leaves the tree's Xup, as aba does)
    for (int k = 0; k < model.nv; ++k) a[k] = tau[k] - a[k];
    Eigen::VectorXd& x = data.v_tree;  // (the right-hand side solved on the workspace's buffer, then copied)
    x.head(model.nv) = a;
    solve_mass_matrix(data.M_mimic, x.head(model.nv));
    for (int k = 0; k < model.nv; ++k) a[k] = x[k];
    return;
  }
  const int nb = model.n_bodies();
  set_joint_placements(model, q, data.axis_angle, data.Xup);
  // Pass 1, outward: angular velocities, velocity-product accelerations c, bias forces
  // (classical accelerations, as in rnea.cpp).
  for (int i = 0; i < nb; ++i) {
    const int p = model.parent[i];
    const Transform& Xup = data.Xup[i];
    const Motion vJ = joint_velocity(model, i, v);
    // w_i = E w_p + wJ,  c_i = Xup (0, w_p x (w_p x r)) + c_J
    Vec3 wp = Vec3::Zero();
    Motion c;
    if (p >= 0) {
      wp = Xup.rotate(data.w[p]);
      c.v = Xup.rotate(centripetal(data.w[p], Xup.r));
    }
    data.c[i] = c + joint_velocity_product(wp, vJ);
    data.w[i] = wp + vJ.w;
    const Inertia& I = model.I[i];
    data.IA[i] = I;
    data.slide[i] = 0.0;
    data.pA[i] = I.bias(data.w[i]);  // pA = (w x Io w, w x (w x h)) - fext
    if (fext) data.pA[i] -= fext[i];
  }
  // Pass 2, inward: articulated inertias IA and bias forces pA.
  for (int i = nb - 1; i >= 0; --i) {
    const int k0 = model.idx_v[i], nj = model.nv_joint[i];
    // U = IA S,  D = S^T U + armature,  u = tau - friction(v) - S^T pA
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6> D(nj, nj);
    for (int k = 0; k < nj; ++k) {
      const Motion& Sk = model.S[k0 + k];
      const auto [e, sign] = model.S_unit[k0 + k];  // U = IA S: +-column e of IA when S is +-that unit vector
      const Mat6& IA = data.IA[i].M;
      data.U[k0 + k] = e >= 0 ? Force(IA.col(e).head<3>(), IA.col(e).tail<3>()) * sign : data.IA[i] * Sk;
      data.u[k0 + k] = tau[k0 + k] - friction_torque(model, k0 + k, v[k0 + k]) - dot(Sk, data.pA[i]);
      for (int l = 0; l < nj; ++l) D(l, k) = dot(model.S[k0 + l], data.U[k0 + k]);
      D(k, k) += model.armature[k0 + k];
    }
    // D = L diag(d) L^T, unpivoted (as symbolic/algebra.py:SPDInverse); Dinv = L^-T diag(1/d) L^-1
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6> L(nj, nj);
    Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1> d(nj);
    L.setIdentity();
    for (int j = 0; j < nj; ++j) {
      d[j] = D(j, j);
      for (int k = 0; k < j; ++k) d[j] -= L(j, k) * L(j, k) * d[k];
      // (the exact test against S^T IC S needs IC only below the model's bound of it)
      const Motion& Sj = model.S[k0 + j];
      const double armature = model.armature[k0 + j];
      if (!(d[j] > singular_pivot_ratio * (model.subtree_extent[i].bound(Sj, data.slide[i]) + armature)) &&
          !(d[j] > singular_pivot_ratio * (dot(Sj, subtree_inertia(model, data, i) * Sj) + armature)))
        throw InvalidArgument("singular mass matrix at joint '" + model.joint_name[i] +
                              "': the inertia it moves vanishes in some direction (a massless subtree, or a "
                              "massless body whose child joint spins about the same axis)");
      for (int r = j + 1; r < nj; ++r) {
        double x = D(r, j);
        for (int k = 0; k < j; ++k) x -= L(r, k) * L(j, k) * d[k];
        L(r, j) = x / d[j];
      }
    }
    Mat6& Dinv = data.Dinv[i];
    if (nj == 1) {
      Dinv(0, 0) = 1.0 / d[0];
    } else {
      decltype(L) Linv = decltype(L)::Identity(nj, nj);
      L.triangularView<Eigen::UnitLower>().solveInPlace(Linv);
      Dinv.topLeftCorner(nj, nj) = Linv.transpose() * d.cwiseInverse().asDiagonal() * Linv;
    }
    const int p = model.parent[i];
    if (p < 0) continue;
    data.slide[p] += data.slide[i] + (model.joint_type[i] == JointType::prismatic ? std::abs(q[model.idx_q[i]]) : 0.0);
    // IA_p += X^T Ia X,  pA_p += X^T pa:  Ia = IA - U D^-1 U^T,
    // pa = pA + Ia c + U D^-1 u = pA + IA c + U D^-1 (u - U^T c)
    // (Ia is never stored here, its rank-nj term carried on its own, see add_to_parent; the CasADi
    // twin forms Ia, whose zeros and ones it folds as it builds the graph.)
    const Force* U = &data.U[k0];
    if (nj == 1) add_to_parent<1>(data.Xup[i], data.IA[i], U, Dinv, 1, data.IA[p]);
    else add_to_parent(data.Xup[i], data.IA[i], U, Dinv, nj, data.IA[p]);
    Force pa = data.pA[i] + data.IA[i] * data.c[i];
    for (int k = 0; k < nj; ++k) {
      double x = 0.0;
      for (int l = 0; l < nj; ++l) x += Dinv(k, l) * (data.u[k0 + l] - dot(data.c[i], U[l]));
      pa += U[k] * x;
    }
    data.pA[p] += data.Xup[i].apply_transpose(pa);
  }
  // Pass 3, outward: accelerations.
  const Motion a0(Vec3::Zero(), -model.gravity);
  for (int i = 0; i < nb; ++i) {
    const int p = model.parent[i], k0 = model.idx_v[i], nj = model.nv_joint[i];
    // a' = Xup a_p + c,  qdd = D^-1 (u - U^T a'),  a_i = a' + S qdd
    const Motion ap = data.Xup[i].apply(p < 0 ? a0 : data.a[p]) + data.c[i];
    double rhs[6], qdd[6];
    for (int k = 0; k < nj; ++k) rhs[k] = data.u[k0 + k] - dot(ap, data.U[k0 + k]);
    // (on scalars, in a fixed order: an Eigen product into the caller's `a` would start its vector
    // loop at the first aligned entry, so that its rounding would follow the address; data.hpp)
    for (int k = 0; k < nj; ++k) {
      qdd[k] = 0.0;
      for (int l = 0; l < nj; ++l) qdd[k] += data.Dinv[i](k, l) * rhs[l];
      a[k0 + k] = qdd[k];
    }
    data.a[i] = ap;
    for (int k = 0; k < nj; ++k) data.a[i] += model.S[k0 + k] * qdd[k];
  }
}

}  // namespace pyoptc
