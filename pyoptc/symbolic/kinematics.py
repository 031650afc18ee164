"""Forward kinematics, frame poses and Jacobians, center of mass (twin of cpp/src/kinematics.cpp). It
builds expressions only and must not call the C++ core or import the OCP.

q is a sequence of nq scalars; results are nested tuples of scalars (see functions.py for
casadi.Function wrappers).
"""

from __future__ import annotations

from . import algebra as al
from .joint import joint_placement
from .spatial import transform_to_parent

REFERENCES = ("world_aligned", "local", "world")


def forward_kinematics(model, data, q):
    """Xup[i] = XJ(q_i) Xtree[i];  X0[i] = Xup[i] X0[parent]  (world -> body)."""
    for i in range(model.n_bodies()):
        p = model.parent[i]
        data.Xup[i] = joint_placement(model, i, q)
        data.X0[i] = data.Xup[i].evaluated() if p < 0 else data.Xup[i] * data.X0[p]


def frame_placement(model, data, frame):
    """world -> frame (a Transform), after forward_kinematics."""
    body, X = model.frame(frame)
    return X if body < 0 else X * data.X0[body]


def frame_pose(model, data, frame):
    """Pose (4x4 nested tuples) of a frame in the world, after forward_kinematics; translation in m."""
    return frame_placement(model, data, frame).pose()


def frame_jacobian(model, data, frame, reference="world_aligned"):
    """Frame Jacobian, 6 rows [linear; angular] x nv columns, after forward_kinematics.

    world_aligned: velocity of the frame origin and angular velocity, world axes;
    local: the same in the frame's axes; world: spatial velocity at the world origin."""
    if reference not in REFERENCES:
        raise ValueError(f"unknown reference '{reference}' (expected world_aligned, local or world)")
    J = [[0.0] * model.nv for _ in range(6)]
    X0f = frame_placement(model, data, frame)
    p = X0f.r  # frame origin in the world
    R = X0f.rotation()  # frame orientation in the world
    j = model.frame(frame)[0]
    while j >= 0:
        for k in range(model.idx_v[j], model.idx_v[j] + model.nv_joint[j]):
            s = data.X0[j].apply_inverse(model.S[k])  # column of S in world coordinates
            lin, ang = s.v, s.w
            if reference != "world":
                lin = al.vadd(lin, al.cross(s.w, p))  # velocity of the point p: v_O + w x p
            if reference == "local":
                lin, ang = al.tmatvec(R, lin), al.tmatvec(R, ang)
            for row, x in enumerate(lin + ang):
                J[row][k] = x
        j = model.parent[j]
    return J


def center_of_mass(model, data):
    """Center of mass of all links in the world (3 scalars) [m], after forward_kinematics."""
    mass = model.root_inertia.m
    moment = model.root_inertia.h  # root frame = world
    for i in range(model.n_bodies()):
        mass += model.I[i].m
        moment = al.vadd(moment, transform_to_parent(data.X0[i], model.I[i]).h)
    return al.vscale(1.0 / mass, moment) if mass > 0 else al.ZERO3
