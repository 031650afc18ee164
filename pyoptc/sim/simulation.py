"""Forward-dynamics simulation running entirely in C++ (pyoptc.simulate, simulate_batch), in free space or
with contacts (pyoptc.GroundContact): this module checks the arguments, calls the C++ stepping loop once and
packs its arrays into a SimulationResult; it must not step, integrate or evaluate dynamics in Python."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Optional, Union

import numpy as np
from numpy.typing import ArrayLike

from .._core import ContactGeometry, JointController, Model, _simulate, _simulate_batch

METHODS = ("euler", "semi_implicit_euler", "rk4", "dopri5")
CONTACT_METHODS = ("euler", "semi_implicit_euler", "rk4")  # the methods of the steps without contact


@dataclass(frozen=True)
class SimulationResult:
    """Recorded knots (leading batch axis B for simulate_batch).

    With record_every = 1 (the default), row k is knot k = 0..steps at t[k] = k dt. With
    record_every = m, the rows are the knots 0, m, 2m, ... and always the final knot `steps`
    (R = ceil(steps / m) + 1 rows; t says which: t[j] = min(j m, steps) dt).
    t (R,) [s]; q (.., R, nq); v, a, tau (.., R, nv); energy (.., R) [J] = kinetic + potential
    (NaN with energy=False). tau[j] is the torque that acted during the step starting at knot
    t[j] / dt (the last row: the torque source at the final state); a[j] = aba(q[j], v[j], tau[j]).

    With simulate(..., sensitivities=True), the Jacobians of the final state x_N = (q_N, v_N),
    q in the tangent space (a change of q is q (+) d, d in R^nv: q_k + d_k on a joint, and on a
    free-flyer base p + R d_lin, R exp(d_ang), d in the base frame as Pinocchio's integrate):
    dxN_dx0 (2 nv, 2 nv): rows (d q_N, d v_N), columns (d q_0, d v_0);
    dxN_dtau (2 nv, R, nv): dxN_dtau[:, r, :] = d x_N / d (row r of the torque table), R its rows
    as given (1 for None or a constant (nv,) torque); from simulate_batch, with a leading axis B.
    Otherwise both are None.

    With contacts (simulate(..., contacts=GroundContact(frames, ...))): contact_forces (.., R, S, 3)
    [N], per contact slot (one per frame of the GroundContact, in its order) the mean force over the
    step the environment exerts on the robot, world axes; contact_active (.., R, S) bool, whether that
    contact pushed (normal force > 0) during the step; a[j] then includes the contact impulses. The
    last row: the step that would follow the final state. Otherwise both are None.
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    tau: np.ndarray
    energy: np.ndarray
    method: str
    substeps: int = 0
    dxN_dx0: Optional[np.ndarray] = None
    dxN_dtau: Optional[np.ndarray] = None
    contact_forces: Optional[np.ndarray] = None
    contact_active: Optional[np.ndarray] = None

    def plot(self, model: Optional[Model] = None):
        """q, v, tau against t (matplotlib); returns the figure. With `model`, joint names."""
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(3, 1, sharex=True, figsize=(8, 7))
        names = model.joint_names if model is not None else None
        for ax, data, label in zip(axes, (self.q, self.v, self.tau), ("q", "v", "tau")):
            ax.plot(self.t, data)
            ax.set_ylabel(label)
        if names and len(names) == self.v.shape[-1]:
            axes[0].legend(names, fontsize="small")
        axes[-1].set_xlabel("t [s]")
        return fig


def _record_every(k) -> int:
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1:
        raise ValueError(f"record_every must be a whole number of steps >= 1, got {k!r}")
    return int(k)


def _steps(dt: float, steps: Optional[int], t_final: Optional[float]) -> int:
    if (steps is None) == (t_final is None):
        raise ValueError("give exactly one of steps or t_final")
    if steps is not None:
        if int(steps) != steps or steps < 1:
            raise ValueError(f"steps must be a positive integer, got {steps!r}")
        return int(steps)
    if not (dt > 0) or not math.isfinite(dt):
        raise ValueError(f"dt must be a positive number of seconds, got {dt!r}")
    if not math.isfinite(t_final) or t_final <= 0:
        raise ValueError(f"t_final must be a positive number of seconds, got {t_final!r}")
    if t_final / dt > 2**31 - 2:
        raise ValueError(f"t_final / dt = {t_final / dt:.3g} steps is too many for one call (at most 2^31 - 2): "
                         "raise dt or split the simulation")
    n = round(t_final / dt)
    if n < 1 or abs(n * dt - t_final) > 1e-9 * max(1.0, t_final):
        raise ValueError(f"t_final = {t_final} s is not a positive whole number of steps dt = {dt} s")
    return n


Controller = Union[JointController, Callable[[float, np.ndarray, np.ndarray], ArrayLike]]


def _method(method: str, contacts: Optional[ContactGeometry]) -> str:
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r}; expected one of {', '.join(METHODS)}")
    if contacts is not None and method not in CONTACT_METHODS:
        raise ValueError(f"method {method!r} cannot be used with contacts: use one of {', '.join(CONTACT_METHODS)} "
                         "(a step in which a contact can touch is semi-implicit Euler with impulses; the method "
                         "integrates the steps without contact, which an adaptive method cannot split)")
    return method


def simulate(model: Model, q0: ArrayLike, v0: Optional[ArrayLike] = None, dt: float = 1e-3,
             steps: Optional[int] = None, t_final: Optional[float] = None,
             torque: Optional[ArrayLike] = None, controller: Optional[Controller] = None,
             method: str = "rk4", interpolation: str = "zoh", saturate: bool = False,
             rtol: float = 1e-8, atol: float = 1e-10, energy: bool = True,
             record_every: int = 1, sensitivities: bool = False,
             contacts: Optional[ContactGeometry] = None) -> SimulationResult:
    """Simulate forward dynamics (ABA) from (q0, v0) for `steps` steps of dt [s] (or up to t_final).

    torque: None (zero), (nv,) constant, or (steps, nv) / (steps + 1, nv) sampled on the step grid,
        held over each step (interpolation="zoh") or interpolated linearly ("linear").
    controller: a pyoptc.control controller (C++, once per step) or a Python callable
        tau = f(t, q, v) (called once per step; slower).
    method: "euler" (explicit), "semi_implicit_euler" (symplectic), "rk4", or
        "dopri5" (adaptive Dormand-Prince 5(4), rtol / atol error control within each step).
    contacts: a pyoptc.GroundContact: unilateral contact with Coulomb friction (the true cone) between
        spheres at its frames and the ground, hard (no stiffness to tune). A step in which a contact can
        touch (its gap closes at the step's free velocity) is velocity-level time stepping,
        semi-implicit Euler with impulses: v+ = v + dt a_free + M^-1 J^T lambda, q+ = q (+) dt v+, the
        impulses from the contact problem with the Coulomb cone (projected Gauss-Seidel, warm
        started), the gap at the end of the step kept >= 0 (time_stepping.hpp). The other steps are
        integrated by `method` (euler, semi_implicit_euler or rk4: flight phases keep rk4's
        accuracy; dopri5 raises ValueError). Results in contact_forces / contact_active (see
        SimulationResult). A start with a contact point more than 1 um inside the ground raises
        ValueError naming the frame and the depth; sensitivities are not available with contacts.
    saturate: clip tau to +-model.effort_limit on the actuated joints (an infinite limit, or a URDF
        effort of 0 which means "not specified", clips nothing), to 0 on passive joints
        (model.actuated False: no motor); a floating base's 6 coordinates are not clipped.
    energy: record kinetic + potential energy at every recorded knot (from the joint placements
        the step's first ABA computed: a fraction of one ABA per knot); False: NaN.
    record_every: record every m-th knot only (and the last; see SimulationResult): the
        trajectory computed is the same, only less of it is stored.
    sensitivities: also return dxN_dx0 and dxN_dtau (see SimulationResult), the chain rule through
        every step of euler, semi_implicit_euler or rk4 (dopri5: ValueError), with the analytical
        derivatives of ABA (pyoptc.aba_derivatives: friction and armature included, the exact
        Coulomb step's slope taken as 0) and of the quaternion update. Open-loop torque only: with
        a controller it raises ValueError (simulate the controller's recorded tau as a table to
        get the open-loop Jacobians). With saturate, a clipped torque has slope 0 (also exactly at
        the limit). Costs about 7-8 plain rollouts (Panda, RK4: an aba_derivatives and a few
        (nq + nv)-row matrix products per stage) and keeps steps x (nq + nv) x (nq + 3 nv)
        doubles until the end.
    The model's friction and armature act as configured (see Model.copy_with). With exact
    Coulomb friction (coulomb_smoothing = 0) prefer a fixed-step method: dopri5 shrinks its
    steps at every velocity reversal. A Python callable on a floating-base model also drives
    the base's 6 coordinates (its first 6 outputs act as a base wrench).
    Raises ValueError on bad input or when the state diverges.
    """
    method = _method(method, contacts)
    n = _steps(dt, steps, t_final)
    v0 = np.zeros(model.nv) if v0 is None else v0
    out = _simulate(model, q0, v0, float(dt), n, torque, controller, method, interpolation,
                          bool(saturate), float(rtol), float(atol), bool(energy), _record_every(record_every),
                          bool(sensitivities), contacts)
    return SimulationResult(out["t"], out["q"], out["v"], out["a"], out["tau"], out["energy"], method,
                            int(out["substeps"]), out.get("dxN_dx0"), out.get("dxN_dtau"),
                            out.get("contact_forces"), out.get("contact_active"))


def simulate_batch(model: Model, q0: ArrayLike, v0: Optional[ArrayLike] = None, dt: float = 1e-3,
                   steps: Optional[int] = None, t_final: Optional[float] = None,
                   torque: Optional[ArrayLike] = None, controller: Optional[Controller] = None,
                   method: str = "rk4", interpolation: str = "zoh", saturate: bool = False,
                   rtol: float = 1e-8, atol: float = 1e-10, energy: bool = True, threads: int = 0,
                   record_every: int = 1, sensitivities: bool = False,
                   contacts: Optional[ContactGeometry] = None) -> SimulationResult:
    """Many rollouts in one C++ call, spread over `threads` threads (0: all cores), GIL released.

    q0 (B, nq) [rad | m] and/or v0 (B, nv) [rad/s | m/s] (a 1-D one is shared); dt [s]; torque
    [N m | N] None, (nv,), (steps, nv) shared, or (B, steps, nv) one sequence per rollout. Returns arrays with a leading axis B (B = 0:
    empty arrays of shape (0, R, n)), written in place by C++ (no per-rollout copies);
    record_every as in simulate (R rows per rollout).
    threads: at most min(threads, B) are used, fewer if the system cannot start more; a Python
    controller runs on one (it may call pyoptc itself). A failing rollout raises ValueError
    "rollout b: ..." naming the first one by index.
    sensitivities: also dxN_dx0 (B, 2 nv, 2 nv) and dxN_dtau (B, 2 nv, R, nv), rollout b's as
    simulate(..., sensitivities=True) gives them (open-loop torque only: no controller, not dopri5).
    contacts: as in simulate (the same geometry for every rollout, each with its own contact state):
    contact_forces (B, R, S, 3), contact_active (B, R, S).
    """
    method = _method(method, contacts)
    n = _steps(dt, steps, t_final)
    v0 = np.zeros(model.nv) if v0 is None else v0
    out = _simulate_batch(model, q0, v0, float(dt), n, torque, controller, method, interpolation,
                                bool(saturate), float(rtol), float(atol), bool(energy),
                                _record_every(record_every), int(threads), bool(sensitivities), contacts)
    return SimulationResult(out["t"], out["q"], out["v"], out["a"], out["tau"], out["energy"], method,
                            dxN_dx0=out.get("dxN_dx0"), dxN_dtau=out.get("dxN_dtau"),
                            contact_forces=out.get("contact_forces"), contact_active=out.get("contact_active"))
