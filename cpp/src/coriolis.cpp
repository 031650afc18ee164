// Coriolis matrix by the body-level factorization (Echeandia & Wensing, "Numerical methods to
// compute the Coriolis matrix and Christoffel symbols for rigid-body systems", J. Comput.
// Nonlinear Dyn. 16(9), 2021), in world coordinates:
//   C = sum_i J_i^T (I_i dJ_i/dt + B_i J_i),
//   B(I, v) = 1/2 (v x* I - I v x + (I v) xbar*),  with (f xbar*) m = m x* f.
// B v = v x* I v (so C v = h - g), dI/dt - 2B = -(I v) xbar* is skew (so dM/dt - 2C is skew),
// and B is the choice that makes C Christoffel-consistent (C(q, x) y = C(q, y) x).
// Expanding the blocks on (angular; linear), with world-frame I = (m, h, Io), v = (w, vo),
// momentum I v = (Io w + h x vo, p), p = m vo + w x h, B has only an angular-input column:
//   B m = (P m.w, m.w x p),   P = 1/2 ([w]x Io - Io [w]x - [Io w]x) - [h]x [vo]x,
// so the composite of a subtree, sum_i B_i, is the pair (sum P_i, sum p_i).
// Then, with composite inertia IC_j, for dof k of body j and l of j or of an ancestor of j:
//   C_lk = s_l . (IC_j sdot_k + BC_j s_k),   C_kl = sdot_l . (IC_j s_k) + s_l . (BC_j^T s_k),
// one inward pass like the CRBA: O(n d) for depth d, O(n^2) at worst.
//
// Pinocchio's computeCoriolisMatrix uses this same factorization (world-frame dJ = v x J and
// per-body B, full 6x6 composites). It was chosen here too: exact, O(n d), no derivative of M,
// and the same C as the Christoffel symbols; the block expansion above lets the composites be a
// 3x3 matrix and a 3-vector instead of a 6x6 matrix. Rejected: Gamma_ijk from dM/dq (O(n^3)
// storage and work) and carrying force columns up in body frames like crba.cpp (more transforms).
//
// Friction (b v + c sign v) is not part of C: it is not a velocity product (rnea adds it apart).
// The rotor inertia (armature) is constant, so it adds nothing to C.
#include "pyoptc/coriolis.hpp"

#include "pyoptc/mimic.hpp"

namespace pyoptc {

void coriolis_matrix(const Model& model, Data& data, CoriolisData& cd, const ConstVec& q, const ConstVec& v,
                     OutMat C) {
  assert(fits(model, data, {{q.size(), model.nq}, {v.size(), model.nv}, {C.rows(), model.nv}, {C.cols(), model.nv},
                            {Eigen::Index(cd.v.size()), model.n_bodies()}}));
  if (model.tree) {  // mimic joints: C = G^T C_tree(q_tree, G v) G (M = G^T M_tree G, G constant)
    expand_configuration(model, q, data.q_tree), expand_velocity(model, v, data.v_tree);
    coriolis_matrix(*model.tree, data, cd, data.q_tree, data.v_tree, cd.C_tree);
    reduce_matrix(model, cd.C_tree, C);
    return;
  }
  const int nb = model.n_bodies();
  set_zero(C);  // dofs on different branches do not couple
  set_joint_placements(model, q, data.axis_angle, data.Xup);
  for (int i = 0; i < nb; ++i) {
    const int p = model.parent[i];
    if (p < 0)
      data.X0[i] = data.Xup[i];
    else
      compose(data.Xup[i], data.X0[p], data.X0[i]);
    // v_i = v_p + sum_k s_k v_k  (world);  then sdot_k = v_i x s_k (S is constant in the body frame)
    Motion vi = p < 0 ? Motion::Zero() : cd.v[p];
    const int k0 = model.idx_v[i], k1 = k0 + model.nv_joint[i];
    for (int k = k0; k < k1; ++k) {
      cd.s[k] = data.X0[i].apply_inverse(model.S[k]);
      vi += cd.s[k] * v[k];
    }
    cd.v[i] = vi;
    Motion adot = p < 0 ? Motion::Zero() : cd.adot[p];  // dJ/dt v = sum_k sdot_k v_k
    for (int k = k0; k < k1; ++k) {
      cd.sdot[k] = cross(vi, cd.s[k]);
      adot += cd.sdot[k] * v[k];
    }
    cd.adot[i] = adot;
    // body i in world coordinates: IC_i = I_i, BC_i = (P_i, p_i), completed by the inward pass
    const Inertia& I = cd.IC[i] = cd.I0[i] = transform_to_parent(data.X0[i], model.I[i]);
    cd.pC[i] = (I * vi).f;
    // [w]x Io - Io [w]x = W + W^T with W = [w]x Io (Io symmetric);  [h]x [vo]x = vo h^T - (h . vo) 1
    const Mat3 W = skew(vi.w) * I.Io;
    Mat3 hv = vi.v * I.h.transpose();
    hv.diagonal().array() -= I.h.dot(vi.v);
    cd.PC[i] = 0.5 * (W + W.transpose() - skew(I.Io * vi.w)) - hv;
  }
  for (int i = nb - 1; i >= 0; --i) {
    const Inertia& IC = cd.IC[i];
    const Mat3& PC = cd.PC[i];
    const Vec3& pC = cd.pC[i];
    for (int k = model.idx_v[i]; k < model.idx_v[i] + model.nv_joint[i]; ++k) {
      const Motion& s = cd.s[k];
      const Force fk = IC * cd.sdot[k] + Force(PC * s.w, s.w.cross(pC));  // IC sdot_k + BC s_k
      const Force gk = IC * s;                                              // IC s_k
      const Vec3 ek = PC.transpose() * s.w + pC.cross(s.v);                 // BC^T s_k (angular part; linear is 0)
      for (int j = i; j >= 0; j = model.parent[j]) {
        for (int l = model.idx_v[j]; l < model.idx_v[j] + model.nv_joint[j]; ++l) {
          C(l, k) = dot(cd.s[l], fk);
          if (j != i) C(k, l) = dot(cd.sdot[l], gk) + cd.s[l].w.dot(ek);
        }
      }
    }
    const int p = model.parent[i];
    if (p < 0) continue;
    cd.IC[p] += IC;
    cd.PC[p] += PC;
    cd.pC[p] += pC;
  }
}

void coriolis_coefficients(const Model& model, Data& data, CoriolisData& cd, const ConstVec& q,
                           OutMat B, OutMat Cc) {
  assert(fits(model, data, {{q.size(), model.nq}, {B.rows(), model.nv}, {B.cols(), model.nv * (model.nv - 1) / 2},
                            {Cc.rows(), model.nv}, {Cc.cols(), model.nv}}));
  // C(q, v) v = sum_jk Gamma_ijk v_j v_k with Gamma_ijk = C(q, e_k)_ij symmetric in j, k:
  //   Cc[:, j] = C(q, e_j) e_j,   B[:, (j, k)] = C(q, e_j) e_k + C(q, e_k) e_j   (j < k).
  const int n = model.nv;
  set_zero(B);
  cd.e.setZero(n);
  for (int m = 0; m < n; ++m) {
    cd.e[m] = 1.0;
    coriolis_matrix(model, data, cd, q, cd.e, cd.C);
    cd.e[m] = 0.0;
    Cc.col(m) = cd.C.col(m);
    for (int k = m + 1; k < n; ++k) B.col(velocity_pair_index(n, m, k)) += cd.C.col(k);
    for (int j = 0; j < m; ++j) B.col(velocity_pair_index(n, j, m)) += cd.C.col(j);
  }
}

}  // namespace pyoptc
