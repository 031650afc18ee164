"""pyoptc.symbolic: the CasADi mirror of the C++ dynamics core.

The same recursions as cpp/src (forward kinematics, RNEA, ABA, CRBA, energy), written on
CasADi scalars from the parameters of a C++ ``pyoptc.Model``, so both describe the same robot.

Two ways to use it:

- ``fns = pyoptc.symbolic.functions(model)``: named ``casadi.Function`` objects (SX graphs)
  ``fns.rnea(q, v, a) -> tau``, ``fns.aba(q, v, tau) -> a``, ``fns.crba(q) -> M``,
  ``fns.gravity(q)``, ``fns.nonlinear_effects(q, v)``, ``fns.kinetic_energy(q, v)``,
  ``fns.potential_energy(q)``, ``fns.center_of_mass(q)``, ``fns.euler_lagrange(q, v, a)``,
  ``fns.frame_pose("tool0")(q) -> (4, 4)``, ``fns.frame_jacobian("tool0")(q) -> (6, nv)``,
  ``fns.frame_velocity("tool0")(q, v)``, ``fns.frame_acceleration("tool0")(q, v, a)``,
  ``fns.com_jacobian(q)``, ``fns.centroidal_momentum_matrix(q)``, ``fns.centroidal_momentum(q, v)``,
  ``fns.centroidal_momentum_rate(q, v, a)``,
  ``fns.constrained_dynamics(frames, kind)(q, v, tau) -> (a, forces)``,
  ``fns.impulse_dynamics(frames, kind)(q, v_minus, restitution) -> (v_plus, impulses)``.
  Embed them in optimization problems: they accept DM/numpy, SX and MX arguments.
- Plain functions with the signatures of the C++ bindings, on SX, MX or numpy inputs:
  ``pyoptc.symbolic.rnea(model, q, v, a, fext=None)`` etc. Symbolic inputs give a symbolic
  result of the same type; numeric inputs give numpy arrays (floats for energies).

Conventions are the C++ ones (docs/conventions.md): q (nq,), v / a / tau (nv,); a floating base has
q = [x y z qx qy qz qw, joints] (quaternion normalized before use) and v = [linear, angular]
in the base frame; Jacobian rows and wrenches are [linear; angular]; SI units.

The mirror builds CasADi expressions from a model's parameters: it must not call the C++
algorithms it mirrors (the tests and pyoptc.crosscheck compare the two) or import the OCP.
"""

from __future__ import annotations

import casadi as cs
import numpy as np

from .aba import check_mass_matrix
from .catalog import functions
from .functions import Functions
from .kinematics import REFERENCES  # noqa: F401  ("world_aligned", "local", "world"; also "local_world_aligned")
from .model import SymbolicModel

__all__ = [
    "Functions",
    "SymbolicModel",
    "aba",
    "center_of_mass",
    "centroidal_momentum",
    "centroidal_momentum_matrix",
    "centroidal_momentum_rate",
    "com_jacobian",
    "constrained_dynamics",
    "crba",
    "euler_lagrange",
    "frame_acceleration",
    "frame_jacobian",
    "frame_pose",
    "frame_velocity",
    "functions",
    "gravity",
    "impulse_dynamics",
    "kinetic_energy",
    "nonlinear_effects",
    "potential_energy",
    "rnea",
]

_SYMBOLIC = (cs.SX, cs.MX)


def _argument(x, name, n):
    """x as a casadi matrix or a float64 numpy vector of n entries; ValueError naming a bad size."""
    if isinstance(x, _SYMBOLIC + (cs.DM,)):
        if x.shape not in ((n, 1), (1, n)):
            raise ValueError(f"{name} has shape {x.shape}, expected ({n}, 1)")
        return x
    if np.iscomplexobj(x):
        raise ValueError(f"{name} is complex: give real numbers (the imaginary part would be dropped)")
    try:
        arr = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an array of {n} numbers or a casadi SX/MX/DM vector") from None
    if arr.shape not in ((n,), (n, 1)):
        raise ValueError(f"{name} has shape {arr.shape}, expected ({n},)")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains a non-finite value")
    return arr.reshape(n)


def _call(function, args, shape):
    """function(*args): symbolic if any argument is SX / MX, else numpy of `shape` (() -> float)."""
    out = function(*args)
    if any(isinstance(x, _SYMBOLIC) for x in args):
        return out
    out = np.array(out, dtype=float)
    return float(out.reshape(())) if shape == () else out.reshape(shape)


def _wrenches(fns, fext):
    if not isinstance(fext, dict):
        raise ValueError("fext must be a dict {link name: wrench (6,) [fx, fy, fz, tx, ty, tz] in that link's frame}")
    for name in fext:
        fns.model.frame(name)  # ValueError naming an unknown frame
    return tuple(fext), [_argument(w, f"fext[{name!r}]", 6) for name, w in fext.items()]


def rnea(model, q, v, a, fext=None):
    """Inverse dynamics tau (nv,) = M(q) a + C(q, v) v + g(q) - sum J^T fext [N m | N].

    q (nq,), v (nv,), a (nv,): numpy, casadi SX or MX. fext: optional {link name: wrench (6,)
    [fx, fy, fz, tx, ty, tz] acting on that link at its origin, in its frame}."""
    fns = functions(model)
    args = [_argument(q, "q", fns.nq), _argument(v, "v", fns.nv), _argument(a, "a", fns.nv)]
    if fext:
        frames, wrenches = _wrenches(fns, fext)
        return _call(fns.rnea_with_forces(frames), args + wrenches, (fns.nv,))
    return _call(fns.rnea, args, (fns.nv,))


def aba(model, q, v, tau, fext=None):
    """Forward dynamics a (nv,) = M(q)^-1 (tau - C(q, v) v - g(q) + sum J^T fext), O(n).

    q (nq,), v (nv,), tau (nv,); fext as in rnea. Numeric inputs at a singular mass matrix raise
    the ValueError of the C++ aba (naming the joint, the same pivot test); a symbolic graph cannot."""
    fns = functions(model)
    args = [_argument(q, "q", fns.nq), _argument(v, "v", fns.nv), _argument(tau, "tau", fns.nv)]
    if not any(isinstance(x, _SYMBOLIC) for x in args):
        fns.check_mass_matrix(args[0])
    if fext:
        frames, wrenches = _wrenches(fns, fext)
        return _call(fns.aba_with_forces(frames), args + wrenches, (fns.nv,))
    return _call(fns.aba, args, (fns.nv,))


def crba(model, q):
    """Joint-space mass matrix M(q) (nv, nv), symmetric."""
    fns = functions(model)
    return _call(fns.crba, [_argument(q, "q", fns.nq)], (fns.nv, fns.nv))


def gravity(model, q):
    """Generalized gravity g(q) = rnea(q, 0, 0), (nv,)."""
    fns = functions(model)
    return _call(fns.gravity, [_argument(q, "q", fns.nq)], (fns.nv,))


def nonlinear_effects(model, q, v):
    """h(q, v) = C(q, v) v + g(q) = rnea(q, v, 0), (nv,)."""
    fns = functions(model)
    return _call(fns.nonlinear_effects, [_argument(q, "q", fns.nq), _argument(v, "v", fns.nv)], (fns.nv,))


def frame_pose(model, q, frame):
    """Pose (4, 4) of a link frame in the world; translation in m."""
    fns = functions(model)
    f = fns.frame_pose(frame)
    return _call(f, [_argument(q, "q", fns.nq)], (4, 4))


def frame_jacobian(model, q, frame, reference="world_aligned"):
    """Frame Jacobian (6, nv), rows [linear; angular]: [v_frame; w] = J v.

    reference: "world_aligned" (velocity of the frame origin, world axes; default), "local"
    (frame axes), "world" (spatial velocity at the world origin)."""
    fns = functions(model)
    f = fns.frame_jacobian(frame, reference)
    return _call(f, [_argument(q, "q", fns.nq)], (6, fns.nv))


def frame_velocity(model, q, v, frame, reference="local"):
    """Spatial velocity (6,) [linear; angular] of a frame, as pyoptc.frame_velocity. reference: "local"
    (default), "world_aligned" (= "local_world_aligned") or "world"."""
    fns = functions(model)
    f = fns.frame_velocity(frame, reference)
    return _call(f, [_argument(q, "q", fns.nq), _argument(v, "v", fns.nv)], (6,))


def frame_acceleration(model, q, v, a, frame, reference="local", classical=False):
    """Spatial acceleration (6,) [linear; angular] of a frame (gravity not included), as
    pyoptc.frame_acceleration; classical=True adds w x v to the linear part."""
    fns = functions(model)
    f = fns.frame_acceleration(frame, reference, classical)
    return _call(f, [_argument(q, "q", fns.nq), _argument(v, "v", fns.nv), _argument(a, "a", fns.nv)], (6,))


def com_jacobian(model, q):
    """Center-of-mass Jacobian (3, nv): d center_of_mass / dt = J v."""
    fns = functions(model)
    return _call(fns.com_jacobian, [_argument(q, "q", fns.nq)], (3, fns.nv))


def centroidal_momentum_matrix(model, q):
    """Centroidal momentum matrix A_G (6, nv): [linear; angular about the center of mass] = A_G v."""
    fns = functions(model)
    return _call(fns.centroidal_momentum_matrix, [_argument(q, "q", fns.nq)], (6, fns.nv))


def centroidal_momentum(model, q, v):
    """Centroidal momentum h_G = A_G v (6,)."""
    fns = functions(model)
    return _call(fns.centroidal_momentum, [_argument(q, "q", fns.nq), _argument(v, "v", fns.nv)], (6,))


def centroidal_momentum_rate(model, q, v, a):
    """dh_G/dt = A_G a + dA_G/dt v (6,); a = 0 gives the bias dA_G/dt v."""
    fns = functions(model)
    args = [_argument(q, "q", fns.nq), _argument(v, "v", fns.nv), _argument(a, "a", fns.nv)]
    return _call(fns.centroidal_momentum_rate, args, (6,))


def kinetic_energy(model, q, v):
    """Kinetic energy 1/2 v^T M(q) v [J]."""
    fns = functions(model)
    return _call(fns.kinetic_energy, [_argument(q, "q", fns.nq), _argument(v, "v", fns.nv)], ())


def potential_energy(model, q):
    """Gravitational potential energy -sum m g . c [J] of all links."""
    fns = functions(model)
    return _call(fns.potential_energy, [_argument(q, "q", fns.nq)], ())


def center_of_mass(model, q):
    """Center of mass (3,) [m] of all links, world frame."""
    fns = functions(model)
    return _call(fns.center_of_mass, [_argument(q, "q", fns.nq)], (3,))


def euler_lagrange(model, q, v, a):
    """tau (nv,) from the Euler-Lagrange equations of L = 1/2 v^T M(q) v - U(q), by CasADi
    automatic differentiation (an independent check of rnea). Fixed base only."""
    fns = functions(model)
    args = [_argument(q, "q", fns.nq), _argument(v, "v", fns.nv), _argument(a, "a", fns.nv)]
    return _call(fns.euler_lagrange, args, (fns.nv,))


def _contact_call(function, args, nv, rows):
    """(x (nv,), forces (rows)) of a contact Function: symbolic for SX / MX arguments, else numpy arrays."""
    x, lam = function(*args)
    if any(isinstance(a, _SYMBOLIC) for a in args):
        return x, lam
    return np.array(x, dtype=float).reshape(nv), np.array(lam, dtype=float).reshape(rows)


def constrained_dynamics(model, q, v, tau, frames, kind="point"):
    """(a (nv,), forces (len(frames), 3 | 6)) with the frames held fixed, as pyoptc.constrained_dynamics
    (world-aligned forces; regular contact sets only: the C++ side has the proximal fallback)."""
    fns = functions(model)
    f = fns.constrained_dynamics(frames, kind)
    args = [_argument(q, "q", fns.nq), _argument(v, "v", fns.nv), _argument(tau, "tau", fns.nv)]
    if not any(isinstance(x, _SYMBOLIC) for x in args):
        fns.check_mass_matrix(args[0])
    return _contact_call(f, args, fns.nv, f.size_out(1))


def impulse_dynamics(model, q, v_minus, frames, restitution=0.0, kind="point"):
    """(v_plus (nv,), impulses (len(frames), 3 | 6)) with J v_plus = -restitution J v_minus, as
    pyoptc.impulse_dynamics."""
    fns = functions(model)
    f = fns.impulse_dynamics(frames, kind)
    args = [_argument(q, "q", fns.nq), _argument(v_minus, "v_minus", fns.nv), restitution]
    if not any(isinstance(x, _SYMBOLIC) for x in args):
        fns.check_mass_matrix(args[0])
    return _contact_call(f, args, fns.nv, f.size_out(1))
