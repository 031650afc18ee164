#pragma once
// The joint-space mass matrix factored with the sparsity of the kinematic tree (Featherstone, RBDA sec. 6.5,
// the LTDL factorization): M = L^T D L, L unit lower triangular with L_kj != 0 only for j on dof k's path to
// the root, so the factor costs O(nv d^2) and a solve O(nv d) for a tree of depth d. Used by aba_derivatives
// (M^-1) and the contact algorithms (M^-1 J^T, the Delassus operator). Factor and solves only: M comes from
// CRBA or the derivatives' own pass.
#include <vector>

#include "pyoptc/joint.hpp"
#include "pyoptc/outputs.hpp"

namespace pyoptc {

// Per dof k: parent[k], the previous dof on its path to the root (-1 at a root; a joint's dofs form a chain,
// its first hanging from the parent joint's last), and body[k], the body it moves.
void dof_tree(const Model& model, std::vector<int>& parent, std::vector<int>& body);

// M = L^T D L in place (lower triangle read and written: D on the diagonal, L below it). From the leaves, D_k
// is the articulated inertia of dof k (S^T IA S + armature) and rigid[k] = M_kk before factoring the rigid one
// (S^T IC S + armature): M is singular, as in aba.hpp, when D_k <= singular_pivot_ratio rigid[k]
// (InvalidArgument naming the joint).
void factor_ltdl(const Model& model, const std::vector<int>& parent, const std::vector<int>& body,
                 const Eigen::VectorXd& rigid, Eigen::MatrixXd& M);

// The rows of X (the columns of W = X^T) replaced by those of L^-T X (solves L^T y = x, leaves first).
void solve_lt(const std::vector<int>& parent, const Eigen::MatrixXd& LD, OutMat W);

// The rows of X (the columns of W = X^T) replaced by those of L^-1 X (solves L y = x, root first).
void solve_l(const std::vector<int>& parent, const Eigen::MatrixXd& LD, OutMat W);

// The rows of X (the columns of W = X^T) replaced by those of M^-1 X: L^T y = x, z = D^-1 y, L x = z.
void solve_ltdl(const std::vector<int>& parent, const Eigen::MatrixXd& LD, OutMat W);

// Minv (nv, nv) = M^-1 = L^-1 D^-1 L^-T from the factor, in O(nv^2 d) (the identity's sparsity kept).
void inverse_ltdl(const Model& model, const std::vector<int>& parent, const std::vector<int>& body,
                  const Eigen::MatrixXd& LD, OutMat Minv);

}  // namespace pyoptc
