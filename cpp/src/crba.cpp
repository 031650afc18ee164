#include "pyoptc/crba.hpp"

#include "pyoptc/kinematics.hpp"

namespace pyoptc {

void crba(const Model& model, Data& data, const ConstVec& q, Eigen::Ref<Eigen::MatrixXd> M) {
  const int nb = model.n_bodies();
  M.setZero();  // entries of bodies on different branches stay zero
  for (int i = 0; i < nb; ++i) data.Xup[i] = joint_placement(model, i, q);
  // Composite inertias, inward: IC_p += Xup^T IC_i Xup
  for (int i = 0; i < nb; ++i) data.IC[i] = model.I[i];
  for (int i = nb - 1; i >= 0; --i) {
    const int p = model.parent[i];
    if (p >= 0) data.IC[p] += transform_to_parent(data.Xup[i], data.IC[i]);
  }
  // M_ij = S_j^T X_j..i^T IC_i S_i for every ancestor j of i
  for (int i = 0; i < nb; ++i) {
    for (int k = model.idx_v[i]; k < model.idx_v[i] + model.nv_joint[i]; ++k) {
      Force F = data.IC[i] * model.S[k];
      for (int j = i;;) {
        for (int l = model.idx_v[j]; l < model.idx_v[j] + model.nv_joint[j]; ++l)
          M(l, k) = M(k, l) = dot(model.S[l], F);
        const int p = model.parent[j];
        if (p < 0) break;
        F = data.Xup[j].apply_transpose(F);
        j = p;
      }
    }
  }
}

}  // namespace pyoptc
