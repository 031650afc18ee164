// Center-of-mass Jacobian and centroidal momentum (centroidal.hpp). All three momenta are sums over
// the bodies, moved to the world origin and then to the center of mass c:
//   a force (n_O, f) at the world origin has the moment n_G = n_O - c x f about c.
// Momentum: sum_i X0_i^T (I_i v_i); its rate: sum_i X0_i^T (I_i a_i + v_i x* I_i v_i), the net
// force on the bodies (Newton-Euler without gravity; d/dt (c x p) = c x dp/dt since dc/dt is parallel
// to p); the matrix column by column, one CRBA-like inward pass: the unit velocity e_k of a dof of
// body i moves i's whole subtree rigidly, with momentum IC_i S_k. The CasADi twin is
// pyoptc/symbolic/centroidal.py.
#include "pyoptc/centroidal.hpp"

#include "pyoptc/mimic.hpp"

namespace pyoptc {
namespace {

// [f; n_O - c x f]: a force at the world origin as [linear; angular] about the point c.
Vec6 about(const Force& f0, const Vec3& c) {
  Vec6 out;
  out << f0.f, f0.n - c.cross(f0.f);
  return out;
}

}  // namespace

void com_jacobian(const Model& model, Data& data, Eigen::Ref<Eigen::Matrix<double, 3, Eigen::Dynamic>> J) {
  assert(fits(model, data, {{J.cols(), model.nv}}));
  if (model.tree) {  // J = J_tree G
    com_jacobian(*model.tree, data, data.J_tree.topRows<3>());
    reduce_columns(model, data.J_tree.topRows<3>(), J);
    return;
  }
  J.setZero();
  const double mass = model.total_mass();
  if (!(mass > 0.0)) return;
  // per subtree: mass m and first moment h = m c (world), inward; column k of a dof of body i:
  //   (m_i v_O + w x h_i) / mass,  (w, v_O) = S_k in world coordinates at the world origin
  std::vector<double> m(model.n_bodies());
  std::vector<Vec3> h(model.n_bodies());
  for (int i = 0; i < model.n_bodies(); ++i)
    m[i] = model.I[i].m, h[i] = data.X0[i].E.transpose() * model.I[i].h + model.I[i].m * data.X0[i].r;
  for (int i = model.n_bodies() - 1; i >= 0; --i) {
    for (int k = model.idx_v[i]; k < model.idx_v[i] + model.nv_joint[i]; ++k) {
      const Motion s = data.X0[i].apply_inverse(model.S[k]);
      J.col(k) = (m[i] * s.v + s.w.cross(h[i])) / mass;
    }
    const int p = model.parent[i];
    if (p >= 0) m[p] += m[i], h[p] += h[i];
  }
}

void centroidal_momentum_matrix(const Model& model, Data& data, Eigen::Ref<Eigen::Matrix<double, 6, Eigen::Dynamic>> A) {
  assert(fits(model, data, {{A.cols(), model.nv}}));
  if (model.tree) {  // A = A_tree G
    centroidal_momentum_matrix(*model.tree, data, data.J_tree);
    reduce_columns(model, data.J_tree, A);
    return;
  }
  const Vec3 c = center_of_mass(model, data);
  for (int i = 0; i < model.n_bodies(); ++i) data.IC[i] = model.I[i];
  for (int i = model.n_bodies() - 1; i >= 0; --i) {
    // column k = IC_i S_k, moved to the world origin, then about c
    for (int k = model.idx_v[i]; k < model.idx_v[i] + model.nv_joint[i]; ++k)
      A.col(k) = about(data.X0[i].apply_transpose(data.IC[i] * model.S[k]), c);
    const int p = model.parent[i];
    if (p >= 0) add_to_parent(data.Xup[i], data.IC[i], data.IC[p]);
  }
}

Vec6 centroidal_momentum(const Model& model, const Data& data) {
  assert(data.fits(model));
  Force h0;  // at the world origin
  for (int i = 0; i < model.n_bodies(); ++i) h0 += data.X0[i].apply_transpose(model.I[i] * data.v[i]);
  return about(h0, center_of_mass(model, data));
}

Vec6 centroidal_momentum_rate(const Model& model, const Data& data) {
  assert(data.fits(model));
  Force f0;  // at the world origin: sum of I a + v x* I v
  for (int i = 0; i < model.n_bodies(); ++i) {
    const Inertia& I = model.I[i];
    const Motion& v = data.v[i];
    f0 += data.X0[i].apply_transpose(I * data.a[i] + cross(v, I * v));
  }
  return about(f0, center_of_mass(model, data));
}

}  // namespace pyoptc
