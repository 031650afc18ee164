"""Euler-Lagrange equations by CasADi automatic differentiation: an independent derivation of
inverse dynamics, for checking RNEA. It must not use the recursions it checks (only the energies).

L(q, v) = 1/2 v^T M(q) v - U(q)  (M from crba, U from potential_energy; Lynch & Park, *Modern Robotics*, sec. 8.1)
tau = d/dt (dL/dv) - dL/dq + friction(v)
    = (d(dL/dv)/dq) v + (d(dL/dv)/dv) a - dL/dq + friction(v)      (fixed base: qdot = v)

(friction, when the model applies it, is the one non-conservative generalized force; M includes
the rotor inertias.)
"""

from __future__ import annotations

import casadi as cs

from . import algebra as al
from .crba import crba
from .data import Data
from .energy import potential_energy
from .friction import friction_torque


def lagrangian(model, q, v):
    """L = 1/2 v^T M(q) v - U(q) [J]; q (nq, 1), v (nv, 1) casadi.SX."""
    M = al.matrix(crba(model, Data(model), al.elements(q)))
    U = cs.SX(potential_energy(model, Data(model), al.elements(q)))
    return 0.5 * cs.mtimes([v.T, M, v]) - U


def euler_lagrange(model, q, v, a):
    """tau (nv, 1) casadi.SX from q (nq, 1), v (nv, 1), a (nv, 1) casadi.SX symbols; fixed base only."""
    if model.nq != model.nv:
        raise ValueError(
            "euler_lagrange needs coordinates with qdot = v: with a floating base or a spherical joint "
            "qdot != v (quaternion), so d/dt(dL/dv) - dL/dq is not the generalized force"
        )
    L = lagrangian(model, q, v)
    dL_dv = cs.gradient(L, v)
    friction = al.column([friction_torque(model, k, v[k]) for k in range(model.nv)])
    return cs.jtimes(dL_dv, q, v) + cs.jtimes(dL_dv, v, a) - cs.gradient(L, q) + friction
