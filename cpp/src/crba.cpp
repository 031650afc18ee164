// Composite-rigid-body algorithm (Featherstone 2008, sec. 6.2). One inward pass: body i's
// composite inertia IC_i is complete when i is reached (children have larger indices); the force
// columns F = IC S of every dof in i's subtree (a contiguous range) are then projected on S_i and
// carried to the parent frame.
//
// Everything is in body coordinates, so a root body's own placement is never used (M does not
// depend on a root joint's position, a floating base's pose included), and a joint whose S is a
// unit vector, or its negative (a revolute or prismatic joint along a coordinate axis, a
// free-flyer's six columns), projects a column by reading one of its entries. A revolute joint
// about a coordinate axis with no tree rotation (most joints of many humanoids) carries its
// columns with a plane rotation. F is stored by rows, each one array across the dofs, so that a
// subtree's carry and projection are vector loops over its columns. (The CasADi twin needs neither
// shortcut: its products with the numbers 0 and 1 are skipped as the graph is built,
// symbolic/algebra.py.)
#include "pyoptc/crba.hpp"

#include "pyoptc/mimic.hpp"

namespace pyoptc {
namespace {

// The carry of a body whose Xup = (E, r) is a rotation by the angle theta about coordinate axis +e_k
// (Model::rotation_axis), r = Xtree.r: E^T then mixes only the two other coordinates,
// E^T x = (.., c x1 - s x2, s x1 + c x2, ..), c = cos theta, s = sin theta (E(k1, k1) = c and
// E(k1, k2) = s, joint.hpp). Same results as the general carry below in 4 products instead of 9 per
// vector, and E^T Io E on the 2x2 block by double angles; Xup itself is never formed. (Written on
// scalars: a vector built by single-entry stores and read back whole stalls the load.)
template <int k>
void carry_about_axis(double c, double s, const Vec3& r, const Inertia& I, Inertia& I_parent, double* const F[6],
                      int ns) {
  constexpr int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
  Vec3 h;
  h[k] = I.h[k], h[k1] = c * I.h[k1] - s * I.h[k2], h[k2] = s * I.h[k1] + c * I.h[k2];
  // [[a b] [b d]] -> rotated by the angle 2 theta about its mean (a + d) / 2
  const double a = I.Io(k1, k1), d = I.Io(k2, k2), b = I.Io(k1, k2), mean = 0.5 * (a + d), half = 0.5 * (a - d);
  const double c2 = c * c - s * s, s2 = 2.0 * c * s, u = I.Io(k1, k), w = I.Io(k2, k);
  Mat3 Io;
  Io(k, k) = I.Io(k, k);
  Io(k1, k1) = mean + half * c2 - b * s2;
  Io(k2, k2) = mean - half * c2 + b * s2;
  Io(k1, k2) = Io(k2, k1) = half * s2 + b * c2;
  Io(k1, k) = Io(k, k1) = c * u - s * w;
  Io(k2, k) = Io(k, k2) = s * u + c * w;
  add_shifted(I.m, h, Io, r, I_parent);
  // f' = E^T f, n' = E^T n + r x f'
  const double rx = r.x(), ry = r.y(), rz = r.z();
#pragma GCC ivdep
  for (int j = 0; j < ns; ++j) {
    double g[6];  // (E^T n, E^T f)
    g[k] = F[k][j], g[k1] = c * F[k1][j] - s * F[k2][j], g[k2] = s * F[k1][j] + c * F[k2][j];
    g[3 + k] = F[3 + k][j];
    g[3 + k1] = c * F[3 + k1][j] - s * F[3 + k2][j], g[3 + k2] = s * F[3 + k1][j] + c * F[3 + k2][j];
    F[0][j] = g[0] + ry * g[5] - rz * g[4];
    F[1][j] = g[1] + rz * g[3] - rx * g[5];
    F[2][j] = g[2] + rx * g[4] - ry * g[3];
    F[3][j] = g[3], F[4][j] = g[4], F[5][j] = g[5];
  }
}

}  // namespace

void crba(const Model& model, Data& data, const ConstVec& q, OutMat M) {
  assert(fits(model, data, {{q.size(), model.nq}, {M.rows(), model.nv}, {M.cols(), model.nv}}));
  if (model.tree) {  // mimic joints: M = G^T M_tree G
    expand_configuration(model, q, data.q_tree);
    crba(*model.tree, data, data.q_tree, data.M_tree);
    reduce_matrix(model, data.M_tree, M);
    return;
  }
  const int nb = model.n_bodies();
  set_zero(M);  // entries of bodies on different branches stay zero
  auto& angle = data.axis_angle;  // the angles of the joints about +-e_k, then their cos and sin
  set_joint_placements(model, q, angle, data.Xup, /*skip_axis_rotations=*/true);
  for (int i = 0; i < nb; ++i) data.IC[i] = model.I[i];
  auto& F = data.F;
  const long nv = model.nv;
  for (int i = nb - 1; i >= 0; --i) {
    const int k0 = model.idx_v[i], nj = model.nv_joint[i], ns = model.subtree_nv[i];
    // F_k = IC_i S_k for the dofs of joint i
    for (int k = k0; k < k0 + nj; ++k) {
      const auto [e, sign] = model.S_unit[k];
      if (e >= 0) {
        data.IC[i].column(e, sign, &F(0, k), nv);
      } else {
        const Force f = data.IC[i] * model.S[k];
        F.col(k).head<3>() = f.n;
        F.col(k).tail<3>() = f.f;
      }
    }
    double* const rows[6] = {&F(0, k0), &F(1, k0), &F(2, k0), &F(3, k0), &F(4, k0), &F(5, k0)};
    // M_kj = S_k^T F_j for j in the subtree of i
    for (int k = k0; k < k0 + nj; ++k) {
      const auto [e, sign] = model.S_unit[k];
      double* Mk = &M(k0, k);  // column k from row k0 (contiguous)
      if (e >= 0) {
        const double* Fe = rows[e];
#pragma GCC ivdep
        for (int j = 0; j < ns; ++j) Mk[j] = sign * Fe[j];
      } else {
        const double s[6] = {model.S[k].w[0], model.S[k].w[1], model.S[k].w[2],
                             model.S[k].v[0], model.S[k].v[1], model.S[k].v[2]};
#pragma GCC ivdep
        for (int j = 0; j < ns; ++j)
          Mk[j] = s[0] * rows[0][j] + s[1] * rows[1][j] + s[2] * rows[2][j] + s[3] * rows[3][j] +
                  s[4] * rows[4][j] + s[5] * rows[5][j];
      }
      for (int j = 1; j < ns; ++j) M(k, k0 + j) = Mk[j];  // and row k, by symmetry
    }
    const int p = model.parent[i];
    if (p < 0) continue;
    // IC_p += Xup^T IC_i Xup;  F <- Xup^T F  (to the parent frame: f' = E^T f, n' = E^T n + r x f')
    const double c = angle(i, 1), s = angle(i, 2);
    const Vec3& r = model.Xtree[i].r;
    switch (model.rotation_axis[i]) {
      case 0: carry_about_axis<0>(c, s, r, data.IC[i], data.IC[p], rows, ns); continue;
      case 1: carry_about_axis<1>(c, s, r, data.IC[i], data.IC[p], rows, ns); continue;
      case 2: carry_about_axis<2>(c, s, r, data.IC[i], data.IC[p], rows, ns); continue;
    }
    const Transform& X = data.Xup[i];
    add_to_parent(X, data.IC[i], data.IC[p]);
    const Mat3& E = X.E;
    const double rx = X.r.x(), ry = X.r.y(), rz = X.r.z();
#pragma GCC ivdep
    for (int j = 0; j < ns; ++j) {
      const double n0 = rows[0][j], n1 = rows[1][j], n2 = rows[2][j];
      const double f0 = rows[3][j], f1 = rows[4][j], f2 = rows[5][j];
      // f' = E^T f, n' = E^T n + r x f' (X.apply_transpose on scalars: through Force it does not vectorize)
      const double g0 = E(0, 0) * f0 + E(1, 0) * f1 + E(2, 0) * f2;
      const double g1 = E(0, 1) * f0 + E(1, 1) * f1 + E(2, 1) * f2;
      const double g2 = E(0, 2) * f0 + E(1, 2) * f1 + E(2, 2) * f2;
      rows[0][j] = E(0, 0) * n0 + E(1, 0) * n1 + E(2, 0) * n2 + ry * g2 - rz * g1;
      rows[1][j] = E(0, 1) * n0 + E(1, 1) * n1 + E(2, 1) * n2 + rz * g0 - rx * g2;
      rows[2][j] = E(0, 2) * n0 + E(1, 2) * n1 + E(2, 2) * n2 + rx * g1 - ry * g0;
      rows[3][j] = g0, rows[4][j] = g1, rows[5][j] = g2;
    }
  }
  M.diagonal() += model.armature;  // rotor inertia
}

}  // namespace pyoptc
