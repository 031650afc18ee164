"""Kinetic and potential energy (twin of cpp/src/energy.cpp). Scalars in J. It builds expressions only
and must not call the C++ core or import the OCP."""

from __future__ import annotations

from . import algebra as al
from .joint import joint_placement, joint_velocity
from .kinematics import center_of_mass, forward_kinematics
from .spatial import dot


def kinetic_energy(model, data, q, v):
    """T = sum_i 1/2 v_i . I_i v_i + 1/2 v^T diag(armature) v  (q: nq scalars, v: nv scalars)."""
    T = al.mul(0.5, al.dot(v, [al.mul(model.armature[k], v[k]) for k in range(model.nv)]))  # rotors
    for i in range(model.n_bodies()):
        p = model.parent[i]
        data.Xup[i] = joint_placement(model, i, q)
        vJ = joint_velocity(model, i, v)
        data.v[i] = vJ if p < 0 else data.Xup[i].apply(data.v[p]) + vJ
        T = al.add(T, al.mul(0.5, dot(data.v[i], model.I[i] * data.v[i])))
    return T


def potential_energy(model, data, q):
    """U = -m g . c  (total mass m, center of mass c)."""
    forward_kinematics(model, data, q)
    return al.neg(al.mul(model.total_mass(), al.dot(model.gravity, center_of_mass(model, data))))
