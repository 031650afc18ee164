# Type stubs for the pybind11 extension (generated with pybind11-stubgen, then argument types refined).
"""
pyoptc C++ core: kinematic-tree model and rigid-body dynamics algorithms.
"""
from __future__ import annotations
import os
import numpy
import numpy.typing
import typing
__all__: list[str] = ['JointController', 'Model', 'ModelBuilder', 'TorqueSource', 'URDFError', 'aba', 'center_of_mass', 'crba', 'frame_jacobian', 'frame_pose', 'gravity', 'kinetic_energy', 'nonlinear_effects', 'potential_energy', 'rnea']
class URDFError(ValueError):
    pass
class Model:
    """
    Kinematic-tree robot model, immutable once built (safe to share between threads).
    
    Make one with Model.from_urdf, Model.from_dh or ModelBuilder. Fixed joints are merged into
    the parent body; every URDF link remains a frame (frame_names).
    """
    @staticmethod
    def from_urdf(path_or_xml: str | os.PathLike[str], floating_base: bool = False, gravity: numpy.typing.ArrayLike = None, joint_friction: bool = False) -> Model:
        """
        Load a URDF file (path) or URDF XML text.
        
        floating_base: add a free-flyer root joint (q += 7 [x y z qx qy qz qw], v += 6 [linear, angular] in the base frame).
        gravity: (3,) [m/s^2] in the world frame, default [0, 0, -9.81].
        joint_friction: apply the URDF <dynamics damping= friction=> (viscous, Coulomb) in rnea/aba.
        Raises URDFError (a ValueError) naming the problem for malformed or non-physical files.
        """
    def __repr__(self) -> str:
        ...
    def copy_with(self, gravity: numpy.typing.ArrayLike = None, damping: numpy.typing.ArrayLike = None, friction: numpy.typing.ArrayLike = None, armature: numpy.typing.ArrayLike = None, joint_friction: typing.Any = None, coulomb_smoothing: typing.Any = None) -> Model:
        """
        A copy of this model with some parameters changed (the model itself is immutable).
        
        gravity (3,) [m/s^2]; damping (nv,) viscous b [N m s/rad]; friction (nv,) Coulomb c [N m];
        armature (nv,) rotor inertia [kg m^2] added to M's diagonal (a scalar sets every joint);
        joint_friction: apply b v + c sign(v) in rnea/aba (off by default);
        coulomb_smoothing eps [rad/s]: use c tanh(v / eps) instead of c sign(v) (0: exact sign).
        """
    def frame_body(self, frame: str) -> int:
        """
        Body a frame is attached to (-1: the world).
        """
    def frame_mass(self, frame: str) -> float:
        """
        Mass [kg] of one URDF link.
        """
    def frame_transform(self, frame: str) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]]:
        """
        (E, r): body frame -> this frame (Featherstone).
        """
    def has_frame(self, arg0: str) -> bool:
        ...
    @property
    def armature(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (nv,) rotor inertia [kg m^2]
        """
    @property
    def body_axes(self) -> list[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]]:
        """
        Unit joint axis of each body, body frame.
        """
    @property
    def body_idx_q(self) -> list[int]:
        ...
    @property
    def body_idx_v(self) -> list[int]:
        ...
    @property
    def body_inertias(self) -> list[tuple[float, typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]]]:
        """
        Each body's spatial inertia as (m, h = m c, Io about the body origin), body frame.
        """
    @property
    def body_joint_names(self) -> list[str]:
        ...
    @property
    def body_joint_types(self) -> list[str]:
        ...
    @property
    def body_names(self) -> list[str]:
        ...
    @property
    def body_nv(self) -> list[int]:
        ...
    @property
    def body_parents(self) -> list[int]:
        """
        Parent body of each body (-1: world).
        """
    @property
    def body_tree_transforms(self) -> list[tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]]]:
        """
        Xtree of each body as (E, r): parent body frame -> joint frame (Featherstone).
        """
    @property
    def coulomb_smoothing(self) -> float:
        """
        eps [rad/s] of c tanh(v / eps); 0: exact c sign(v).
        """
    @property
    def damping(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (nv,) viscous [N m s/rad]
        """
    @property
    def effort_limit(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (nv,)
        """
    @property
    def floating_base(self) -> bool:
        ...
    @property
    def frame_names(self) -> list[str]:
        """
        Every URDF link, depth-first.
        """
    @property
    def friction(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (nv,) Coulomb [N m]
        """
    @property
    def gravity(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        (3,) [m/s^2]
        """
    @property
    def idx_q(self) -> list[int]:
        """
        Index in q of each joint of joint_names.
        """
    @property
    def idx_v(self) -> list[int]:
        """
        Index in v (and tau) of each joint of joint_names.
        """
    @property
    def joint_friction(self) -> bool:
        """
        Whether damping and friction act in rnea/aba (see copy_with).
        """
    @property
    def joint_names(self) -> list[str]:
        """
        Movable joints in q order (the floating root excluded).
        """
    @property
    def lower_position_limit(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (nq,)
        """
    @property
    def motion_subspace(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 6]"]:
        """
        (nv, 6): row k is column k of S in its body frame, [linear; angular].
        """
    @property
    def n_bodies(self) -> int:
        """
        Moving bodies (one per movable joint, plus a floating base).
        """
    @property
    def nq(self) -> int:
        """
        Number of position coordinates.
        """
    @property
    def nv(self) -> int:
        """
        Number of velocity coordinates.
        """
    @property
    def root_inertia(self) -> tuple[float, typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]]:
        """
        (m, h, Io) of the links fixed to the world (fixed base).
        """
    @property
    def root_link(self) -> str:
        ...
    @property
    def total_mass(self) -> float:
        """
        [kg], all links
        """
    @property
    def upper_position_limit(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (nq,)
        """
    @property
    def velocity_limit(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (nv,)
        """
    @property
    def warnings(self) -> list[str]:
        """
        Doubtful input found while building (also issued as UserWarning).
        """
class ModelBuilder:
    """
    Builds a Model link by link, without a URDF file.
    
    ModelBuilder(root="base", mass=0, com=[0, 0, 0], inertia=zeros(3, 3)) starts with the root link.
    """
    def __init__(self, root: str = 'base', mass: typing.SupportsFloat | typing.SupportsIndex = 0.0, com: numpy.typing.ArrayLike = None, inertia: numpy.typing.ArrayLike = None) -> None:
        ...
    def add_link(self, name: str, parent: str, joint: str = 'fixed', axis: numpy.typing.ArrayLike = [0.0, 0.0, 1.0], origin: numpy.typing.ArrayLike = None, xyz: numpy.typing.ArrayLike = None, rpy: numpy.typing.ArrayLike = None, mass: typing.SupportsFloat | typing.SupportsIndex = 0.0, com: numpy.typing.ArrayLike = None, inertia: numpy.typing.ArrayLike = None, joint_name: str = '', lower: typing.SupportsFloat | typing.SupportsIndex = ..., upper: typing.SupportsFloat | typing.SupportsIndex = ..., velocity: typing.SupportsFloat | typing.SupportsIndex = ..., effort: typing.SupportsFloat | typing.SupportsIndex = ..., damping: typing.SupportsFloat | typing.SupportsIndex = 0.0, friction: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        """
        Add link `name` attached to `parent` by a joint.
        
        joint: "revolute", "continuous", "prismatic" or "fixed"; axis (3,) in the link frame (normalized).
        origin: (4, 4) pose of the link frame in the parent link frame at q = 0 — or xyz (3,) [m] and rpy (3,) [rad].
        mass [kg], com (3,) [m] in the link frame, inertia (3, 3) [kg m^2] about the com in link axes.
        joint_name defaults to "<parent>_to_<name>"; limits: lower/upper [rad or m], velocity, effort;
        damping (viscous) and friction (Coulomb).
        """
    def build(self, floating_base: bool = False, gravity: numpy.typing.ArrayLike = None) -> Model:
        """
        Make the immutable Model.
        """
class TorqueSource:
    """
    What drives the joints in simulate().
    """
class JointController(TorqueSource):
    """
    Joint-space feedback in C++ around a reference sampled on the simulation's knots.
    
    law: "pd" (tau = Kp e + Kd de), "pd_gravity" (+ g(q)), "computed_torque" (tau = M(q)(a_ref + Kp e + Kd de) + h(q, v));
    model: the controller's own model (a different one = model mismatch); q_ref (nq,) or (steps + 1, nq),
    v_ref / a_ref (nv,) or (steps + 1, nv); kp, kd (nv,) or scalars [1/s^2, 1/s] (computed torque) or [N m/rad, N m s/rad].
    """
    def __init__(self, law: str, model: Model, q_ref: numpy.typing.ArrayLike, *, v_ref: numpy.typing.ArrayLike = None, a_ref: numpy.typing.ArrayLike = None, kp: numpy.typing.ArrayLike, kd: numpy.typing.ArrayLike) -> None:
        ...
def _simulate(model: Model, q0: numpy.typing.ArrayLike, v0: numpy.typing.ArrayLike, dt: typing.SupportsFloat | typing.SupportsIndex, steps: typing.SupportsInt | typing.SupportsIndex, torque: numpy.typing.ArrayLike, controller: typing.Any, method: str, interpolation: str, saturate: bool, rtol: typing.SupportsFloat | typing.SupportsIndex, atol: typing.SupportsFloat | typing.SupportsIndex, energy: bool) -> dict:
    ...
def _simulate_batch(model: Model, q0: numpy.typing.ArrayLike, v0: numpy.typing.ArrayLike, dt: typing.SupportsFloat | typing.SupportsIndex, steps: typing.SupportsInt | typing.SupportsIndex, torque: numpy.typing.ArrayLike, controller: typing.Any, method: str, interpolation: str, saturate: bool, rtol: typing.SupportsFloat | typing.SupportsIndex, atol: typing.SupportsFloat | typing.SupportsIndex, energy: bool, threads: typing.SupportsInt | typing.SupportsIndex) -> dict:
    ...
def aba(model: Model, q: numpy.typing.ArrayLike, v: numpy.typing.ArrayLike, tau: numpy.typing.ArrayLike, fext: dict[str, numpy.typing.ArrayLike] | None = None) -> numpy.typing.NDArray[numpy.float64]:
    """
    Forward dynamics (articulated-body algorithm, O(n)): a = M(q)^-1 (tau - C(q, v) v - g(q) + sum J^T fext).
    
    q (nq,), v (nv,), tau (nv,) — or (N, .) batches. Returns a (nv,) or (N, nv).
    """
def center_of_mass(model: Model, q: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]:
    """
    Center of mass (3,) [m] of all links, world frame.
    """
def crba(model: Model, q: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]:
    """
    Joint-space mass matrix M(q) (composite-rigid-body algorithm), full and symmetric: (nv, nv) or (N, nv, nv).
    """
def frame_jacobian(model: Model, q: numpy.typing.ArrayLike, frame: str, reference: str = 'world_aligned') -> numpy.typing.NDArray[numpy.float64]:
    """
    Frame Jacobian (6, nv), rows [linear; angular]: [v_frame; w] = J v.
    
    reference: "world_aligned" (velocity of the frame origin, world axes; default), "local" (frame axes),
    "world" (spatial velocity at the world origin).
    """
def frame_pose(model: Model, q: numpy.typing.ArrayLike, frame: str) -> numpy.typing.NDArray[numpy.float64]:
    """
    Pose (4, 4) of a link frame in the world (or (N, 4, 4) for q of shape (N, nq)); translation in m.
    """
def gravity(model: Model, q: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]:
    """
    Generalized gravity g(q) = rnea(q, 0, 0): (nv,) or (N, nv).
    """
def kinetic_energy(model: Model, q: numpy.typing.ArrayLike, v: numpy.typing.ArrayLike) -> float:
    """
    Kinetic energy 1/2 v^T M(q) v [J].
    """
def nonlinear_effects(model: Model, q: numpy.typing.ArrayLike, v: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]:
    """
    Nonlinear effects h(q, v) = C(q, v) v + g(q) = rnea(q, v, 0): (nv,) or (N, nv).
    """
def potential_energy(model: Model, q: numpy.typing.ArrayLike) -> float:
    """
    Gravitational potential energy -sum m g . c [J] of all links.
    """
def rnea(model: Model, q: numpy.typing.ArrayLike, v: numpy.typing.ArrayLike, a: numpy.typing.ArrayLike, fext: dict[str, numpy.typing.ArrayLike] | None = None) -> numpy.typing.NDArray[numpy.float64]:
    """
    Inverse dynamics (recursive Newton-Euler): tau = M(q) a + C(q, v) v + g(q) - sum J^T fext.
    
    q (nq,), v (nv,), a (nv,) — or (N, nq), (N, nv), (N, nv) for N states. Returns tau (nv,) or (N, nv) [N m | N].
    fext: optional {link name: wrench (6,) [fx, fy, fz, tx, ty, tz] acting on that link at its origin, in its frame}.
    """
