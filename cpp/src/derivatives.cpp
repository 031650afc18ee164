// Analytical derivatives of RNEA and ABA (Carpentier & Mansard, RSS 2018), derived in the world
// frame, where a perturbation of joint k moves its whole subtree rigidly.
//
// World-frame quantities (Featherstone's spatial vectors, spatial accelerations): J_k = 0X_i^-1 S_k
// the motion axis of dof k of body i, v_i, a_i (a_0 = (0, -g)), I_i, h_i = I_i v_i,
//   f_i = I_i a_i + v_i x* h_i - fext_i,   F_i = sum of f over the subtree of i,   tau_k = J_k . F_i.
// Perturbing q_k (tangent space) turns the subtree of k by J_k, so every world quantity X of the
// subtree changes by J_k x X ("geometric" part), except what the ancestors set: with p the parent of
// k's body b and
//   psi_k = J_k x v_p,   alpha_k = J_k x a_p - psi_k x v_p,   chi_k = J_k x (v_p + v_b),
// the subtree's velocities change by -psi_k and accelerations by -alpha_k - psi_k x v_i besides
// (the paper's derivation, in this file's notation); d/dv_k adds J_k to v_i and J_k x v_i - chi_k to a_i. With the linear map
//   B_i u = u x* h_i + dI_i u,   dI_i = v_i x* I_i - I_i v_i x  (= dI_i/dt, an inertia with m = 0),
// f_i changes by -I_i alpha_k - B_i psi_k (q) and by B_i J_k - I_i chi_k (v). Summed over subtrees
// (IC, dIC, H, F: composites), and as (J_j x J_k) . F + J_j . (J_k x* F) = 0, for dof j in the
// subtree of k (j's body below or at k's):
//   dtau_j/dq_k = -(P_j . alpha_k + Q_j . psi_k),  dtau_j/dv_k = Q_j . J_k - P_j . chi_k,
//     P_j = IC_j J_j,  Q_j = BC_j^T J_j = dIC_j J_j - J_j x* H_j,
// and for j an ancestor of k (j's body strictly above k's):
//   dtau_j/dq_k = -J_j . uq_k,  uq_k = IC_k alpha_k + BC_k psi_k - J_k x* F_k,
//   dtau_j/dv_k =  J_j . uv_k,  uv_k = BC_k J_k - IC_k chi_k.
// The mass matrix comes for free: M_jk = P_j . J_k (CRBA). Each pair (j, k) costs a few 6-vector
// dot products, O(n d) in all.
//
// ABA derivatives: a = M^-1 (tau - ...) gives da/dx = -M^-1 dtau/dx at (q, v, a), da/dtau = M^-1.
// The passes run first at a = 0, giving h = tau(q, v, 0) and M (CRBA from the same composites);
// M is factored as L^T D L with the sparsity of the tree (Featherstone, RBDA sec. 6.5), whose
// pivots are ABA's articulated inertias (the singularity test of aba.hpp; a free flyer's 6 pivots
// are taken from its last coordinate, not its first, which matters only at the threshold), a = M^-1 (tau - h
// - friction), and the a-dependent terms are updated (a linear correction, O(n)). M^-1 = L^-1 D^-1
// L^-T from the identity in O(n^2 d); the two products with M^-1 are dense (matrix-matrix products
// run several times faster per operation than the 2 nv sparse solves they replace, which measured
// slower on Talos). No O(n^2) ABA-like M^-1 recursion is needed: the factor is already there.
#include "pyoptc/derivatives.hpp"

#include <cmath>

#include "pyoptc/aba.hpp"  // (singular_pivot_ratio)
#include "pyoptc/errors.hpp"
#include "pyoptc/crba.hpp"
#include "pyoptc/derivatives_pass.hpp"
#include "pyoptc/friction.hpp"
#include "pyoptc/mimic.hpp"
#include "pyoptc/tree_factorization.hpp"

namespace pyoptc {

namespace {

// dI/dt = v x* I - I v x of a rigid body with inertia I moving with velocity v (same frame):
// m' = 0, h' = w x h + m v, Io' = [w]x Io - Io [w]x - [v]x [h]x - [h]x [v]x.
Inertia inertia_rate(const Inertia& I, const Motion& v) {
  Mat3 A;  // [w]x Io, and Io [w]x = -A^T (Io symmetric)
  for (int c = 0; c < 3; ++c) A.col(c) = v.w.cross(I.Io.col(c));
  // [v]x [h]x + [h]x [v]x = h v^T + v h^T - 2 (v . h) 1
  Mat3 Io = A + A.transpose() - I.h * v.v.transpose() - v.v * I.h.transpose();
  Io.diagonal().array() += 2.0 * v.v.dot(I.h);
  return {0.0, v.w.cross(I.h) + I.m * v.v, Io};
}

// d/dv of friction_torque (friction.hpp)
double friction_slope(const Model& model, int k, double vk) {
  if (!model.joint_friction) return 0.0;
  const double eps = model.coulomb_smoothing;
  double slope = model.damping[k];
  if (eps > 0) {
    const double t = std::tanh(vk / eps);
    slope += model.friction[k] * (1.0 - t * t) / eps;
  }
  return slope;
}

// Outward pass at (q, v, a): J_k = 0X_i^-1 S_k,  v_i = v_p + sum J_k v_k,
// a_i = a_p + sum J_k a_k + v_i x vJ (a_0 = (0, -g)),  h_i = I_i v_i,  dI_i,
// f_i = I_i a_i + v_i x* h_i - fext_i, all in the world frame (IC, dIC, H, F: the body's own).
void outward_pass(const Model& model, DerivativeData& d, const ConstVec& q, const ConstVec& v, const ConstVec& a,
                  const Force* fext, const Vec3& gravity) {
  const Motion a0(Vec3::Zero(), -gravity);  // gravity as a base acceleration
  set_joint_placements(model, q, d.axis_angle, d.Xup);
  for (int i = 0; i < model.n_bodies(); ++i) {
    const int p = model.parent[i], k0 = model.idx_v[i], nj = model.nv_joint[i];
    if (p < 0) d.X0[i] = d.Xup[i];
    else compose(d.Xup[i], d.X0[p], d.X0[i]);
    Motion vJ, aJ;
    for (int k = k0; k < k0 + nj; ++k) {
      d.J[k] = d.X0[i].apply_inverse(model.S[k]);
      vJ += d.J[k] * v[k];
      aJ += d.J[k] * a[k];
    }
    d.v[i] = (p < 0 ? Motion::Zero() : d.v[p]) + vJ;
    d.a[i] = (p < 0 ? a0 : d.a[p]) + aJ + cross(d.v[i], vJ);
    const Inertia& I = d.I[i] = d.IC[i] = transform_to_parent(d.X0[i], model.I[i]);
    d.dIC[i] = inertia_rate(I, d.v[i]);
    d.H[i] = I * d.v[i];
    d.F[i] = I * d.a[i] + cross(d.v[i], d.H[i]);
    if (fext) d.F[i] -= d.X0[i].apply_transpose(fext[i]);
  }
}

// Inward pass: IC, dIC, H, F become sums over each subtree (children have larger indices).
void composites(const Model& model, DerivativeData& d) {
  for (int i = model.n_bodies() - 1; i > 0; --i) {
    const int p = model.parent[i];
    if (p < 0) continue;
    d.IC[p] += d.IC[i];
    d.dIC[p] += d.dIC[i];
    d.H[p] += d.H[i];
    d.F[p] += d.F[i];
  }
}

// The per-dof vectors of the file comment (psi, alpha, chi, P, Q, uq, uv), from the composites.
void dof_terms(const Model& model, DerivativeData& d, const Vec3& gravity) {
  const Motion a0(Vec3::Zero(), -gravity);
  for (int i = 0; i < model.n_bodies(); ++i) {
    const int p = model.parent[i], k0 = model.idx_v[i], nj = model.nv_joint[i];
    const Motion vp = p < 0 ? Motion::Zero() : d.v[p];
    const Motion ap = p < 0 ? a0 : d.a[p];
    const Inertia &IC = d.IC[i], &dIC = d.dIC[i];
    const Force& H = d.H[i];
    const auto B = [&](const Motion& u) { return cross(u, H) + dIC * u; };  // BC u = u x* H + dIC u
    for (int k = k0; k < k0 + nj; ++k) {
      const Motion& Jk = d.J[k];
      d.psi[k] = cross(Jk, vp);
      d.alpha[k] = cross(Jk, ap) - cross(d.psi[k], vp);
      d.chi[k] = cross(Jk, vp + d.v[i]);
      d.P[k] = IC * Jk;
      d.Q[k] = dIC * Jk - cross(Jk, H);
      d.uq[k] = IC * d.alpha[k] + B(d.psi[k]) - cross(Jk, d.F[i]);
      d.uv[k] = B(Jk) - IC * d.chi[k];
    }
  }
}

// The lower triangle of M (CRBA): M_jk = J_k . IC_j J_j for k on the path of j to the root,
// plus the armature (d.rigid: the diagonal); d.P = IC J on the way.
void mass_matrix(const Model& model, DerivativeData& d) {
  for (int i = 0; i < model.n_bodies(); ++i)
    for (int j = model.idx_v[i]; j < model.idx_v[i] + model.nv_joint[i]; ++j) {
      const Force& Pj = d.P[j] = d.IC[i] * d.J[j];
      for (int k = j; k >= 0; k = d.dof_parent[k]) d.M(j, k) = dot(d.J[k], Pj);
      d.rigid[j] = d.M(j, j) += model.armature[j];
    }
}

// With accelerations qdd: a_i += A_i = A_p + sum J_k qdd_k and f_i += I_i A_i (composites too).
void add_accelerations(const Model& model, DerivativeData& d, const ConstVec& qdd) {
  for (int i = 0; i < model.n_bodies(); ++i) {
    const int p = model.parent[i];
    Motion& A = d.A[i] = p < 0 ? Motion::Zero() : d.A[p];
    for (int k = model.idx_v[i]; k < model.idx_v[i] + model.nv_joint[i]; ++k) A += d.J[k] * qdd[k];
    d.a[i] += A;
    d.G[i] = d.I[i] * A;
  }
  for (int i = model.n_bodies() - 1; i >= 0; --i) {
    const int p = model.parent[i];
    if (p >= 0) d.G[p] += d.G[i];
    d.F[i] += d.G[i];
  }
}
}  // namespace

namespace {

// The pairs (j, k) of the file comment: dq(j, k) = dtau_j/dq_k, dv(j, k) = dtau_j/dv_k (zero
// across branches).
void derivative_pairs(const Model& model, const DerivativeData& d, OutMat dq, OutMat dv) {
  set_zero(dq);
  set_zero(dv);
  for (int i = 0; i < model.n_bodies(); ++i) {
    const int j0 = model.idx_v[i], nj = model.nv_joint[i];
    for (int j = j0; j < j0 + nj; ++j) {
      const Force &Pj = d.P[j], &Qj = d.Q[j];
      // k in the same body, or in an ancestor: j is in the subtree of k
      const auto below = [&](int k) {
        dq(j, k) = -(dot(d.alpha[k], Pj) + dot(d.psi[k], Qj));
        dv(j, k) = dot(d.J[k], Qj) - dot(d.chi[k], Pj);
      };
      for (int k = j0; k < j0 + nj; ++k) below(k);
      for (int b = model.parent[i]; b >= 0; b = model.parent[b])
        for (int k = model.idx_v[b]; k < model.idx_v[b] + model.nv_joint[b]; ++k) {
          below(k);
          // k above j: dtau_k/dq_j = -J_k . uq_j,  dtau_k/dv_j = J_k . uv_j
          dq(k, j) = -dot(d.J[k], d.uq[j]);
          dv(k, j) = dot(d.J[k], d.uv[j]);
        }
    }
  }
}

}  // namespace

void rnea_derivatives(const Model& model, Data& data, const ConstVec& q, const ConstVec& v, const ConstVec& a,
                      OutMat dtau_dq, OutMat dtau_dv, const Force* fext) {
  assert(fits(model, data, {{q.size(), model.nq}, {v.size(), model.nv}, {a.size(), model.nv},
                            {dtau_dq.rows(), model.nv}, {dtau_dq.cols(), model.nv},
                            {dtau_dv.rows(), model.nv}, {dtau_dv.cols(), model.nv}}));
  if (model.tree) {  // mimic joints: G^T (dtau_tree / dx_tree) G (mimic.hpp)
    expand_configuration(model, q, data.q_tree), expand_velocity(model, v, data.v_tree), expand_velocity(model, a, data.a_tree);
    Lent<DerivativeData> d(*model.tree);
    rnea_derivatives(*model.tree, data, data.q_tree, data.v_tree, data.a_tree, d->dtau_dq, d->dtau_dv, fext);
    reduce_matrix(model, d->dtau_dq, dtau_dq);
    reduce_matrix(model, d->dtau_dv, dtau_dv);
    return;
  }
  Lent<DerivativeData> d(model);  // (the derivatives' own workspace)
  rnea_derivatives(model, *d, q, v, a, dtau_dq, dtau_dv, fext);
}

void rnea_derivatives(const Model& model, DerivativeData& d, const ConstVec& q, const ConstVec& v, const ConstVec& a,
                      OutMat dtau_dq, OutMat dtau_dv, const Force* fext, bool gravity) {
  const Vec3 g = gravity ? model.gravity : Vec3::Zero();
  outward_pass(model, d, q, v, a, fext, g);
  composites(model, d);
  dof_terms(model, d, g);
  derivative_pairs(model, d, dtau_dq, dtau_dv);
  for (int k = 0; k < model.nv; ++k) dtau_dv(k, k) += friction_slope(model, k, v[k]);
}

void aba_derivatives(const Model& model, Data& data, const ConstVec& q, const ConstVec& v, const ConstVec& tau,
                     OutMat da_dq, OutMat da_dv, OutMat da_dtau, const Force* fext) {
  assert(fits(model, data, {{q.size(), model.nq}, {v.size(), model.nv}, {tau.size(), model.nv},
                            {da_dq.rows(), model.nv}, {da_dq.cols(), model.nv}, {da_dv.rows(), model.nv},
                            {da_dv.cols(), model.nv}, {da_dtau.rows(), model.nv}, {da_dtau.cols(), model.nv}}));
  const int n = model.nv;
  if (model.tree) {  // mimic joints: da/dx = -M^-1 dtau/dx at a = aba(q, v, tau), M dense (mimic.hpp)
    Eigen::VectorXd a(n);
    aba(model, data, q, v, tau, a, fext);  // (leaves M's factor in data.M_mimic)
    rnea_derivatives(model, data, q, v, a, da_dq, da_dv, fext);
    Eigen::MatrixXd x = -da_dq;
    solve_mass_matrix(data.M_mimic, x);
    da_dq = x;
    x = -da_dv;
    solve_mass_matrix(data.M_mimic, x);
    da_dv = x;
    x.setIdentity(n, n);
    solve_mass_matrix(data.M_mimic, x);
    da_dtau = x;
    return;
  }
  Lent<DerivativeData> d(model);
  // At a = 0: h = tau(q, v, 0) = J_k . F_k, and M; then a = M^-1 (tau - h - friction(v)).
  outward_pass(model, *d, q, v, data.zero, fext, model.gravity);
  composites(model, *d);
  mass_matrix(model, *d);
  factor_ltdl(model, d->dof_parent, d->dof_body, d->rigid, d->M);
  auto& a = d->qdd;
  for (int k = 0; k < n; ++k)
    a[k] = tau[k] - dot(d->J[k], d->F[d->dof_body[k]]) - friction_torque(model, k, v[k]);
  solve_ltdl(d->dof_parent, d->M, Eigen::Map<Eigen::MatrixXd>(a.data(), 1, n));
  // The derivatives at (q, v, a), then da/dx = -M^-1 dtau/dx.
  add_accelerations(model, *d, a);
  dof_terms(model, *d, model.gravity);
  derivative_pairs(model, *d, d->dtau_dq, d->dtau_dv);
  for (int k = 0; k < n; ++k) d->dtau_dv(k, k) += friction_slope(model, k, v[k]);
  inverse_ltdl(model, d->dof_parent, d->dof_body, d->M, da_dtau);
  // The products formed in the workspace, then copied: Eigen's product loops start their vector part
  // at the first aligned entry of their destination (those of nv <= 6 are such loops), so written
  // into the caller's arrays their rounding would depend on the arrays' addresses (data.hpp).
  d->product.noalias() = -da_dtau * d->dtau_dq;
  da_dq = d->product;
  d->product.noalias() = -da_dtau * d->dtau_dv;
  da_dv = d->product;
}

}  // namespace pyoptc
