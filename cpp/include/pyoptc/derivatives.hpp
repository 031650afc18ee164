#pragma once
// Analytical first derivatives of inverse and forward dynamics (Carpentier & Mansard, "Analytical
// Derivatives of Rigid Body Dynamics Algorithms", RSS 2018), O(n d) for a tree of depth d.
//
// Derivatives with respect to q are taken in the tangent space: q is perturbed as q (+) dq,
// dq in R^nv, which for a free-flyer base is the pose M exp(dq) (dq = [linear; angular] in the base
// frame, as the base velocity) and q_k + dq_k for a 1-dof joint; this is Pinocchio's convention
// (computeRNEADerivatives / computeABADerivatives). Friction (model.joint_friction) is included:
// d/dv of b v + c sign(v) is b (the Coulomb step's derivative is taken as 0, at v = 0 too), of the
// smooth law b v + c tanh(v / eps) it is b + c (1 - tanh^2(v / eps)) / eps. Armature enters M.
#include "pyoptc/data.hpp"
#include "pyoptc/joint.hpp"
#include "pyoptc/outputs.hpp"

namespace pyoptc {


// Partial derivatives of tau = rnea(q, v, a, fext) (rnea.hpp): dtau_dq, dtau_dv (nv, nv). The
// third one, dtau/da, is the mass matrix M(q) (crba.hpp), armature included. fext: per-body
// forces in body frames (as rnea), or nullptr; they are held fixed in the body frames.
void rnea_derivatives(const Model& model, Data& data, const ConstVec& q, const ConstVec& v, const ConstVec& a,
                      OutMat dtau_dq, OutMat dtau_dv, const Force* fext = nullptr);

// Partial derivatives of a = aba(q, v, tau, fext) (aba.hpp): da_dq, da_dv, da_dtau (nv, nv).
// da/dtau = M^-1 and da/dx = -M^-1 dtau/dx at (q, v, a). Throws InvalidArgument, as aba, when
// M(q) is singular.
void aba_derivatives(const Model& model, Data& data, const ConstVec& q, const ConstVec& v, const ConstVec& tau,
                     OutMat da_dq, OutMat da_dv, OutMat da_dtau, const Force* fext = nullptr);

}  // namespace pyoptc
