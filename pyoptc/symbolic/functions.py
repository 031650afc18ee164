"""casadi.Function wrappers of the symbolic recursions, one set per model: naming, argument checks and
caching of the graphs; the recursions are the other modules', and this one must not write any.

Every function is built once, on first use, as an SX function from the numeric model
parameters (so constants fold and the graph stays small); call it with numbers (DM / numpy),
casadi.SX or casadi.MX arguments.

Function names are identifiers made from the robot's names by :func:`naming.function_name`
(CasADi refuses names such as "frame_pose_link_1.0"); the real link name is kept in the
function's ``label`` and ``frame`` attributes and used in every message.
"""

from __future__ import annotations

from functools import cached_property

import casadi as cs
import numpy as np

from . import algebra as al
from .aba import aba, check_mass_matrix
from .crba import crba
from .data import Data
from .energy import kinetic_energy, potential_energy
from .integrate import configuration_rate, difference_configuration, integrate_configuration
from .centroidal import centroidal_momentum, centroidal_momentum_matrix, centroidal_momentum_rate, com_jacobian
from .kinematics import (center_of_mass, forward_kinematics, forward_kinematics_motion, frame_acceleration,
                         frame_jacobian, frame_pose, frame_velocity, reference_name)
from .lagrangian import euler_lagrange
from .model import SymbolicModel
from .naming import function_name
from .rnea import add_frame_force, gravity, no_external_forces, nonlinear_effects, rnea
from .spatial import Force


class Function(cs.Function):
    """A casadi.Function that refuses an empty argument (CasADi would read it as zeros) and
    knows what it computes: ``label`` (e.g. "frame_pose('link_1.0')"), ``frame`` (the link
    name for frame functions, else None). Everything else is casadi.Function's."""

    label = ""
    frame = None

    def __call__(self, *args, **kwargs):
        names = self.name_in()
        for name, x in list(zip(names, args)) + list(kwargs.items()):
            index = names.index(name) if name in names else None
            if index is not None and self.numel_in(index) > 0 and _numel(x) == 0:
                shape = (self.size1_in(index), self.size2_in(index))
                raise ValueError(f"{self.label or self.name()}: input {name} is empty, expected shape {shape} "
                                 "(CasADi would read an empty argument as zeros)")
        return super().__call__(*args, **kwargs)


def _numel(x):
    """Number of entries of a casadi matrix or array-like (None when unknown)."""
    if isinstance(x, (cs.SX, cs.MX, cs.DM)):
        return x.numel()
    try:
        return np.size(x)
    except Exception:  # (ragged or odd input: casadi decides)
        return None


class Functions:
    """Named casadi.Functions of one robot model (SX graphs; call with numbers, SX or MX).

    Attributes (built on first access):

    - ``rnea(q, v, a) -> tau``            inverse dynamics, (nv,) [N m | N]
    - ``aba(q, v, tau) -> a``             forward dynamics, (nv,)
    - ``crba(q) -> M``                    mass matrix, (nv, nv)
    - ``gravity(q) -> g``                 = rnea(q, 0, 0), (nv,)
    - ``nonlinear_effects(q, v) -> h``    = rnea(q, v, 0), (nv,)
    - ``kinetic_energy(q, v) -> T``, ``potential_energy(q) -> U``   [J]
    - ``center_of_mass(q) -> com``        (3,) [m], world frame
    - ``euler_lagrange(q, v, a) -> tau``  AD of the Lagrangian (fixed base only), (nv,)
    - ``rnea_derivatives(q, v, a) -> (dtau_dq, dtau_dv)``, ``aba_derivatives(q, v, tau) ->
      (da_dq, da_dv, da_dtau)``: (nv, nv) each, by AD of rnea / aba; d/dq in the tangent space
      (q (+) dq, as pyoptc.rnea_derivatives)

    - ``com_jacobian(q) -> J`` (3, nv): d com / dt = J v
    - ``centroidal_momentum_matrix(q) -> A`` (6, nv), ``centroidal_momentum(q, v) -> h`` (6,),
      ``centroidal_momentum_rate(q, v, a) -> hdot`` (6,): [linear; angular about the CoM], world axes

    Methods: ``constrained_dynamics(frames, kind="point")`` -> ``(q, v, tau) -> (a, forces)``;
    ``impulse_dynamics(frames, kind="point")`` -> ``(q, v_minus, restitution) -> (v_plus, impulses)``;
    ``frame_pose(frame)`` -> Function ``q -> T`` (4, 4); ``frame_jacobian(frame,
    reference="world_aligned")`` -> Function ``q -> J`` (6, nv), rows [linear; angular];
    ``frame_velocity(frame, reference="local")`` -> ``(q, v) -> (6,)``;
    ``frame_acceleration(frame, reference="local", classical=False)`` -> ``(q, v, a) -> (6,)``;
    ``rnea_with_forces(frames)`` -> ``(q, v, a, w_1, ..) -> tau`` and ``aba_with_forces(frames)``
    -> ``(q, v, tau, w_1, ..) -> a``, one wrench w (6,) = [fx, fy, fz, tx, ty, tz] per named frame,
    acting at the frame origin, in frame axes.

    q is (nq,) = [x y z qx qy qz qw, joints] with a floating base (the quaternion is normalized
    before use), v (nv,) = [linear, angular in the base frame, joints].
    """

    DEFAULT_OPTIONS = {"cse": True}  # casadi merges repeated subexpressions (a few % fewer instructions)

    def __init__(self, model, options=None):
        """model: a pyoptc.Model (or a SymbolicModel); options: casadi.Function options
        (default {"cse": True})."""
        self.model = model if isinstance(model, SymbolicModel) else SymbolicModel(model)
        self.options = dict(self.DEFAULT_OPTIONS if options is None else options)
        self.nq, self.nv = self.model.nq, self.model.nv
        self._frame_functions = {}

    def __repr__(self):
        return f"Functions(nq={self.nq}, nv={self.nv}, floating_base={self.model.floating_base})"

    # ---------------------------------------------------------------- building blocks

    def _function(self, label, inputs, output_name, build, frame=None, name_parts=None):
        """Function computing `label` of SX symbols {input name: size}; build(*element lists) -> SX.

        Its casadi name is function_name(*name_parts) (default: the label), valid for any robot name."""
        syms = [cs.SX.sym(n, size) for n, size in inputs]
        out = build(*[al.elements(s) for s in syms])
        f = Function(function_name(*(name_parts or (label,))), syms, [out], [n for n, _ in inputs], [output_name],
                     self.options)
        f.label, f.frame = label, frame
        return f

    def _qva(self, third="a"):
        return [("q", self.nq), ("v", self.nv), (third, self.nv)]

    def check_mass_matrix(self, q):
        """Raise the C++ aba's ValueError (naming the joint) if M(q) is singular at the numeric q."""
        check_mass_matrix(self.model, q)

    # ---------------------------------------------------------------- dynamics

    @cached_property
    def rnea(self) -> cs.Function:
        m = self.model
        return self._function("rnea", self._qva(), "tau", lambda q, v, a: al.column(rnea(m, Data(m), q, v, a)))

    @cached_property
    def aba(self) -> cs.Function:
        m = self.model
        return self._function("aba", self._qva("tau"), "a", lambda q, v, tau: al.column(aba(m, Data(m), q, v, tau)))

    @cached_property
    def crba(self) -> cs.Function:
        m = self.model
        return self._function("crba", [("q", self.nq)], "M", lambda q: al.matrix(crba(m, Data(m), q)))

    @cached_property
    def gravity(self) -> cs.Function:
        m = self.model
        return self._function("gravity", [("q", self.nq)], "g", lambda q: al.column(gravity(m, Data(m), q)))

    @cached_property
    def nonlinear_effects(self) -> cs.Function:
        m = self.model
        return self._function(
            "nonlinear_effects", self._qva()[:2], "h", lambda q, v: al.column(nonlinear_effects(m, Data(m), q, v))
        )

    def _with_forces(self, algorithm, name, third, output, frames):
        frames = tuple(frames)
        for f in frames:
            self.model.frame(f)  # ValueError naming an unknown frame
        key = (name, frames)
        if key not in self._frame_functions:
            m = self.model

            def build(q, v, x, *wrenches):
                fext = no_external_forces(m)
                for frame, w in zip(frames, wrenches):
                    add_frame_force(m, frame, Force.from_vector(w), fext)
                return al.column(algorithm(m, Data(m), q, v, x, fext))

            inputs = self._qva(third) + [(f"w_{k}", 6) for k in range(len(frames))]
            label = f"{name}({list(frames)!r})"
            self._frame_functions[key] = self._function(label, inputs, output, build, name_parts=(name, *frames))
        return self._frame_functions[key]

    def rnea_with_forces(self, frames) -> cs.Function:
        """(q, v, a, w_1, .., w_n) -> tau with wrenches w_k (6,) [fx fy fz tx ty tz] on frames[k], frame axes."""
        return self._with_forces(rnea, "rnea_fext", "a", "tau", frames)

    def aba_with_forces(self, frames) -> cs.Function:
        """(q, v, tau, w_1, .., w_n) -> a with wrenches w_k (6,) on frames[k], frame axes."""
        return self._with_forces(aba, "aba_fext", "tau", "a", frames)

    # ---------------------------------------------------------------- contact dynamics

    def _contact_function(self, name, frames, kind, inputs, outputs, build):
        from .contact_dynamics import KINDS, check_held_frames

        frames = [frames] if isinstance(frames, str) else list(frames)
        check_held_frames(self.model, frames, kind)
        key = (name, tuple(frames), kind)
        if key not in self._frame_functions:
            syms = [cs.SX.sym(n, size) for n, size in inputs]
            x, lam = build(*[al.elements(s) for s in syms])
            lam = cs.reshape(lam, KINDS[kind], len(frames)).T  # (frames, rows): one force / wrench per row
            f = Function(function_name(name, *frames, kind), syms, [x, lam], [n for n, _ in inputs], list(outputs),
                         self.options)
            f.label, f.frame = f"{name}({frames!r}, kind={kind!r})", None
            self._frame_functions[key] = f
        return self._frame_functions[key]

    def constrained_dynamics(self, frames, kind: str = "point") -> cs.Function:
        """Function (q, v, tau) -> (a (nv,), forces (len(frames), 3 | 6)): forward dynamics with the frames held
        fixed (J a = -Jdot v), forces world-aligned [N] (kind "surface": wrenches [f; moment about the frame
        origin]), as pyoptc.constrained_dynamics; regular contact sets only (no proximal fallback in a graph)."""
        from .contact_dynamics import constrained_dynamics

        m = self.model
        return self._contact_function(
            "constrained_dynamics", frames, kind, self._qva("tau"), ("a", "forces"),
            lambda q, v, tau: constrained_dynamics(m, Data(m), q, v, tau, list(frames) if not isinstance(frames, str)
                                                   else [frames], kind))

    def impulse_dynamics(self, frames, kind: str = "point") -> cs.Function:
        """Function (q, v_minus, restitution) -> (v_plus (nv,), impulses (len(frames), 3 | 6)) with
        J v_plus = -restitution J v_minus, as pyoptc.impulse_dynamics."""
        from .contact_dynamics import impulse_dynamics

        m = self.model
        return self._contact_function(
            "impulse_dynamics", frames, kind, [("q", self.nq), ("v_minus", self.nv), ("restitution", 1)],
            ("v_plus", "impulses"),
            lambda q, v, e: impulse_dynamics(m, Data(m), q, v, list(frames) if not isinstance(frames, str)
                                             else [frames], e[0], kind))

    # ---------------------------------------------------------------- energy, kinematics

    @cached_property
    def kinetic_energy(self) -> cs.Function:
        m = self.model
        return self._function(
            "kinetic_energy", self._qva()[:2], "T", lambda q, v: cs.SX(kinetic_energy(m, Data(m), q, v))
        )

    @cached_property
    def potential_energy(self) -> cs.Function:
        m = self.model
        return self._function(
            "potential_energy", [("q", self.nq)], "U", lambda q: cs.SX(potential_energy(m, Data(m), q))
        )

    @cached_property
    def center_of_mass(self) -> cs.Function:
        m = self.model

        def build(q):
            data = Data(m)
            forward_kinematics(m, data, q)
            return al.column(center_of_mass(m, data))

        return self._function("center_of_mass", [("q", self.nq)], "com", build)

    def frame_pose(self, frame: str) -> cs.Function:
        """Function q -> T (4, 4): pose of the named frame in the world (translation in m)."""
        self.model.frame(frame)
        key = ("pose", frame)
        if key not in self._frame_functions:
            m = self.model

            def build(q):
                data = Data(m)
                forward_kinematics(m, data, q)
                return al.matrix(frame_pose(m, data, frame))

            self._frame_functions[key] = self._function(
                f"frame_pose({frame!r})", [("q", self.nq)], "T", build, frame, ("frame_pose", frame))
        return self._frame_functions[key]

    def frame_jacobian(self, frame: str, reference: str = "world_aligned") -> cs.Function:
        """Function q -> J (6, nv), rows [linear; angular]: [v_frame; w] = J v.

        reference: "world_aligned" (velocity of the frame origin, world axes; default),
        "local" (frame axes), "world" (spatial velocity at the world origin)."""
        self.model.frame(frame)
        reference = reference_name(reference)
        key = ("jacobian", frame, reference)
        if key not in self._frame_functions:
            m = self.model

            def build(q):
                data = Data(m)
                forward_kinematics(m, data, q)
                return al.matrix(frame_jacobian(m, data, frame, reference))

            label = f"frame_jacobian({frame!r}, {reference!r})"
            self._frame_functions[key] = self._function(
                label, [("q", self.nq)], "J", build, frame,
                ("frame_jacobian", frame) + (() if reference == "world_aligned" else (reference,)))
        return self._frame_functions[key]

    def frame_velocity(self, frame: str, reference: str = "local") -> cs.Function:
        """Function (q, v) -> (6,) spatial velocity [linear; angular] of the frame, as pyoptc.frame_velocity.

        reference: "local" (frame axes, at its origin; default), "world_aligned" (= "local_world_aligned":
        world axes, at its origin), "world" (at the world origin)."""
        self.model.frame(frame)
        reference = reference_name(reference)
        key = ("velocity", frame, reference)
        if key not in self._frame_functions:
            m = self.model

            def build(q, v):
                data = Data(m)
                forward_kinematics_motion(m, data, q, v, [0.0] * m.nv)
                return al.column(frame_velocity(m, data, frame, reference))

            self._frame_functions[key] = self._function(
                f"frame_velocity({frame!r}, {reference!r})", self._qva()[:2], "velocity", build, frame,
                ("frame_velocity", frame, reference))
        return self._frame_functions[key]

    def frame_acceleration(self, frame: str, reference: str = "local", classical: bool = False) -> cs.Function:
        """Function (q, v, a) -> (6,) spatial acceleration [linear; angular] of the frame (gravity not
        included), as pyoptc.frame_acceleration; classical=True adds w x v to the linear part."""
        self.model.frame(frame)
        reference = reference_name(reference)
        key = ("acceleration", frame, reference, bool(classical))
        if key not in self._frame_functions:
            m = self.model

            def build(q, v, a):
                data = Data(m)
                forward_kinematics_motion(m, data, q, v, a)
                return al.column(frame_acceleration(m, data, frame, reference, classical))

            kind = "classical_acceleration" if classical else "frame_acceleration"
            self._frame_functions[key] = self._function(
                f"frame_acceleration({frame!r}, {reference!r}, classical={bool(classical)})", self._qva(),
                "acceleration", build, frame, (kind, frame, reference))
        return self._frame_functions[key]

    # ---------------------------------------------------------------- center of mass, centroidal momentum

    @cached_property
    def com_jacobian(self) -> cs.Function:
        """q -> J (3, nv): d center_of_mass / dt = J v, world axes."""
        m = self.model

        def build(q):
            data = Data(m)
            forward_kinematics(m, data, q)
            return al.matrix(com_jacobian(m, data))

        return self._function("com_jacobian", [("q", self.nq)], "J", build)

    @cached_property
    def centroidal_momentum_matrix(self) -> cs.Function:
        """q -> A (6, nv): h_G = A v, [linear; angular about the center of mass], world axes."""
        m = self.model

        def build(q):
            data = Data(m)
            forward_kinematics(m, data, q)
            return al.matrix(centroidal_momentum_matrix(m, data))

        return self._function("centroidal_momentum_matrix", [("q", self.nq)], "A", build)

    @cached_property
    def centroidal_momentum(self) -> cs.Function:
        """(q, v) -> h_G (6,) = A_G v."""
        m = self.model

        def build(q, v):
            data = Data(m)
            forward_kinematics_motion(m, data, q, v, [0.0] * m.nv)
            return al.column(centroidal_momentum(m, data))

        return self._function("centroidal_momentum", self._qva()[:2], "h", build)

    @cached_property
    def centroidal_momentum_rate(self) -> cs.Function:
        """(q, v, a) -> dh_G/dt (6,) = A_G a + dA_G/dt v (a = 0: the bias dA_G/dt v)."""
        m = self.model

        def build(q, v, a):
            data = Data(m)
            forward_kinematics_motion(m, data, q, v, a)
            return al.column(centroidal_momentum_rate(m, data))

        return self._function("centroidal_momentum_rate", self._qva(), "hdot", build)

    # ---------------------------------------------------------------- derivatives (AD)

    def _derivatives(self, name, third, outputs, algorithm):
        """(q, v, x) -> d algorithm / d(q, v, x) by casadi.jacobian; d/dq is taken along q (+) dq,
        i.e. times the tangent map T(q) of qdot = T(q) v (integrate.py), at dq = 0."""
        m = self.model
        q, v, x = (cs.SX.sym(n, size) for n, size in self._qva(third))
        y = al.column(algorithm(m, Data(m), al.elements(q), al.elements(v), al.elements(x)))
        T = cs.jacobian(al.column(configuration_rate(m, al.elements(q), al.elements(v))), v)
        jacobians = [cs.mtimes(cs.jacobian(y, q), T), cs.jacobian(y, v), cs.jacobian(y, x)][: len(outputs)]
        f = Function(function_name(name), [q, v, x], jacobians, ["q", "v", third], list(outputs), self.options)
        f.label = name
        return f

    @cached_property
    def rnea_derivatives(self) -> cs.Function:
        """(q, v, a) -> (dtau_dq, dtau_dv), (nv, nv) each, AD of rnea (dtau/da is crba)."""
        return self._derivatives("rnea_derivatives", "a", ("dtau_dq", "dtau_dv"), rnea)

    @cached_property
    def aba_derivatives(self) -> cs.Function:
        """(q, v, tau) -> (da_dq, da_dv, da_dtau), (nv, nv) each, AD of aba (da_dtau = M^-1)."""
        return self._derivatives("aba_derivatives", "tau", ("da_dq", "da_dv", "da_dtau"), aba)

    # ---------------------------------------------------------------- the configuration manifold

    @cached_property
    def integrate(self) -> cs.Function:
        """(q (nq,), d (nv,)) -> q1 = q (+) d (nq,), as pyoptc.integrate (the derivatives' tangent convention)."""
        m = self.model
        return self._function("integrate", [("q", self.nq), ("d", self.nv)], "q1",
                              lambda q, d: al.column(integrate_configuration(m, q, d)))

    @cached_property
    def difference(self) -> cs.Function:
        """(q0 (nq,), q1 (nq,)) -> d (nv,) with q0 (+) d = q1, as pyoptc.difference."""
        m = self.model
        return self._function("difference", [("q0", self.nq), ("q1", self.nq)], "d",
                              lambda q0, q1: al.column(difference_configuration(m, q0, q1)))

    # ---------------------------------------------------------------- independent derivation

    @cached_property
    def euler_lagrange(self) -> cs.Function:
        """(q, v, a) -> tau from the Euler-Lagrange equations of L = 1/2 v^T M(q) v - U(q), by AD."""
        syms = [cs.SX.sym(n, size) for n, size in self._qva()]
        tau = euler_lagrange(self.model, *syms)
        f = Function("euler_lagrange", syms, [tau], ["q", "v", "a"], ["tau"], self.options)
        f.label = "euler_lagrange"
        return f

    # ---------------------------------------------------------------- structure of the equations of motion

    @cached_property
    def coriolis_matrix(self) -> cs.Function:
        """(q, v) -> C (nv, nv): Christoffel-consistent Coriolis matrix, C v + g = nonlinear_effects."""
        from .coriolis import CoriolisData, coriolis_matrix

        m = self.model
        return self._function("coriolis_matrix", self._qva()[:2], "C",
                              lambda q, v: al.matrix(coriolis_matrix(m, Data(m), CoriolisData(m), q, v)))

    @cached_property
    def coriolis_coefficients(self) -> cs.Function:
        """q -> B (nv, nv(nv-1)/2) on [v0 v1, v0 v2, ..., v1 v2, ...] (row-major upper triangle)."""
        from .coriolis import coriolis_coefficients

        m = self.model
        return self._function("coriolis_coefficients", [("q", self.nq)], "B",
                              lambda q: al.matrix(coriolis_coefficients(m, Data(m), q)[0]) if m.nv > 1
                              else cs.SX(m.nv, 0))

    @cached_property
    def centrifugal_coefficients(self) -> cs.Function:
        """q -> Cc (nv, nv) on [v0^2, ..., v(n-1)^2]."""
        from .coriolis import coriolis_coefficients

        m = self.model
        return self._function("centrifugal_coefficients", [("q", self.nq)], "Cc",
                              lambda q: al.matrix(coriolis_coefficients(m, Data(m), q)[1]))

    def operational_space(self, frame: str, reference: str = "world_aligned", part="full",
                          damping: float = 0.0) -> cs.Function:
        """Function (q, v) -> (Mx, Vx, Gx, J, Jdot_v): F = Mx xdd + Vx + Gx, xdd = J a + Jdot_v the
        frame's classical acceleration (see pyoptc.operational_space; no singularity check here)."""
        from .operational_space import operational_space, task_rows

        self.model.frame(frame)
        rows = task_rows(part)
        key = ("operational_space", frame, reference, rows, float(damping))
        if key not in self._frame_functions:
            m = self.model
            q, v = cs.SX.sym("q", self.nq), cs.SX.sym("v", self.nv)
            outs = operational_space(m, Data(m), al.elements(q), al.elements(v), frame, reference, rows, damping)
            f = Function(function_name("operational_space", frame), [q, v], list(outs), ["q", "v"],
                         ["Mx", "Vx", "Gx", "J", "Jdot_v"], self.options)
            f.label, f.frame = f"operational_space({frame!r})", frame
            self._frame_functions[key] = f
        return self._frame_functions[key]
