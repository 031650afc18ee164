#pragma once
// Mimic joints (URDF <mimic joint= multiplier= offset=>): a revolute or prismatic joint that copies
// another, q_m = multiplier q_j + offset, so one coordinate moves the pair. A model with mimic joints
// keeps the tree with every joint its own coordinate (Model::tree) and the linear map from its
// independent coordinates to the tree's:
//   q_tree = offset + G q,   v_tree = G v,   a_tree = G a,
// G (nv_tree x nv) with one non-zero per row (1, or the multiplier on a mimic joint's row). By virtual
// work its generalized forces and mass matrix are those of the tree mapped back,
//   tau = G^T tau_tree(q_tree, v_tree, a_tree),   M = G^T M_tree G,   J = J_tree G,
// so each algorithm on such a model expands its arguments, runs on the tree and maps its result back
// with the functions below (forward dynamics and its derivatives solve with M). This file builds such
// models and holds the maps; it runs no dynamics.
#include <memory>
#include <vector>

#include "pyoptc/joint.hpp"
#include "pyoptc/outputs.hpp"

namespace pyoptc {

// `model` (with or without mimic joints of its own: then its tree's) with the joints of `mimic` following
// the joints they name. A chain (a mimics b mimics c) is resolved to c; throws ModelError for an unknown
// joint, a mimic cycle, a joint named twice, a joint that is not revolute or prismatic, or a multiplier
// that is not finite and non-zero.
std::shared_ptr<const Model> with_mimic(const Model& model, const std::vector<MimicJoint>& mimic);

// q_tree = offset + m q[source] (nq_tree): the tree configuration of q (nq).
void expand_configuration(const Model& model, const ConstVec& q, OutVec q_tree);
// v_tree = G v (nv_tree): of velocities, accelerations and tangent vectors.
void expand_velocity(const Model& model, const ConstVec& v, OutVec v_tree);
// tau = G^T tau_tree (nv): of generalized forces.
void reduce_force(const Model& model, const ConstVec& tau_tree, OutVec tau);
// G^T A G (nv x nv) of a tree matrix A (nv_tree x nv_tree): mass matrix, Coriolis matrix, derivatives.
void reduce_matrix(const Model& model, const Eigen::Ref<const Eigen::MatrixXd>& A, OutMat out);
// A G (rows x nv) of a matrix whose columns are tree velocity coordinates (Jacobians).
void reduce_columns(const Model& model, const Eigen::Ref<const Eigen::MatrixXd>& A, OutMat out);
// The independent coordinates of a tree configuration (nq) or tangent vector (nv).
void restrict_configuration(const Model& model, const ConstVec& q_tree, OutVec q);
void restrict_velocity(const Model& model, const ConstVec& v_tree, OutVec v);
// R A Gq (nq x nq), R E G (nq x nv), R T Gq (nv x nq): the configuration maps of integrate.hpp of the
// tree, restricted to the independent coordinates (R) and taken along q_tree(q) (Gq) or v_tree(v) (G).
void reduce_configuration_map(const Model& model, const Eigen::Ref<const Eigen::MatrixXd>& A, bool rows_are_q,
                              bool columns_are_q, OutMat out);

// M (nv x nv, symmetric) = L D L^T in place, unpivoted, D_k > singular_pivot_ratio M_kk required (the
// rule of aba.hpp: M_kk is the rigid inertia the dof moves); throws InvalidArgument naming the joint.
void factor_mass_matrix(const Model& model, Eigen::MatrixXd& M);
// x <- M^-1 x with the factor of factor_mass_matrix (x: nv rows, any columns).
void solve_mass_matrix(const Eigen::MatrixXd& LD, Eigen::Ref<Eigen::MatrixXd> x);

}  // namespace pyoptc
