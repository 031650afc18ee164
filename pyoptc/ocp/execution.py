"""Executing a Solution under feedback in the C++ simulator: :func:`track`, and :func:`report` (what a user
can trust the plan by: its verification and its execution). It reads a Solution and runs
pyoptc.simulate; it must not import the problem or the transcription, nor judge the plan (that is
:mod:`pyoptc.ocp.verification`).
"""
from __future__ import annotations

import numpy as np

from .._core import crba
from ..sim.control import ComputedTorque, PDFeedforward
from ..sim.simulation import SimulationResult, simulate
from .verification import model_of


def track(sol, model=None, dt: float = 1e-3, kp=400.0, kd=None, method: str = "rk4",
          saturate: bool = False, controller: str = "auto") -> SimulationResult:
    """Execute the plan in the C++ simulator under feedback around it, the reference sampled from
    the collocation interpolation every dt [s] (the control period, about 1e-3), from the
    planned start. Returns the simulation (t, q, v, a, tau, energy on the dt grid); compare with
    ``sol.sample(result.t)``.

    controller: "computed-torque": tau = M(q) (a_ref + Kp e + Kd de) + h(q, v), e = q_ref - q
        (needs a motor on every joint: ValueError on an underactuated model);
        "pd-feedforward": tau = tau_ref + M0 (Kp e + Kd de) on the actuated joints, 0 on passive
        ones, with M0 the diagonal of M(q_start) (so the gains keep their 1/s^2 meaning);
        "auto" (default): computed torque when every joint is actuated, else pd-feedforward.
    kp [1/s^2] scalar or (n,), kd default 2 sqrt(kp). saturate: clip to the model's effort limits
    (see pyoptc.simulate).

    For a fixed-base plan without contacts; Solution.track runs a contact plan in the contact simulator
    (pyoptc.ocp.contact_tracking), and a floating base without contacts only falls (ValueError)."""
    model = model_of(sol, model)
    if sol.floating_base or sol.contacts:
        raise ValueError("this track() is for fixed-base plans without contacts: a contact plan is executed by "
                         "Solution.track in the contact simulator; a floating base without contacts only falls "
                         "(check such a plan with verify())")
    if controller not in ("auto", "computed-torque", "pd-feedforward"):
        raise ValueError(f"controller must be 'auto', 'computed-torque' or 'pd-feedforward', got {controller!r}")
    if controller == "auto":
        controller = "pd-feedforward" if not np.all(model.actuated) else "computed-torque"
    steps = max(1, round(sol.T / dt))
    ref = sol.sample(np.linspace(0.0, sol.T, steps + 1))
    kd = 2.0 * np.sqrt(np.asarray(kp, dtype=float)) if kd is None else kd
    if controller == "computed-torque":
        law = ComputedTorque(model, ref.q, ref.v, ref.a, kp=kp, kd=kd)
    else:
        scale = np.diag(crba(model, sol.q[0]))
        law = PDFeedforward(model, ref.q, ref.tau, v_ref=ref.v, kp=scale * kp, kd=scale * kd)
    return simulate(model, sol.q[0], sol.v[0], dt=sol.T / steps, steps=steps, controller=law,
                    method=method, saturate=saturate)


def report(sol, model=None, dt: float = 1e-3) -> str:
    """What a user can trust the plan by: verify() with the C++ core; the plan executed by
    track(dt) (feedback in the C++ simulator: computed torque, or PD around the planned torques
    when joints are passive) with its largest |q - q_plan| and the largest torque it put on a
    passive joint (0 by construction); and the plan's warnings, if any."""
    model = model_of(sol, model)
    run = sol.track(model, dt=dt)
    error = np.abs(run.q - sol.sample(run.t).q).max()
    actuated = np.asarray(model.actuated, dtype=bool)
    law = "computed-torque" if actuated.all() else "PD + planned-torque"
    motion = max(float(np.ptp(sol.q, axis=0).max()), 1e-3)
    held = error <= 0.05 * motion
    lines = [f"verification with the C++ core: {sol.verify(model)}",
             f"executed every {dt * 1e3:g} ms with {law} feedback: max |q - q_plan| = {error:.1e} "
             + ("(an open-loop rollout may drift; feedback holds the plan)" if held else
                f"= {error / motion:.0%} of the motion: joint feedback does NOT hold this plan (an unstable "
                "motion of an underactuated robot needs a model-based stabilizer, e.g. time-varying LQR)")]
    if not actuated.all():
        lines.append(f"passive joints {', '.join(sol.passive_joints)}: tau = 0 in the plan, max |tau| applied "
                     f"when executing = {np.abs(run.tau[:, ~actuated]).max():.1e}")
    lines += [f"warning: {w}" for w in sol.warnings]
    return "\n".join(lines)
