#pragma once
// Analytical first derivatives of the constrained and impulse dynamics of held frames (contact_dynamics.hpp):
// da/d(q, v, tau) and dlambda/d(q, v, tau), dv_plus/d(q, v_minus) and dLambda/d(q, v_minus), and the q-derivative
// of the contact response M^-1 J^T lambda, by differentiating
// their KKT systems at the solution (Budhiraja, Carpentier, Mastalli & Mansard, "Differential dynamic programming
// for multi-phase rigid contact dynamics", Humanoids 2018; the derivatives of inverse dynamics and of the motion of
// bodies from Carpentier & Mansard, RSS 2018, derivatives.hpp). q-derivatives in the tangent space, as
// rnea_derivatives. Regular contact sets only: the minimum-norm forces of a redundant set (the proximal path) are
// not differentiated here.
#include "pyoptc/contact_dynamics.hpp"
#include "pyoptc/outputs.hpp"

namespace pyoptc {

// At (q, v, tau): a and lambda as constrained_dynamics (held.rows() forces, world-aligned), and
// da_dq, da_dv, da_dtau (nv, nv), dlambda_dq, dlambda_dv, dlambda_dtau (held.rows(), nv). Friction and armature
// as in constrained_dynamics. Throws InvalidArgument as constrained_dynamics, and when the contact constraints are
// redundant at this state (G = J M^-1 J^T singular: its solution is the proximal one, whose derivatives these are
// not).
void constrained_dynamics_derivatives(const Model& model, Data& data, ContactData& cd, const ConstVec& q,
                                      const ConstVec& v, const ConstVec& tau, const HeldFrames& held, OutVec a,
                                      OutVec lambda, OutMat da_dq, OutMat da_dv, OutMat da_dtau, OutMat dlambda_dq,
                                      OutMat dlambda_dv, OutMat dlambda_dtau);

// At (q, v_minus): v_plus and the impulses Lambda as impulse_dynamics (held.rows(), world-aligned), and their
// derivatives dvplus_dq, dvplus_dv (nv, nv), dimpulse_dq, dimpulse_dv (held.rows(), nv) (v: v_minus), from the
// KKT system M (v_plus - v_minus) = J^T Lambda, J v_plus = -e J v_minus (Pinocchio's
// computeImpulseDynamicsDerivatives). Throws InvalidArgument as impulse_dynamics, and for a redundant set.
void impulse_dynamics_derivatives(const Model& model, Data& data, ContactData& cd, const ConstVec& q,
                                  const ConstVec& v_minus, const HeldFrames& held, double restitution, OutVec v_plus,
                                  OutVec impulses, OutMat dvplus_dq, OutMat dvplus_dv, OutMat dimpulse_dq,
                                  OutMat dimpulse_dv);

// dw_dq (nv, nv) = d(M^-1 J^T lambda)/dq at q, the world-aligned lambda (held.rows()) held fixed: the q-derivative
// of the response w = M^-1 J^T lambda to fixed impulses (the curvature of a position correction along M^-1 J^T,
// shooting_step.hpp). From M w = J^T lambda: dw/dq = M^-1 (d(J^T lambda)/dq - d(M w)/dq), the bracket from one
// rnea_derivatives pass without gravity at v = 0, a = w. Throws InvalidArgument as factor_mass_matrix for a singular M.
void contact_response_derivative(const Model& model, Data& data, ContactData& cd, const ConstVec& q,
                                 const HeldFrames& held, const ConstVec& lambda, OutMat dw_dq);

}  // namespace pyoptc
