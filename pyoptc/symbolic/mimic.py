"""casadi.Functions of a model with mimic joints (twin of cpp/src/mimic.cpp): each one the tree's
function (every joint its own coordinate, ``model.tree``) composed with the linear map of the model's
coordinates to the tree's,

    q_tree = offset + Gq q,   v_tree = G v,   tau = G^T tau_tree,   M = G^T M_tree G,   J = J_tree G,

and forward dynamics a = M^-1 (tau - h) solved with the unpivoted L diag(d) L^T of algebra.SPDInverse
and the pivot test of aba.hpp (the C++ twin's factor_mass_matrix). It composes the tree's graphs and
must not write a recursion of its own or call the C++ core.
"""

from __future__ import annotations

from functools import cached_property

import casadi as cs
import numpy as np

from . import algebra as al
from .functions import Function, Functions
from .naming import function_name


class MimicMap:
    """The numeric map of a model with mimic joints (``model.coordinate_map``): Gq (nq_tree, nq), offset
    (nq_tree,), G (nv_tree, nv), and the restrictions Rq (nq, nq_tree), Rv (nv, nv_tree)."""

    def __init__(self, model):
        c = model.coordinate_map
        nq_tree, nv_tree = len(c["source_q"]), len(c["source_v"])
        self.Gq, self.G = np.zeros((nq_tree, model.nq)), np.zeros((nv_tree, model.nv))
        self.Gq[np.arange(nq_tree), c["source_q"]] = c["multiplier_q"]
        self.G[np.arange(nv_tree), c["source_v"]] = c["multiplier_v"]
        self.offset = np.asarray(c["offset_q"], dtype=float)
        self.Rq, self.Rv = np.zeros((model.nq, nq_tree)), np.zeros((model.nv, nv_tree))
        self.Rq[np.arange(model.nq), c["independent_q"]] = 1.0
        self.Rv[np.arange(model.nv), c["independent_v"]] = 1.0

    def q(self, q):
        return cs.mtimes(cs.DM(self.Gq), q) + cs.DM(self.offset)

    def v(self, v):
        return cs.mtimes(cs.DM(self.G), v)


class MimicModel:
    """What Functions.model is for a model with mimic joints: the tree's SymbolicModel (frames, gravity,
    floating base, ...) with the model's own nq and nv, and the pyoptc model itself (``pyoptc_model``)."""

    def __init__(self, model, tree):
        self.pyoptc_model, self.tree = model, tree
        self.nq, self.nv = int(model.nq), int(model.nv)

    def __getattr__(self, name):
        return getattr(self.tree, name)


class MimicFunctions:
    """The Functions interface (see :class:`Functions`) of a model with mimic joints, from its tree's."""

    def __init__(self, model, options=None):
        self.tree = Functions(model.tree, options)
        self.map = MimicMap(model)
        self.model = MimicModel(model, self.tree.model)
        self.options = self.tree.options
        self.nq, self.nv = int(model.nq), int(model.nv)
        self._frame_functions = {}

    def __repr__(self):
        return f"Functions(nq={self.nq}, nv={self.nv}, floating_base={self.model.floating_base}, mimic)"

    def check_mass_matrix(self, q):
        """Raise the C++ aba's ValueError (naming the joint) if M(q) is singular at the numeric q."""
        check_mass_matrix(self.model.pyoptc_model, q, self)

    # ---------------------------------------------------------------- composition

    def _compose(self, label, tree_function, inputs, fold, name_parts=None, frame=None):
        """Function of symbols `inputs` [(name, kind)] (kind "q", "v" expanded to the tree, else (name, n)
        passed as is) computing fold(tree_function(expanded inputs)); fold: "force" (G^T x), "matrix"
        (G^T X G), "columns" (X G) or None."""
        syms, args = [], []
        for name, kind in inputs:
            size = {"q": self.nq, "v": self.nv}.get(kind, kind)
            s = cs.SX.sym(name, size)
            syms.append(s)
            args.append(self.map.q(s) if kind == "q" else self.map.v(s) if kind == "v" else s)
        out = tree_function(*args)
        G = cs.DM(self.map.G)
        if fold == "force":
            out = cs.mtimes(G.T, out)
        elif fold == "matrix":
            out = cs.mtimes(cs.mtimes(G.T, out), G)
        elif fold == "columns":
            out = cs.mtimes(out, G)
        f = Function(function_name(*(name_parts or (label,))), syms, [out], [n for n, _ in inputs],
                     list(tree_function.name_out()), self.options)
        f.label, f.frame = label, frame
        return f

    def _framed(self, key, build):
        if key not in self._frame_functions:
            self._frame_functions[key] = build()
        return self._frame_functions[key]

    QVA = (("q", "q"), ("v", "v"), ("a", "v"))

    # ---------------------------------------------------------------- dynamics

    @cached_property
    def rnea(self):
        return self._compose("rnea", self.tree.rnea, self.QVA, "force")

    @cached_property
    def crba(self):
        return self._compose("crba", self.tree.crba, (("q", "q"),), "matrix")

    @cached_property
    def gravity(self):
        return self._compose("gravity", self.tree.gravity, (("q", "q"),), "force")

    @cached_property
    def nonlinear_effects(self):
        return self._compose("nonlinear_effects", self.tree.nonlinear_effects, self.QVA[:2], "force")

    def _forward(self, name, frames=()):
        """(q, v, tau, w..) -> a = M^-1 (tau - rnea(q, v, 0, w..)), M's pivots tested as in C++."""
        q, v, tau = cs.SX.sym("q", self.nq), cs.SX.sym("v", self.nv), cs.SX.sym("tau", self.nv)
        wrenches = [cs.SX.sym(f"w_{k}", 6) for k in range(len(frames))]
        M = self.crba(q)
        inverse = self.rnea_with_forces(frames) if frames else self.rnea
        h = inverse(q, v, cs.SX.zeros(self.nv), *wrenches)
        rows = [[M[j, k] for k in range(self.nv)] for j in range(self.nv)]
        inv = al.SPDInverse(rows)  # (the pivot test needs numbers: check_mass_matrix)
        a = al.column(inv.solve([tau[k] - h[k] for k in range(self.nv)]))
        label = name if not frames else f"{name}({list(frames)!r})"
        f = Function(function_name(name, *frames), [q, v, tau, *wrenches], [a],
                     ["q", "v", "tau"] + [f"w_{k}" for k in range(len(frames))], ["a"], self.options)
        f.label = label
        return f

    @cached_property
    def aba(self):
        return self._forward("aba")

    def rnea_with_forces(self, frames):
        frames = tuple(frames)
        tree = self.tree.rnea_with_forces(frames)
        return self._framed(("rnea_fext", frames), lambda: self._compose(
            f"rnea_fext({list(frames)!r})", tree, self.QVA + tuple((f"w_{k}", 6) for k in range(len(frames))),
            "force", ("rnea_fext", *frames)))

    def aba_with_forces(self, frames):
        frames = tuple(frames)
        for f in frames:
            self.model.frame(f)
        return self._framed(("aba_fext", frames), lambda: self._forward("aba_fext", frames))

    # ---------------------------------------------------------------- energy, kinematics, momentum

    @cached_property
    def kinetic_energy(self):
        return self._compose("kinetic_energy", self.tree.kinetic_energy, self.QVA[:2], None)

    @cached_property
    def potential_energy(self):
        return self._compose("potential_energy", self.tree.potential_energy, (("q", "q"),), None)

    @cached_property
    def center_of_mass(self):
        return self._compose("center_of_mass", self.tree.center_of_mass, (("q", "q"),), None)

    @cached_property
    def com_jacobian(self):
        return self._compose("com_jacobian", self.tree.com_jacobian, (("q", "q"),), "columns")

    @cached_property
    def centroidal_momentum_matrix(self):
        return self._compose("centroidal_momentum_matrix", self.tree.centroidal_momentum_matrix, (("q", "q"),),
                             "columns")

    @cached_property
    def centroidal_momentum(self):
        return self._compose("centroidal_momentum", self.tree.centroidal_momentum, self.QVA[:2], None)

    @cached_property
    def centroidal_momentum_rate(self):
        return self._compose("centroidal_momentum_rate", self.tree.centroidal_momentum_rate, self.QVA, None)

    def frame_pose(self, frame):
        tree = self.tree.frame_pose(frame)
        return self._framed(("pose", frame), lambda: self._compose(
            tree.label, tree, (("q", "q"),), None, ("frame_pose", frame), frame))

    def frame_jacobian(self, frame, reference="world_aligned"):
        tree = self.tree.frame_jacobian(frame, reference)
        return self._framed(("jacobian", frame, reference), lambda: self._compose(
            tree.label, tree, (("q", "q"),), "columns", ("frame_jacobian", frame, reference), frame))

    def frame_velocity(self, frame, reference="local"):
        tree = self.tree.frame_velocity(frame, reference)
        return self._framed(("velocity", frame, reference), lambda: self._compose(
            tree.label, tree, self.QVA[:2], None, ("frame_velocity", frame, reference), frame))

    def frame_acceleration(self, frame, reference="local", classical=False):
        tree = self.tree.frame_acceleration(frame, reference, classical)
        return self._framed(("acceleration", frame, reference, bool(classical)), lambda: self._compose(
            tree.label, tree, self.QVA, None, ("frame_acceleration", frame, reference, str(classical)), frame))

    # ---------------------------------------------------------------- structure of the equations of motion

    @cached_property
    def coriolis_matrix(self):
        return self._compose("coriolis_matrix", self.tree.coriolis_matrix, self.QVA[:2], "matrix")

    def _coefficients(self, centrifugal):
        """B or Cc from C(q, e_j) of the model's own C (as coriolis.cpp): Cc[:, j] = C(q, e_j) e_j,
        B[:, (j, k)] = C(q, e_j) e_k + C(q, e_k) e_j (j < k)."""
        q, n = cs.SX.sym("q", self.nq), self.nv
        C = [self.coriolis_matrix(q, cs.DM(np.eye(n)[j])) for j in range(n)]
        if centrifugal:
            out = cs.horzcat(*[C[j][:, j] for j in range(n)]) if n else cs.SX(0, 0)
        else:
            cols = [C[j][:, k] + C[k][:, j] for j in range(n) for k in range(j + 1, n)]
            out = cs.horzcat(*cols) if cols else cs.SX(n, 0)
        name = "centrifugal_coefficients" if centrifugal else "coriolis_coefficients"
        f = Function(function_name(name), [q], [out], ["q"], ["Cc" if centrifugal else "B"], self.options)
        f.label = name
        return f

    @cached_property
    def coriolis_coefficients(self):
        return self._coefficients(False)

    @cached_property
    def centrifugal_coefficients(self):
        return self._coefficients(True)

    def operational_space(self, frame, reference="world_aligned", part="full", damping=0.0):
        """(q, v) -> (Mx, Vx, Gx, J, Jdot_v) from this model's M, C v, g, J and the classical acceleration
        at a = 0 (operational_space.task_space)."""
        from .operational_space import task_rows, task_space

        if reference not in ("world_aligned", "local"):
            raise ValueError(f"unknown reference '{reference}' (expected world_aligned or local)")
        rows = task_rows(part)
        key = ("operational_space", frame, reference, rows, float(damping))
        if key not in self._frame_functions:
            q, v = cs.SX.sym("q", self.nq), cs.SX.sym("v", self.nv)
            J6 = self.frame_jacobian(frame, reference)(q)
            a6 = self.frame_acceleration(frame, reference, True)(q, v, cs.SX.zeros(self.nv))
            J = cs.vertcat(*[J6[r, :] for r in rows])
            Jdot_v = cs.vertcat(*[a6[r] for r in rows])
            outs = task_space(self.crba(q), cs.mtimes(self.coriolis_matrix(q, v), v), self.gravity(q), J, Jdot_v,
                              damping)
            f = Function(function_name("operational_space", frame), [q, v], list(outs), ["q", "v"],
                         ["Mx", "Vx", "Gx", "J", "Jdot_v"], self.options)
            f.label, f.frame = f"operational_space({frame!r})", frame
            self._frame_functions[key] = f
        return self._frame_functions[key]

    # ---------------------------------------------------------------- the configuration manifold, derivatives

    @cached_property
    def integrate(self):
        """(q, d) -> q (+) d: the tree's, restricted to the independent coordinates."""
        tree = self.tree.integrate
        return self._restricted("integrate", lambda q, d: tree(self.map.q(q), self.map.v(d)),
                                (("q", self.nq), ("d", self.nv)), "q1", self.map.Rq)

    @cached_property
    def difference(self):
        tree = self.tree.difference
        return self._restricted("difference", lambda q0, q1: tree(self.map.q(q0), self.map.q(q1)),
                                (("q0", self.nq), ("q1", self.nq)), "d", self.map.Rv)

    def _restricted(self, name, build, inputs, output, R):
        syms = [cs.SX.sym(n, size) for n, size in inputs]
        f = Function(function_name(name), syms, [cs.mtimes(cs.DM(R), build(*syms))], [n for n, _ in inputs],
                     [output], self.options)
        f.label = name
        return f

    def _configuration_rate(self, q, v):
        from .integrate import configuration_rate

        rate = al.column(configuration_rate(self.tree.model, al.elements(self.map.q(q)), al.elements(self.map.v(v))))
        return cs.mtimes(cs.DM(self.map.Rq), rate)

    def _derivatives(self, name, algorithm, third, outputs):
        q, v, x = cs.SX.sym("q", self.nq), cs.SX.sym("v", self.nv), cs.SX.sym(third, self.nv)
        y = algorithm(q, v, x)
        T = cs.jacobian(self._configuration_rate(q, v), v)
        jacobians = [cs.mtimes(cs.jacobian(y, q), T), cs.jacobian(y, v), cs.jacobian(y, x)][: len(outputs)]
        f = Function(function_name(name), [q, v, x], jacobians, ["q", "v", third], list(outputs), self.options)
        f.label = name
        return f

    @cached_property
    def rnea_derivatives(self):
        return self._derivatives("rnea_derivatives", self.rnea, "a", ("dtau_dq", "dtau_dv"))

    @cached_property
    def aba_derivatives(self):
        return self._derivatives("aba_derivatives", self.aba, "tau", ("da_dq", "da_dv", "da_dtau"))

    @cached_property
    def euler_lagrange(self):
        """(q, v, a) -> tau by AD of L = 1/2 v^T M v - U of the model's own M and U (qdot = v only)."""
        if self.nq != self.nv:
            raise ValueError("euler_lagrange needs coordinates with qdot = v (no floating base, no spherical joint)")
        q, v, a = (cs.SX.sym(n, self.nv if n != "q" else self.nq) for n in ("q", "v", "a"))
        L = 0.5 * cs.mtimes(v.T, cs.mtimes(self.crba(q), v)) - self.potential_energy(q)
        dL_dv = cs.gradient(L, v)
        tau = cs.jtimes(dL_dv, q, v) + cs.jtimes(dL_dv, v, a) - cs.gradient(L, q)
        f = Function("euler_lagrange", [q, v, a], [tau], ["q", "v", "a"], ["tau"], self.options)
        f.label = "euler_lagrange"
        return f


def check_mass_matrix(model, q, fns):
    """Raise the C++ aba's ValueError (naming the joint) if the mass matrix of a model with mimic joints
    (fns its MimicFunctions) is singular at the numeric q: a pivot of M's unpivoted L diag(d) L^T at most
    SINGULAR_PIVOT_RATIO times M's diagonal entry (mimic.cpp's factor_mass_matrix)."""
    from .._core import SINGULAR_PIVOT_RATIO

    if len(q) != model.nq:
        raise ValueError(f"q has {len(q)} entries, expected nq = {model.nq}")
    M = np.array(fns.crba(np.asarray(q, dtype=float)), dtype=float)
    for j in range(len(M)):  # the first leading block whose last pivot fails
        floor = [0.0] * j + [SINGULAR_PIVOT_RATIO * M[j, j]]
        try:
            al.SPDInverse([list(row[: j + 1]) for row in M[: j + 1]], floor=floor)
        except ValueError:
            c = model.coordinate_map
            k = c["independent_v"][j]  # the tree dof, and its body
            body = max(i for i, first in enumerate(model.body_idx_v) if first <= k)
            raise ValueError(f"singular mass matrix at joint '{model.body_joint_names[body]}': the inertia it moves "
                             "vanishes in some direction (a massless subtree, or a massless body whose child joint "
                             "spins about the same axis)") from None
