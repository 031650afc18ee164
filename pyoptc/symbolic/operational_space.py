"""Operational-space dynamics F = Mx xdd + Vx + Gx (twin of cpp/src/operational_space.cpp). It
builds expressions only and must not call the C++ core or import the OCP.

Lambda^-1 = J M^-1 J^T (+ damping^2 1),  Jbar^T = Lambda J M^-1,  Mx = Lambda,
Vx = Jbar^T C v - Lambda Jdot_v,  Gx = Jbar^T g  (Khatib 1987; Craig's J^-T M J^-1 for a square J).
M^-1 through the Cholesky factor M = L L^T (casadi.chol gives R = L^T): X = L^-1 J^T.
The CasADi twin does not check for singular configurations (a graph has no branch): there
Lambda is inf / NaN unless damping > 0; pyoptc.operational_space (C++) raises.
"""

from __future__ import annotations

import math

import casadi as cs

from . import algebra as al
from .coriolis import CoriolisData, coriolis_matrix
from .crba import crba
from .kinematics import frame_jacobian, frame_pose
from .rnea import gravity

PARTS = {"full": (0, 1, 2, 3, 4, 5), "position": (0, 1, 2)}


def task_rows(part):
    """"full" -> rows 0..5, "position" -> 0..2 of [vx, vy, vz, wx, wy, wz], or a list of row indices."""
    if isinstance(part, str):
        if part not in PARTS:
            raise ValueError(f"unknown part '{part}' (expected 'full', 'position' or a list of rows of "
                             "[vx, vy, vz, wx, wy, wz])")
        return PARTS[part]
    rows = tuple(int(r) for r in part)
    if not rows or len(set(rows)) != len(rows) or any(r < 0 or r > 5 for r in rows):
        raise ValueError(f"part: {list(part)} must be distinct row indices 0..5 of [vx, vy, vz, wx, wy, wz]")
    return rows


def operational_space(model, data, q, v, frame, reference="world_aligned", part="full", damping=0.0):
    """(Mx, Vx, Gx, J, Jdot_v) as SX (m x m, m, m, m x nv, m) for the element lists q, v."""
    if reference not in ("world_aligned", "local"):
        raise ValueError(f"unknown reference '{reference}' (expected world_aligned or local)")
    if not (math.isfinite(damping) and damping >= 0.0):
        raise ValueError("operational_space: damping must be finite and >= 0")
    rows = task_rows(part)
    model.frame(frame)  # ValueError naming an unknown frame
    M = al.matrix(crba(model, data, q))
    g = al.column(gravity(model, data, q))
    cd = CoriolisData(model)
    Cm = al.matrix(coriolis_matrix(model, data, cd, q, v))  # also data.X0 and cd.adot = dJ/dt v
    Cv = cs.mtimes(Cm, al.column(v))
    J6 = al.matrix(frame_jacobian(model, data, frame, reference))
    # Jdot_v: classical acceleration of the frame origin p at a = 0:
    #   pdd = adot.v + adot.w x p + w x (vo + w x p),  wd = adot.w
    T = frame_pose(model, data, frame)
    p = tuple(T[i][3] for i in range(3))
    body = model.frame(frame)[0]
    if body >= 0:
        ad, vb = cd.adot[body], cd.v[body]
        lin = al.vadd(al.vadd(ad.v, al.cross(ad.w, p)), al.cross(vb.w, al.vadd(vb.v, al.cross(vb.w, p))))
        a6 = list(lin) + list(ad.w)
    else:
        a6 = [0.0] * 6
    if reference == "local":
        R = tuple(tuple(T[i][j] for j in range(3)) for i in range(3))
        a6 = list(al.tmatvec(R, a6[0:3])) + list(al.tmatvec(R, a6[3:6]))
    J = cs.vertcat(*[J6[r, :] for r in rows])
    Jdot_v = al.column([a6[r] for r in rows])
    return task_space(M, Cv, g, J, Jdot_v, damping)


def task_space(M, Cv, g, J, Jdot_v, damping):
    """(Mx, Vx, Gx, J, Jdot_v) from the joint-space M, C v, g and the task rows J, Jdot_v (SX)."""
    m = J.shape[0]
    if M.shape[0] == 0:  # nothing moves the frame (nv = 0): J M^-1 J^T = 0, Lambda = (damping^2 I)^-1
        X = MinvJt = cs.SX(0, m)
    else:
        Lt = cs.chol(M)                                 # upper R with M = R^T R, L = R^T
        X = al.forward_substitution(Lt.T, J.T)            # L^-1 J^T
        MinvJt = al.back_substitution(Lt, X)              # M^-1 J^T = L^-T X
    Linv = cs.mtimes(X.T, X) + damping**2 * cs.SX.eye(m)
    R = cs.chol(Linv)                                   # Lambda^-1 = R^T R
    Mx = al.back_substitution(R, al.forward_substitution(R.T, cs.SX.eye(m)))
    JbarT = cs.mtimes(Mx, MinvJt.T)
    Vx = cs.mtimes(JbarT, Cv) - cs.mtimes(Mx, Jdot_v)
    Gx = cs.mtimes(JbarT, g)
    return Mx, Vx, Gx, J, Jdot_v
