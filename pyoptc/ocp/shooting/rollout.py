"""The SQP's trial points: a closed-loop rollout of the QP's step through the exact-contact steps.

FDDP's nonlinear rollout (Mastalli et al., "Crocoddyl", ICRA 2020), on the multiple-shooting trajectory: from
x^_0 = x_0 (+) alpha dx_0,

    u^_k = u_k + alpha du_k + K_k (x^_k (-) (x_k (+) alpha dx_k)),   x^_{k+1} = F_k(x^_k, u^_k) (+) (1 - alpha) g_{k+1},

so the gaps g shrink to (1 - alpha) g, as the QP's linear model predicts, and close at a full step; to first
order in alpha it is the linear update x (+) alpha dx, the feedback K keeps the nonlinear trajectory near the
QP's prediction. Torques are clipped to their limits. The rollout is one C++ call over the intervals
(pyoptc.shooting_rollout, beside the step in cpp/src/shooting_step.cpp). The gains are the QP's (pyoptc.solve_ocp_qp's
feedback with feedback_weight=ROW_WEIGHT: its Riccati recursion at the solution with each stage row's barrier Hessian,
multiplier / slack, capped), so that the rows the solution holds active are respected. Measured on the legged benchmarks (branch ddp, sqp_rollout.py): the Solo12 jump in
19-23 SQP iterations instead of 38, the Talos squat 5 instead of 15, the trot 12 instead of 22; a cap of 1e2 on
the row weights (0: 47 / 24 on the jump, 1e4: stiff gains push the landing's forces out of the cone). This module
must not import the problem.
"""
from __future__ import annotations

import numpy as np

from ..._core import shooting_rollout

#: the cap on the rows' barrier weights in the gains (see the module docstring)
ROW_WEIGHT = 1e2


def closed_loop(tr, X, U, dX, dU, alpha: float, gains: list, gaps: np.ndarray):
    """(X^, U^, Evaluation) of the trial point at step length alpha (module docstring) on a ShootingTranscription
    tr, or None where a step or a projection refuses a state. X (N + 1, nq + nv), U (N + 1, nu), dX (N + 1, 2 nv),
    dU (N + 1, nu), gains: N + 1 of (nu, 2 nv), gaps (N + 1, 2 nv) the current ones."""
    sch, K = tr.schedule, tr.N + 1
    try:
        Xn, Un, a, forces, new_gaps = shooting_rollout(
            tr.model, tr.x_start, X, U, dX, dU, alpha, np.reshape(gains, (K, tr.nu * 2 * tr.nv)), gaps, tr.h,
            [list(held) for held in sch.held], [list(t) for t in sch.touching], tr.knots.act.tolist(), tr.knots.tau_max,
            sch.kind)
    except ValueError:
        return None
    if not (np.all(np.isfinite(Xn)) and np.all(np.isfinite(new_gaps)) and np.all(np.isfinite(a))):
        return None
    return Xn, Un, tr.evaluation(Xn, a, forces, new_gaps)
