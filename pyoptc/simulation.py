"""Forward-dynamics simulation running entirely in C++ (pyoptc.simulate, simulate_batch)."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Optional, Union

import numpy as np
from numpy.typing import ArrayLike

from . import _core
from ._core import JointController, Model

METHODS = ("euler", "semi_implicit_euler", "rk4", "dopri5")


@dataclass(frozen=True)
class SimulationResult:
    """Knots k = 0..steps at t[k] = k dt (leading batch axis B for simulate_batch).

    t (steps+1,) [s]; q (.., steps+1, nq); v, a, tau (.., steps+1, nv); energy (.., steps+1) [J]
    = kinetic + potential. tau[k] is the torque that acted during step k (the last row: the
    torque source at the final state); a[k] = aba(q[k], v[k], tau[k]).
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    tau: np.ndarray
    energy: np.ndarray
    method: str
    substeps: int = 0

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


def simulate(model: Model, q0: ArrayLike, v0: Optional[ArrayLike] = None, dt: float = 1e-3,
             steps: Optional[int] = None, t_final: Optional[float] = None,
             torque: Optional[ArrayLike] = None, controller: Optional[Controller] = None,
             method: str = "rk4", interpolation: str = "zoh", saturate: bool = False,
             rtol: float = 1e-8, atol: float = 1e-10, energy: bool = True) -> SimulationResult:
    """Simulate forward dynamics (ABA) from (q0, v0) for `steps` steps of dt [s] (or up to t_final).

    torque: None (zero), (nv,) constant, or (steps, nv) / (steps + 1, nv) sampled on the step grid,
        held over each step (interpolation="zoh") or interpolated linearly ("linear").
    controller: a pyoptc.control controller (C++, once per step) or a Python callable
        tau = f(t, q, v) (called once per step; slower).
    method: "euler" (explicit), "semi_implicit_euler" (symplectic), "rk4", or
        "dopri5" (adaptive Dormand-Prince 5(4), rtol / atol error control within each step).
    saturate: clip tau to +-model.effort_limit on the actuated joints (an infinite limit, or a URDF
        effort of 0 which means "not specified", clips nothing), to 0 on passive joints
        (model.actuated False: no motor); a floating base's 6 coordinates are not clipped.
    energy: record kinetic + potential energy at every knot (costs about one ABA per knot).
    The model's friction and armature act as configured (see Model.copy_with). With exact
    Coulomb friction (coulomb_smoothing = 0) prefer a fixed-step method: dopri5 shrinks its
    steps at every velocity reversal. A Python callable on a floating-base model also drives
    the base's 6 coordinates (its first 6 outputs act as a base wrench).
    Raises ValueError on bad input or when the state diverges.
    """
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r}; expected one of {', '.join(METHODS)}")
    n = _steps(dt, steps, t_final)
    v0 = np.zeros(model.nv) if v0 is None else v0
    out = _core._simulate(model, q0, v0, float(dt), n, torque, controller, method, interpolation,
                          bool(saturate), float(rtol), float(atol), bool(energy))
    return SimulationResult(out["t"], out["q"], out["v"], out["a"], out["tau"], out["energy"], method,
                            int(out["substeps"]))


def simulate_batch(model: Model, q0: ArrayLike, v0: Optional[ArrayLike] = None, dt: float = 1e-3,
                   steps: Optional[int] = None, t_final: Optional[float] = None,
                   torque: Optional[ArrayLike] = None, controller: Optional[Controller] = None,
                   method: str = "rk4", interpolation: str = "zoh", saturate: bool = False,
                   rtol: float = 1e-8, atol: float = 1e-10, energy: bool = True, threads: int = 0) -> SimulationResult:
    """Many rollouts in one C++ call, spread over `threads` threads (0: all cores), GIL released.

    q0 (B, nq) and/or v0 (B, nv) (a 1-D one is shared); torque None, (nv,), (steps, nv) shared,
    or (B, steps, nv) one sequence per rollout. Returns arrays with a leading axis B (B = 0:
    empty arrays of shape (0, steps + 1, n)), written in place by C++ (no per-rollout copies).
    threads: at most min(threads, B) are used, fewer if the system cannot start more; a Python
    controller runs on one (it may call pyoptc itself). A failing rollout raises ValueError
    "rollout b: ..." naming the first one by index.
    """
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r}; expected one of {', '.join(METHODS)}")
    n = _steps(dt, steps, t_final)
    v0 = np.zeros(model.nv) if v0 is None else v0
    out = _core._simulate_batch(model, q0, v0, float(dt), n, torque, controller, method, interpolation,
                                bool(saturate), float(rtol), float(atol), bool(energy), int(threads))
    return SimulationResult(out["t"], out["q"], out["v"], out["a"], out["tau"], out["energy"], method)
