"""The values a solve produces, as plain data: the :class:`Trajectory` at the collocation points and a
:class:`Sample` of its interpolation.

A Trajectory is what a transcription decodes from a decision vector: the horizon T, the values at the
N + 1 knots and at the interior points of the intervals (the ``_mid`` fields: Hermite-Simpson's
midpoints; None for a method without interior points), and the method object that says how to read
them (its interpolation, its points). It holds no problem, NLP or solver; this module must not import
anything else of :mod:`pyoptc.ocp`.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Sample:
    """Trajectory values at times t (k,) [s]: q (k, nq), v, a, tau (k, nv) — or (nq,), (nv,) for a scalar t;
    contact_forces {frame: (k, 3 | 6)} in the world frame [N, N m] (empty without contacts)."""

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    tau: np.ndarray
    contact_forces: dict = field(default_factory=dict)


def _array(x):
    return None if x is None else np.asarray(x, dtype=float)


@dataclass(frozen=True, eq=False)
class Trajectory:
    """The decoded result of a solve (see the module docstring).

    method: the Discretization (pyoptc.ocp.methods) the values are points of; form: the dynamics form
    ("inverse" | "forward"); T [s]; t (N+1,), q (N+1, nq), v, a, tau (N+1, nv) at the knots;
    contact_forces {frame: (N+1, 3 | 6)} (world frame, zero outside the contact's phases);
    t_mid, q_mid, v_mid, a_mid, tau_mid, contact_forces_mid at the interior points (or None);
    velocity_slack_mid (N, nv) or None: the contacts' velocity slack sum_c J_c(q_m)^T gamma_c in the
    quadrature of q of each interval (contacts held at the knots, see pyoptc.ocp.contacts)."""

    method: object
    form: str
    T: float
    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    tau: np.ndarray
    contact_forces: dict = field(default_factory=dict)
    t_mid: np.ndarray | None = None
    q_mid: np.ndarray | None = None
    v_mid: np.ndarray | None = None
    a_mid: np.ndarray | None = None
    tau_mid: np.ndarray | None = None
    contact_forces_mid: dict | None = None
    velocity_slack_mid: np.ndarray | None = None

    def __post_init__(self):
        object.__setattr__(self, "T", float(self.T))
        for name in ("t", "q", "v", "a", "tau", "t_mid", "q_mid", "v_mid", "a_mid", "tau_mid", "velocity_slack_mid"):
            object.__setattr__(self, name, _array(getattr(self, name)))
        object.__setattr__(self, "contact_forces", {k: _array(v) for k, v in (self.contact_forces or {}).items()})
        if self.contact_forces_mid is not None:
            object.__setattr__(self, "contact_forces_mid", {k: _array(v) for k, v in self.contact_forces_mid.items()})

    @property
    def N(self) -> int:
        """Number of intervals."""
        return len(self.t) - 1

    def values(self, name: str, suffix: str = ""):
        """The values of ``name`` ("t", "q", "v", "a", "tau", "contact_forces") at the points whose group has
        ``suffix`` ("" the knots, "_mid" ...)."""
        return getattr(self, name + suffix)
