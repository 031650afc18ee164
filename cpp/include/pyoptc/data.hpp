#pragma once
// Per-call workspace of the algorithms; one per thread. Sized for a model on first use,
// so repeated calls on a model allocate nothing.
#include <vector>

#include "pyoptc/model.hpp"

namespace pyoptc {

struct Data {
  Data() = default;
  explicit Data(const Model& model) { resize(model); }

  std::vector<Transform> Xup;   // parent body -> body i
  std::vector<Transform> X0;    // world -> body i
  std::vector<Motion> v, a, c;  // body velocity, acceleration, velocity-product acceleration
  std::vector<Vec3> w;          // body angular velocity (rnea / aba carry only this)
  std::vector<Force> f, pA;     // body force, articulated bias force
  std::vector<Inertia> IC;      // composite inertia
  std::vector<ArticulatedInertia> IA;
  std::vector<Force> U;         // per dof: IA S
  std::vector<Mat6> Dinv;       // per body: (S^T IA S)^-1 (top-left nv_joint block)
  Eigen::VectorXd u;            // per dof: tau - S^T pA
  Eigen::Matrix<double, 6, Eigen::Dynamic> F;  // crba: columns IC S as forces [n; f], per dof
  std::vector<Force> fext;      // per body external force, body frame
  Eigen::VectorXd zero;         // nv zeros (v = 0 or a = 0 arguments)

  void resize(const Model& model) {
    const auto nb = static_cast<size_t>(model.n_bodies());
    const auto nv = static_cast<size_t>(model.nv);
    Xup.resize(nb); X0.resize(nb); v.resize(nb); w.resize(nb); a.resize(nb); c.resize(nb);
    f.resize(nb); pA.resize(nb); IC.resize(nb); IA.resize(nb); Dinv.resize(nb); fext.resize(nb);
    U.resize(nv);
    if (u.size() != model.nv) u.resize(model.nv), F.resize(6, model.nv), zero.setZero(model.nv);
  }
};

}  // namespace pyoptc
