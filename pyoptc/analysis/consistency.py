"""Cross-check: every algorithm in C++ and in the CasADi mirror (and Euler-Lagrange by AD). It compares
the two implementations and reports; it must not change a model it is given (the perturbed model of
its self-test is a new one) or import the OCP.

``pyoptc.crosscheck(model)`` evaluates both implementations at random states and reports the
worst disagreement per algorithm; ``pyoptc check ROBOT.urdf`` runs it from the shell.
CasADi is imported only when a check runs, so ``import pyoptc`` stays fast.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

import pyoptc._core as _core  # (the C++ side of every comparison, named so at each call)

from ..model.configurations import random_configuration
from ..model.urdf_text import with_link_mass_scaled

COEFFICIENTS_MAX_NV = 12  # coriolis / centrifugal coefficient tables are compared up to this size


@dataclass
class CheckRow:
    """One algorithm: worst absolute error, worst relative error ||x - y|| / max(1, ||y||)
    (y the C++ value) over the samples, and whether that is within the tolerance."""

    name: str
    max_abs: float = 0.0
    max_rel: float = 0.0
    worst: str = ""  # where the worst relative error occurred
    count: int = 0  # comparisons made
    skipped: str = ""  # reason, when the algorithm could not be compared
    tol: float = 1e-9

    @property
    def passed(self) -> bool:
        """True when the row was skipped (both sides refused) or every comparison was within tol."""
        return bool(self.skipped) or (self.count > 0 and self.max_rel <= self.tol)

    def add(self, got, expected, where=""):
        """Record one comparison of `got` (CasADi) with `expected` (C++)."""
        got, expected = np.asarray(got, dtype=float), np.asarray(expected, dtype=float)
        if got.shape != expected.shape or not np.all(np.isfinite(got)):
            err_abs = err_rel = math.inf
        else:
            diff = got - expected
            err_abs = float(np.max(np.abs(diff), initial=0.0))
            err_rel = float(np.linalg.norm(diff) / max(1.0, np.linalg.norm(expected)))
        self.count += 1
        if self.count == 1 or err_rel > self.max_rel:
            self.worst = where
        self.max_abs = max(self.max_abs, err_abs)
        self.max_rel = max(self.max_rel, err_rel)


@dataclass
class CrosscheckReport:
    """Result of :func:`crosscheck`: ``rows`` (one CheckRow per algorithm), ``passed`` (all within
    ``tol``), ``failures`` (the rows that are not); ``str(report)`` is a readable table."""

    rows: list = field(default_factory=list)
    tol: float = 1e-9
    samples: int = 0
    seed: int = 0
    description: str = ""

    @property
    def passed(self) -> bool:
        """True when every row passed."""
        return all(row.passed for row in self.rows)

    @property
    def failures(self) -> list:
        """The rows that did not pass."""
        return [row for row in self.rows if not row.passed]

    def __getitem__(self, name) -> CheckRow:
        for row in self.rows:
            if row.name == name:
                return row
        raise KeyError(f"no algorithm {name!r} in the report (have: {', '.join(r.name for r in self.rows)})")

    def __str__(self):
        w = max([len(r.name) for r in self.rows] + [9])
        lines = [
            f"pyoptc crosscheck: C++ vs CasADi{' - ' + self.description if self.description else ''}",
            f"{self.samples} random states, seed {self.seed}, tolerance {self.tol:.1e} on ||x - y|| / max(1, ||y||)",
            "",
            f"{'algorithm':<{w}} {'max abs err':>12} {'max rel err':>12}  result",
            f"{'-' * w} {'-' * 12} {'-' * 12}  ------",
        ]
        for row in self.rows:
            if row.skipped:
                lines.append(f"{row.name:<{w}} {'-':>12} {'-':>12}  skipped ({row.skipped})")
                continue
            result = "ok" if row.passed else "FAIL" + (f" (worst: {row.worst})" if row.worst else "")
            lines.append(f"{row.name:<{w}} {row.max_abs:>12.2e} {row.max_rel:>12.2e}  {result}")
        checked = [r for r in self.rows if not r.skipped]
        lines.append("")
        if self.passed:
            lines.append(f"PASSED: all {len(checked)} algorithms agree")
        else:
            names = ", ".join(r.name for r in self.failures)
            lines.append(f"FAILED: {len(self.failures)} of {len(checked)} disagree: {names}")
        return "\n".join(lines)

    __repr__ = __str__


def tip_frames(model, limit=3):
    """Up to `limit` frames on leaf bodies (the last frame of each), e.g. end effectors."""
    parents = set(model.body_parents)
    leaves = [b for b in range(model.n_bodies) if b not in parents]
    tips = {}
    for name in model.frame_names:
        body = model.frame_body(name)
        if body in leaves:
            tips[body] = name
    return [tips[b] for b in sorted(tips)][-limit:] if tips else list(model.frame_names[-1:])


def crosscheck(model, samples: int = 10, seed: int = 0, tol: float = 1e-9, symbolic_model=None,
               frames=None) -> CrosscheckReport:
    """Evaluate every algorithm in C++ and in CasADi (pyoptc.symbolic) at random states.

    model: the pyoptc.Model evaluated in C++. symbolic_model: the Model the CasADi functions are
    built from (default: the same); pass a different one to see the check fail.
    samples: random states (q, v, a, tau); seed: numpy seed; tol: the largest relative error
    ||casadi - c++|| / max(1, ||c++||) that passes. frames: link frames whose poses and
    Jacobians are compared (default: up to 3 frames on leaf bodies); external forces are
    applied on them in the rnea/aba fext checks.

    Also compares the Euler-Lagrange equations of L = 1/2 v^T M v - U (CasADi AD, fixed base
    only) with the C++ rnea, and constrained / impulse dynamics with up to nv / 3 of the frames
    held as point contacts and the first as a surface contact (nv >= 6). Returns a
    CrosscheckReport (``.passed``, ``print(report)``).
    """
    from ..symbolic import functions as symbolic_functions  # imports casadi
    from ..symbolic.kinematics import REFERENCES

    if samples < 1:
        raise ValueError(f"samples must be >= 1, got {samples}")
    sym = symbolic_model if symbolic_model is not None else model
    if (sym.nq, sym.nv, sym.floating_base) != (model.nq, model.nv, model.floating_base):
        raise ValueError(
            f"symbolic_model has nq={sym.nq}, nv={sym.nv}, floating_base={sym.floating_base}; "
            f"model has nq={model.nq}, nv={model.nv}, floating_base={model.floating_base}"
        )
    fns = symbolic_functions(sym)
    frames = list(frames) if frames is not None else tip_frames(model)
    for name in frames:
        if not model.has_frame(name):
            raise ValueError(f"unknown frame {name!r} (not a link of this model)")
    rng = np.random.default_rng(seed)
    rows = {}

    def row(name):
        if name not in rows:
            rows[name] = CheckRow(name, tol=tol)
        return rows[name]

    def compare(name, casadi_value, cpp_call, where):
        """Compare casadi_value() with cpp_call(); a ValueError on both sides (e.g. a singular
        mass matrix) skips the algorithm, on one side only it fails."""
        r = row(name)
        if r.skipped:
            return
        results, errors = [], []
        for call in (casadi_value, cpp_call):
            try:
                results.append(call())
            except ValueError as e:
                results.append(None)
                errors.append(str(e))
        if len(errors) == 2:
            r.skipped = f"both refuse: {errors[1]}"
        elif errors:
            r.add(np.full(1, np.nan), np.zeros(1), f"{where}: {errors[0]}")
        else:
            r.add(results[0], results[1], where)

    def value(function, *args):
        return np.array(function(*args), dtype=float)

    def matrices(function, q, *args, forward=False):
        """The (nv, nv) outputs of a CasADi derivative function, stacked; forward: M(q)'s
        singularity refused first, as in forward()."""
        if forward:
            fns.check_mass_matrix(q)
        return np.stack([np.array(x, dtype=float) for x in function(q, *args)])

    def forward(function, q, *args):
        """A CasADi forward-dynamics value; the graph's pivots are symbolic, so the singularity
        test that raises in C++ is made on the numeric q first (the same ValueError)."""
        fns.check_mass_matrix(q)
        return value(function, q, *args).ravel()

    def contact(side, function, *args):
        """Both outputs of a contact algorithm, flattened; a singular mass matrix is refused on both sides
        (the CasADi graph's test made on the numeric q)."""
        if side == "casadi":
            fns.check_mass_matrix(args[0])
        return np.concatenate([np.array(x, dtype=float).ravel() for x in function(*args)])

    wrench_frames = frames[:2]
    held = _held_frames(model, frames, np.random.default_rng(seed + 1))
    for s in range(samples):
        q = random_configuration(model, rng, unit_quaternion=False)
        v, a, tau = rng.normal(size=model.nv), rng.normal(size=model.nv), rng.normal(size=model.nv)
        fext = {name: rng.normal(size=6) for name in wrench_frames}
        at = f"sample {s}"
        compare("rnea", lambda: value(fns.rnea, q, v, a).ravel(), lambda: _core.rnea(model, q, v, a), at)
        compare("rnea (external forces)",
                lambda: value(fns.rnea_with_forces(fext), q, v, a, *fext.values()).ravel(),
                lambda: _core.rnea(model, q, v, a, fext), at)
        compare("aba", lambda: forward(fns.aba, q, v, tau), lambda: _core.aba(model, q, v, tau), at)
        compare("aba (external forces)",
                lambda: forward(fns.aba_with_forces(fext), q, v, tau, *fext.values()),
                lambda: _core.aba(model, q, v, tau, fext), at)
        compare("crba", lambda: value(fns.crba, q), lambda: _core.crba(model, q), at)
        # analytical derivatives (C++) against AD of the CasADi recursions, d/dq in the tangent space
        compare("rnea_derivatives", lambda: matrices(fns.rnea_derivatives, q, v, a),
                lambda: np.stack(_core.rnea_derivatives(model, q, v, a)), at)
        compare("aba_derivatives", lambda: matrices(fns.aba_derivatives, q, v, tau, forward=True),
                lambda: np.stack(_core.aba_derivatives(model, q, v, tau)), at)
        d = rng.normal(size=model.nv)
        compare("integrate", lambda: value(fns.integrate, q, d).ravel(), lambda: _core.integrate(model, q, d), at)
        q1 = _core.integrate(model, q, d)
        compare("difference", lambda: value(fns.difference, q, q1).ravel(), lambda: _core.difference(model, q, q1), at)
        compare("gravity", lambda: value(fns.gravity, q).ravel(), lambda: _core.gravity(model, q), at)
        compare("nonlinear_effects", lambda: value(fns.nonlinear_effects, q, v).ravel(),
                lambda: _core.nonlinear_effects(model, q, v), at)
        for name in frames:
            where = f"{name}, {at}"
            compare("frame_pose", lambda: value(fns.frame_pose(name), q),
                    lambda: _core.frame_pose(model, q, name), where)
            for ref in REFERENCES:
                compare(f"frame_jacobian ({ref})", lambda: value(fns.frame_jacobian(name, ref), q),
                        lambda: _core.frame_jacobian(model, q, name, ref), where)
        for name in frames[:1]:  # (velocities and accelerations: one frame, every reference)
            where = f"{name}, {at}"
            for ref in REFERENCES:
                compare(f"frame_velocity ({ref})", lambda: value(fns.frame_velocity(name, ref), q, v).ravel(),
                        lambda: _core.frame_velocity(model, q, v, name, ref), where)
                for classical in (False, True):
                    compare(f"frame_acceleration ({ref}{', classical' if classical else ''})",
                            lambda: value(fns.frame_acceleration(name, ref, classical), q, v, a).ravel(),
                            lambda: _core.frame_acceleration(model, q, v, a, name, ref, classical), where)
        compare("kinetic_energy", lambda: value(fns.kinetic_energy, q, v).reshape(()),
                lambda: _core.kinetic_energy(model, q, v), at)
        compare("potential_energy", lambda: value(fns.potential_energy, q).reshape(()),
                lambda: _core.potential_energy(model, q), at)
        compare("center_of_mass", lambda: value(fns.center_of_mass, q).ravel(),
                lambda: _core.center_of_mass(model, q), at)
        compare("com_jacobian", lambda: value(fns.com_jacobian, q), lambda: _core.com_jacobian(model, q), at)
        compare("centroidal_momentum_matrix", lambda: value(fns.centroidal_momentum_matrix, q),
                lambda: _core.centroidal_momentum_matrix(model, q), at)
        compare("centroidal_momentum", lambda: value(fns.centroidal_momentum, q, v).ravel(),
                lambda: _core.centroidal_momentum(model, q, v), at)
        compare("centroidal_momentum_rate", lambda: value(fns.centroidal_momentum_rate, q, v, a).ravel(),
                lambda: _core.centroidal_momentum_rate(model, q, v, a), at)
        if model.floating_base:
            row("euler_lagrange vs rnea").skipped = "floating base: qdot != v"
        elif model.nq != model.nv:
            row("euler_lagrange vs rnea").skipped = "spherical joints: qdot != v"
        else:
            compare("euler_lagrange vs rnea", lambda: value(fns.euler_lagrange, q, v, a).ravel(),
                    lambda: _core.rnea(model, q, v, a), at)
        # structure of the equations of motion (pyoptc.coriolis_matrix, ..., operational_space)
        compare("coriolis_matrix", lambda: value(fns.coriolis_matrix, q, v),
                lambda: _core.coriolis_matrix(model, q, v), at)
        if model.nv > COEFFICIENTS_MAX_NV:
            row("coriolis_coefficients").skipped = row("centrifugal_coefficients").skipped = (
                f"nv = {model.nv} > {COEFFICIENTS_MAX_NV}: tables of nv^2 (nv - 1) / 2 entries")
        else:
            compare("coriolis_coefficients",
                    lambda: value(fns.coriolis_coefficients, q).reshape(model.nv, model.nv * (model.nv - 1) // 2),
                    lambda: _core.coriolis_coefficients(model, q), at)
            compare("centrifugal_coefficients", lambda: value(fns.centrifugal_coefficients, q),
                    lambda: _core.centrifugal_coefficients(model, q), at)
        for name in frames[:1]:
            part = "full" if model.nv >= 6 else "position"
            try:  # at a singular configuration (or with fewer joints than task rows) compare the damped form
                _core.operational_space(model, q, v, name, part=part)
                damping = 0.0
            except ValueError:
                damping = 0.1

            def operational_space(side, out, name=name, part=part, damping=damping):
                """One output of the operational-space form, C++ or CasADi; both need M^-1: a singular
                mass matrix is refused on both sides (the CasADi graph's test made on the numeric q)."""
                if side == "cpp":
                    return getattr(_core.operational_space(model, q, v, name, part=part, damping=damping), out)
                fns.check_mass_matrix(q)
                outs = fns.operational_space(name, part=part, damping=damping)(q, v)
                return np.array(outs[OPERATIONAL_SPACE_OUTPUTS.index(out)], dtype=float)

            for out in OPERATIONAL_SPACE_OUTPUTS:
                compare(f"operational_space ({out})",
                        lambda out=out: operational_space("casadi", out).reshape(np.shape(operational_space("cpp", out))),
                        lambda out=out: operational_space("cpp", out), f"{name}, {at}" + (f", damping {damping}" if damping else ""))
        for kind, names in held.items():
            where = f"{', '.join(names)}, {at}"
            compare(f"constrained_dynamics ({kind})",
                    lambda: contact("casadi", fns.constrained_dynamics(names, kind), q, v, tau),
                    lambda: contact("cpp", _core.constrained_dynamics, model, q, v, tau, names, kind), where)
            compare(f"impulse_dynamics ({kind})",
                    lambda: contact("casadi", fns.impulse_dynamics(names, kind), q, v, 0.5),
                    lambda: contact("cpp", _core.impulse_dynamics, model, q, v, names, 0.5, kind), where)
    description = f"nq={model.nq}, nv={model.nv}, {'floating' if model.floating_base else 'fixed'} base"
    if symbolic_model is not None and symbolic_model is not model:
        description += ", CasADi side from symbolic_model"
    return CrosscheckReport(list(rows.values()), tol, samples, seed, description)


OPERATIONAL_SPACE_OUTPUTS = ("Mx", "Vx", "Gx", "J", "Jdot_v")


def _held_frames(model, frames, rng):
    """The frames constrained and impulse dynamics are compared on: {"point": as many as keep the stacked
    Jacobian of full row rank at a random configuration, "surface": the first whose 6 rows have full rank}, so
    that G = J M^-1 J^T is regular (the CasADi graph has no proximal fallback); a kind without frames has no row.
    None for a model with mimic joints (contacts refuse it: {})."""
    held = {}
    if model.mimic_joints:
        return held
    q = random_configuration(model, rng)
    for kind, rows, most in (("point", 3, len(frames)), ("surface", 6, 1)):
        names = []
        for name in frames:
            trial = names + [name]
            if len(names) < most and model.frame_body(name) >= 0:
                J = np.vstack([_core.frame_jacobian(model, q, f)[:rows] for f in trial])
                if np.linalg.matrix_rank(J, tol=1e-8 * max(1.0, np.abs(J).max())) == J.shape[0]:
                    names = trial
        if names:
            held[kind] = names
    return held


# --------------------------------------------------------------------------- self-test helper


def perturbed_mass_model(urdf, floating_base=False, factor=1.01, link=None):
    """(Model, link): the URDF (path or XML text) with the mass of one link multiplied by
    `factor` (default: the heaviest link that moves). For checking that crosscheck notices."""
    model = _core.Model.from_urdf(urdf, floating_base=floating_base)
    if link is None:
        moving = [n for n in model.frame_names if model.frame_body(n) >= 0 and model.frame_mass(n) > 0]
        if not moving:
            raise ValueError("no moving link has a mass to perturb")
        link = max(moving, key=model.frame_mass)
    return _core.Model.from_urdf(with_link_mass_scaled(urdf, link, factor), floating_base=floating_base), link
