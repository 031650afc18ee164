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
#include <vector>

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

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using ConstRows = Eigen::Ref<const RowMatrix>;

// The frames of a shooting trajectory of K = N + 1 knots: held[k] over interval k and touching[k] at its end
// (k < N), held[N] those of the last knot's dynamics; h [s] the intervals' step.
struct ShootingSchedule {
  std::vector<HeldFrames> held, touching;
  double h = 0.0;
};

// A trajectory of the rollout, one knot per row: x (K, nq + nv), u (K, nu) the actuated torques (tau = S u),
// a (K, nv), forces (K, m) with lambda_k in its first held[k].rows() entries and zeros after (m: the largest
// held[k].rows()), gaps (K, 2 nv).
struct ShootingRollout {
  RowMatrix x, u, a, forces, gaps;
};

// FDDP's nonlinear rollout of an SQP step (dx, du) with feedback gains K_k (Mastalli et al., "Crocoddyl", ICRA 2020;
// pyoptc/ocp/shooting/rollout.py): with x_k, u_k the current knots, g_k their gaps and x-_k = x_k (+) alpha dx_k,
//   x^_0 = x-_0,   u^_k = clip(u_k + alpha du_k + K_k (x^_k (-) x-_k), -tau_max, tau_max),
//   x^_{k+1} = F_k(x^_k, S u^_k) (+) (1 - alpha) g_{k+1}   (F_k: shooting_step with held[k], touching[k]),
// the last knot's a and lambda by constrained_dynamics with held[N] (aba without), the new gaps
// g^_0 = x_start (-) x^_0, g^_{k+1} = F_k (-) x^_{k+1}; (-) on states: difference_configuration on q, v_b - v_a.
// actuated: the nu velocity indices S selects. x, dx, gaps, gains (K rows; gains row k the (nu, 2 nv) K_k in row
// order) as the result's. Throws InvalidArgument as shooting_step does at the first interval that refuses its
// state, and for a state that is not finite.
void shooting_rollout(const Model& model, Data& data, ContactData& cd, const ShootingSchedule& schedule,
                      const std::vector<int>& actuated, const ConstVec& tau_max, const ConstVec& x_start,
                      const ConstRows& x, const ConstRows& u, const ConstRows& dx, const ConstRows& du,
                      const ConstRows& gains, const ConstRows& gaps, double alpha, ShootingRollout& out);

}  // namespace pyoptc
