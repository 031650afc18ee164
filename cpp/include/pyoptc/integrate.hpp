#pragma once
// The configuration ODE dq/dt = qdot(q, v): 1-dof joints move with v; a free-flyer base moves as
// dp/dt = R v_linear and dQ/dt = 1/2 Q (x) (w, 0) (body-frame w), a spherical joint's quaternion as
// the base's. Integrating this plain ODE with any Runge-Kutta method keeps that method's order;
// quaternions are renormalized after each step.
#include "pyoptc/joint.hpp"
#include "pyoptc/outputs.hpp"

namespace pyoptc {

void configuration_rate(const Model& model, const ConstVec& q, const ConstVec& v, OutVec qdot);

// Rescales each quaternion (free flyer, spherical joints) to unit norm.
void normalize_configuration(const Model& model, OutVec q);

}  // namespace pyoptc

// Derivatives of the above (the simulator's sensitivities chain them through each step). A
// configuration change is written in the tangent space as q (+) d, d in R^nv: a 1-dof joint
// moves q_k + d_k; a free flyer (position p, unit quaternion Q, rotation R) moves to
// p + R d_lin, R exp([d_ang]x) (d in the base frame, as the base velocity; Pinocchio's convention
// to first order); a spherical joint to R exp([d]x) (d in the body frame, as its angular velocity). Matrices are column-major Eigen matrices of the stated sizes.
namespace pyoptc {

// q (+) d (nq): the configuration reached from q along the tangent vector d (nv): a 1-dof joint
// q_k + d_k; a free flyer p + R d_lin, Q (x) exp(d_ang), exp(w) = (sin(|w|/2) w/|w|, cos(|w|/2)) the
// unit quaternion of the rotation vector w (d in the base frame).
void integrate_configuration(const Model& model, const ConstVec& q, const ConstVec& d, OutVec out);

// The tangent vector d (nv) with q0 (+) d = q1, the inverse of integrate_configuration: a 1-dof joint
// q1_k - q0_k; a free flyer d_lin = R0^T (p1 - p0), d_ang = log(conj(Q0) (x) Q1), the rotation vector
// of the shorter way (|d_ang| <= pi).
void difference_configuration(const Model& model, const ConstVec& q0, const ConstVec& q1, OutVec d);

// The Jacobians (nv, nv) of q1 = q (+) d in the tangent spaces (Pinocchio's dIntegrate, ARG0 and ARG1):
// q1 (+) (dq_dq e) = (q (+) e) (+) d and q1 (+) (dq_dd e) = q (+) (d + e) to first order in e. Block
// diagonal, functions of d alone: 1 for a 1-dof joint; for an orientation (Sola et al. 2018, eqs. 143-146)
// Exp(w)^T and the right Jacobian Jr(w) of SO(3), w its rows of d; a free flyer's position (p + R d_lin, read
// in the frame R Exp(w)) adds rows Exp(w)^T [I, -[d_lin]x] to dq_dq and Exp(w)^T to dq_dd. (pyoptc's free
// flyer moves on R^3 x SO(3): its blocks are not those of Pinocchio's SE(3) exp unless d = 0.)
void integrate_derivatives(const Model& model, const ConstVec& q, const ConstVec& d, OutMat dq_dq, OutMat dq_dd);

// The Jacobians (nv, nv) of d = difference(q0, q1) in the tangent spaces (Pinocchio's dDifference, ARG0 and
// ARG1): difference(q0 (+) e, q1) = d + dd_dq0 e, difference(q0, q1 (+) e) = d + dd_dq1 e to first order.
// 1-dof joint: -1 and 1; an orientation: -Jl(w)^-1 and Jr(w)^-1 (ibid.), w its rows of
// d; a free flyer's position rows [-I, [d_lin]x] in dd_dq0 and Exp(w) in dd_dq1. dd_dq1 inverts dq_dd of
// integrate_derivatives at q1 = q0 (+) d, |w| < pi.
void difference_derivatives(const Model& model, const ConstVec& q0, const ConstVec& q1, OutMat dd_dq0,
                            OutMat dd_dq1);

// log(Q): the rotation vector [rad] of a unit quaternion Q, the shorter way (angle in [0, pi]).
Vec3 rotation_log(Eigen::Quaterniond Q);

// E = d(q (+) d)/dd at d = 0 (nq, nv), at a unit-quaternion q ("dIntegrate" with respect to d).
void tangent_to_configuration(const Model& model, const ConstVec& q, OutMat E);

// T (nv, nq): the tangent d of a change dq of the coordinates, d = T dq, at any q with non-zero
// quaternions (the quaternion's length does not matter: joint placements use Q / |Q|). T E = I.
// Free flyer: d_lin = R^T dp, d_ang = 2 vec(conj(Q) (x) dQ) / |Q|^2.
void configuration_to_tangent(const Model& model, const ConstVec& q, OutMat T);

// d qdot / d q (nq, nq) and d qdot / d v (nq, nv) of configuration_rate, in plain coordinates.
void configuration_rate_derivatives(const Model& model, const ConstVec& q, const ConstVec& v, OutMat dqdot_dq,
                                    OutMat dqdot_dv);

// The Jacobian (nq, nq) of normalize_configuration at q: (I - Qh Qh^T) / |Q| on each quaternion
// (Qh = Q / |Q|), the identity elsewhere.
void normalize_configuration_jacobian(const Model& model, const ConstVec& q, OutMat N);

}  // namespace pyoptc
