#pragma once
// The Coriolis matrix C(q, v) of M(q) a + C(q, v) v + g(q) = tau, Christoffel-consistent
// (C_ij = sum_k Gamma_ijk v_k, Gamma_ijk = 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i)), and the
// configuration-space coefficient matrices built from it (Craig 3rd ed. sec. 6.8).
#include <vector>

#include "pyoptc/data.hpp"
#include "pyoptc/joint.hpp"
#include "pyoptc/outputs.hpp"

namespace pyoptc {

// Workspace of the Coriolis recursions (one per thread, like Data), all in world coordinates.
struct CoriolisData {
  explicit CoriolisData(const Model& model) { resize(model); }

  std::vector<Motion> s, sdot;  // per dof: column of the world Jacobian J_k and of dJ_k/dt = v_i x J_k
  std::vector<Motion> v;        // per body: spatial velocity (at the world origin)
  std::vector<Motion> adot;     // per body: spatial acceleration at a = 0, dJ/dt v (operational_space)
  std::vector<Inertia> IC;      // per body: composite inertia of the subtree
  std::vector<Mat3> PC;         // per body: composite angular block of the body Coriolis matrix B
  std::vector<Vec3> pC;         // per body: composite linear momentum
  std::vector<Inertia> I0;      // per body: inertia (world)
  Eigen::MatrixXd C;            // nv x nv scratch (coriolis_coefficients)
  Eigen::VectorXd e;            // nv scratch: a unit velocity
  Eigen::MatrixXd C_tree;       // nv_tree x nv_tree: the tree's C of a model with mimic joints (mimic.hpp)

  // Per body and dof of the tree the recursion runs on (a model with mimic joints: its tree's), C and e
  // of the model's own size.
  void resize(const Model& model) {
    const Model& tree = model.kinematic_tree();
    const auto nb = static_cast<size_t>(tree.n_bodies()), nv = static_cast<size_t>(tree.nv);
    s.resize(nv); sdot.resize(nv);
    v.resize(nb); adot.resize(nb); IC.resize(nb); PC.resize(nb); pC.resize(nb); I0.resize(nb);
    if (C.rows() != model.nv) C.resize(model.nv, model.nv), e.setZero(model.nv);
    if (model.tree) C_tree.resize(tree.nv, tree.nv);
  }
};

// C(q, v) (nv x nv): C v + g = nonlinear_effects (friction excluded: it is its own term), and
// dM/dt - 2 C skew-symmetric. Leaves data.X0 (world -> body) and cd.adot = dJ/dt v filled.
void coriolis_matrix(const Model& model, Data& data, CoriolisData& cd, const ConstVec& q, const ConstVec& v,
                     OutMat C);

// Coriolis coefficients B(q) (nv x nv(nv-1)/2) on the velocity products
// [v0 v1, v0 v2, ..., v0 v(n-1), v1 v2, ...] (row-major upper triangle) and centrifugal
// coefficients Cc(q) (nv x nv) on [v0^2, ..., v(n-1)^2]:  B [vv] + Cc [v^2] = C(q, v) v.
void coriolis_coefficients(const Model& model, Data& data, CoriolisData& cd, const ConstVec& q,
                           OutMat B, OutMat Cc);

// Column of B multiplying v_j v_k (j < k).
inline int velocity_pair_index(int n, int j, int k) { return j * (2 * n - j - 1) / 2 + (k - j - 1); }

}  // namespace pyoptc
