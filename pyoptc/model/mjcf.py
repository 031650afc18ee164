"""Models from MuJoCo's MJCF files, through MuJoCo's own compiler (``mujoco.MjModel``: positions,
orientations, inertias after ``inertiafromgeom``, joint axes, ranges, actuators), and the maps between
pyoptc's q, v, a, tau and MuJoCo's qpos, qvel, qacc, qfrc. It reads the compiled model's arrays into a
``ModelBuilder``; it parses no XML itself and must not run a dynamics algorithm.

The tree. Every MuJoCo body is a pyoptc frame of the same name, at the same place (MuJoCo's xpos,
xquat); every named site is a frame too. A body with one joint whose anchor is at its origin (and no
``ref``) is one pyoptc body; a body with several joints, or a joint off its origin, is a chain of
massless bodies, one per joint, named "<body>:<joint>", with the body's frame and mass on the last
(MuJoCo applies a body's joints in order, each about its anchor ``jnt_pos``). The bodies are taken in
MuJoCo's order, so the joints and dofs of the pyoptc model are MuJoCo's, in the same order.

Coordinates (docs/guide/dynamics.md, "MuJoCo models"): a hinge's or slide's q is MuJoCo's qpos (the angle or length
itself, ``ref`` included: the compiled geometry is at qpos0 = ref); the free joint is the floating
base, q[0:7] = [x y z qx qy qz qw] where qpos has [x y z qw qx qy qz], and v[0:6] = [linear; angular]
both in the base frame where qvel has the linear velocity in the world frame; a ball joint's q is its
quaternion [qx qy qz qw] (qpos [qw qx qy qz]), its v the angular velocity in the child frame, as
MuJoCo's. ``to_mujoco_qpos`` and the others convert.
"""
from __future__ import annotations

import os

import numpy as np

from .._core import Model, ModelBuilder

MAX_FILE_BYTES = 256 * 2**20  # an MJCF file larger than this (256 MB) is refused before MuJoCo reads it

_FREE, _BALL, _SLIDE, _HINGE = 0, 1, 2, 3  # mjtJoint
_TRN_JOINT, _TRN_JOINTINPARENT = 0, 1  # mjtTrn
_TRN_NAMES = {2: "a slider-crank", 3: "a tendon", 4: "a site", 5: "a body"}


def model_from_mjcf(path_or_xml, *, root: str | None = None, joint_friction: bool = False,
                    repair_inertia: bool = False) -> Model:
    """Load an MJCF model (a file path or the XML text) through MuJoCo's compiler (``pip install mujoco``).

    Read: hinge, slide, ball and free joints (the free joint as the floating base, one per model),
    several joints in one body, ``ref``, joint ranges (position limits), armature (rotor inertia),
    damping and frictionloss (viscous and Coulomb friction, applied with ``joint_friction=True`` as for
    URDF), gravity, and the joint actuators' force limits (``forcerange``, or ``ctrlrange`` times the gain
    of a motor), times their gear, as effort limits. With actuators in the model, a joint that none
    drives is passive (``model.actuated`` False); with none, every joint is actuated, unlimited.
    Every body and named site is a frame. Left out, each with a warning naming it: tendons, equality
    constraints, flex (and composite) bodies, joint springs, gravity compensation, fluid forces, ball
    joints' ranges (cone limits), and actuators through tendons, sites or bodies. Geometry and contacts are not read.

    root: the name of one top-level body (a child of the worldbody) whose tree alone is the model, the
    others left out with a warning (a scene's robot beside free objects); default: every body. A free
    joint on the root (then the only one) makes the floating base.

    Raises ValueError for a file MuJoCo refuses (its message), a model pyoptc cannot hold (several free
    bodies, or a free body beside other moving bodies, without ``root``), or a path that is not a regular
    file up to 256 MB."""
    mj = _compile(path_or_xml)
    return _Reader(mj, repair_inertia).model(root, joint_friction)


# --------------------------------------------------------------------------- compiling


def _compile(source):
    try:
        import mujoco
    except ImportError:
        raise ImportError("Model.from_mjcf needs MuJoCo's compiler: pip install mujoco") from None
    if isinstance(source, (bytes, bytearray)):
        source = bytes(source).decode("utf-8")
    if isinstance(source, str) and source.lstrip().startswith("<"):
        try:
            return mujoco.MjModel.from_xml_string(source)
        except ValueError as e:
            raise ValueError(f"MJCF text refused by MuJoCo's compiler: {e}") from None
    try:
        path = os.fspath(source)
    except TypeError:
        raise ValueError(f"path_or_xml must be a file path or the MJCF XML text, got {type(source).__name__}") from None
    if isinstance(path, bytes):
        path = os.fsdecode(path)
    if not os.path.isfile(path):
        raise ValueError(f"MJCF file not found or not a regular file: {path!r}")
    if os.path.getsize(path) > MAX_FILE_BYTES:
        raise ValueError(f"MJCF file {path!r} is larger than {MAX_FILE_BYTES // 2**20} MB")
    try:
        return mujoco.MjModel.from_xml_path(path)
    except ValueError as e:
        raise ValueError(f"MJCF file {path!r} refused by MuJoCo's compiler: {e}") from None


# --------------------------------------------------------------------------- poses (4x4, parent -> child)


def _pose(position=(0.0, 0.0, 0.0), wxyz=(1.0, 0.0, 0.0, 0.0)) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = _rotation(wxyz)
    T[:3, 3] = position
    return T


def _rotation(wxyz) -> np.ndarray:
    w, x, y, z = np.asarray(wxyz, dtype=float) / np.linalg.norm(wxyz)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def _axis_angle(u, angle) -> np.ndarray:
    """Pose of a rotation by `angle` [rad] about the unit axis u (Rodrigues)."""
    u = np.asarray(u, dtype=float)
    K = np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
    T = np.eye(4)
    T[:3, :3] = np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * (K @ K)
    return T


def _translation(p) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = p
    return T


# --------------------------------------------------------------------------- the reader


class _Reader:
    """The compiled MuJoCo model's arrays into a ModelBuilder, body by body in MuJoCo's order."""

    def __init__(self, mj, repair_inertia):
        self.mj = mj
        self.repair_inertia = repair_inertia
        self.warnings = []
        self.link_of = {}  # MuJoCo body id -> the pyoptc link at its frame
        self.names = set()

    def name(self, kind, i, fallback):
        import mujoco

        name = mujoco.mj_id2name(self.mj, getattr(mujoco.mjtObj, f"mjOBJ_{kind}"), i)
        return name if name else fallback

    def body_name(self, b):
        return self.name("BODY", b, "world" if b == 0 else f"body{b}")

    def joint_name(self, j):
        return self.name("JOINT", j, f"{self.body_name(self.mj.jnt_bodyid[j])}_joint{j}")

    def joints(self, b):
        adr, n = self.mj.body_jntadr[b], self.mj.body_jntnum[b]
        return list(range(adr, adr + n)) if n > 0 else []

    def inertia(self, b):
        """(mass, com, inertia about the com in body axes) of MuJoCo body b."""
        mj = self.mj
        R = _rotation(mj.body_iquat[b])
        return float(mj.body_mass[b]), np.array(mj.body_ipos[b]), R @ np.diag(mj.body_inertia[b]) @ R.T

    # ---------------------------------------------------------------- the model

    def model(self, root_name, joint_friction):
        mj = self.mj
        self.note_left_out()
        kept = self.kept_tree(root_name)
        root = self.floating_root(kept)
        if root is None:
            builder = ModelBuilder(self.body_name(0), repair_inertia=self.repair_inertia)
            self.link_of[0] = self.body_name(0)
        else:
            mass, com, inertia = self.inertia(root)
            builder = ModelBuilder(self.body_name(root), mass=mass, com=com, inertia=inertia,
                                   repair_inertia=self.repair_inertia)
            self.link_of[root] = self.body_name(root)
        self.names.add(next(iter(self.link_of.values())))
        builder.set_limits_source("MJCF")
        efforts, actuated = self.actuation()
        for b in range(1, mj.nbody):
            if b == root or b not in kept or mj.body_parentid[b] not in self.link_of:
                continue  # the floating root, or left out
            self.add_body(builder, b, efforts, actuated)
        for s in range(mj.nsite):
            self.add_site(builder, s)
        for w in self.warnings:
            builder.warn(w)
        gravity = np.zeros(3) if mj.opt.disableflags & _disable_bit("GRAVITY") else np.array(mj.opt.gravity)
        model = builder.build(floating_base=root is not None, gravity=gravity)
        armature = np.zeros(model.nv)
        for j in range(mj.njnt):
            if mj.jnt_type[j] != _FREE:
                iv, n = mj.jnt_dofadr[j], _dofs(mj.jnt_type[j])
                armature[iv: iv + n] = mj.dof_armature[iv: iv + n] + self.actuator_armature(j)
        return model.copy_with(armature=armature, joint_friction=bool(joint_friction))

    def top(self, b):
        """The top-level body (a child of the worldbody) of body b's tree."""
        return self.ancestors(b)[-1]

    def ancestors(self, b):
        """Body b and its ancestors up to the top-level one."""
        chain = [b]
        while self.mj.body_parentid[chain[-1]] != 0:
            chain.append(self.mj.body_parentid[chain[-1]])
        return chain

    def kept_tree(self, root_name):
        """The bodies of the model: every one, or the tree of the top-level body `root_name` (the others
        left out, with a warning naming those that move)."""
        mj = self.mj
        flex = {int(b) for b in getattr(mj, "flex_vertbodyid", ()) if b > 0}  # a flex's vertex bodies (left out)
        bodies = {b for b in range(1, mj.nbody) if not any(a in flex for a in self.ancestors(b))}
        if root_name is None:
            return bodies
        tops = {self.body_name(b): b for b in bodies if mj.body_parentid[b] == 0}
        if root_name not in tops:
            raise ValueError(f"root {root_name!r} is not a top-level body of the MJCF (a child of the worldbody): "
                             f"{', '.join(repr(n) for n in tops)}")
        kept = {b for b in bodies if self.top(b) == tops[root_name]}
        moving = sorted({self.body_name(self.top(b)) for b in bodies - kept if mj.body_jntnum[b] > 0})
        if moving:
            self.warnings.append(f"MJCF: left out with root={root_name!r}: the moving bodies of {', '.join(moving)}")
        return kept

    def floating_root(self, kept):
        """The body of the one free joint (then the floating base), or None; ValueError for what a
        pyoptc model cannot hold."""
        mj = self.mj
        free = [j for j in range(mj.njnt) if mj.jnt_type[j] == _FREE and mj.jnt_bodyid[j] in kept]
        if not free:
            return None
        if len(free) > 1:
            bodies = ", ".join(repr(self.body_name(mj.jnt_bodyid[j])) for j in free)
            raise ValueError(f"MJCF has {len(free)} free bodies ({bodies}): a pyoptc model is one tree with at most "
                             "one floating base; choose one with Model.from_mjcf(path, root=NAME)")
        root = int(mj.jnt_bodyid[free[0]])
        if mj.body_jntnum[root] > 1:
            raise ValueError(f"MJCF body {self.body_name(root)!r} has a free joint and other joints: not supported")
        left_out = []
        for b in sorted(kept):
            if self.top(b) == root:
                continue
            if mj.body_jntnum[b] > 0:
                raise ValueError(f"MJCF body {self.body_name(b)!r} moves (joint {self.joint_name(mj.body_jntadr[b])!r}) "
                                 f"outside the tree of the free body {self.body_name(root)!r}: a pyoptc model is one "
                                 "tree; choose one with Model.from_mjcf(path, root=NAME)")
            if mj.body_mass[b] > 0:
                left_out.append(self.body_name(b))
        if left_out:
            self.warnings.append(f"MJCF: bodies fixed to the world beside the floating base are left out: "
                                 f"{', '.join(left_out)}")
        return root

    def add_body(self, builder, b, efforts, actuated):
        """MuJoCo body b: its joints in order (each about its anchor), then its frame and inertia."""
        mj = self.mj
        name = self.unique(self.body_name(b))
        mass, com, inertia = self.inertia(b)
        current = self.link_of[mj.body_parentid[b]]
        pending = _pose(mj.body_pos[b], mj.body_quat[b])  # current link -> the next joint's frame, at qpos0
        joints = [j for j in self.joints(b)]
        for k, j in enumerate(joints):
            kind, p, u = mj.jnt_type[j], np.array(mj.jnt_pos[j]), np.array(mj.jnt_axis[j])
            ref = float(mj.qpos0[mj.jnt_qposadr[j]])
            if kind == _HINGE:  # T(p) R(u, q - ref) T(-p): the joint frame at the anchor, R(u, -ref) T(-p) after
                origin, after = pending @ _translation(p), _axis_angle(u, -ref) @ _translation(-p)
            elif kind == _SLIDE:  # T(u (q - ref))
                origin, after = pending, _translation(-ref * u)
            else:  # ball: T(p) R(quaternion) T(-p), no ref
                origin, after = pending @ _translation(p), _translation(-p)
            last = k == len(joints) - 1
            link = name if last and np.array_equal(after, np.eye(4)) else self.unique(f"{name}:{self.joint_name(j)}")
            iv = mj.jnt_dofadr[j]
            common = dict(joint_name=self.joint_name(j), origin=origin,
                          **(dict(mass=mass, com=com, inertia=inertia) if link == name else {}))
            if kind == _BALL:
                builder.add_link(link, current, joint="spherical", **common,
                                 damping=float(mj.dof_damping[iv]), friction=float(mj.dof_frictionloss[iv]),
                                 effort=efforts[j], actuated=actuated[j])
            else:
                limited = bool(mj.jnt_limited[j])
                lower, upper = (mj.jnt_range[j] if limited else (-np.inf, np.inf))
                builder.add_link(link, current, joint="revolute" if kind == _HINGE else "prismatic", axis=u,
                                 lower=float(lower), upper=float(upper), effort=efforts[j], actuated=actuated[j],
                                 damping=float(mj.dof_damping[iv]), friction=float(mj.dof_frictionloss[iv]), **common)
            current, pending = link, after
        if current != name:  # the body's frame (and mass) after its last joint, or welded to its parent
            builder.add_link(name, current, joint="fixed", origin=pending, mass=mass, com=com, inertia=inertia)
        self.link_of[b] = name

    def add_site(self, builder, s):
        mj = self.mj
        b = int(mj.site_bodyid[s])
        name = self.name("SITE", s, "")
        if not name or b not in self.link_of:
            return  # unnamed, or on a body left out
        if name in self.names:
            name = self.unique(f"site:{name}")
        self.names.add(name)
        builder.add_link(name, self.link_of[b], joint="fixed", origin=_pose(mj.site_pos[s], mj.site_quat[s]))

    def unique(self, name):
        if name in self.names:
            raise ValueError(f"MJCF: two frames would be named {name!r} (a body and a joint frame or site); "
                             "rename one of them")
        self.names.add(name)
        return name

    # ---------------------------------------------------------------- actuators, left-out elements

    def actuation(self):
        """(effort limit, actuated) per joint: the sum over the joint actuators of |gear| times their force
        bound, capped by the joint's actuatorfrcrange; passive when the model has actuators and none drives it."""
        mj = self.mj
        effort = {j: 0.0 for j in range(mj.njnt)}
        driven = set()
        others = []
        for a in range(mj.nu):
            kind, j = int(mj.actuator_trntype[a]), int(mj.actuator_trnid[a, 0])
            if kind not in (_TRN_JOINT, _TRN_JOINTINPARENT):
                others.append(f"{self.name('ACTUATOR', a, f'actuator{a}')!r} ({_TRN_NAMES.get(kind, 'another')} "
                              "transmission)")
                continue
            driven.add(j)
            effort[j] += abs(float(mj.actuator_gear[a, 0])) * self.force_bound(a)
        if others:
            self.warnings.append("MJCF: actuators left out (pyoptc drives joints only): " + ", ".join(others))
        limits, actuated = {}, {}
        for j in range(mj.njnt):
            bound = effort[j] if j in driven else np.inf
            if mj.jnt_actfrclimited[j]:
                bound = min(bound, float(np.max(np.abs(mj.jnt_actfrcrange[j]))))
            limits[j] = bound
            actuated[j] = j in driven or mj.nu == 0 or bool(others)
        return limits, actuated

    def force_bound(self, a):
        """The largest |force| actuator a can apply (before its gear): forcerange, and for a motor (fixed
        gain, no bias) the gain times ctrlrange; inf when neither bounds it."""
        mj = self.mj
        bound = np.inf
        if mj.actuator_forcelimited[a]:
            lo, hi = mj.actuator_forcerange[a]
            if lo != -hi:
                self.warnings.append(f"MJCF: actuator {self.name('ACTUATOR', a, f'actuator{a}')!r} has the asymmetric "
                                     f"forcerange [{lo:g}, {hi:g}]: the effort limit is the larger magnitude")
            bound = max(abs(lo), abs(hi))
        if mj.actuator_ctrllimited[a] and mj.actuator_gaintype[a] == 0 and mj.actuator_biastype[a] == 0:
            bound = min(bound, abs(float(mj.actuator_gainprm[a, 0])) * float(np.max(np.abs(mj.actuator_ctrlrange[a]))))
        return bound

    def actuator_armature(self, j):
        """Rotor inertia the joint actuators of joint j add (MuJoCo's actuator armature, times gear^2)."""
        mj = self.mj
        if not hasattr(mj, "actuator_armature"):
            return 0.0
        return sum(float(mj.actuator_armature[a]) * float(mj.actuator_gear[a, 0]) ** 2 for a in range(mj.nu)
                   if mj.actuator_trntype[a] in (_TRN_JOINT, _TRN_JOINTINPARENT) and mj.actuator_trnid[a, 0] == j)

    def note_left_out(self):
        mj = self.mj

        def names(kind, n):
            listed = [repr(self.name(kind, i, f"#{i}")) for i in range(min(n, 8))]
            return ", ".join(listed) + (", ..." if n > 8 else "")

        if mj.ntendon:
            self.warnings.append(f"MJCF: {mj.ntendon} tendon(s) left out ({names('TENDON', mj.ntendon)}): pyoptc "
                                 "models the joints only")
        if mj.neq:
            self.warnings.append(f"MJCF: {mj.neq} equality constraint(s) left out ({names('EQUALITY', mj.neq)}): "
                                 "the joints move independently")
        if getattr(mj, "nflex", 0):
            self.warnings.append(f"MJCF: {mj.nflex} flex (deformable or composite) object(s) left out, with their "
                                 f"vertex bodies ({names('FLEX', mj.nflex)})")
        springs = [self.joint_name(j) for j in range(mj.njnt) if mj.jnt_stiffness[j] != 0]
        if springs:
            self.warnings.append(f"MJCF: joint springs (stiffness) left out on {', '.join(springs[:8])}"
                                 + (", ..." if len(springs) > 8 else ""))
        cones = [self.joint_name(j) for j in range(mj.njnt) if mj.jnt_type[j] == _BALL and mj.jnt_limited[j]]
        if cones:
            self.warnings.append(f"MJCF: the range (cone limit) of ball joints left out on {', '.join(cones[:8])}")
        gravcomp = [self.body_name(b) for b in range(mj.nbody) if mj.body_gravcomp[b] != 0]
        if gravcomp:
            self.warnings.append(f"MJCF: gravity compensation (gravcomp) left out on {', '.join(gravcomp[:8])}")
        for j in range(mj.njnt):
            iv = mj.jnt_dofadr[j]
            if mj.jnt_type[j] == _FREE and np.any(np.r_[mj.dof_armature, mj.dof_damping, mj.dof_frictionloss]
                                                  .reshape(3, -1)[:, iv: iv + 6]):
                self.warnings.append(f"MJCF: armature, damping and frictionloss of the free joint "
                                     f"{self.joint_name(j)!r} left out (the floating base has no motor)")
        if mj.opt.density > 0 or mj.opt.viscosity > 0:
            self.warnings.append("MJCF: fluid forces (option density / viscosity) left out")


def _dofs(kind):
    return {_FREE: 6, _BALL: 3}.get(int(kind), 1)


def _disable_bit(name):
    import mujoco

    return int(getattr(mujoco.mjtDisableBit, f"mjDSBL_{name}"))


# --------------------------------------------------------------------------- pyoptc <-> MuJoCo coordinates


def _rows(x, n, name):
    x = np.asarray(x, dtype=float)
    if x.ndim not in (1, 2) or x.shape[-1] != n:
        raise ValueError(f"{name} must have shape ({n},) or (N, {n}), got {x.shape}")
    return np.atleast_2d(x), x.ndim == 1


def _joints(model):
    """(kind, idx_q, idx_v) of every joint of a pyoptc model, the floating base included."""
    return list(zip(model.body_joint_types, model.body_idx_q, model.body_idx_v))


def _base_rotation(model, q):
    """Rotation (3, 3) of the floating base at the pyoptc configuration q (None without one)."""
    if not model.floating_base:
        return None
    x, y, z, w = q[3:7]
    return _rotation((w, x, y, z))


def _convert_q(model, x, to_mujoco):
    X, single = _rows(x, model.nq, "q" if to_mujoco else "qpos")
    out = X.copy()
    for kind, iq, _ in _joints(model):
        if kind in ("free_flyer", "spherical"):
            k = iq + (3 if kind == "free_flyer" else 0)  # the quaternion: pyoptc [x y z w], MuJoCo [w x y z]
            out[:, k: k + 4] = np.roll(X[:, k: k + 4], 1 if to_mujoco else -1, axis=1)
    return out[0] if single else out


def to_mujoco_qpos(model, q):
    """MuJoCo's qpos of the pyoptc configuration q (nq,) or (N, nq) of a model from Model.from_mjcf:
    quaternions reordered [x y z w] -> [w x y z]; hinge and slide coordinates unchanged."""
    return _convert_q(model, q, True)


def from_mujoco_qpos(model, qpos):
    """pyoptc's q of MuJoCo's qpos (the inverse of to_mujoco_qpos)."""
    return _convert_q(model, qpos, False)


def _convert_v(model, q, x, to_mujoco, name, accelerations=None):
    """Velocity-like vectors: the floating base's linear part R x (to MuJoCo's world frame) or R^T x."""
    Q, _ = _rows(q, model.nq, "q")
    X, single = _rows(x, model.nv, name)
    out = X.copy()
    if model.floating_base:
        for i in range(len(X)):
            R = _base_rotation(model, Q[0] if len(Q) == 1 else Q[i])
            out[i, :3] = R @ X[i, :3] if to_mujoco else R.T @ X[i, :3]
            if accelerations is not None:
                out[i, :3] += accelerations(i, R)
    return out[0] if single else out


def to_mujoco_qvel(model, q, v):
    """MuJoCo's qvel of pyoptc's v at q: the free joint's linear velocity in the world frame (R v_lin);
    its angular velocity, ball joints' and hinge/slide rates unchanged."""
    return _convert_v(model, q, v, True, "v")


def from_mujoco_qvel(model, q, qvel):
    """pyoptc's v of MuJoCo's qvel at the pyoptc configuration q: v_lin = R^T qvel_lin (base frame)."""
    return _convert_v(model, q, qvel, False, "qvel")


def to_mujoco_qacc(model, q, v, a):
    """MuJoCo's qacc of pyoptc's a at (q, v): the base's linear part R (a_lin + w x v_lin) (MuJoCo's is
    the world-frame acceleration of the base origin, pyoptc's the derivative of the base-frame velocity)."""
    V, _ = _rows(v, model.nv, "v")
    return _convert_v(model, q, a, True, "a",
                      lambda i, R: R @ np.cross(V[min(i, len(V) - 1), 3:6], V[min(i, len(V) - 1), :3]))


def to_mujoco_qfrc(model, q, tau):
    """MuJoCo's generalized force (qfrc_*) of pyoptc's tau at q: the base force in the world frame (R f)."""
    return _convert_v(model, q, tau, True, "tau")


def from_mujoco_qfrc(model, q, qfrc):
    """pyoptc's tau of a MuJoCo generalized force at q: the base force in the base frame (R^T f)."""
    return _convert_v(model, q, qfrc, False, "qfrc")
