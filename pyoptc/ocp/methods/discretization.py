"""What a discretization of the horizon is: its points, its formulas on one interval, and what follows.

A :class:`Discretization` cuts [0, T] into N uniform intervals of length h = T / N and owns everything
that depends on how a trajectory is represented on them: the collocation points (the N + 1 knots, and
the ``interior`` points of every interval, e.g. Hermite-Simpson's midpoint), the defects that make an
interval consistent with the dynamics, the quadrature of running costs, the interpolation of states
and inputs between the points (what :meth:`pyoptc.ocp.Solution.sample` evaluates), the Lie-group step
of a floating base's orientation, the Bernstein control points that bound the interpolation between
the points (``enforce_between``) and how a contact phase is held. The transcription, the guess and
the solution ask it, never branch on which one it is; a new method (e.g. multiple shooting: no interior
point, defects from an integrator) is a new subclass.

The formulas are written once with plain arithmetic on lists over the points of ONE interval, in
time order — ``x = [x_k, (interior...), x_{k+1}]`` a state component, ``f`` its time derivative at the
same points (for x = q, f = v; for x = v, f = a), ``u`` an input-like quantity (tau, a contact force) —
so the same code runs on numpy arrays (sampling and verifying a solution) and on CasADi symbols
(building the NLP). s = (t - t_k) / h in [0, 1] is the normalized time inside the interval.
Notation: Kelly, "An Introduction to Trajectory Optimization" (SIAM Review 2017); Betts, "Practical
Methods for Optimal Control" (2010).

This module must not import the problem, the transcription or the solution (they import it);
a point is named (group, k): group 0 the knots (k = 0..N), group j >= 1 the j-th interior point of
interval k (k = 0..N-1).
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

#: How a contact phase is held (the option contact_constraints, see pyoptc.ocp.contacts): "knots" (where
#: the method supports it, Hermite-Simpson: position, velocity and acceleration at the knots, a velocity
#: slack per interval, as DIRCON) or "points" (the position at every collocation point, the acceleration
#: at the phase's first one). The first is the default.
CONTACT_CONSTRAINTS = ("knots", "points")


def check_contact_constraints(value) -> str:
    """The contact_constraints option, or ValueError naming the allowed values."""
    if not isinstance(value, str) or value not in CONTACT_CONSTRAINTS:
        raise ValueError(f"contact_constraints must be one of {', '.join(map(repr, CONTACT_CONSTRAINTS))} "
                         f"(how a contact phase is held), got {value!r}")
    return value


def bernstein_interior(d: int, x_a, dx_a, x_b, dx_b, ds):
    """Interior Bernstein control points of a polynomial of degree d <= 3 on a piece of length ds in
    s, from its values x and slopes dx = dx/ds at the piece's ends: [] (d = 1), [x_a + ds/2 dx_a]
    (d = 2), [x_a + ds/3 dx_a, x_b - ds/3 dx_b] (d = 3). The polynomial lies in the convex hull of
    its control points (Farouki, "The Bernstein polynomial basis: a centennial retrospective",
    CAGD 2012), so bounding them bounds the whole piece."""
    if d == 1:
        return []
    if d == 2:
        return [x_a + ds / 2 * dx_a]
    return [x_a + ds / 3 * dx_a, x_b - ds / 3 * dx_b]


@dataclass(frozen=True)
class Discretization(ABC):
    """N uniform intervals and the formulas of one method on them (a value: frozen, hashable, picklable).

    N: number of intervals (>= 1); contact_constraints: how contact phases are held ("knots" or
    "points", see :data:`CONTACT_CONSTRAINTS`; a method that cannot hold them at the knots holds them
    at every point whatever this says)."""

    N: int
    contact_constraints: str = "knots"

    #: the method's name ("trapezoidal", ...), as Problem.solve(method=...) takes it
    name: ClassVar[str]
    #: the interior collocation points of an interval: (suffix of their variables' names, s)
    interior: ClassVar[tuple[tuple[str, float], ...]] = ()
    #: polynomial degree per interval of the (state, input) interpolants
    degree: ClassVar[tuple[int, int]]
    #: what the collocation points are, in words ("a knot", "a knot or a midpoint")
    point_kinds: ClassVar[str] = "a knot"
    #: True for a method solved by pyoptc.ocp.shooting (its own solvers) rather than as a CasADi NLP
    shooting: ClassVar[bool] = False

    def __post_init__(self):
        N = self.N
        if isinstance(N, bool) or not isinstance(N, (int, np.integer)) or N < 1:
            raise ValueError(f"N (number of intervals) must be an integer >= 1, got {N!r}")
        object.__setattr__(self, "N", int(N))
        check_contact_constraints(self.contact_constraints)

    # ================================================================ points

    @property
    def groups(self) -> tuple[tuple[str, float], ...]:
        """The point groups, (suffix, s): the knots ("", 0.0), then each interior point of an interval."""
        return (("", 0.0),) + self.interior

    def count(self, group: int) -> int:
        """Number of points in a group: N + 1 knots, N of each interior point."""
        return self.N + 1 if group == 0 else self.N

    def interval_points(self, k: int) -> list[tuple[int, int]]:
        """The points (group, k) of interval k in time order: knot k, its interior points, knot k + 1."""
        return [(0, k)] + [(j, k) for j in range(1, len(self.groups))] + [(0, k + 1)]

    def point_times(self, T: float) -> list[tuple[float, int, int]]:
        """All collocation points in time order: (t [s], group, k)."""
        h = T / self.N
        out = [(k * h, 0, k) for k in range(self.N + 1)]
        out += [((k + s) * h, j, k) for j, (_, s) in enumerate(self.interior, start=1) for k in range(self.N)]
        return sorted(out)

    def group_fractions(self, group: int) -> np.ndarray:
        """Time fractions t / T of a group's points (count(group),)."""
        return (np.arange(self.count(group)) + self.groups[group][1]) / self.N

    def locate(self, fraction: float) -> tuple[int, float]:
        """(interval k, normalized time s in [0, 1]) of time fraction ``fraction`` (t / T)."""
        x = fraction * self.N
        k = min(int(np.floor(x)), self.N - 1)
        return k, x - k

    def point_at(self, fraction: float, tol: float = 1e-12) -> tuple[int, int] | None:
        """The collocation point (group, k) at time fraction ``fraction``, or None between points."""
        k, s = self.locate(fraction)
        if abs(s) < tol:
            return 0, k
        if abs(s - 1) < tol:
            return 0, k + 1
        return next(((j, k) for j, (_, sj) in enumerate(self.interior, start=1) if abs(s - sj) < tol), None)

    def split_name(self, name: str) -> tuple[str, float]:
        """(name without its group suffix, the group's s) of a name such as "rnea_mid" (the time of row i
        of such a block is (i + s) h)."""
        for suffix, s in self.interior:
            if name.endswith(suffix):
                return name[: -len(suffix)], s
        return name, 0.0

    # ================================================================ formulas on one interval

    @abstractmethod
    def defects(self, x: list, f: list, h) -> list:
        """The defects of one interval, zero on a consistent trajectory: one per point after the first
        (the interior points', then the last knot's), each of x's shape."""

    @abstractmethod
    def quadrature(self, L: list, h):
        """Integral over one interval of a running cost with values L at its points [unit * s]."""

    @abstractmethod
    def rate_squared_integral(self, u: list, h, dot):
        """Exact integral over one interval of |du/dt|^2 for the input interpolant; dot(a, b) is the inner
        product for the array type at hand (numpy or CasADi)."""

    @abstractmethod
    def state_at(self, s, x: list, f: list, h):
        """The interpolant of a state at normalized time s (scalar or broadcastable), from its values x and
        rates f at the interval's points (entries it does not use may be None)."""

    @abstractmethod
    def state_rate_at(self, s, x: list, f: list, h):
        """d/dt of :meth:`state_at` (the interpolant's own slope, compared with f for the collocation error)."""

    @abstractmethod
    def input_at(self, s, u: list):
        """The input interpolant at normalized time s, from its values u at the interval's points."""

    @abstractmethod
    def input_rate_at(self, s, u: list):
        """d/ds of :meth:`input_at` (per unit normalized time; divide by h for d/dt)."""

    def rotation_increment(self, s, w: list, w_s, h, slack=None):
        """Theta(s) (3,): a floating base's rotation vector from the start of the interval to normalized time
        s, from the body rates w at the interval's points and w_s = w(s) (see pyoptc.ocp.floating_base):
        w's interpolant integrated from Theta = 0, its end value the method's quadrature of w. slack (3,) or
        None: added to the interior rates in the quadrature (the contacts' velocity slack, DIRCON)."""
        rates = w if slack is None else [w[0], *(wj + slack for wj in w[1:-1]), w[-1]]
        total = self.quadrature(rates, h)
        return self.state_at(s, [0.0 * w[0], *[None] * len(self.interior), total], w, h)

    def quadrature_weights(self) -> list[np.ndarray]:
        """Per group, the weights (per unit step h) of :meth:`quadrature` over the N intervals: the integral
        of a running cost is h * sum_j weights[j] @ L_j, L_j its values at group j's points."""
        out = [np.zeros(self.count(j)) for j in range(len(self.groups))]
        points = len(self.groups) + 1
        for k in range(self.N):  # the rule applied to unit values, interval by interval
            for position, (j, i) in enumerate(self.interval_points(k)):
                out[j][i] += self.quadrature([1.0 if p == position else 0.0 for p in range(points)], 1.0)
        return out

    def control_points(self, enforce: int, x: list, f: list, u: list, h) -> tuple[list, list]:
        """Bernstein control points bounding the interpolation between the points with ``enforce`` = k cuts:
        each interval cut at s_j = j / (k + 1) into k + 1 pieces, the interior control points of each
        piece of the state and input interpolants from the values and slopes at the cuts.
        x, f: lists over the interval's points for each state [(x, f), ...]; u: inputs [u, ...].
        Returns (rows, cuts): rows [(kind index, control point)] — kind index i < len(x) a state,
        len(x) + i an input — and cuts [(s, [state values], [input values])] at the k cuts that are no
        collocation point (whose variables are bounded already)."""
        cuts = [j / (enforce + 1) for j in range(enforce + 2)]
        d_state, d_input = self.degree

        def at(s):  # [(value, d/ds)] of each state and input at s
            return ([(self.state_at(s, xi, fi, h), h * self.state_rate_at(s, xi, fi, h)) for xi, fi in zip(x, f)]
                    + [(self.input_at(s, ui), self.input_rate_at(s, ui)) for ui in u])

        ends = [at(s) for s in cuts]
        rows = []
        for j in range(enforce + 1):  # interior control points of piece j
            ds = cuts[j + 1] - cuts[j]
            for i, ((xa, dxa), (xb, dxb)) in enumerate(zip(ends[j], ends[j + 1])):
                rows += [(i, p) for p in bernstein_interior(d_state if i < len(x) else d_input, xa, dxa, xb, dxb, ds)]
        interior = {s for _, s in self.interior}
        between = [(s, [v for v, _ in end[:len(x)]], [v for v, _ in end[len(x):]])
                   for s, end in zip(cuts[1:-1], ends[1:-1]) if s not in interior]
        return rows, between

    # ================================================================ contacts

    def holds_at_knots(self, phase) -> bool:
        """Whether a contact phase (its points (group, k) in time order) is held at the knots with a velocity
        slack per interval rather than at every point (see pyoptc.ocp.contacts)."""
        return False

    def held_intervals(self, phase) -> list[int]:
        """The intervals k (knots k and k + 1 both in it) of a knot-held phase; [] for another phase."""
        return list(range(phase[0][1], phase[-1][1])) if self.holds_at_knots(phase) else []

    def slack_contacts(self, contacts: int) -> list[int]:
        """Which of ``contacts`` contacts have a velocity slack per interval ("slack_<c>"): none here."""
        return []

    def contact_scheme(self) -> str:
        """One line saying how contact phases are held (for summaries)."""
        why = f" ({self.name})" if self.contact_constraints == "knots" else ""
        return f"contacts held by their position at every collocation point{why}"

    # ================================================================ trajectories

    def interval_values(self, trajectory, name: str, k):
        """The values of ``name`` ("q", "v", "a", "tau") at the points of intervals k (array (m,)): a list
        over the interval's points of (m, n) arrays."""
        knots = trajectory.values(name)
        return [knots[k]] + [trajectory.values(name, suffix)[k] for suffix, _ in self.interior] + [knots[k + 1]]

    def _where(self, trajectory, t):
        h = trajectory.T / self.N
        k = np.clip(np.floor(t / h).astype(int), 0, self.N - 1)
        return h, k, (t / h - k)[:, None]

    def trajectory_defects(self, trajectory, layout, spec=None, model=None) -> dict | None:
        """The defects of a method whose equations are not :meth:`defects` on the points (which need the spec and
        the model, e.g. a shooting step's), in pyoptc.ocp.verification.method_defects' form; None (here): the
        verification evaluates :meth:`defects` on the stored values."""
        return None

    def points(self, trajectory) -> dict:
        """All collocation points in time order: {"t": (P,), "q", "v", "a", "tau": (P, n), "midpoint": (P,)
        bool (an interior point), "contact_forces": {frame: (P, 3 | 6)}}."""
        suffixes = [suffix for suffix, _ in self.groups]
        order = np.argsort(np.concatenate([trajectory.values("t", sfx) for sfx in suffixes]), kind="stable")
        out = {name: np.concatenate([trajectory.values(name, sfx) for sfx in suffixes])[order]
               for name in ("t", "q", "v", "a", "tau")}
        out["midpoint"] = np.concatenate([np.full(self.count(j), j > 0) for j in range(len(suffixes))])[order]
        out["contact_forces"] = {frame: np.concatenate([trajectory.values("contact_forces", sfx)[frame]
                                                        for sfx in suffixes])[order]
                                 for frame in trajectory.contact_forces}
        return out

    def slack(self, trajectory, k):
        """The contacts' velocity slack of intervals k (m, nv), or None."""
        return None

    def sample(self, trajectory, t: np.ndarray, layout) -> dict:
        """The interpolation at times t (k,) within [0, T]: {"q", "v", "a", "tau": (k, n),
        "contact_forces": {frame: (k, 3 | 6)}}; layout (pyoptc.ocp.floating_base.Layout) integrates a
        floating base's orientation."""
        h, k, s = self._where(trajectory, t)
        values = {name: self.interval_values(trajectory, name, k) for name in ("q", "v", "a", "tau")}
        v = self.state_at(s, values["v"], values["a"], h)
        q = layout.sample_configuration(self, s, values["q"], values["v"], v, h, self.slack(trajectory, k))
        forces = {}
        for frame, f in trajectory.contact_forces.items():
            u = [f[k]] + [trajectory.values("contact_forces", suffix)[frame][k] for suffix, _ in self.interior]
            forces[frame] = self.input_at(s, u + [f[k + 1]])
        return {"q": q, "v": v, "a": self.input_at(s, values["a"]), "tau": self.input_at(s, values["tau"]),
                "contact_forces": forces}

    def state_rates(self, trajectory, t: np.ndarray, layout) -> tuple[np.ndarray, np.ndarray]:
        """Slopes at times t of the interpolants of q (its Euclidean part with a floating base: base
        position and joints) and of v: ((k, nq | nq - 4), (k, nv))."""
        h, k, s = self._where(trajectory, t)
        q, v, a = (self.interval_values(trajectory, name, k) for name in ("q", "v", "a"))
        E = layout.euclidean
        rates = [layout.euclidean_rate(qj, vj) for qj, vj in zip(q, v)]
        return (self.state_rate_at(s, [qj[:, E] for qj in q], rates, h), self.state_rate_at(s, v, a, h))
