#pragma once
// One interval of a multiple-shooting transcription with exact rigid contacts, and its Jacobians: a semi-implicit
// Euler step of the constrained dynamics closed on the contact manifold by post-stabilization (Ascher, Chin &
// Reich, "Stabilization of DAEs and invariant manifolds", Numer. Math. 1994; Cline & Pai, "Post-stabilization for
// rigid body simulation with contact and constraints", ICRA 2003). From (q, v, tau) over a step h, with the frames
// `held` over the interval and the frames `touching` at its end (either set may be empty):
//   a, lambda = constrained_dynamics(q, v, tau, held)        (aba when nothing is held)
//   v~ = v + h a,   q~ = q (+) h v~
//   q1 = q~ (+) B mu,   B = M(q~)^-1 G(q~)^T,   mu by Newton so that c(q1) = c(q)   (position projection, if held)
//   v1 = impulse_dynamics(q1, v~, touching, restitution 0)                            (velocity projection)
// c stacks the held frames' positions (point) or poses (surface), G = dc/dq its world-aligned rows (the contact
// Jacobian J). The correction is the M-metric one (a position-level impulse on the held frames; Gauss' least
// constraint, as the velocity projection). The target is c at the interval's start, so the step is a function of
// (q, v, tau) alone and a closed trajectory keeps each held frame where its phase began. No cone, no
// unilaterality, no choice of the contact sets (the caller's schedule), no transcription.
#include "pyoptc/contact_dynamics.hpp"
#include "pyoptc/outputs.hpp"

namespace pyoptc {

// The position projection's Newton iteration: converged when every entry of c(q1) - c(q) [m | rad] is within
// tolerance (1 + the largest coordinate of the held frames' positions [m]).
struct ProjectionSettings {
  double tolerance = 1e-13;
  int max_iterations = 20;
};

// q1 (nq), v1 (nv), a (nv) and lambda (held.rows(), world-aligned forces as constrained_dynamics; empty when
// held.frames is) of the step above. held or touching with no frames: no constraint (flight, no impact).
// Throws InvalidArgument for h not positive and finite, as constrained_dynamics / impulse_dynamics for bad frames,
// when G M^-1 G^T at q~ is singular (redundant held frames: the correction is not unique), and when the Newton
// iteration does not converge (the held frames cannot be brought back from q~ along B).
void shooting_step(const Model& model, Data& data, ContactData& cd, const ConstVec& q, const ConstVec& v,
                   const ConstVec& tau, double h, const HeldFrames& held, const HeldFrames& touching, OutVec q1,
                   OutVec v1, OutVec a, OutVec lambda, const ProjectionSettings& settings = {});

// shooting_step and its Jacobians in the tangent spaces (x = (q, v), q perturbed as q (+) dq, as
// rnea_derivatives): dx1_dx (2 nv, 2 nv), dx1_dtau (2 nv, nv), da_dx (nv, 2 nv), da_dtau (nv, nv),
// dlambda_dx (m, 2 nv), dlambda_dtau (m, nv), m = held.rows(). By the implicit function theorem on
// c(q~ (+) B(q~) mu) = c(q) (shooting_step.cpp). Throws as shooting_step, and as constrained_dynamics_derivatives
// for a redundant held set.
void shooting_step_derivatives(const Model& model, Data& data, ContactData& cd, const ConstVec& q, const ConstVec& v,
                               const ConstVec& tau, double h, const HeldFrames& held, const HeldFrames& touching,
                               OutVec q1, OutVec v1, OutVec a, OutVec lambda, OutMat dx1_dx, OutMat dx1_dtau,
                               OutMat da_dx, OutMat da_dtau, OutMat dlambda_dx, OutMat dlambda_dtau,
                               const ProjectionSettings& settings = {});

}  // namespace pyoptc
