"""The CasADi dynamics a transcription is built on, taken from :mod:`pyoptc.symbolic`.

:class:`RobotDynamics` is the only thing the transcription knows about the robot: forward
dynamics (ABA), inverse dynamics (RNEA) and frame poses as ``casadi.Function`` objects. By
default they come from pyoptc's CasADi mirror of the C++ core (:func:`from_model`); any other
source with the same signatures can be plugged in (the benchmark does this with adam-robotics).
It must not import anything else of :mod:`pyoptc.ocp` (a model's equations know no problem or method).
"""
from __future__ import annotations

from typing import Callable

import casadi as cs

from .._core import Model
from ..symbolic.naming import function_name


def _as_sx(function: cs.Function) -> cs.Function:
    """SX version of a CasADi function when it has one (MX graphs are expanded once here)."""
    if function.is_a("MXFunction"):
        try:
            return function.expand()
        except RuntimeError:  # not expandable (e.g. a callback): keep the MX function
            return function
    return function


class RobotDynamics:
    """Forward and inverse dynamics and frame poses of one model, as CasADi functions.

    forward(q (nq,), v (nv,), tau (nv,)) -> a (nv,)   [rad/s^2 | m/s^2], a = M^-1 (tau - C v - g)
    inverse(q (nq,), v (nv,), a (nv,)) -> tau (nv,)   [N m | N],         tau = M a + C v + g
    frame_pose(frame) -> Function q (nq,) -> (4, 4) pose of the frame in the world [m]

    with_forces(frames) (optional) -> (inverse, forward) with wrenches: (q, v, a, w_1, .., w_c) -> tau and
        (q, v, tau, w_1, .., w_c) -> a, w_k (6,) [f; torque] acting at the origin of frames[k], in that
        frame's axes (pyoptc.symbolic's rnea_with_forces / aba_with_forces);
    frame_jacobian(frame) (optional) -> Function q -> (6, nv), rows [v_origin; w] in world axes.
    centroidal_momentum (optional) -> Function (q, v) -> (6,), [linear; angular about the CoM], world axes.

    forward and inverse may be given as Functions or as zero-argument callables returning one
    (built on first use: an inverse-form NLP never builds ABA). MX functions are expanded to SX.
    The dynamics are the model's, as in pyoptc.rnea / pyoptc.aba: joint friction (viscous and
    Coulomb) and rotor inertia are included when the model has them switched on.
    """

    def __init__(self, nq: int, nv: int, forward, inverse, frame_pose: Callable[[str], cs.Function],
                 with_forces: Callable | None = None, frame_jacobian: Callable[[str], cs.Function] | None = None,
                 centroidal_momentum: Callable[[], cs.Function] | None = None):
        self.nq, self.nv = int(nq), int(nv)
        self._with_forces_factory, self._jacobian_factory = with_forces, frame_jacobian
        self._factories = {"forward": forward, "inverse": inverse}
        self._centroidal_factory = centroidal_momentum
        self._built: dict[str, cs.Function] = {}
        self._frame_pose_factory = frame_pose
        self._frame_poses: dict[str, cs.Function] = {}

    @property
    def forward(self) -> cs.Function:
        """(q, v, tau) -> a, the forward dynamics (ABA)."""
        return self._function("forward")

    @property
    def inverse(self) -> cs.Function:
        """(q, v, a) -> tau, the inverse dynamics (RNEA)."""
        return self._function("inverse")

    def _function(self, name: str) -> cs.Function:
        if name not in self._built:
            f = self._factories[name]
            f = _as_sx(f if isinstance(f, cs.Function) else f())
            sizes = (self.nq, self.nv, self.nv)
            got = tuple(f.numel_in(i) for i in range(f.n_in()))
            if f.n_in() != 3 or f.n_out() != 1 or got != sizes or f.numel_out(0) != self.nv:
                raise ValueError(f"{name} dynamics must map inputs of sizes {sizes} to ({self.nv},), got {f}")
            self._built[name] = f
        return self._built[name]

    @classmethod
    def from_model(cls, model: Model) -> "RobotDynamics":
        """The dynamics of ``model`` from pyoptc.symbolic (the CasADi mirror of the C++ core)."""
        from ..symbolic.catalog import functions as symbolic_functions  # (the CasADi mirror's graphs)

        functions = symbolic_functions(model)
        return cls(model.nq, model.nv, forward=lambda: functions.aba, inverse=lambda: functions.rnea,
                   frame_pose=functions.frame_pose,
                   with_forces=lambda frames: (functions.rnea_with_forces(frames), functions.aba_with_forces(frames)),
                   frame_jacobian=functions.frame_jacobian,
                   centroidal_momentum=lambda: functions.centroidal_momentum)

    @property
    def centroidal_momentum(self) -> cs.Function:
        """(q, v) -> h_G (6,): [linear momentum; angular momentum about the center of mass], world axes."""
        if self._centroidal_factory is None:
            raise ValueError("these RobotDynamics have no centroidal momentum (centroidal_momentum=)")
        if "centroidal_momentum" not in self._built:
            self._built["centroidal_momentum"] = _as_sx(self._centroidal_factory())
        return self._built["centroidal_momentum"]

    def with_forces(self, frames) -> tuple[cs.Function, cs.Function]:
        """(inverse, forward) dynamics with one wrench (6,) per frame (frame axes, at its origin), SX."""
        frames = tuple(frames)
        if not frames:
            return self.inverse, self.forward
        if self._with_forces_factory is None:
            raise ValueError("these RobotDynamics have no dynamics with external forces (with_forces=)")
        key = ("with_forces",) + frames
        if key not in self._built:
            self._built[key] = tuple(_as_sx(f) for f in self._with_forces_factory(frames))
        return self._built[key]

    def frame_jacobian(self, frame: str) -> cs.Function:
        """Function q (nq,) -> (6, nv): [velocity of the frame origin; angular velocity] = J v, world axes."""
        if self._jacobian_factory is None:
            raise ValueError("these RobotDynamics have no frame Jacobians (frame_jacobian=)")
        key = f"{frame}/jacobian"
        if key not in self._frame_poses:
            self._frame_poses[key] = _as_sx(self._jacobian_factory(frame))
        return self._frame_poses[key]

    def frame_pose(self, frame: str) -> cs.Function:
        """Function q (nq,) -> (4, 4) world pose of ``frame`` (built once per frame)."""
        if frame not in self._frame_poses:
            self._frame_poses[frame] = _as_sx(self._frame_pose_factory(frame))
        return self._frame_poses[frame]

    def frame_position(self, frame: str) -> cs.Function:
        """Function q (nq,) -> (3,) world position of the origin of ``frame`` [m]."""
        return self._frame_part(frame, "position", lambda T: T[:3, 3])

    def frame_rotation(self, frame: str) -> cs.Function:
        """Function q (nq,) -> (3, 3) rotation of ``frame`` in the world."""
        return self._frame_part(frame, "rotation", lambda T: T[:3, :3])

    def _frame_part(self, frame: str, what: str, part) -> cs.Function:
        key = f"{frame}/{what}"
        if key not in self._frame_poses:
            pose = self.frame_pose(frame)
            q = (cs.SX if pose.is_a("SXFunction") else cs.MX).sym("q", self.nq)
            self._frame_poses[key] = cs.Function(function_name(frame, what), [q], [part(pose(q))], ["q"], [what])
        return self._frame_poses[key]
