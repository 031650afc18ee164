#include "pyoptc/aba.hpp"

#include <Eigen/LU>

#include "pyoptc/errors.hpp"

namespace pyoptc {

void aba(const Model& model, Data& data, const ConstVec& q, const ConstVec& v, const ConstVec& tau,
         OutVec a, const Force* fext) {
  const int nb = model.n_bodies();
  // Pass 1, outward: velocities, velocity-product accelerations c, bias forces.
  for (int i = 0; i < nb; ++i) {
    const int p = model.parent[i];
    data.Xup[i] = joint_placement(model, i, q);
    const Motion vJ = joint_velocity(model, i, v);
    data.v[i] = p < 0 ? vJ : data.Xup[i].apply(data.v[p]) + vJ;
    data.c[i] = cross(data.v[i], vJ);
    const Inertia& I = model.I[i];
    data.IA[i] = ArticulatedInertia(I);
    data.pA[i] = cross(data.v[i], I * data.v[i]);  // pA = v x* I v - fext
    if (fext) data.pA[i] -= fext[i];
  }
  // Pass 2, inward: articulated inertias IA and bias forces pA.
  for (int i = nb - 1; i >= 0; --i) {
    const int k0 = model.idx_v[i], nj = model.nv_joint[i];
    // U = IA S,  D = S^T U,  u = tau - S^T pA
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6> D(nj, nj);
    for (int k = 0; k < nj; ++k) {
      data.U[k0 + k] = data.IA[i] * model.S[k0 + k];
      data.u[k0 + k] = tau[k0 + k] - dot(model.S[k0 + k], data.pA[i]);
      for (int l = 0; l < nj; ++l) D(l, k) = dot(model.S[k0 + l], data.U[k0 + k]);
    }
    if (!(D.diagonal().minCoeff() > 0.0))
      throw InvalidArgument("singular mass matrix: joint '" + model.joint_name[i] +
                            "' moves no inertia (its subtree is massless)");
    Mat6& Dinv = data.Dinv[i];
    if (nj == 1) Dinv(0, 0) = 1.0 / D(0, 0);
    else Dinv.topLeftCorner(nj, nj) = D.inverse();
    const int p = model.parent[i];
    if (p < 0) continue;
    // Ia = IA - U D^-1 U^T,  pa = pA + Ia c + U D^-1 u
    ArticulatedInertia Ia = data.IA[i];
    Force pa = data.pA[i];
    for (int k = 0; k < nj; ++k)
      for (int l = 0; l < nj; ++l) {
        Ia.subtract_outer(data.U[k0 + k], data.U[k0 + l], Dinv(k, l));
        pa += data.U[k0 + k] * (Dinv(k, l) * data.u[k0 + l]);
      }
    pa += Ia * data.c[i];
    data.IA[p] += transform_to_parent(data.Xup[i], Ia);
    data.pA[p] += data.Xup[i].apply_transpose(pa);
  }
  // Pass 3, outward: accelerations.
  const Motion a0(Vec3::Zero(), -model.gravity);
  for (int i = 0; i < nb; ++i) {
    const int p = model.parent[i], k0 = model.idx_v[i], nj = model.nv_joint[i];
    // a' = Xup a_p + c,  qdd = D^-1 (u - U^T a'),  a_i = a' + S qdd
    const Motion ap = data.Xup[i].apply(p < 0 ? a0 : data.a[p]) + data.c[i];
    Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1> rhs(nj);
    for (int k = 0; k < nj; ++k) rhs[k] = data.u[k0 + k] - dot(ap, data.U[k0 + k]);
    a.segment(k0, nj) = data.Dinv[i].topLeftCorner(nj, nj) * rhs;
    data.a[i] = ap;
    for (int k = 0; k < nj; ++k) data.a[i] += model.S[k0 + k] * a[k0 + k];
  }
}

}  // namespace pyoptc
