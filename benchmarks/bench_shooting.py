"""Multiple shooting on the constrained dynamics for legged plans, against today's Hermite-Simpson and crocoddyl.

A measurement (issue 29, item 5), not a method of pyoptc: nothing in pyoptc may import it. :func:`shooting_nlp`
builds crocoddyl's kind of NLP from a pyoptc Problem's own description (``prob.spec()``: contacts, phases,
start, goal, cost weights, bounds), so any quadruped or biped task defined as a Problem comes for free:

- states x_k = (q_k (nq), v_k (nv)) at the N + 1 knots (x_0 = the start, fixed), controls u_k = the actuated
  torques (piecewise constant on interval k; u_N, the last knot's, sets only its forces and acceleration);
- x_{k+1} = F(x_k, u_k): one RK4 (or semi-implicit Euler: crocoddyl's gaits' integrator) step of
  a = FD_S(q, v, S^T u), the constrained dynamics with the feet in stance S over the interval held
  (J a = -Jdot v, pyoptc.symbolic's twin of the C++ contact dynamics; ABA in flight), q advanced on its Lie
  group (integrate: the quaternion exponential), as crocoddyl's IntegratedActionModelRK4 / Euler; defects
  x_{k+1} - F(x_k, u_k) (nq + nv rows: identity on x_{k+1});
- a touchdown at knot k + 1 (a contact whose phase starts there): the impulse map v+ = impulse_dynamics(q, v-)
  of every foot in contact at that knot inside F, and the landing foot on the ground (one row); feet out of
  contact above the ground at every knot;
- the forces lambda_k = the constrained dynamics' multipliers at (x_k, u_k) in the friction pyramid
  (pyoptc.ocp.contacts.friction_pyramid: unilateral too); torque, joint and velocity limits as bounds;
- cost: the Problem's effort, contact-force and acceleration weights times the rectangle rule at the knots
  0..N-1 (exact for the piecewise-constant torque), a_k the constrained dynamics' acceleration;
- goal: the Problem's frame target rows at x_N; its final velocity on nv - m coordinates of v_N (m = the rows
  held at the last knot): with the feet held, J v_N = 0 holds up to the integration error already and the
  whole v_N = 0 would repeat it (nearly dependent rows); the coordinates are picked by a pivoted Gram-Schmidt
  on the null space of J at the first guess's last knot (for a quadruped on four feet: the base's).

Variables and rows are laid out stage by stage ([x_0, u_0, x_1, .., x_N]; rows [defect_k, stage k's own]) so
that FATROP (CasADi's nlpsol plugin, structure_detection="manual") runs its Riccati recursion on it; IPOPT
takes the same NLP. Each plan is checked with Pinocchio like bench_legged.py
(legged_common.motion_quality(oracle="pinocchio")) at the knots, and its defects re-integrated with the C++
core (pyoptc.constrained_dynamics, impulse_dynamics, integrate): ``rollout`` = max |x_{k+1} - F_cpp(x_k, u_k)|.

Rows (one run): crocoddyl's FDDP (benchmarks/croc_legged.py in .venv-croc, as bench_legged.py), HS IPOPT
(prob.solve(), today's default), then the variants ms-<rk4|euler>-<ipopt|fatrop>[-gn] (IPOPT's Gauss-Newton
Hessian from the cost residuals; FATROP exact only: CasADi's plugin takes no hess_lag). build = transcription +
solver creation [s], solve [s], it. Measured 2026-12-24 (docs/speed.md): 4-13x slower than HS on every task,
CasADi's derivatives of the constrained dynamics ~1 s an iteration; not kept as a method.

    .venv/bin/python benchmarks/bench_shooting.py --tasks jump --max-iter 150 \
        --variants ms-euler-ipopt,ms-rk4-ipopt,ms-euler-fatrop
    .venv/bin/python benchmarks/bench_shooting.py --tasks squat,trot --variants ms-euler-ipopt --max-iter 150
"""
from __future__ import annotations

import argparse
import contextlib
import io
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import casadi as cs
import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "examples"))
import bench_legged as bl  # noqa: E402
import legged_common as lc  # noqa: E402

UNSUPPORTED = ("waypoints", "path_constraints", "custom_costs")
COSTS = ("effort", "contact_forces", "acceleration")


@dataclass
class ShootingNLP:
    """The NLP of :func:`shooting_nlp`: nlp {x, f, g}; bounds lbx, ubx, lbg, ubg; x0 the first guess; FATROP's
    structure (N, nx, nu, ng per stage); knots: (x, u) -> (q (N+1, nq), v, a, tau, forces) of a decision
    vector; rollout: its defects re-integrated with the C++ core."""

    nlp: dict
    lbx: np.ndarray
    ubx: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    x0: np.ndarray
    structure: dict
    knots: object
    rollout: object
    gauss_newton: cs.Function


def _stance(spec, N):
    """(active[k][c] at the knots, stance[k][c] over interval k (both ends in one phase), touchdown[k] the
    contacts whose phase starts at knot k > 0)."""
    T = spec.t_max
    tol, t = 1e-9 * T, np.linspace(0.0, T, N + 1)
    active = [[c.active(tk, tol) for c in spec.contacts] for tk in t]
    stance = [[any(t0 - tol <= t[k] and t[k + 1] <= t1 + tol for t0, t1 in c.phases) for c in spec.contacts]
              for k in range(N)]
    touchdown = [[]] + [[i for i, c in enumerate(spec.contacts) if active[k][i] and not stance[k - 1][i]]
                        for k in range(1, N + 1)]
    return active, stance, touchdown


def _refuse(spec):
    if spec.free_time:
        raise ValueError("multiple shooting here takes a fixed horizon T")
    for field in UNSUPPORTED:
        if getattr(spec, field):
            raise ValueError(f"multiple shooting here does not take {field.replace('_', ' ')} yet")
    other = [term for term, w in spec.cost_weights if w and term not in COSTS]
    if other:
        raise ValueError(f"multiple shooting here has the cost terms {COSTS} only, not {other}")
    kinds = {c.kind for c in spec.contacts}
    if len(kinds) > 1:
        raise ValueError("multiple shooting here holds contacts of one kind (point or surface), not a mix")
    if spec.goal is not None and spec.goal.q is not None:
        raise ValueError("multiple shooting here takes a frame target goal, not a goal configuration")


def _euler(step, integrate, q, v, u_tau, h):
    """One semi-implicit Euler step (crocoddyl's IntegratedActionModelEuler, its gaits' choice): v+ = v + h a(q, v),
    q+ = q (+) h v+; returns (q+, v+, a, lambda)."""
    a, f = step(q, v, u_tau)
    v1 = v + h * a
    return integrate(q, h * v1), v1, a, f


def _rk4(step, integrate, q, v, u_tau, h):
    """One RK4 step of (q, v)' = (v, a(q, v)) on the configuration's Lie group (crocoddyl's
    IntegratedActionModelRK4): stages at q (+) c h v_i; returns (q+, v+, a_1, lambda_1)."""
    a1, f1 = step(q, v, u_tau)
    v2 = v + h / 2 * a1
    a2, _ = step(integrate(q, h / 2 * v), v2, u_tau)
    v3 = v + h / 2 * a2
    a3, _ = step(integrate(q, h / 2 * v2), v3, u_tau)
    v4 = v + h * a3
    a4, _ = step(integrate(q, h * v3), v4, u_tau)
    return (integrate(q, h / 6 * (v + 2 * v2 + 2 * v3 + v4)), v + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4), a1, f1)


INTEGRATORS = {"rk4": _rk4, "euler": _euler}


def shooting_nlp(prob, integrator: str = "rk4") -> ShootingNLP:
    """Crocoddyl's formulation of a pyoptc Problem (see the module docstring); integrator "rk4" or "euler" (one
    constrained-dynamics evaluation per interval instead of four); ValueError for what it cannot take."""
    import pyoptc
    from pyoptc.ocp.contacts import friction_pyramid
    from pyoptc.ocp.pieces import frame_errors

    if integrator not in INTEGRATORS:
        raise ValueError(f"integrator must be one of {', '.join(INTEGRATORS)}, got {integrator!r}")
    step_rule = INTEGRATORS[integrator]
    spec = prob.spec()
    _refuse(spec)
    model, dyn = spec.reduced_model, prob.dynamics
    fns = pyoptc.symbolic.functions(model)
    nq, nv, N, T = spec.nq, spec.nv, prob.N, spec.t_max
    h = T / N
    act = np.flatnonzero(spec.actuated)
    nu, nx = len(act), nq + nv
    S = np.zeros((nv, nu))
    S[act, np.arange(nu)] = 1.0
    contacts = spec.contacts
    kind = contacts[0].kind if contacts else "point"
    rows = 3 if kind == "point" else 6
    active, stance, touchdown = _stance(spec, N)
    weights = dict(spec.cost_weights)

    xs, us = cs.SX.sym("x", nx), cs.SX.sym("u", nu)
    q, v = xs[:nq], xs[nq:]
    integrate = fns.integrate

    def interval_function(held: tuple, impulse: tuple):
        """F(x, u) -> (x+, a_k, forces_k) for the feet held over the interval and the impulse at its end."""
        if held:
            cd = fns.constrained_dynamics([contacts[i].frame for i in held], kind)
            def step(qq, vv, tt):  # forces (frames, rows) -> one column, frame by frame
                a, f = cd(qq, vv, tt)
                return a, cs.reshape(f.T, -1, 1)
        else:
            step = lambda qq, vv, tt: (fns.aba(qq, vv, tt), cs.SX(0, 1))  # noqa: E731
        q1, v1, a1, f1 = step_rule(step, integrate, q, v, cs.mtimes(S, us), h)
        if impulse:
            v1 = fns.impulse_dynamics([contacts[i].frame for i in impulse], kind)(q1, v1, 0.0)[0]
        return cs.Function("F_h" + "".join(map(str, held)) + "_i" + "".join(map(str, impulse)), [xs, us],
                           [cs.vertcat(q1, v1), a1, f1])

    functions = {}
    plan = []  # per interval: (held, impulse)
    for k in range(N):
        held = tuple(i for i in range(len(contacts)) if stance[k][i])
        impulse = tuple(i for i in range(len(contacts)) if active[k + 1][i]) if touchdown[k + 1] else ()
        if (held, impulse) not in functions:
            functions[held, impulse] = interval_function(held, impulse)
        plan.append((held, impulse))

    X = [cs.MX.sym(f"x_{k}", nx) for k in range(N + 1)]
    U = [cs.MX.sym(f"u_{k}", nu) for k in range(N + 1)]  # u_N: the last knot's torque, for its forces only
    w, g, lbg, ubg, residuals = [], [], [], [], []
    ng = []

    def stage_rows(k, qk, forces, held):
        """Stage k's own rows: cone of the held feet, heights of the others, touchdown on the ground."""
        out, lo, hi = [], [], []
        for j, i in enumerate(held):
            P = friction_pyramid(contacts[i].normal, contacts[i].friction)
            out.append(cs.mtimes(P, forces[j * rows:j * rows + 3]))
            lo += [0.0] * len(P)
            hi += [np.inf] * len(P)
        for i, c in enumerate(contacts):
            if (k > 0 and not active[k][i]) or i in touchdown[k]:
                out.append(cs.dot(cs.DM(c.normal), dyn.frame_position(c.frame)(qk)) - c.height)
                lo.append(0.0)
                hi.append(0.0 if i in touchdown[k] else np.inf)
        return out, lo, hi

    for k in range(N):
        held, impulse = plan[k]
        x_next, a_k, f_k = functions[held, impulse](X[k], U[k])
        w += [X[k], U[k]]
        g.append(X[k + 1] - x_next)
        lbg += [0.0] * nx
        ubg += [0.0] * nx
        out, lo, hi = stage_rows(k, X[k][:nq], f_k, held)
        g += out
        lbg += lo
        ubg += hi
        ng.append(len(lo))
        for term, value in (("effort", U[k]), ("contact_forces", f_k), ("acceleration", a_k)):
            if weights.get(term, 0.0) and value.numel():
                residuals.append(np.sqrt(weights[term] * h) * value)
    w += [X[N], U[N]]
    qN = X[N][:nq]
    held_N = tuple(i for i in range(len(contacts)) if active[N][i])
    if (held_N, ()) not in functions:
        functions[held_N, ()] = interval_function(held_N, ())
    plan.append((held_N, ()))
    _, a_N, f_N = functions[held_N, ()](X[N], U[N])
    out, lo, hi = stage_rows(N, qN, f_N, held_N)
    goal = spec.goal
    if goal is not None and goal.target is not None:
        for name, expr in frame_errors(dyn, goal.target, qN, cs.DM(goal.target.rotation)
                                       if goal.target.rotation is not None else None).items():
            out.append(expr)
            if name == "position":
                lo += list(goal.target.position)
                hi += list(goal.target.position)
            elif name == "orientation":
                lo += [0.0] * 3
                hi += [0.0] * 3
            else:
                lo.append(0.0)
                hi.append(np.inf)
    g += out
    lbg += lo
    ubg += hi
    ng.append(len(lo))

    r = cs.vertcat(*residuals)
    wv = cs.vertcat(*w)
    nlp = {"x": wv, "f": cs.dot(r, r), "g": cs.vertcat(*g)}
    lam_f, lam_g = cs.MX.sym("lam_f"), cs.MX.sym("lam_g", nlp["g"].numel())
    Jr = cs.jacobian(r, wv)
    gauss_newton = cs.Function("nlp_hess_l", [wv, cs.MX.sym("p", 0), lam_f, lam_g],
                               [cs.triu(2 * lam_f * cs.mtimes(Jr.T, Jr))],
                               ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"])

    # bounds and the first guess
    b = spec.bounds
    qlo, qhi = np.asarray(b.q_min, float), np.asarray(b.q_max, float)
    vmax, tmax = np.asarray(b.v_max, float), np.asarray(b.tau_max, float)[act]
    x_lo, x_hi = np.r_[qlo, -vmax], np.r_[qhi, vmax]
    q0, v0 = np.asarray(spec.q0, float), np.asarray(spec.v0, float)
    guess_q = np.tile(q0, (N + 1, 1))
    if goal is not None and goal.target is not None and goal.target.position is not None and spec.floating_base:
        shift = goal.target.position - pyoptc.frame_pose(model, q0, goal.target.frame)[:3, 3]
        guess_q[:, :3] += np.linspace(0.0, 1.0, N + 1)[:, None] * shift
    lbx, ubx, x0 = [], [], []
    for k in range(N + 1):
        lo_k, hi_k = (np.r_[q0, v0],) * 2 if k == 0 else (x_lo.copy(), x_hi.copy())
        if k == N and goal is not None and goal.v is not None:
            coords = _free_coordinates(model, guess_q[N], [contacts[i].frame for i in range(len(contacts))
                                                           if stance[N - 1][i]], rows, nv)
            lo_k, hi_k = lo_k.copy(), hi_k.copy()
            lo_k[nq + coords] = hi_k[nq + coords] = np.asarray(goal.v)[coords]
        lbx.append(lo_k)
        ubx.append(hi_k)
        x0.append(np.r_[guess_q[k], np.zeros(nv)])
        lbx.append(-tmax)
        ubx.append(tmax)
        held = [contacts[i].frame for i in plan[k][0]]
        x0.append(_quasi_static(model, guess_q[k], held, rows, act))
    nus = [nu] * (N + 1)

    def knots(xv):
        """(q (N+1, nq), v, a (N+1, nv), tau (N+1, nu), forces (N+1, contacts, rows)) of a decision vector, each
        knot's a and forces the constrained dynamics' at (x_k, u_k) (the feet held over interval k; at the last
        knot, those in contact there)."""
        xv = np.asarray(xv, float).ravel()
        stride = nx + nu
        Xk = np.array([xv[k * stride:k * stride + nx] for k in range(N + 1)])
        Uk = np.array([xv[k * stride + nx:(k + 1) * stride] for k in range(N + 1)])
        a = np.zeros((N + 1, nv))
        forces = np.zeros((N + 1, len(contacts), rows))
        for k in range(N + 1):
            held, impulse = plan[k]
            _, ak, fk = functions[held, impulse](Xk[k], Uk[k])
            a[k] = np.asarray(ak).ravel()
            fk = np.asarray(fk).ravel()
            for j, i in enumerate(held):
                forces[k, i] = fk[j * rows:(j + 1) * rows]
        return Xk[:, :nq], Xk[:, nq:], a, Uk, forces

    def rollout(xv):
        """max |x_{k+1} - RK4(x_k, u_k)| with the C++ core's constrained dynamics, impulse map and integrate."""
        qk, vk, _, Uk, _ = knots(xv)
        worst = 0.0
        for k in range(N):
            held, impulse = plan[k]
            frames = [contacts[i].frame for i in held]

            def step(qq, vv, tt):
                if frames:
                    return pyoptc.constrained_dynamics(model, qq, vv, tt, frames, kind)[0], None
                return pyoptc.aba(model, qq, vv, tt), None

            q1, v1, _, _ = step_rule(step, lambda a, d: pyoptc.integrate(model, a, d), qk[k], vk[k], S @ Uk[k], h)
            if impulse:
                v1 = pyoptc.impulse_dynamics(model, q1, v1, [contacts[i].frame for i in impulse], 0.0, kind)[0]
            worst = max(worst, float(np.abs(np.r_[q1 - qk[k + 1], v1 - vk[k + 1]]).max()))
        return worst

    structure = {"N": N, "nx": [nx] * (N + 1), "nu": nus, "ng": ng}
    return ShootingNLP(nlp, np.concatenate(lbx), np.concatenate(ubx), np.array(lbg), np.array(ubg),
                       np.concatenate(x0), structure, knots, rollout, gauss_newton)


def _free_coordinates(model, q, frames, rows, nv):
    """nv - m coordinates of v complementary to the held rows at q (pyoptc.ocp.shooting.knots')."""
    from pyoptc.ocp.shooting.knots import free_velocity_coordinates

    return free_velocity_coordinates(model, q, frames, rows)


def _quasi_static(model, q, frames, rows, act):
    """The actuated torques u (least norm) with the held feet carrying the robot at rest: g(q) = S^T u + J^T lambda."""
    import pyoptc

    if not frames:
        return np.zeros(len(act))
    nv = model.nv
    S = np.zeros((nv, len(act)))
    S[act, np.arange(len(act))] = 1.0
    J = np.vstack([pyoptc.frame_jacobian(model, q, f, "world_aligned")[:rows] for f in frames])
    sol = np.linalg.lstsq(np.hstack([S, J.T]), pyoptc.gravity(model, q), rcond=None)[0]
    return sol[:len(act)]


# ------------------------------------------------------------------ solving and checking


def solve(ms: ShootingNLP, solver: str, hessian: str = "exact", verbose: bool = False, max_iter: int = 1000) -> dict:
    """Solve the shooting NLP with "ipopt" or "fatrop"; {x, build, solve, it, ok, status}."""
    from pyoptc.ocp.fatrop import DEFAULT_FATROP_OPTIONS
    from pyoptc.ocp.ipopt import DEFAULT_IPOPT_OPTIONS

    started = time.perf_counter()
    if solver == "ipopt":
        options = {"ipopt": {**DEFAULT_IPOPT_OPTIONS, "print_level": 5 if verbose else 0, "max_iter": max_iter},
                   "print_time": False}
        if hessian == "gauss-newton":
            options["hess_lag"] = ms.gauss_newton
    else:
        options = {"structure_detection": "manual", **ms.structure, "print_time": False, "error_on_fail": False,
                   "fatrop": {**DEFAULT_FATROP_OPTIONS, "print_level": 5 if verbose else 0, "max_iter": max_iter}}
        if hessian != "exact":
            raise ValueError("CasADi's FATROP plugin takes no hess_lag: the exact Hessian only")
    with contextlib.nullcontext() if verbose else contextlib.redirect_stdout(io.StringIO()):
        nlpsol = cs.nlpsol("shooting", solver, ms.nlp, options)
    build = time.perf_counter() - started
    started = time.perf_counter()
    with contextlib.nullcontext() if verbose else contextlib.redirect_stdout(io.StringIO()):
        out = nlpsol(x0=ms.x0, lbx=ms.lbx, ubx=ms.ubx, lbg=ms.lbg, ubg=ms.ubg)
    elapsed = time.perf_counter() - started
    stats = nlpsol.stats()
    names = ("nlp_f", "nlp_g", "nlp_grad_f", "nlp_jac_g", "nlp_hess_l")
    split = ", ".join(f"{name} {stats[f't_wall_{name}']:.2f} s / {stats[f'n_call_{name}']}"
                      for name in names if f"t_wall_{name}" in stats)
    return dict(split=split, x=np.asarray(out["x"]).ravel(), build=build, solve=elapsed,
                it=int(stats.get("iter_count", 0)),
                ok=bool(stats.get("success", False)), status=str(stats.get("return_status", "")),
                cost=float(out["f"]))


def quality(prob, model, legged, ms: ShootingNLP, x) -> dict:
    """motion_quality (Pinocchio) of a shooting plan on the full model, and its C++ rollout error."""
    spec = prob.spec()
    q, v, a, u, forces = ms.knots(x)
    N = prob.N
    t = np.linspace(0.0, spec.t_max, N + 1)
    names = list(model.joint_names)
    cols = [names.index(j) for j in spec.joint_names]
    qf = np.array([prob.full_configuration(qk) for qk in q])
    vf, af = np.zeros((N + 1, model.nv)), np.zeros((N + 1, model.nv))
    vf[:, :6], af[:, :6] = v[:, :6], a[:, :6]
    vf[:, [6 + c for c in cols]], af[:, [6 + c for c in cols]] = v[:, 6:], a[:, 6:]
    tau = np.full((N + 1, model.nv - 6), np.nan)
    act = np.flatnonzero(spec.actuated)
    tau_full = np.zeros((N + 1, spec.nv))
    tau_full[:, act] = u
    tau[:, cols] = tau_full[:, 6:]
    f = {c.frame: forces[:, i] for i, c in enumerate(spec.contacts)}
    out = lc.motion_quality(model, legged, t, qf, vf, af, tau, f, oracle="pinocchio")
    out["rollout"] = ms.rollout(x)
    return out


def run_shooting(task: str, integrator: str, solver: str, hessian: str, verbose: bool, max_iter: int = 1000) -> dict:
    factory, N = bl.TASKS[task]
    prob, model, q0, legged = factory(N)
    started = time.perf_counter()
    ms = shooting_nlp(prob, integrator)
    transcribe = time.perf_counter() - started
    r = solve(ms, solver, hessian, verbose, max_iter)
    qual = quality(prob, model, legged, ms, r["x"])
    n_w, n_g = ms.nlp["x"].numel(), ms.nlp["g"].numel()
    label = f"MS {integrator} {solver}" + (" GN" if hessian == "gauss-newton" else "")
    return dict(label=label, build=transcribe + r["build"], solve=r["solve"], it=r["it"], ok=r["ok"],
                dx=float(qual["final_base"][0] - q0[0]), dz=float(qual["final_base"][2] - q0[2]),
                note=f"{r['status']}; evaluations: {r['split']}; cost {r['cost']:.6g}; {n_w} variables, {n_g} rows; "
                     f"C++ rollout error "
                     f"{qual['rollout']:.1e}; dynamics_base {qual['dynamics_base']:.1e}, lift {qual['lift']:.1e}, "
                     f"penetration {qual['penetration']:.1e}, unilateral {qual['unilateral']:.1e}",
                **qual)


#: variant -> (integrator, solver, Hessian); CasADi's FATROP plugin takes no hess_lag (its options refuse it)
VARIANTS = {f"ms-{integrator}-{solver}{'-gn' if hessian == 'gauss-newton' else ''}": (integrator, solver, hessian)
            for integrator in INTEGRATORS for solver, hessian in (("ipopt", "exact"), ("ipopt", "gauss-newton"),
                                                                  ("fatrop", "exact"))}


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--tasks", default="jump,squat,trot", help=f"comma-separated, of {', '.join(bl.TASKS)}")
    parser.add_argument("--variants", default="ms-euler-ipopt,ms-euler-ipopt-gn,ms-euler-fatrop,ms-rk4-ipopt-gn",
                        help=f"shooting rows, of {', '.join(VARIANTS)}")
    parser.add_argument("--no-hs", action="store_true", help="skip the Hermite-Simpson IPOPT row (prob.solve())")
    parser.add_argument("--no-croc", action="store_true", help="skip the crocoddyl row")
    parser.add_argument("--repeat", type=int, default=3, help="crocoddyl solves per task (the median is shown)")
    parser.add_argument("--verbose", action="store_true", help="the solvers' iteration logs")
    parser.add_argument("--max-iter", type=int, default=1000, help="iteration limit of the shooting solves")
    args = parser.parse_args(argv)
    tasks, variants = args.tasks.split(","), args.variants.split(",")
    for given, known in ((tasks, bl.TASKS), (variants, VARIANTS)):
        unknown = [x for x in given if x not in known]
        if unknown:
            parser.error(f"unknown {unknown}: choose from {', '.join(known)}")
    print(f"casadi {cs.__version__}; plans checked with Pinocchio at the knots")
    for task in tasks:
        print(f"\n{task}, N = {bl.TASKS[task][1]}\n{bl.HEADER}", flush=True)
        croc = None if args.no_croc else bl.run_crocoddyl(task, args.repeat)
        if croc is not None:
            bl.print_row(croc, croc)
        if not args.no_hs:
            bl.print_row(bl.run_pyoptc(task, "ipopt", False, ""), croc)
        for variant in variants:
            try:
                bl.print_row(run_shooting(task, *VARIANTS[variant], args.verbose, args.max_iter), croc)
            except Exception as exc:  # a failed variant is a row saying why, the others still run
                print(f"MS {variant}: failed: {type(exc).__name__}: {exc}", flush=True)


if __name__ == "__main__":
    main()
