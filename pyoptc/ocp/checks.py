"""Checks of what a user gives a Problem: vectors, bounds, rotations, weights, functions, URDF limits.

Each function returns the value in the form the OCP uses (float arrays of the right size, a rotation
matrix, a casadi.Function of (q, v, tau)) or raises ValueError naming what is wrong and what to do.
It must not import the problem, the transcription or the solution (the problem and the contacts use it).
"""
from __future__ import annotations

import math

import casadi as cs
import numpy as np

from .._core import Model
from .spec import Bounds


def vector(value, size: int, what: str) -> np.ndarray:
    """A finite float (size,) array (a copy: the caller's array is not kept or changed), or ValueError
    naming ``what``."""
    try:
        x = np.array(value, dtype=float)
    except (TypeError, ValueError) as error:
        raise ValueError(f"{what}: not a numeric vector ({error})") from None
    if x.ndim == 0:
        raise ValueError(f"{what}: expected a vector of size {size}, got a scalar")
    x = x.ravel() if x.ndim == 2 and 1 in x.shape else x
    if x.shape != (size,):
        raise ValueError(f"{what}: expected size {size}, got shape {np.shape(value)}")
    if not np.all(np.isfinite(x)):
        raise ValueError(f"{what}: non-finite entries at {np.flatnonzero(~np.isfinite(x)).tolist()}")
    return x


def bound_vector(value, size: int, what: str, nonnegative: bool) -> np.ndarray:
    """A (size,) bound array from a scalar or array; inf allowed, NaN not."""
    try:
        x = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{what}: expected a number or {size} numbers, got {type(value).__name__} "
                         f"{value!r:.60}") from None
    if x.ndim == 0:
        x = np.full(size, float(x))
    elif x.shape in ((size, 1), (1, size)):
        x = x.ravel()
    if x.shape != (size,):
        raise ValueError(f"{what}: expected a scalar or size {size}, got shape {np.shape(value)}")
    if np.any(np.isnan(x)):
        raise ValueError(f"{what}: NaN entries at {np.flatnonzero(np.isnan(x)).tolist()}")
    if nonnegative and np.any(x < 0):
        raise ValueError(f"{what}: negative entries at {np.flatnonzero(x < 0).tolist()} (bounds are |x| <= max)")
    return x


def rotation(orientation) -> np.ndarray:
    """(3, 3) rotation from a rotation matrix or a unit quaternion [qx, qy, qz, qw]."""
    R = np.asarray(orientation, dtype=float)
    if R.shape == (4,):
        n = np.linalg.norm(R)
        if not np.isfinite(n) or abs(n - 1.0) > 1e-6:
            raise ValueError(f"orientation quaternion [qx, qy, qz, qw] must have unit norm, got norm {n}")
        x, y, z, w = R / n
        R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                      [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                      [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    if R.shape != (3, 3) or not np.all(np.isfinite(R)):
        raise ValueError(f"orientation must be a (3, 3) rotation matrix or a quaternion (4,), got shape {R.shape}")
    if np.abs(R.T @ R - np.eye(3)).max() > 1e-6 or np.linalg.det(R) < 0:
        raise ValueError("orientation matrix is not a rotation (R^T R != I or det R < 0)")
    return R


def cost_weight(weight, what: str) -> float:
    w = float(weight)
    if not math.isfinite(w) or w < 0:
        raise ValueError(f"{what}: weight must be finite and >= 0, got {weight}")
    return w


def urdf_bounds(model: Model, q_names, v_names) -> tuple[Bounds, list[str]]:
    """Bounds from the URDF limits with the policy of pyoptc.ocp.problem's docstring, and notes on what was dropped.
    A floating base is unbounded, without a motor (tau = 0)."""
    lo = np.asarray(model.lower_position_limit, dtype=float).copy()
    hi = np.asarray(model.upper_position_limit, dtype=float).copy()
    v_max = np.asarray(model.velocity_limit, dtype=float).copy()
    tau_max = np.asarray(model.effort_limit, dtype=float).copy()
    actuated = np.asarray(model.actuated, dtype=bool)
    base_q, base_v = (7, 6) if model.floating_base else (0, 0)
    lo[:base_q], hi[:base_q] = -np.inf, np.inf
    for k in model.quaternion_indices:  # (not even a quaternion's |q_i| <= 1: the Lie-group step keeps it
        lo[k:k + 4], hi[k:k + 4] = -np.inf, np.inf  # unit, and IPOPT would relax an active bound qw <= 1 by
        # 1e-8, bound_relax_factor, making it non-unit by that much)
    v_max[:base_v], tau_max[:base_v] = np.inf, np.inf
    notes = []
    source = model.limits_source  # where the limits were given, so that the note names it
    given = {"URDF": ("the URDF's <limit effort=0>", "the URDF's <limit velocity=0>",
                      "the URDF's <limit lower == upper>"),
             "ModelBuilder": ("ModelBuilder.add_link(effort=0)", "ModelBuilder.add_link(velocity=0)",
                              "ModelBuilder.add_link(lower == upper)"),
             }.get(source, ("copy_with(effort_limit=0)", "copy_with(velocity_limit=0)",
                            "copy_with(lower_position_limit == upper_position_limit)"))
    for what, mask, names in zip(given, ((tau_max == 0) & actuated, v_max == 0, lo == hi),
                                 (v_names, v_names, q_names)):
        if np.any(mask):
            joints = ", ".join(names[i] for i in np.flatnonzero(mask))
            notes.append(f"{what} read as unspecified (unbounded), as URDF parsers write 0 for a missing "
                         f"attribute, for: {joints}; override with Problem.set_bounds (a joint without a motor "
                         "is declared passive: ModelBuilder.add_link(actuated=False) or "
                         "Model.copy_with(passive_joints=[...]))")
    tau_max[(tau_max == 0) & actuated] = np.inf
    tau_max[~actuated] = 0.0  # a passive joint: tau is fixed to 0 in the NLP (not a bound)
    v_max[v_max == 0] = np.inf
    same = lo == hi
    lo[same], hi[same] = -np.inf, np.inf
    return Bounds(lo, hi, v_max, tau_max), notes


def user_function(fn, nq: int, nv: int, what: str) -> cs.Function:
    """A casadi.Function (q, v, tau) -> column vector from a Function or a Python callable on symbols."""
    n = nq
    if isinstance(fn, cs.Function):
        if fn.n_in() != 3 or fn.n_out() != 1:
            raise ValueError(f"{what}: the Function must map (q, v, tau) to one output, got {fn}")
        sizes = [fn.size1_in(i) * fn.size2_in(i) for i in range(3)]
        if sizes != [n, nv, nv]:
            raise ValueError(f"{what}: input sizes {sizes}, expected [{n}, {nv}, {nv}] (q, v, tau)")
        return fn
    if not callable(fn):
        raise ValueError(f"{what}: expected a casadi.Function or a callable f(q, v, tau), got {type(fn).__name__}")
    for sym in (cs.SX, cs.MX):
        q, v, tau = sym.sym("q", n), sym.sym("v", nv), sym.sym("tau", nv)
        try:
            out = fn(q, v, tau)
        except Exception as error:  # an SX-incompatible expression: retry with MX
            last = error
            continue
        try:
            out = sym(out) if not isinstance(out, sym) else out
            return cs.Function(what.replace(" ", "_"), [q, v, tau], [cs.vec(out)], ["q", "v", "tau"], ["out"])
        except Exception as error:
            last = error
    raise ValueError(f"{what}: calling it on CasADi symbols (q, v, tau) failed: {last}")
