"""The configuration ODE dq/dt = qdot(q, v) (twin of cpp/src/integrate.cpp).

Joints move with v; a free-flyer base moves as dp/dt = R v_linear and dQ/dt = 1/2 Q (x) (w, 0)
(w the body-frame angular velocity). Linear in v: qdot = T(q) v, and T(q) dq is the first-order
change of q (+) dq, the tangent-space perturbation of the derivatives (derivatives.py).
"""

from __future__ import annotations

from . import algebra as al
from .joint import quaternion_rotation


def configuration_rate(model, q, v):
    """qdot (nq scalars) of q (nq scalars), v (nv scalars)."""
    qdot = [0.0] * model.nq
    for i in range(model.n_bodies()):
        iq, iv = model.idx_q[i], model.idx_v[i]
        if model.joint_type[i] != "free_flyer":
            qdot[iq] = v[iv]
            continue
        x, y, z, w = q[iq + 3 : iq + 7]
        u, om = (x, y, z), tuple(v[iv + 3 : iv + 6])
        qdot[iq : iq + 3] = al.matvec(quaternion_rotation(q[iq + 3 : iq + 7]), tuple(v[iv : iv + 3]))  # R v
        qdot[iq + 3 : iq + 6] = [al.mul(0.5, c) for c in al.vadd(al.vscale(w, om), al.cross(u, om))]  # Q (x) w / 2
        qdot[iq + 6] = al.mul(-0.5, al.dot(u, om))
    return qdot
