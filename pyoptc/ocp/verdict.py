"""When a plan passes its verification: tolerances scaled to the robot, and the failures in words.

:func:`tolerances` derives what :func:`pyoptc.ocp.verification.verify` accepts from the robot and the
plan: its size L (the extent of its frames at the start), its weight F = m |g| and its torque scale
(the largest of F L, the holding torques |g(q)| along the plan and the planned |tau|). Each tolerance
is ``relative`` (default 1e-6) times that scale (or 1, whichever is larger), so that it is never
below what IPOPT's constraints are solved to (1e-8 at convergence, 1e-6 at its acceptable level) in
SI units; at the points where a contact is held only through the integration (Hermite-Simpson's
midpoints in DIRCON's scheme) the contact's position may be off by ``BETWEEN`` times more (1e-2 L).
:func:`excess` turns measurements into sentences naming the quantity, where (the point and its time,
the coordinate or frame), the value and the tolerance. It reads numbers only; it must not import the
problem, the transcription or the solution.
"""
from __future__ import annotations

from dataclasses import dataclass, fields, replace

import numpy as np

from .._core import frame_pose, gravity

#: Default relative tolerance of verify() (times the robot's scale of each quantity).
RELATIVE = 1e-6
#: How much more a contact's position may be off at points the NLP holds only through the integration
#: (DIRCON's midpoints: the integration error, 1.2 mm for the Talos squat at N = 10, 1e-2 L by default).
BETWEEN = 1e4


@dataclass(frozen=True)
class Tolerances:
    """Absolute tolerances of verify() in SI units (see the module docstring; ``verify(tol=...)``:
    a number replaces ``relative``, a dict {field: value} replaces fields).

    torque [N m], force [N]: RNEA defect and base residual (per coordinate by its unit), cone,
    unilateral and zero-force violations of the contacts (force); length [m], angle [rad]: the
    discretization's defects of q, boundary conditions, contact height, slip and penetration where the
    NLP holds them; length_between, angle_between: the same at points held through the integration;
    speed [m/s], angular_speed [rad/s]: defects of v, boundary velocities, touchdown speed;
    quaternion: | |quaternion| - 1 |; bound: bound excess relative to max(1, |limit|).
    scales: (L [m], F [N], torque scale [N m]) they were derived from."""

    relative: float
    torque: float
    force: float
    length: float
    angle: float
    length_between: float
    angle_between: float
    speed: float
    angular_speed: float
    quaternion: float
    bound: float
    scales: tuple = ()

    def of(self, units) -> np.ndarray:
        """The tolerances of coordinates of the given units ("N m", "N", "m", "rad", "m/s", "rad/s", "1")."""
        table = {"N m": self.torque, "N": self.force, "m": self.length, "rad": self.angle, "m/s": self.speed,
                 "rad/s": self.angular_speed, "1": self.quaternion}
        return np.array([table[u] for u in units], dtype=float)


def robot_size(model, q) -> float:
    """L [m]: the diagonal of the box holding every frame origin at configuration q (at least 1e-3 m)."""
    origins = np.array([frame_pose(model, q, f)[:3, 3] for f in model.frame_names])
    return max(float(np.linalg.norm(np.ptp(origins, axis=0))), 1e-3)


def tolerances(model, q, tau, joint_units, T: float, tol=None) -> Tolerances:
    """The Tolerances of a plan of ``model`` with configurations q (P, nq) and torques tau (P, nv) over
    T [s]; joint_units: "m" or "rad" per moving joint (after a floating base's 6 coordinates);
    tol: None, a relative tolerance, or a dict of fields to replace (a Tolerances is returned as it is)."""
    if isinstance(tol, Tolerances):
        return tol
    relative = RELATIVE
    if tol is not None and not isinstance(tol, dict):
        relative = float(tol)
        if not (np.isfinite(relative) and relative > 0):
            raise ValueError(f"verify: tol must be a positive number or a dict of tolerances, got {tol!r}")
    L = robot_size(model, q[0])
    F = float(model.total_mass * np.linalg.norm(model.gravity))
    joints = slice(6, None) if model.floating_base else slice(None)
    holding = float(np.abs(gravity(model, q)[:, joints]).max(initial=0.0))
    torque = max(F * L, holding, float(np.abs(tau).max(initial=0.0)))
    rate = max(1.0, 1.0 / T) if np.isfinite(T) and T > 0 else 1.0
    out = Tolerances(relative=relative, torque=relative * max(torque, 1.0), force=relative * max(F, torque / L, 1.0),
                     length=relative * max(L, 1.0), angle=relative, length_between=BETWEEN * relative * L,
                     angle_between=BETWEEN * relative, speed=relative * max(L, 1.0) * rate,
                     angular_speed=relative * rate, quaternion=relative, bound=relative, scales=(L, F, torque))
    if isinstance(tol, dict):
        known = {f.name for f in fields(Tolerances)} - {"scales", "relative"}
        unknown = sorted(set(tol) - known)
        if unknown:
            raise ValueError(f"verify: unknown tolerance(s) {unknown}; known: {', '.join(sorted(known))}")
        bad = [k for k, v in tol.items() if not (isinstance(v, (int, float)) and np.isfinite(v) and v >= 0)]
        if bad:
            raise ValueError(f"verify: tolerance {bad[0]!r} must be a finite number >= 0, got {tol[bad[0]]!r}")
        out = replace(out, **{k: float(v) for k, v in tol.items()})
    return out


def units(model, floating: bool, joint_types) -> tuple[list, list, list]:
    """(units of q's entries, of v's, of tau's) from the moving joints' types (a ball joint: a unit
    quaternion (4 entries), an angular velocity and a torque (3 each); prismatic: m; else rad)."""
    q, v, tau = [], [], []
    for t in joint_types:
        if t == "spherical":
            q, v, tau = q + ["1"] * 4, v + ["rad/s"] * 3, tau + ["N m"] * 3
        else:
            u = "m" if t == "prismatic" else "rad"
            q, v, tau = q + [u], v + [u + "/s"], tau + ["N" if t == "prismatic" else "N m"]
    if not floating:
        return q, v, tau
    return ["m"] * 3 + ["1"] * 4 + q, ["m/s"] * 3 + ["rad/s"] * 3 + v, ["N"] * 3 + ["N m"] * 3 + tau


def where(t: float, midpoint: bool, T: float, N: int) -> str:
    """The point at time t [s] in words: "knot k (t = ... s)" or "the midpoint of interval k (t = ... s)"."""
    h = T / N
    if midpoint:
        return f"an interior point of interval {min(int(np.floor(t / h)), N - 1)} (t = {t:.4g} s)"
    return f"knot {int(round(t / h))} (t = {t:.4g} s)"


def excess(quantity: str, values, tol, places, names, unit: str) -> str | None:
    """The failure sentence of measurements ``values`` (P, n) (or (P,)) against tolerances ``tol``
    (broadcast to them; NaN counts as failed), or None when every entry is within: the worst entry
    relative to its tolerance, at ``places[i]`` (words for row i) and ``names[j]`` (column j; None for
    (P,) values), and how many other entries fail."""
    values = np.abs(np.asarray(values, dtype=float))
    if values.size == 0:
        return None
    column = values.ndim == 1
    tol = np.asarray(tol, dtype=float)
    if column and tol.ndim == 1:
        tol = tol[:, None]
    values = values.reshape(len(values), -1)
    tol = np.broadcast_to(tol, values.shape)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(np.isnan(values), np.inf, values / np.where(tol > 0, tol, np.inf))
        ratio = np.where((tol == 0) & (values > 0), np.inf, ratio)
    bad = ratio > 1.0
    if not bad.any():
        return None
    i, j = np.unravel_index(np.argmax(np.where(bad, ratio, -1.0)), ratio.shape)
    unit_text = unit if isinstance(unit, str) else unit[j]
    unit_text = "" if unit_text == "1" else unit_text  # (a ratio: no unit)
    name = "" if column or names is None else f", {names[j]}"
    more = int(bad.sum()) - 1
    return (f"{quantity} {values[i, j]:.3g} {unit_text} at {places[i]}{name} (tolerance {tol[i, j]:.3g} "
            f"{unit_text})" + (f"; {more} more entr{'y' if more == 1 else 'ies'} beyond it" if more else ""))
