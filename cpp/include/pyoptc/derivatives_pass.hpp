#pragma once
// The workspace of the derivative passes of derivatives.cpp (world-frame quantities per body and per dof, named
// as in that file's comment), and rnea_derivatives into it, for algorithms that differentiate more than the joint
// torques: the motion of a frame under a perturbation of q or v is read from J_k, psi_k, alpha_k, chi_k
// (contact_derivatives.cpp). Internal to the C++ core: no binding, no new algorithm here.
#include <vector>

#include "pyoptc/data.hpp"
#include "pyoptc/outputs.hpp"
#include "pyoptc/tree_factorization.hpp"

namespace pyoptc {

struct DerivativeData {
  std::vector<Transform> Xup;         // parent -> body
  Eigen::Matrix<double, Eigen::Dynamic, 3> axis_angle;  // set_joint_placements' scratch
  std::vector<Transform> X0;          // world -> body
  std::vector<Motion> v, a;           // body velocity, acceleration (world; a_0 = (0, -g))
  std::vector<Inertia> I, IC, dIC;    // body inertia, composite inertia and its rate (world)
  std::vector<Force> H, F;            // composite momentum and force (world)
  std::vector<Motion> A;              // per body: sum J_k qdd_k over its path (aba_derivatives)
  std::vector<Force> G;               // per body: composite of I A (aba_derivatives)
  std::vector<Motion> J, psi, alpha, chi;  // per dof
  std::vector<Force> P, Q, uq, uv;         // per dof
  std::vector<int> dof_parent;        // per dof: the previous dof on the path to the root, -1 at it
  std::vector<int> dof_body;          // per dof: its body
  Eigen::MatrixXd M;                  // mass matrix (lower triangle), then its L^T D L factor
  Eigen::VectorXd rigid;              // M's diagonal before factoring
  Eigen::MatrixXd dtau_dq, dtau_dv;   // (aba_derivatives)
  Eigen::MatrixXd product;            // (aba_derivatives: M^-1 dtau/dx, before it is copied out)
  Eigen::VectorXd qdd;

  explicit DerivativeData(const Model& model) { resize(model); }
  void resize(const Model& model) {
    const auto nb = static_cast<size_t>(model.n_bodies()), nv = static_cast<size_t>(model.nv);
    Xup.resize(nb), axis_angle.resize(nb, 3), X0.resize(nb), v.resize(nb), a.resize(nb), I.resize(nb), IC.resize(nb), dIC.resize(nb), H.resize(nb);
    F.resize(nb), A.resize(nb), G.resize(nb);
    J.resize(nv), psi.resize(nv), alpha.resize(nv), chi.resize(nv);
    P.resize(nv), Q.resize(nv), uq.resize(nv), uv.resize(nv);
    dof_tree(model, dof_parent, dof_body);
    if (M.rows() != model.nv)
      M.resize(model.nv, model.nv), dtau_dq.resize(model.nv, model.nv), dtau_dv.resize(model.nv, model.nv),
          product.resize(model.nv, model.nv), qdd.resize(model.nv), rigid.resize(model.nv);
  }
};

// rnea_derivatives (derivatives.hpp) of a model without mimic joints, leaving its passes in d: X0, J, v, a at
// (q, v, a), and psi, alpha, chi of every dof. gravity = false: of rnea without gravity (M a + C v - J^T fext: at
// v = 0 the derivative of M a - J^T fext alone, contact_response_derivative).
void rnea_derivatives(const Model& model, DerivativeData& d, const ConstVec& q, const ConstVec& v, const ConstVec& a,
                      OutMat dtau_dq, OutMat dtau_dv, const Force* fext, bool gravity = true);

}  // namespace pyoptc
