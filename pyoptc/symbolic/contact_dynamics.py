"""Constrained and impulse dynamics of held frames (twin of cpp/src/contact_dynamics.cpp): the C++ passes on
CasADi scalars; it builds expressions only and must not call the C++ core or import the OCP.

With a_free = M^-1 (tau - h) and G = J M^-1 J^T (M = L^T D L, tree_factorization.py), the KKT system
of M a + h = tau + J^T lambda, J a + Jdot v = 0 reduces to G lambda = -(J a_free + Jdot v),
a = a_free + M^-1 J^T lambda. h and Jdot v come from one RNEA at a = 0 (its classical body
accelerations, gravity taken out again); rows and forces are world-aligned, per frame [force] (point)
or [force; moment about the origin] (surface), and "surface" holds the frame's spatial acceleration
at 0 (Pinocchio's CONTACT_6D), as in C++. The C++ side falls back on Pinocchio's proximal algorithm for
redundant sets; a graph has no branch: here G is solved by its Cholesky factor (regular sets only).
"""

from __future__ import annotations

import casadi as cs

from . import algebra as al
from .crba import crba
from .kinematics import forward_kinematics, frame_jacobian
from .rnea import rnea
from .spatial import centripetal
from .tree_factorization import dof_tree, factor_ltdl, solve_l, solve_lt, solve_ltdl

KINDS = {"point": 3, "surface": 6}  # rows per frame


def check_held_frames(model, frames, kind):
    """The ValueErrors of the C++ check_held_frames (and an unknown kind or frame)."""
    if kind not in KINDS:
        raise ValueError(f"unknown contact kind '{kind}' (expected 'point' or 'surface')")
    if not frames:
        raise ValueError("no frames to hold: give at least one contact frame")
    for k, name in enumerate(frames):
        if model.frame(name)[0] < 0:
            raise ValueError(f"contact frame '{name}' is fixed to the world (no joint moves it): holding it "
                             "constrains nothing; give frames of moving links")
        if name in frames[:k]:
            raise ValueError(f"contact frame '{name}' is listed twice")


def held_frame_jacobian(model, data, frame, kind):
    """The frame's rows of J (world-aligned), after forward_kinematics."""
    return frame_jacobian(model, data, frame, "world_aligned")[: KINDS[kind]]


def frame_drift(model, data, frame, kind, Jf, v):
    """The frame's acceleration at a = 0 (its rows of Jdot v), after rnea(q, v, 0) and forward_kinematics."""
    body, X = model.frame(frame)
    X0, r, w, ab = data.X0[body], X.r, data.v[body].w, data.a[body]
    # pdd = E^T (a_o + alpha x r + w x (w x r)) + g: the classical acceleration of the origin, world axes
    pdd = al.vadd(al.tmatvec(X0.E, al.vadd(al.vadd(ab.v, al.cross(ab.w, r)), centripetal(w, r))), model.gravity)
    if kind == "point":
        return list(pdd)
    # the frame's spatial acceleration at its origin: (pdd - omega x pd, alpha), world axes
    omega = al.tmatvec(X0.E, w)
    pd = tuple(al.dot(row, v) for row in Jf[:3])
    return list(al.vsub(pdd, al.cross(omega, pd))) + list(al.tmatvec(X0.E, ab.w))


def factor_mass_matrix(model, data, q):
    """(parent, LD): crba(q) factored as L^T D L."""
    parent, _ = dof_tree(model)
    return parent, factor_ltdl(parent, [list(row) for row in crba(model, data, q)])


def free_acceleration(parent, LD, tau, h):
    """M^-1 (tau - h) as a list of nv scalars."""
    return [row[0] for row in solve_ltdl(parent, LD, [[al.sub(t, x)] for t, x in zip(tau, h)])]


def delassus(parent, LD, J):
    """(W, G): W = J L^-1 D^-1/2 (per dof, the m rows' entries) and G = J M^-1 J^T = W W^T (SX)."""
    W = solve_lt(parent, LD, [[row[k] for row in J] for k in range(len(LD))])
    W = [[al.div(w, al.sqrt(LD[k][k])) for w in W[k]] for k in range(len(LD))]
    Wm = al.matrix(W)  # (nv, m)
    return W, cs.mtimes(Wm.T, Wm)


def contact_response(parent, LD, W, lam):
    """M^-1 J^T lambda = L^-1 D^-1/2 W^T lambda, a list of nv scalars."""
    x = [[al.div(al.total([al.mul(w, l) for w, l in zip(W[k], lam)]), al.sqrt(LD[k][k]))] for k in range(len(LD))]
    return [row[0] for row in solve_l(parent, LD, x)]


def solve_contact_system(G, b):
    """lambda = -G^-1 b by the Cholesky factor G = R^T R (the C++ direct path)."""
    R = cs.chol(G)
    return -al.back_substitution(R, al.forward_substitution(R.T, b))


def constrained_dynamics(model, data, q, v, tau, frames, kind="point"):
    """(a (nv,), lambda (rows,)) as SX for the element lists q, v, tau; frames held fixed (J a = -Jdot v)."""
    check_held_frames(model, frames, kind)
    zero = [0.0] * model.nv
    h = rnea(model, data, q, v, zero)  # h, and the body accelerations at a = 0 and angular velocities
    forward_kinematics(model, data, q)
    J, drift = [], []
    for frame in frames:
        Jf = held_frame_jacobian(model, data, frame, kind)
        J += Jf
        drift += frame_drift(model, data, frame, kind, Jf, v)
    parent, LD = factor_mass_matrix(model, data, q)
    a_free = free_acceleration(parent, LD, tau, h)
    b = al.column([al.add(al.dot(row, a_free), d) for row, d in zip(J, drift)])  # J a_free + Jdot v
    W, G = delassus(parent, LD, J)
    lam = solve_contact_system(G, b)
    response = contact_response(parent, LD, W, al.elements(lam))
    return al.column([al.add(x, y) for x, y in zip(a_free, response)]), lam


def impulse_dynamics(model, data, q, v_minus, frames, restitution, kind="point"):
    """(v_plus (nv,), impulses (rows,)) as SX: J v_plus = -restitution J v_minus."""
    check_held_frames(model, frames, kind)
    forward_kinematics(model, data, q)
    J = []
    for frame in frames:
        J += held_frame_jacobian(model, data, frame, kind)
    b = al.column([al.mul(al.add(1.0, restitution), al.dot(row, v_minus)) for row in J])
    parent, LD = factor_mass_matrix(model, data, q)
    W, G = delassus(parent, LD, J)
    lam = solve_contact_system(G, b)
    response = contact_response(parent, LD, W, al.elements(lam))
    return al.column([al.add(x, y) for x, y in zip(v_minus, response)]), lam
