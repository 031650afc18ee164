"""pyoptc.ocp_qp_barrier_step, one Newton step of an OCP QP's barrier problem from a given primal-dual point (the
iteration of pyoptc.ocp.shooting.interior): against the dense solve of the same Newton system on the stacked QP;
its costates make the Lagrangian stationary along the controls after the step; re-linearized at each step with mu
falling, the steps reach qpOASES's solution (the barrier path of a convex QP); bad points are refused by name."""

import numpy as np
import pytest

import pyoptc
from ocp_qp_problems import qpoases, random_problem, stacked


def stage_hessians(P):
    """Each stage's [[Q, S^T], [S, R]] (the last one Q)."""
    N = len(P["A"])
    return [np.block([[P["Q"][k], P["S"][k].T], [P["S"][k], P["R"][k]]]) for k in range(N)] + [P["Q"][N]]


def rollout(P):
    """z0: the states from x_init with u = 0, the controls 0, as stage vectors (x_k, u_k)."""
    N, nu = len(P["A"]), P["B"][0].shape[1]
    x, out = P["x_init"], []
    for k in range(N):
        out.append(np.r_[x, np.zeros(nu)])
        x = P["A"][k] @ x + P["b"][k]
    return out + [x]


def random_point(rng, P, mu):
    """Slacks and multipliers, stacked over the stages' rows: the rows' own slacks at z0 where positive (else 0.1),
    lambda = mu / s, the equality multipliers random."""
    z = rollout(P)
    F = [np.hstack([P["C"][k], P["D"][k]]) if k < len(P["A"]) else P["C"][k] for k in range(len(z))]
    value = np.concatenate([F[k] @ z[k] for k in range(len(z))])
    lg, ug = np.concatenate(P["lg"]), np.concatenate(P["ug"])
    s_lo = np.where(np.isfinite(lg), np.maximum(value - lg, 0.1), 1.0)
    s_up = np.where(np.isfinite(ug), np.maximum(ug - value, 0.1), 1.0)
    l_lo, l_up = mu / s_lo * rng.uniform(0.5, 2.0, len(lg)), mu / s_up * rng.uniform(0.5, 2.0, len(lg))
    l_up = np.where(lg == ug, rng.normal(size=len(lg)), l_up)
    return dict(slack_lower=s_lo, slack_upper=s_up, multiplier_lower=l_lo, multiplier_upper=l_up)


def dense_newton_step(P, point, mu):
    """(dz on [x_0 u_0 .. x_N], ds, dlambda per inequality side, dy per equality row, their (stacked row, side)
    keys): the Newton system of the barrier KKT conditions written densely on the stacked QP, H dz + G^T dlambda
    + E^T dy + Dyn^T pi = -(H z + g + G^T lambda + E^T y), G dz + ds = -(G z + s - beta), Lambda ds + S dlambda =
    mu - s o lambda, E dz = -(E z - e), Dyn dz = 0 (the dynamics and the start, which z0 keeps). (The solver
    regularizes its equality rows, E dz - delta dy = -r_e, and refines that step to the unregularized one.)"""
    H, g, _, _, _, off, N, nx, nu = stacked(P)
    n = H.shape[0]
    z0 = np.concatenate(rollout(P))
    F = np.zeros((0, n))
    for k in range(N + 1):  # the stage rows on the stacked variables
        Fk = np.zeros((len(P["lg"][k]), n))
        w = nx + (nu if k < N else 0)
        Fk[:, off[k]:off[k] + w] = np.hstack([P["C"][k], P["D"][k]]) if k < N else P["C"][k]
        F = np.vstack([F, Fk])
    lg, ug = np.concatenate(P["lg"]), np.concatenate(P["ug"])
    eq = lg == ug
    G, beta, s, lam, keys = [], [], [], [], []
    for i in range(len(lg)):
        if eq[i]:
            continue
        if np.isfinite(ug[i]):
            G.append(F[i]), beta.append(ug[i]), keys.append((i, "upper"))
            s.append(point["slack_upper"][i]), lam.append(point["multiplier_upper"][i])
        if np.isfinite(lg[i]):
            G.append(-F[i]), beta.append(-lg[i]), keys.append((i, "lower"))
            s.append(point["slack_lower"][i]), lam.append(point["multiplier_lower"][i])
    G, beta, s, lam = np.array(G), np.array(beta), np.array(s), np.array(lam)
    E, e, y = F[eq], lg[eq], point["multiplier_upper"][eq]
    dyn = np.zeros(((N + 1) * nx, n))  # x_(k+1) - A_k x_k - B_k u_k = b_k, x_0 = x_init
    for k in range(N):
        dyn[k * nx:(k + 1) * nx, off[k]:off[k] + nx] = -P["A"][k]
        dyn[k * nx:(k + 1) * nx, off[k] + nx:off[k] + nx + nu] = -P["B"][k]
        dyn[k * nx:(k + 1) * nx, off[k + 1]:off[k + 1] + nx] = np.eye(nx)
    dyn[N * nx:, :nx] = np.eye(nx)
    m, p, d = len(s), len(e), len(dyn)
    K = np.zeros((n + 2 * m + p + d, n + 2 * m + p + d))
    rhs = np.zeros(len(K))
    iz, is_, il, iy, ip = 0, n, n + m, n + 2 * m, n + 2 * m + p
    K[iz:is_, iz:is_], K[iz:is_, il:iy], K[iz:is_, iy:ip], K[iz:is_, ip:] = H, G.T, E.T, dyn.T
    rhs[iz:is_] = -(H @ z0 + g + G.T @ lam + E.T @ y)
    K[is_:il, iz:is_], K[is_:il, is_:il] = G, np.eye(m)
    rhs[is_:il] = -(G @ z0 + s - beta)
    K[il:iy, is_:il], K[il:iy, il:iy] = np.diag(lam), np.diag(s)
    rhs[il:iy] = mu - s * lam
    K[iy:ip, iz:is_] = E
    rhs[iy:ip] = -(E @ z0 - e)
    K[ip:, iz:is_] = dyn
    sol = np.linalg.solve(K, rhs)
    return z0 + sol[iz:is_], sol[is_:il], sol[il:iy], sol[iy:ip], keys, off


@pytest.mark.parametrize("seed", range(6))
def test_the_step_is_the_dense_newton_step_of_the_barrier_kkt_system(seed):
    rng = np.random.default_rng(seed)
    N, nx, nu = int(rng.integers(1, 6)), int(rng.integers(1, 5)), int(rng.integers(1, 4))
    P = random_problem(rng, N, nx, nu, state_bounds=bool(seed % 2))
    mu = 10.0 ** rng.uniform(-4, 0)
    point = random_point(rng, P, mu)
    out = pyoptc.ocp_qp_barrier_step(**P, **point, mu=mu)
    assert out["ok"] and out["status"] == "step" and out["factorizations"] == 1
    z, ds, dlam, dy, keys, off = dense_newton_step(P, point, mu)
    scale = 1 + np.abs(z).max()
    for k, o in enumerate(off):
        np.testing.assert_allclose(out["x"][k], z[o:o + nx], atol=1e-9 * scale)
        if k < N:
            np.testing.assert_allclose(out["u"][k], z[o + nx:o + nx + nu], atol=1e-9 * scale)
    for j, (i, side) in enumerate(keys):
        assert out[f"slack_{side}"][i] == pytest.approx(ds[j], abs=1e-9 * (1 + abs(ds).max()))
        assert out[f"multiplier_{side}"][i] == pytest.approx(dlam[j], abs=1e-9 * (1 + abs(dlam).max()))
    eq = np.concatenate(P["lg"]) == np.concatenate(P["ug"])
    np.testing.assert_allclose(out["multiplier_upper"][eq], dy, atol=1e-8 * (1 + abs(dy).max()))
    untouched = ~np.isfinite(np.concatenate(P["lg"])) & ~eq
    assert np.all(out["slack_lower"][untouched] == 0.0) and np.all(out["multiplier_lower"][untouched] == 0.0)


def test_after_the_step_its_costates_make_the_lagrangian_stationary_along_the_controls():
    """The step solves the Newton system exactly, and the QP is quadratic with linear rows: at the full step's
    iterate the reduced gradient grad_u L_k + B_k^T pi_(k+1) vanishes, pi from the returned costates."""
    rng = np.random.default_rng(21)
    N, nx, nu = 5, 3, 2
    P = random_problem(rng, N, nx, nu, state_bounds=True)
    mu = 1e-2
    point = random_point(rng, P, mu)
    out = pyoptc.ocp_qp_barrier_step(**P, **point, mu=mu)
    lam = {side: point[f"multiplier_{side}"] + out[f"multiplier_{side}"] for side in ("lower", "upper")}
    hessians, at = stage_hessians(P), 0
    for k in range(N + 1):
        z = np.r_[out["x"][k], out["u"][k]] if k < N else out["x"][k]
        F = np.hstack([P["C"][k], P["D"][k]]) if k < N else P["C"][k]
        rows = slice(at, at + len(P["lg"][k]))
        lg, ug = P["lg"][k], P["ug"][k]
        signed = np.where(lg == ug, lam["upper"][rows], np.where(np.isfinite(ug), lam["upper"][rows], 0.0)
                          - np.where(np.isfinite(lg) & (lg != ug), lam["lower"][rows], 0.0))
        grad = hessians[k] @ z + np.r_[P["q"][k], P["r"][k] if k < N else []] + F.T @ signed
        if k < N:
            reduced = grad[nx:] + P["B"][k].T @ out["costates"][k + 1]
            assert np.abs(reduced).max() < 1e-9 * (1 + np.abs(grad).max())
        at += len(lg)


def recentered(P, xs, us):
    """The QP in the step around (xs, us): gradients H z + g, the rows' bounds minus their values, the dynamics'
    residuals as b, x_init - x_0 (an SQP's subproblem of the QP itself)."""
    N = len(P["A"])
    Q = dict(P, q=[], r=[], lg=[], ug=[], b=[], x_init=P["x_init"] - xs[0])
    for k in range(N + 1):
        z = np.r_[xs[k], us[k]] if k < N else xs[k]
        grad = stage_hessians(P)[k] @ z + np.r_[P["q"][k], P["r"][k] if k < N else []]
        F = np.hstack([P["C"][k], P["D"][k]]) if k < N else P["C"][k]
        Q["q"].append(grad[:len(xs[k])])
        Q["lg"].append(P["lg"][k] - F @ z), Q["ug"].append(P["ug"][k] - F @ z)
        if k < N:
            Q["r"].append(grad[len(xs[k]):])
            Q["b"].append(P["A"][k] @ xs[k] + P["B"][k] @ us[k] + P["b"][k] - xs[k + 1])
    return Q


@pytest.mark.parametrize("seed", range(4))
def test_steps_relinearized_with_a_falling_mu_reach_the_qps_solution(seed):
    """A primal-dual interior point written with the barrier step (fraction to the boundary 0.99, mu x 0.2 an
    iteration): 60 iterations end at qpOASES's solution of the QP."""
    rng = np.random.default_rng(100 + seed)
    N, nx, nu = int(rng.integers(2, 7)), int(rng.integers(1, 5)), int(rng.integers(1, 4))
    P = random_problem(rng, N, nx, nu, state_bounds=bool(seed % 2))
    xs, us = np.zeros((N + 1, nx)), np.zeros((N, nu))
    mu = 1.0
    point = random_point(rng, recentered(P, xs, us), mu)
    lower, upper = np.isfinite(np.concatenate(P["lg"])), np.isfinite(np.concatenate(P["ug"]))
    eq = np.concatenate(P["lg"]) == np.concatenate(P["ug"])
    for _ in range(60):
        out = pyoptc.ocp_qp_barrier_step(**recentered(P, xs, us), **point, mu=mu)
        assert out["ok"], out["status"]
        alpha = 1.0
        for v, dv, mask in [(point[key], out[key], (lower if "lower" in key else upper) & ~eq) for key in point]:
            shrinking = mask & (dv < 0)
            alpha = min(alpha, np.min(-0.99 * v[shrinking] / dv[shrinking], initial=1.0))
        xs, us = xs + alpha * out["x"], us + alpha * out["u"]
        for key in point:
            point[key] = point[key] + alpha * out[key]
        mu = max(0.2 * mu, 1e-12)
    x, u, f, _ = qpoases(P)
    np.testing.assert_allclose(xs, x, atol=1e-7)
    np.testing.assert_allclose(us, u, atol=1e-7)


def test_bad_points_are_refused_by_name():
    rng = np.random.default_rng(3)
    P = random_problem(rng, 3, 2, 1)
    point = random_point(rng, P, 0.1)
    rows = len(point["slack_lower"])
    with pytest.raises(ValueError, match="mu must be finite and > 0"):
        pyoptc.ocp_qp_barrier_step(**P, **point, mu=0.0)
    with pytest.raises(ValueError, match=f"slack_upper must have {rows} entries"):
        pyoptc.ocp_qp_barrier_step(**P, **dict(point, slack_upper=point["slack_upper"][:-1]), mu=0.1)
    lg, ug = np.concatenate(P["lg"]), np.concatenate(P["ug"])
    bounded = np.flatnonzero(np.isfinite(lg) & (lg != ug))
    for key, value in (("slack_lower", 0.0), ("multiplier_lower", -1.0), ("slack_lower", np.nan)):
        bad = point[key].copy()
        bad[bounded[0]] = value
        with pytest.raises(ValueError, match=f"{key} of stage .* must be finite and > 0"):
            pyoptc.ocp_qp_barrier_step(**P, **dict(point, **{key: bad}), mu=0.1)
    with pytest.raises(ValueError, match="slack_lower must be an array of real numbers, got dtype complex128"):
        pyoptc.ocp_qp_barrier_step(**P, **dict(point, slack_lower=point["slack_lower"] + 0j), mu=0.1)
    with pytest.raises(ValueError, match="slack_upper must be a vector"):
        pyoptc.ocp_qp_barrier_step(**P, **dict(point, slack_upper=point["slack_upper"][None]), mu=0.1)
    with pytest.raises(ValueError, match="feedback_weight"):
        pyoptc.ocp_qp_barrier_step(**P, **point, mu=0.1, feedback_weight=-1.0)
    with pytest.raises(ValueError, match="A of stage 0 must be"):
        pyoptc.ocp_qp_barrier_step(**dict(P, A=[np.eye(3)] * 3), **point, mu=0.1)


def moved(P, rng):
    """P with each row's bounds moved by one random amount (lg = ug stays an equality, infinite sides stay so),
    and those bounds stacked."""
    shift = [rng.normal(scale=0.3, size=len(lg)) for lg in P["lg"]]
    lg, ug = [lg + d for lg, d in zip(P["lg"], shift)], [ug + d for ug, d in zip(P["ug"], shift)]
    return dict(P, lg=lg, ug=ug), np.concatenate(lg), np.concatenate(ug)


@pytest.mark.parametrize("seed", range(4))
def test_one_system_gives_the_steps_of_fresh_calls_for_each_mu_and_moved_bounds(seed):
    """OcpQpBarrierSystem factors once; its steps at several mu and with the rows' bounds moved are those of
    ocp_qp_barrier_step called afresh on each (to the bit, in any order), and the moved bounds' step is the dense
    Newton step of the QP with those bounds."""
    rng = np.random.default_rng(200 + seed)
    N, nx, nu = int(rng.integers(1, 6)), int(rng.integers(1, 5)), int(rng.integers(1, 4))
    P = random_problem(rng, N, nx, nu, state_bounds=bool(seed % 2))
    point = random_point(rng, P, 0.1)
    P_moved, lg, ug = moved(P, rng)
    weight = 10.0 if seed % 2 else 0.0
    system = pyoptc.OcpQpBarrierSystem(**P, **point, feedback_weight=weight)
    calls = [(1e-1, None), (1e-3, (lg, ug)), (1e-6, None), (1e-3, None), (1e-1, (lg, ug))]
    for mu, bounds in calls:
        got = system.step(mu) if bounds is None else system.step(mu, lg=bounds[0], ug=bounds[1])
        fresh = pyoptc.ocp_qp_barrier_step(**(P if bounds is None else P_moved), **point, mu=mu,
                                           feedback_weight=weight)
        assert got["ok"] and fresh["ok"]
        for key in ("x", "u", "costates", "slack_lower", "slack_upper", "multiplier_lower", "multiplier_upper"):
            assert np.array_equal(got[key], fresh[key]), key
        assert all(np.array_equal(a, b) for a, b in zip(got["feedback"], fresh["feedback"]))
        assert got["primal_residual"] == fresh["primal_residual"]
    assert system.factorizations == (2 if weight else 1)
    out = system.step(1e-3, lg=lg, ug=ug)
    z, ds, dlam, _, keys, off = dense_newton_step(P_moved, point, 1e-3)
    for k, o in enumerate(off):
        np.testing.assert_allclose(out["x"][k], z[o:o + nx], atol=1e-9 * (1 + np.abs(z).max()))
    for j, (i, side) in enumerate(keys):
        assert out[f"slack_{side}"][i] == pytest.approx(ds[j], abs=1e-9 * (1 + abs(ds).max()))


def test_moved_bounds_that_change_the_rows_are_refused_by_name():
    rng = np.random.default_rng(5)
    P = random_problem(rng, 3, 2, 1, state_bounds=True)
    system = pyoptc.OcpQpBarrierSystem(**P, **random_point(rng, P, 0.1))
    lg, ug = np.concatenate(P["lg"]), np.concatenate(P["ug"])
    ends = np.cumsum([len(b) for b in P["lg"]])
    stage_of = lambda i: int(np.searchsorted(ends, i, side="right"))  # noqa: E731
    finite = np.flatnonzero(np.isfinite(lg) & (lg != ug))[0]
    infinite = np.flatnonzero(~np.isfinite(lg))[0]
    for what, i, lg_bad in (("a finite side made infinite", finite, -np.inf), ("an infinite side made finite",
                                                                             infinite, -1.0),
                            ("a row made an equality", finite, ug[finite]), ("NaN", finite, np.nan)):
        bad = lg.copy()
        bad[i] = lg_bad
        with pytest.raises(ValueError, match=f"row .* of stage {stage_of(i)} moved to the bounds"):
            system.step(0.1, lg=bad, ug=ug)
    with pytest.raises(ValueError, match=f"lg must have {len(lg)} entries"):
        system.step(0.1, lg=lg[:-1], ug=ug)
    with pytest.raises(ValueError, match="give both moved bounds lg and ug"):
        system.step(0.1, lg=lg)
    with pytest.raises(ValueError, match="mu must be finite and > 0"):
        system.step(-1.0)
    assert system.step(0.1)["ok"]  # (the refusals left the system as it was)
