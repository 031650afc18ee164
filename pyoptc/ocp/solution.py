"""What came out: the optimized trajectory as plain data, its interpolation, its checks, plots and files.

A :class:`Solution` is ``Solution(spec, trajectory, stats)``: the ProblemSpec it was solved for (models,
bounds, start, goal, waypoints, contacts), the :class:`pyoptc.ocp.trajectory.Trajectory` (the values at
the collocation points and the method object that interpolates them) and the
:class:`pyoptc.ocp.solver.Stats` of the solve. It samples itself through its method
(:meth:`Solution.sample`), verifies itself with the C++ core (:mod:`pyoptc.ocp.verification`), plots
(:mod:`pyoptc.ocp.plot`) and saves itself as CSV or JSON. Arrays are (points, n) in SI units (see
:mod:`pyoptc.ocp.problem`). It must not import the problem or the transcription.
"""
from __future__ import annotations

import csv
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np

from .._files import bounded_json, read_text
from ..model.locking import full_configuration
from . import contact_tracking, execution, solution_file, verification
from . import plot as plotting
from .floating_base import Layout
from .methods import Collocation
from .serialization import dumps, write_text
from .solver import Stats
from .spec import ProblemSpec
from .trajectory import Sample, Trajectory
from .verification import Excess, Verification  # noqa: F401  (the types of verify()'s results)


def _delegate(owner: str, name: str, doc: str) -> property:
    return property(lambda self: getattr(getattr(self, owner), name), doc=doc)


class Solution:
    """Result of Problem.solve: a (possibly failed) optimized trajectory, as plain data.

    Solution(spec, trajectory, stats, warnings=()): the spec it was solved for, the trajectory, the stats.

    From the stats: success (bool), status (the solver's return status), message (readable),
    iterations, solve_time [s] (the solver call), build_time [s] (spent building the NLP and the
    solver for this solve: 0 when a cached NLP and solver were reused), cost (objective value),
    cost_terms ({term: unweighted value}), cost_weights ({term: weight}), stats (the Stats; as a
    mapping the solver's own statistics), timing ({"functions", "derivatives", "solver", ...} [s]).
    From the trajectory: T [s], t (N+1,), q, v, a, tau (N+1, n) at the knots; t_mid, q_mid, v_mid,
    a_mid, tau_mid (N, n) at the interval midpoints (Hermite-Simpson, else None); collocation (method,
    N, form); contact_forces, contact_forces_mid, velocity_slack_mid.
    From the spec, as it was at solve time (what verify(), plot() and full_q() need): ``model`` (the
    model solved on: the reduced one when joints are locked), ``full_model`` and ``locked_joints``
    ({name: position}), ``bounds``, ``start`` (q0, v0), ``goal``, ``waypoints``, ``path_constraints``,
    ``joint_names``, ``passive_joints`` (the joints without a motor, whose tau is 0 in the plan).
    A solution read from JSON (:meth:`from_json`) has them all but the models (give ``model=``) and the
    path constraints.

    ``warnings``: what makes the plan doubtful although the solver converged (found by
    :meth:`quality_warnings` at solve time, also issued as UserWarning): the interpolation breaking a
    bound between collocation points, a large collocation error (N too small), torque chatter.

    A floating base (``floating_base``): q (., nq) = [base position, quaternion [qx qy qz qw], joints],
    v, a, tau (., nv) with the base rows first (v_lin, w in the base frame; tau's base rows are 0, the base
    has no motor). ``contacts`` (pyoptc.ocp.spec.Contact) and ``contact_forces`` {frame: (N+1, 3 | 6)}:
    each contact's force (or wrench [f; torque]) in the world frame [N, N m] at the frame's origin, zero
    outside its phases (``contact_forces_mid`` at the midpoints). ``velocity_slack_mid`` (N, nv) or None:
    with Hermite-Simpson and contacts held at the knots (DIRCON, see pyoptc.ocp.contacts), the
    correction sum_c J_c(q_m)^T gamma_c of the configuration's rate at each midpoint in the Simpson
    quadrature of q (the rate there is v_mid + velocity_slack_mid; it vanishes as N grows); None: zero.
    ``contact_constraints``: how the contacts were held ("knots" or "points",
    pyoptc.ocp.methods.CONTACT_CONSTRAINTS; None without contacts), saved with the plan; :meth:`summary`
    says what it meant for this method.

    A failed solve keeps the solver's last iterate (all NaN if CasADi itself failed).
    """

    def __init__(self, spec: ProblemSpec, trajectory: Trajectory, stats: Stats, warnings=()):
        if not isinstance(spec, ProblemSpec) or not isinstance(trajectory, Trajectory) or not isinstance(stats, Stats):
            raise ValueError("Solution(spec, trajectory, stats) takes a ProblemSpec, a Trajectory and a Stats")
        self.spec, self.trajectory, self.stats = spec, trajectory, stats
        self.warnings = list(warnings)
        self.layout = Layout(self.q.shape[1], self.v.shape[1], spec.floating_base, spec.ball_quaternions)
        self._verification = None  # verify()'s result with the default arguments, made once

    cost_terms = property(lambda self: dict(self.stats.cost_terms), doc="{term: unweighted value}.")
    cost_weights = property(lambda self: dict(self.stats.cost_weights), doc="{term: weight}.")
    model = property(lambda self: self.spec.reduced_model, doc="The model solved on (None when loaded without one).")
    full_model = property(lambda self: self.spec.model if self.spec.model is not None else self.spec.reduced_model,
                          doc="The model the problem was given (with the locked joints).")
    locked_joints = property(lambda self: self.spec.locked, doc="{joint: position} of the locked joints.")
    start = property(lambda self: None if self.spec.q0 is None else (self.spec.q0, self.spec.v0),
                     doc="(q0, v0), or None.")
    waypoints = property(lambda self: list(self.spec.waypoints), doc="The problem's waypoints, as solved.")
    path_constraints = property(lambda self: list(self.spec.path_constraints),
                                doc="The problem's path constraints, as solved.")
    contacts = property(lambda self: list(self.spec.contacts), doc="The problem's contacts, as solved.")
    joint_names = property(lambda self: list(self.spec.joint_names), doc="The joints of q, in order.")
    passive_joints = property(lambda self: list(self.spec.passive_joints),
                              doc="The joints without a motor (their tau is 0 in the plan).")

    @property
    def method(self) -> str:
        """The collocation method's name, "hermite-simpson" or "trapezoidal"."""
        return self.trajectory.method.name

    @property
    def collocation(self) -> Collocation:
        """(method, N, form) of the solve."""
        return Collocation(self.method, self.N, self.form)

    @property
    def contact_constraints(self) -> str | None:
        """How the contacts were held ("knots" or "points"; None without contacts)."""
        return self.trajectory.method.contact_constraints if self.contacts else None

    @property
    def dynamics(self) -> str:
        """Deprecated spelling of :attr:`form` ("dynamics" means the CasADi dynamics, a RobotDynamics)."""
        warnings.warn("Solution.dynamics is now Solution.form", DeprecationWarning, stacklevel=2)
        return self.form

    # ---------------------------------------------------------------- derived

    @property
    def timing(self) -> dict:
        """Seconds of the solve, from CasADi's timings of the oracle (t_wall_nlp_*, any backend): "solve" (wall,
        the solver call), "build", "functions" (nlp_f and nlp_g: the objective and the rows), "derivatives"
        (nlp_grad_f, nlp_jac_g, nlp_hess_l and nlp_grad: gradient, Jacobian, Hessian of the Lagrangian),
        "nlp_functions" (their sum), "solver" (solve - nlp_functions: the solver itself, mostly its linear
        algebra; "ipopt" the same number, its older name), and each t_wall_nlp_* entry."""
        nlp = {k[len("t_wall_"):]: float(v) for k, v in self.stats.items()
               if k.startswith("t_wall_nlp_") and isinstance(v, (int, float))}
        total_nlp = sum(nlp.values())
        functions = nlp.get("nlp_f", 0.0) + nlp.get("nlp_g", 0.0)
        solver = max(self.solve_time - total_nlp, 0.0)
        return {"solve": self.solve_time, "build": self.build_time, "functions": functions,
                "derivatives": total_nlp - functions, "nlp_functions": total_nlp, "solver": solver, "ipopt": solver,
                **nlp}

    def points(self) -> dict:
        """All collocation points in time order: {"t": (P,), "q", "v", "a", "tau": (P, n), "midpoint": (P,) bool
        (an interior point), "contact_forces": {frame: (P, 3 | 6)}}."""
        return self.trajectory.method.points(self.trajectory)

    def full_q(self, q=None) -> np.ndarray:
        """Configurations of the original model (locked joints filled in), (N+1, full_model.nq)."""
        if self.full_model is None:
            raise ValueError("full_q needs the model (a loaded solution has none: Solution.from_json(path, model=...))")
        return full_configuration(self.full_model, self.locked_joints, self.q if q is None else q)

    # ---------------------------------------------------------------- interpolation

    def sample(self, t, extrapolate: str = "raise") -> Sample:
        """The trajectory at time(s) t [s], interpolated as the collocation method implies (the method
        object's interpolants, pyoptc.ocp.methods).

        Trapezoidal: q, v quadratic per interval (integrals of the linear v, a), a and tau linear.
        Hermite-Simpson: q, v cubic Hermite (slopes v, a at the knots), a and tau quadratic through the
        knot, midpoint and knot values. Returns a Sample; its arrays are (len(t), n), or (n,) for a
        scalar t. Times outside [0, T] (beyond round-off, 1e-9 T): ``extrapolate="raise"`` (default)
        raises ValueError; ``"clamp"`` returns the values at 0 or T (the polynomials are not
        continued past the ends: a held end state, not a prediction)."""
        if extrapolate not in ("raise", "clamp"):
            raise ValueError(f"extrapolate must be 'raise' or 'clamp', got {extrapolate!r}")
        scalar = np.ndim(t) == 0
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if not np.all(np.isfinite(t)):
            raise ValueError("sample: t contains a non-finite time")
        slack = 1e-9 * max(self.T, 1e-300)
        if extrapolate == "raise" and (np.any(t < -slack) or np.any(t > self.T + slack)):
            bad = t[(t < -slack) | (t > self.T + slack)][0]
            raise ValueError(f"sample: t = {bad:.6g} s is outside the trajectory [0, {self.T:.6g}] s "
                             "(pass extrapolate='clamp' to hold the end values)")
        t = np.clip(t, 0.0, self.T)
        x = self.trajectory.method.sample(self.trajectory, t, self.layout)
        if scalar:
            return Sample(t[0], x["q"][0], x["v"][0], x["a"][0], x["tau"][0],
                          {name: f[0] for name, f in x["contact_forces"].items()})
        return Sample(t, x["q"], x["v"], x["a"], x["tau"], x["contact_forces"])

    # ---------------------------------------------------------------- checks with the C++ core (verification.py)

    def verify(self, model=None, substeps: int = 10, points: int = 10, tol=None) -> Verification:
        """Check the solution with the C++ core and judge it (``.passed``, ``.failures``; ``tol``: a relative
        tolerance or a dict of tolerances, see pyoptc.ocp.verdict): :func:`pyoptc.ocp.verification.verify`.
        With the default arguments the result is made once and kept."""
        default = model is None and substeps == 10 and points == 10 and tol is None
        if default and self._verification is not None:
            return self._verification
        check = verification.verify(self, model, substeps, points, tol)
        if default:
            self._verification = check
        return check

    def collocation_error(self, model=None, samples_per_interval: int = 11) -> np.ndarray:
        """See :func:`pyoptc.ocp.verification.collocation_error`."""
        return verification.collocation_error(self, model, samples_per_interval)

    def rollout(self, model=None, substeps: int = 10) -> tuple[np.ndarray, np.ndarray]:
        """See :func:`pyoptc.ocp.verification.rollout`."""
        return verification.rollout(self, model, substeps)

    def track(self, model=None, dt: float = 1e-3, kp=None, kd=None, method: str = "rk4", saturate: bool = False,
              controller: str = "auto", contacts=None):
        """Execute the plan in the C++ simulator under feedback: see :func:`pyoptc.ocp.execution.track`; a plan
        with contacts in the contact simulator, see :func:`pyoptc.ocp.contact_tracking.track`."""
        if self.contacts:
            return contact_tracking.track(self, model, dt, kp, kd, method, saturate, controller, contacts)
        if contacts is not None:
            raise ValueError("contacts= is for a plan with contacts (Problem.contact); this plan has none")
        return execution.track(self, model, dt, 400.0 if kp is None else kp, kd, method, saturate, controller)

    def report(self, model=None, dt: float = 1e-3) -> str:
        """See :func:`pyoptc.ocp.execution.report`."""
        return execution.report(self, model, dt)

    def between_excess(self, points: int = 10) -> dict:
        """See :func:`pyoptc.ocp.verification.between_excess`."""
        return verification.between_excess(self, points)

    def quality_warnings(self, model=None, points: int = 10, check: Verification | None = None) -> list[str]:
        """See :func:`pyoptc.ocp.verification.quality_warnings`."""
        return verification.quality_warnings(self, model, points, check)

    def plot(self, path: str | Path | None = None, samples: int = 400):
        """The figure of :func:`pyoptc.ocp.plot.plot` (saved to ``path`` if given)."""
        return plotting.plot(self, path, samples)

    # ---------------------------------------------------------------- reporting

    def summary(self) -> str:
        """One paragraph: status, cost, time, iterations."""
        state = "solved" if self.success else "FAILED"
        terms = ", ".join(f"{k} {v:.6g}" for k, v in self.cost_terms.items())
        timing = self.timing
        return (f"{state} [{self.status}] {self.message}\n"
                f"  {self.method}, {self.form} dynamics, N = {self.N}, T = {self.T:.4g} s; "
                f"cost {self.cost:.8g} ({terms})\n"
                f"  {self.iterations} iterations, solve {self.solve_time * 1e3:.1f} ms (functions "
                f"{timing['functions'] * 1e3:.1f} ms, derivatives {timing['derivatives'] * 1e3:.1f} ms, solver "
                f"{timing['solver'] * 1e3:.1f} ms), build {self.build_time * 1e3:.1f} ms"
                + (f"\n  {self.trajectory.method.contact_scheme()}"
                   if self.contacts and self.contact_constraints else ""))

    __str__ = summary

    def __repr__(self) -> str:
        return (f"Solution(success={self.success}, status={self.status!r}, cost={self.cost:.6g}, "
                f"method={self.method!r}, form={self.form!r}, N={self.N}, T={self.T:.4g})")

    def _repr_html_(self) -> str:  # (Jupyter: the summary)
        import html

        return f"<pre>{html.escape(self.summary())}</pre>"

    # ---------------------------------------------------------------- files

    def to_csv(self, path: str | Path) -> None:
        """Write the collocation points in time order: t, midpoint (0/1), q_<name> (spec.q_names), v_<name>,
        a_<name>, tau_<name> (spec.v_names) columns."""
        pts = self.points()
        names = {"q": self.spec.q_names, "v": self.spec.v_names, "a": self.spec.v_names, "tau": self.spec.v_names}
        header = ["t", "midpoint"] + [f"{x}_{j}" for x in ("q", "v", "a", "tau") for j in names[x]]
        with open(path, "w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(header)
            for i in range(len(pts["t"])):
                writer.writerow([repr(float(pts["t"][i])), int(pts["midpoint"][i])]
                                + [repr(float(x)) for name in ("q", "v", "a", "tau") for x in pts[name][i]])

    def to_dict(self) -> dict:
        """JSON-ready dict of the trajectory, the solve's results, what it was solved for and the robot (its
        model state): pyoptc.ocp.solution_file.to_dict."""
        return solution_file.to_dict(self)

    def to_json(self, path: str | Path | None = None) -> str | None:
        """:meth:`to_dict` as JSON text (NaN and inf, which JSON lacks, as the strings "nan", "inf", "-inf",
        as pyoptc.ocp.serialization writes a Problem), written to ``path`` (atomically), or returned
        when no path is given."""
        text = dumps(self.to_dict(), "json")
        if path is None:
            return text
        write_text(path, text)
        return None

    @classmethod
    def from_dict(cls, d: dict, model=None, base_dir=None, verify: bool = True) -> "Solution":
        """The Solution of :meth:`to_dict`'s data, checked (ValueError naming a bad entry:
        pyoptc.ocp.solution_file): the trajectory, the results, what it was solved for, and its model (the
        file's robot, or ``model``: the model it was solved on, the reduced one when joints are locked), so
        that verify() and track() check what they check on the solve's own Solution — all but the path
        constraints, which are CasADi functions, not data. A plan that says it succeeded is verified when
        read (``verify``): one that fails reads with success False and status "Verification_Failed"."""
        sol = solution_file.from_dict(cls, d, model, base_dir)
        if verify and sol.success and sol.model is not None:
            check = sol.verify()
            if not check.passed:
                sol.stats = replace(sol.stats, success=False, status=VERIFICATION_FAILED,
                                    message=f"the file says {sol.status} but the plan fails its verification with "
                                            f"the C++ core: {'; '.join(check.failures)}")
        return sol

    @classmethod
    def from_json(cls, path: str | Path, model=None, verify: bool = True) -> "Solution":
        """A Solution read from :meth:`to_json`'s file (see :meth:`from_dict`; null entries of files of
        earlier versions read as NaN)."""
        path = Path(path)
        d = bounded_json(read_text(path, "solution file"))  # (a regular file of at most 64 MiB)
        if not isinstance(d, dict):
            raise ValueError(f"{path}: not a solution file (a JSON mapping written by Solution.to_json)")
        try:
            return cls.from_dict(d, model, base_dir=path.parent, verify=verify)
        except ValueError as error:
            raise ValueError(f"{path}: {error}") from None
        except (TypeError, KeyError, IndexError, AttributeError) as error:  # (a file may come from anyone)
            raise ValueError(f"{path}: not a solution file written by Solution.to_json: an entry is missing or of "
                             f"the wrong kind ({type(error).__name__}: {str(error)[:200]})") from None

    # ---------------------------------------------------------------- pictures (pyoptc.viz)

    def to_html(self, path: str | Path, **options) -> Path:
        """A self-contained interactive HTML page of the motion (the robot's meshes or its 3-D stick figure,
        the obstacles, play/pause, time slider, mouse rotation, torque plots): pyoptc.viz.html_viewer.solution_page
        (options: geometry=, obstacles=, meshes=, effector=, title=, max_faces=). Returns the path."""
        from ..viz.html_viewer import solution_page

        return solution_page(self, path, **options)

    def animate(self, path: str | Path, **options) -> Path:
        """The motion as an animated GIF (the robot's meshes or its 3-D stick figure, the obstacles):
        pyoptc.viz.animation.solution_gif (options: frames=, size=, geometry=, obstacles=, meshes=, effector=).
        Returns the path."""
        from ..viz.animation import solution_gif

        return solution_gif(self, path, **options)


for _owner, _names in (("stats", ("success", "status", "message", "iterations", "solve_time", "build_time", "cost")),
                       ("trajectory", ("T", "t", "q", "v", "a", "tau", "t_mid", "q_mid", "v_mid", "a_mid", "tau_mid",
                                       "contact_forces", "contact_forces_mid", "velocity_slack_mid", "form", "N")),
                       ("spec", ("bounds", "goal", "floating_base", "q_names", "v_names"))):
    for _name in _names:  # (read-only views of the three values a Solution is made of)
        setattr(Solution, _name, _delegate(_owner, _name, f"The {_owner}'s {_name}."))
del _owner, _names, _name


#: The status of a solve the solver called converged but whose plan fails its verification.
VERIFICATION_FAILED = "Verification_Failed"


def judged(solution: Solution) -> Solution:
    """A converged Solution verified with the C++ core (pyoptc.ocp.verification): success stays True only when
    the plan passes; otherwise status VERIFICATION_FAILED and a message naming the failures (the solver's own
    status is kept in ``stats.solver["return_status"]``). The warnings of a converged plan
    (Solution.quality_warnings) are found from the same verification and issued as UserWarnings."""
    check = solution.verify()
    if not check.passed:
        stats = solution.stats
        solution.stats = replace(stats, success=False, status=VERIFICATION_FAILED,
                                 message=f"the solver converged ({stats.status}: {stats.message}) but the plan fails "
                                         f"its verification with the C++ core: {'; '.join(check.failures)}")
    solution.warnings = solution.quality_warnings(check=check)
    for text in solution.warnings:
        warnings.warn(text, UserWarning, stacklevel=4)
    return solution
