"""Forward kinematics (placements; velocities and accelerations), frame poses, Jacobians, velocities and
accelerations, center of mass (twin of cpp/src/kinematics.cpp). It builds expressions only and must
not call the C++ core or import the OCP.

q is a sequence of nq scalars; results are nested tuples of scalars (see functions.py for
casadi.Function wrappers).
"""

from __future__ import annotations

from . import algebra as al
from .joint import joint_placement, joint_velocity
from .spatial import Motion, cross, transform_to_parent

REFERENCES = ("world_aligned", "local", "world")
ALIASES = {"local_world_aligned": "world_aligned"}  # Pinocchio's name of world_aligned


def reference_name(reference):
    """The reference's name in REFERENCES ("local_world_aligned" is "world_aligned"); ValueError otherwise."""
    name = ALIASES.get(reference, reference)
    if name not in REFERENCES:
        raise ValueError(f"unknown reference '{reference}' (expected local, world_aligned (= local_world_aligned) "
                         "or world)")
    return name


def forward_kinematics(model, data, q):
    """Xup[i] = XJ(q_i) Xtree[i];  X0[i] = Xup[i] X0[parent]  (world -> body)."""
    for i in range(model.n_bodies()):
        p = model.parent[i]
        data.Xup[i] = joint_placement(model, i, q)
        data.X0[i] = data.Xup[i].evaluated() if p < 0 else data.Xup[i] * data.X0[p]


def forward_kinematics_motion(model, data, q, v, a):
    """Second order: also v_i = Xup v_p + S qd, a_i = Xup a_p + S qdd + v_i x (S qd), body coordinates,
    gravity not included (data.v, data.a)."""
    for i in range(model.n_bodies()):
        p = model.parent[i]
        Xup = data.Xup[i] = joint_placement(model, i, q)
        vJ = joint_velocity(model, i, v)
        # v_i = Xup v_p + vJ,  a_i = Xup a_p + S qdd + v_i x vJ
        data.v[i] = vJ if p < 0 else Xup.apply(data.v[p]) + vJ
        data.a[i] = (Motion() if p < 0 else Xup.apply(data.a[p])) + joint_velocity(model, i, a) + cross(data.v[i], vJ)
        data.X0[i] = Xup.evaluated() if p < 0 else Xup * data.X0[p]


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
    reference = reference_name(reference)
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


def _in_reference(m, X0f, reference):
    """A frame's motion m (frame axes, at its origin) in `reference`, as [linear; angular] (6 scalars)."""
    if reference == "local":
        return m.to_vector()
    if reference == "world_aligned":
        R = X0f.rotation()
        return al.matvec(R, m.v) + al.matvec(R, m.w)
    return X0f.apply_inverse(m).to_vector()


def frame_velocity(model, data, frame, reference="local"):
    """Spatial velocity [linear; angular] (6 scalars) of a frame, after forward_kinematics_motion:
    local (frame axes, at its origin), world_aligned (world axes, at its origin), world (at the world origin)."""
    reference = reference_name(reference)
    body, X = model.frame(frame)
    if body < 0:  # fixed to the world
        return (0.0,) * 6
    return _in_reference(X.apply(data.v[body]), frame_placement(model, data, frame), reference)


def frame_acceleration(model, data, frame, reference="local", classical=False):
    """Spatial acceleration [linear; angular] of a frame, after forward_kinematics_motion; classical:
    the linear part plus w x v in that reference."""
    reference = reference_name(reference)
    body, X = model.frame(frame)
    if body < 0:
        return (0.0,) * 6
    X0f = frame_placement(model, data, frame)
    acc = _in_reference(X.apply(data.a[body]), X0f, reference)
    if classical:  # + w x v, both in this reference
        vel = _in_reference(X.apply(data.v[body]), X0f, reference)
        acc = al.vadd(acc[:3], al.cross(vel[3:], vel[:3])) + acc[3:]
    return acc


def center_of_mass(model, data):
    """Center of mass of all links in the world (3 scalars) [m], after forward_kinematics."""
    mass = model.root_inertia.m
    moment = model.root_inertia.h  # root frame = world
    for i in range(model.n_bodies()):
        mass += model.I[i].m
        moment = al.vadd(moment, transform_to_parent(data.X0[i], model.I[i]).h)
    return al.vscale(1.0 / mass, moment) if mass > 0 else al.ZERO3
