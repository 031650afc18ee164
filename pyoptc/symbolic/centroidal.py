"""Center-of-mass Jacobian and centroidal momentum (twin of cpp/src/centroidal.cpp): [linear; angular
about the center of mass], world axes (Orin, Goswami and Lee 2013). It builds expressions only and
must not call the C++ core or import the OCP.

All three are sums over the bodies moved to the world origin and then to the center of mass c (a
force (n_O, f) at the origin has the moment n_O - c x f about c): the momentum sum X0^T I v, its rate
sum X0^T (I a + v x* I v), and the matrix by one inward pass of composite inertias, column k of a dof
of body i being IC_i S_k.
"""

from __future__ import annotations

from . import algebra as al
from .kinematics import center_of_mass
from .spatial import Force, cross, transform_to_parent


def _about(f0, c):
    """[f; n_O - c x f] (6 scalars): a force at the world origin about the point c."""
    return f0.f + al.vsub(f0.n, al.cross(c, f0.f))


def com_jacobian(model, data):
    """J_com (3 x nv nested lists): d com / dt = J_com v, after forward_kinematics."""
    J = [[0.0] * model.nv for _ in range(3)]
    mass = model.total_mass()
    if not mass > 0.0:
        return J
    # per subtree: mass m and first moment h = m c (world), inward; column k of a dof of body i:
    #   (m_i v_O + w x h_i) / mass,  (w, v_O) = S_k in world coordinates at the world origin
    m = [I.m for I in model.I]
    h = [transform_to_parent(data.X0[i], model.I[i]).h for i in range(model.n_bodies())]
    for i in reversed(range(model.n_bodies())):
        for k in range(model.idx_v[i], model.idx_v[i] + model.nv_joint[i]):
            s = data.X0[i].apply_inverse(model.S[k])
            col = al.vscale(1.0 / mass, al.vadd(al.vscale(m[i], s.v), al.cross(s.w, h[i])))
            for row in range(3):
                J[row][k] = col[row]
        p = model.parent[i]
        if p >= 0:
            m[p], h[p] = m[p] + m[i], al.vadd(h[p], h[i])
    return J


def centroidal_momentum_matrix(model, data):
    """A_G (6 x nv nested lists), after forward_kinematics: h_G = A_G v."""
    c = center_of_mass(model, data)
    A = [[0.0] * model.nv for _ in range(6)]
    IC = list(model.I)
    for i in reversed(range(model.n_bodies())):
        # column k = IC_i S_k, moved to the world origin, then about c
        for k in range(model.idx_v[i], model.idx_v[i] + model.nv_joint[i]):
            col = _about(data.X0[i].apply_transpose(IC[i] * model.S[k]), c)
            for row in range(6):
                A[row][k] = col[row]
        p = model.parent[i]
        if p >= 0:
            IC[p] = IC[p] + transform_to_parent(data.Xup[i], IC[i])
    return A


def centroidal_momentum(model, data):
    """h_G = A_G v (6 scalars), after forward_kinematics_motion."""
    h0 = Force.Zero()
    for i in range(model.n_bodies()):
        h0 = h0 + data.X0[i].apply_transpose(model.I[i] * data.v[i])
    return _about(h0, center_of_mass(model, data))


def centroidal_momentum_rate(model, data):
    """dh_G/dt = A_G a + dA_G/dt v (6 scalars), after forward_kinematics_motion."""
    f0 = Force.Zero()
    for i in range(model.n_bodies()):
        I, v = model.I[i], data.v[i]
        f0 = f0 + data.X0[i].apply_transpose(I * data.a[i] + cross(v, I * v))
    return _about(f0, center_of_mass(model, data))
