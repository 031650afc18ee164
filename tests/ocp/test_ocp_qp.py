"""pyoptc.solve_ocp_qp, the Riccati interior point for linear-quadratic OCPs with stage rows: against qpOASES
(CasADi's conic, an active-set solver on the stacked QP) on random feasible problems with two-sided, one-sided,
bound and equality rows (terminal state equalities included); against the dense KKT solve of an unconstrained
LQR; its multipliers satisfy the stacked QP's stationarity; infeasible and non-convex problems come back with
a failure status, never a crash; bad data is refused by name; two calls give the same bits. A warm start from a
guessed active set (right, wrong or empty) reaches qpOASES's solution too, and the returned active set is the
rows qpOASES's multipliers hold. The feedback gains
against a finite-horizon Riccati recursion written here and the dense KKT system's sensitivity of u_k to x_k."""

import casadi as cs
import numpy as np
import pytest

import pyoptc
from ocp_qp_problems import qpoases, random_problem, stacked


def assert_matches_qpoases(res, P):
    """res (a solve_ocp_qp result) converged to qpOASES's solution of P: states, controls, multipliers, cost."""
    assert res["converged"], res["status"]
    x, u, f, multipliers = qpoases(P)
    np.testing.assert_allclose(res["x"], x, atol=1e-10)
    np.testing.assert_allclose(res["u"], u, atol=1e-10)
    for ours, theirs in zip(res["multipliers"], multipliers):
        np.testing.assert_allclose(ours, theirs, atol=1e-9)
    assert res["objective"] == pytest.approx(f, rel=1e-12, abs=1e-12)


def z_of(res, off, nx, nu, n):
    z = np.zeros(n)
    for k, o in enumerate(off):
        z[o:o + nx] = res["x"][k]
        if k < len(off) - 1:
            z[o + nx:o + nx + nu] = res["u"][k]
    return z


@pytest.mark.parametrize("seed", range(12))
def test_it_matches_qpoases(seed):
    rng = np.random.default_rng(seed)
    N, nx, nu = int(rng.integers(1, 9)), int(rng.integers(1, 6)), int(rng.integers(1, 4))
    P = random_problem(rng, N, nx, nu)
    res = pyoptc.solve_ocp_qp(**P)
    assert_matches_qpoases(res, P)
    assert res["violation"] <= 1e-12


@pytest.mark.parametrize("seed", range(4))
def test_state_bounds_and_many_rows_match_qpoases(seed):
    """The SQP subproblem's shape: bounds on every state and control, several general rows per stage."""
    rng = np.random.default_rng(100 + seed)
    P = random_problem(rng, 15, 6, 3, general=(3, 8), state_bounds=True)
    assert_matches_qpoases(pyoptc.solve_ocp_qp(**P), P)


@pytest.mark.parametrize("seed, tolerance", [(2, 1e-12), (0, 1e-10), (1, 1e-10)])
def test_a_legged_size_qp_converges_with_its_kkt_conditions_to_round_off(seed, tolerance):
    """The SQP subproblem of a legged robot (N 59, nx 36, nu 12, 10-15 general rows a stage, bounds on every
    state and control, a terminal equality), at a tight and at the default tolerance: "converged", and its KKT
    conditions checked here with numpy to round-off (the solution polished: at the default tolerance an
    unpolished interior point leaves a weakly active row at s ~ lambda ~ 1e-5, x 6e-5 off on seed 0): the rows
    hold, the multipliers vanish off the active rows with the right signs, and the gradient of the Lagrangian
    along the controls (costates pi_N = dL/dx_N, pi_k = dL/dx_k + A_k^T pi_(k+1)) vanishes."""
    P = random_problem(np.random.default_rng(seed), 59, 36, 12, general=(10, 16), state_bounds=True)
    res = pyoptc.solve_ocp_qp(**P, tolerance=tolerance)
    assert res["status"] == "converged"
    N, nx = len(P["A"]), len(P["x_init"])
    z = [np.r_[res["x"][k], res["u"][k] if k < N else []] for k in range(N + 1)]
    worst_gradient, pi = 0.0, None
    for k in reversed(range(N + 1)):
        F = np.hstack([P["C"][k]] + ([P["D"][k]] if k < N else []))
        H = np.block([[P["Q"][k], P["S"][k].T], [P["S"][k], P["R"][k]]]) if k < N else P["Q"][k]
        m, v = res["multipliers"][k], F @ z[k]
        assert np.all(v <= P["ug"][k] + 1e-12) and np.all(v >= P["lg"][k] - 1e-12)
        assert np.all((m <= 0) | (v >= P["ug"][k] - 1e-12)) and np.all((m >= 0) | (v <= P["lg"][k] + 1e-12))
        grad = H @ z[k] + np.r_[P["q"][k], P["r"][k] if k < N else []] + F.T @ m
        if k < N:
            worst_gradient = max(worst_gradient, np.abs(grad[nx:] + P["B"][k].T @ pi).max())
            pi = grad[:nx] + P["A"][k].T @ pi
        else:
            pi = grad[:nx]
    assert worst_gradient < 1e-10


@pytest.mark.parametrize("seed", range(4))
def test_a_weakly_active_bound_leaves_the_unconstrained_solution(seed):
    """u_1[0] <= its value at the unconstrained optimum: that optimum still, with a zero multiplier (slack and
    multiplier both vanish there: no strict complementarity, which an active-set guess gets either way)."""
    P = random_problem(np.random.default_rng(30 + seed), 6, 4, 2, rows=False)
    free = pyoptc.solve_ocp_qp(**P)
    P["C"][1], P["D"][1] = np.zeros((1, 4)), np.eye(2)[:1]
    P["lg"][1], P["ug"][1] = np.array([-np.inf]), free["u"][1][:1].copy()
    res = pyoptc.solve_ocp_qp(**P)
    assert res["converged"] and res["complementarity"] <= 1e-10
    np.testing.assert_allclose(res["u"], free["u"], atol=1e-10)
    assert abs(res["multipliers"][1][0]) <= 1e-10


def test_a_repeated_row_shares_the_multiplier_of_the_single_one():
    P = random_problem(np.random.default_rng(20), 6, 4, 2)
    single = pyoptc.solve_ocp_qp(**P)
    k, n = 2, len(P["lg"][2])
    P = dict(P, **{key: list(P[key]) for key in ("C", "D", "lg", "ug")})
    for key in ("C", "D"):
        P[key][k] = np.vstack([P[key][k]] * 2)
    for key in ("lg", "ug"):
        P[key][k] = np.r_[P[key][k], P[key][k]]
    res = pyoptc.solve_ocp_qp(**P)
    assert res["converged"]
    np.testing.assert_allclose(res["x"], single["x"], atol=1e-12)
    m = res["multipliers"][k]
    np.testing.assert_allclose(m[:n] + m[n:], single["multipliers"][k], atol=1e-12)


def test_the_multipliers_make_the_stacked_qp_stationary():
    """H z + g + A_dyn^T pi + F^T multipliers = 0 for some costates pi (least squares on the dynamics rows), and
    those are the returned costates."""
    rng = np.random.default_rng(42)
    P = random_problem(rng, 6, 4, 2)
    res = pyoptc.solve_ocp_qp(**P)
    assert res["converged"]
    H, g, A, lba, uba, off, N, nx, nu = stacked(P)
    z = z_of(res, off, nx, nu, len(g))
    # the rows of A: per stage [dynamics (k < N), the stage's rows], then x_0 = x_init
    stage_rows, dyn_rows, r = [], [], 0
    for k in range(N + 1):
        if k < N:
            dyn_rows.append(np.arange(r, r + nx))
            r += nx
        stage_rows.append(np.arange(r, r + len(P["lg"][k])))
        r += len(P["lg"][k])
    free = np.concatenate(dyn_rows + [np.arange(r, r + nx)])  # the dynamics and the start: free multipliers
    rows = np.concatenate(stage_rows)
    known = A[rows].T @ np.concatenate(res["multipliers"])
    pi = np.linalg.lstsq(A[free].T, -(H @ z + g + known), rcond=None)[0]
    assert np.abs(H @ z + g + known + A[free].T @ pi).max() < 1e-12
    # the multiplier of dynamics row k (A_k x_k + B_k u_k - x_(k+1)) is pi_(k+1); that of x_0 = x_init is -pi_0
    np.testing.assert_allclose(res["costates"][1:], pi[:N * nx].reshape(N, nx), atol=1e-10)
    np.testing.assert_allclose(res["costates"][0], -pi[N * nx:], atol=1e-10)
    # and the signs: > 0 only at an active upper bound, < 0 only at an active lower one
    v = A[rows] @ z
    m = np.concatenate(res["multipliers"])
    assert np.all((m < 1e-12) | (np.abs(v - uba[rows]) < 1e-12))
    assert np.all((m > -1e-12) | (np.abs(v - lba[rows]) < 1e-12))


def test_an_unconstrained_lqr_is_the_dense_kkt_solution():
    rng = np.random.default_rng(3)
    P = random_problem(rng, 10, 4, 2, rows=False)
    res = pyoptc.solve_ocp_qp(**P)
    assert res["converged"] and res["iterations"] <= 1
    H, g, A, lba, uba, off, N, nx, nu = stacked(P)
    K = np.block([[H, A.T], [A, np.zeros((len(A), len(A)))]])
    z = np.linalg.solve(K, np.concatenate([-g, lba]))[:len(g)]
    np.testing.assert_allclose(z_of(res, off, nx, nu, len(g)), z, atol=1e-10)


def test_failures_come_back_as_a_status():
    rng = np.random.default_rng(5)
    P = random_problem(rng, 5, 3, 2)
    P["lg"][2] = P["lg"][2].copy()
    P["ug"][2] = P["ug"][2].copy()
    P["D"][2] = np.vstack([P["D"][2], np.eye(2)[:1], np.eye(2)[:1]])  # u_2[0] >= 1 and u_2[0] <= -1
    P["C"][2] = np.vstack([P["C"][2], np.zeros((2, 3))])
    P["lg"][2] = np.r_[P["lg"][2], 1.0, -np.inf]
    P["ug"][2] = np.r_[P["ug"][2], np.inf, -1.0]
    res = pyoptc.solve_ocp_qp(**P, max_iterations=60)
    assert not res["converged"] and res["status"] in ("max_iterations", "singular", "diverged")
    assert np.all(np.isfinite(res["x"])) and np.all(np.isfinite(res["u"]))
    Q = random_problem(rng, 4, 3, 2, rows=False)
    Q["R"] = [-np.eye(2)] * 4  # concave in the controls, the states free of cost, nothing to bound them
    Q["S"] = [np.zeros((2, 3))] * 4
    Q["Q"] = [np.zeros((3, 3))] * 5
    assert pyoptc.solve_ocp_qp(**Q)["status"] == "singular"


def test_bad_data_is_refused_by_name():
    rng = np.random.default_rng(6)
    P = random_problem(rng, 3, 2, 1)
    cases = [
        ("B", P["B"][:2], "B must have 3 stages"),
        ("Q", P["Q"][:3], "Q must have 4 stages"),
        ("A", [np.eye(3)] * 3, "A of stage 0 must be"),
        ("x_init", np.array([np.nan, 0.0]), "x_init has non-finite"),
        ("x_init", np.array([1j, 0.0]), "x_init must be an array of real numbers, got dtype complex128"),
        ("A", np.array(P["A"]) + 0j, "A must be an array of real numbers"),  # (a cast would drop the imaginary part)
        ("R", [np.eye(1)] * 2 + [np.array(["a"])], "R of stage 2 must be an array of real numbers"),
        ("C", [np.zeros((2, 2, 1))] * 4, "C of stage 0 must have 2 dimensions, got 3"),
        ("q", [np.r_[np.inf, 0.0]] + P["q"][1:], "q of stage 0 has non-finite"),
        ("lg", [np.full(len(u), 1.0) for u in P["ug"]], None),  # (lg > ug somewhere: refused below)
    ]
    for key, value, match in cases:
        bad = dict(P, **{key: value})
        if match is None:
            bad["ug"] = [np.full(len(u), 0.0) for u in P["ug"]]
            match = "need lg <= ug"
        with pytest.raises(ValueError, match=match):
            pyoptc.solve_ocp_qp(**bad)
    with pytest.raises(ValueError, match="need N >= 1"):
        pyoptc.solve_ocp_qp(**dict(P, A=[], B=[], b=[], S=[], R=[], r=[], D=[], Q=P["Q"][:1], q=P["q"][:1],
                                     C=P["C"][:1], lg=P["lg"][:1], ug=P["ug"][:1]))
    with pytest.raises(ValueError, match="tolerance must be > 0"):
        pyoptc.solve_ocp_qp(**P, tolerance=0.0)


def test_it_is_deterministic():
    """The same bits on a repeat, after another problem of other sizes, and from Fortran-ordered copies."""
    P = random_problem(np.random.default_rng(8), 12, 5, 3)
    a = pyoptc.solve_ocp_qp(**P)
    pyoptc.solve_ocp_qp(**random_problem(np.random.default_rng(9), 7, 3, 2, state_bounds=True))
    F = {key: [np.asfortranarray(v) for v in vs] if isinstance(vs, list) else vs for key, vs in P.items()}
    for b in (pyoptc.solve_ocp_qp(**P), pyoptc.solve_ocp_qp(**F)):
        assert a["iterations"] == b["iterations"] and a["objective"] == b["objective"]
        assert np.array_equal(a["x"], b["x"]) and np.array_equal(a["u"], b["u"])
        assert all(np.array_equal(m, n) for m, n in zip(a["multipliers"], b["multipliers"]))
        assert all(np.array_equal(K, L) for K, L in zip(a["feedback"], b["feedback"]))


def lqr_gains(P):
    """The finite-horizon LQR's gains, written out: P_N = Q_N, then per stage backwards Quu = R + B^T P B,
    Qux = S + B^T P A, K = -Quu^-1 Qux, P = Q + A^T P A + Qux^T K (Anderson & Moore, Optimal Control, 1990)."""
    N = len(P["A"])
    cost_to_go, gains = P["Q"][N], [None] * N
    for k in reversed(range(N)):
        A, B = P["A"][k], P["B"][k]
        Quu, Qux = P["R"][k] + B.T @ cost_to_go @ B, P["S"][k] + B.T @ cost_to_go @ A
        gains[k] = -np.linalg.solve(Quu, Qux)
        cost_to_go = P["Q"][k] + A.T @ cost_to_go @ A + Qux.T @ gains[k]
    return gains


def kkt_sensitivity(P, k, held=()):
    """d u_k / d x_k by the dense KKT system of the tail problem from stage k (x_k its x_init; the solution is
    affine in x_init), with the stage rows ``held`` ((stage, row) pairs of the full problem) as equalities."""
    tail = {key: v[k:] for key, v in P.items() if key != "x_init"}
    tail["x_init"] = P["x_init"]
    H, g, A, lba, uba, off, N, nx, nu = stacked(tail)
    rows, r = [], 0  # the rows of A: per stage [dynamics (< N), the stage's rows], then the start
    for j in range(N + 1):
        if j < N:
            rows += list(range(r, r + nx))
            r += nx
        rows += [r + i for (stage, i) in held if stage == k + j]
        r += len(tail["lg"][j])
    rows += list(range(r, r + nx))
    E = A[rows]
    KKT = np.block([[H, E.T], [E, np.zeros((len(rows), len(rows)))]])
    rhs = np.zeros((len(KKT), nx))
    rhs[-nx:] = np.eye(nx)  # d x_init
    return np.linalg.solve(KKT, rhs)[nx:nx + nu]


def test_the_feedback_of_an_unconstrained_lqr_is_the_riccati_gain_and_the_kkt_sensitivity():
    rng = np.random.default_rng(11)
    P = random_problem(rng, 8, 4, 2, rows=False)
    res = pyoptc.solve_ocp_qp(**P)
    assert res["converged"] and len(res["feedback"]) == 8
    gains = lqr_gains(P)
    for k in range(8):
        assert res["feedback"][k].shape == (2, 4)
        np.testing.assert_allclose(res["feedback"][k], gains[k], atol=1e-10)
        np.testing.assert_allclose(res["feedback"][k], kkt_sensitivity(P, k), atol=1e-10)


@pytest.mark.parametrize("seed", range(3))
def test_the_polished_feedback_holds_the_active_bounds(seed):
    """Bounds on the controls that the solution meets: the gains are the dense KKT sensitivity with the
    active bounds held as equalities (to O(delta), the weight 1 / delta = 1e6 max|H| they are held with)."""
    rng = np.random.default_rng(40 + seed)
    N, nx, nu = 8, 4, 2
    P = random_problem(rng, N, nx, nu, rows=False)
    bound = 0.7 * np.abs(pyoptc.solve_ocp_qp(**P)["u"]).max()  # (the unconstrained solution exceeds it)
    P["C"], P["D"] = [np.zeros((nu, nx))] * N + [np.zeros((0, nx))], [np.eye(nu)] * N
    P["lg"], P["ug"] = [np.full(nu, -bound)] * N + [np.zeros(0)], [np.full(nu, bound)] * N + [np.zeros(0)]
    res = pyoptc.solve_ocp_qp(**P)
    assert res["converged"]
    held = [(k, i) for k in range(N) for i, m in enumerate(res["multipliers"][k]) if abs(m) > 1e-9]
    assert held
    for k in range(N):
        np.testing.assert_allclose(res["feedback"][k], kkt_sensitivity(P, k, held), atol=1e-5)


@pytest.mark.parametrize("cap", [1e2, 1e4])
def test_capped_feedback_weights_are_the_riccati_gains_of_the_soft_rows(cap):
    """feedback_weight: the gains of the stage Hessians plus C^T W C (and the D, cross terms) with every row's
    weight min(|multiplier| / slack, cap) at the solution, cap on the equality rows; written out here."""
    rng = np.random.default_rng(50)
    P = random_problem(rng, 10, 4, 2, general=(1, 3))
    res = pyoptc.solve_ocp_qp(**P, feedback_weight=cap)
    assert res["converged"]
    N = len(P["A"])

    def weights(k, v):
        lg, ug, m = P["lg"][k], P["ug"][k], res["multipliers"][k]
        slack = np.where(m > 0, ug - v, v - lg)
        W = np.where(m != 0, np.minimum(np.abs(m) / np.maximum(slack, 1e-300), cap), 0.0)
        return np.where(lg == ug, cap, W)

    C = P["C"][N]
    P_ = P["Q"][N] + C.T @ (weights(N, C @ res["x"][N])[:, None] * C)
    for k in reversed(range(N)):
        A, B, C, D = P["A"][k], P["B"][k], P["C"][k], P["D"][k]
        W = weights(k, C @ res["x"][k] + D @ res["u"][k])[:, None]
        Quu, Qux = P["R"][k] + D.T @ (W * D) + B.T @ P_ @ B, P["S"][k] + D.T @ (W * C) + B.T @ P_ @ A
        K = -np.linalg.solve(Quu, Qux)
        np.testing.assert_allclose(res["feedback"][k], K, atol=1e-10)
        P_ = P["Q"][k] + C.T @ (W * C) + A.T @ P_ @ A + Qux.T @ K
    with pytest.raises(ValueError, match="feedback_weight must be finite and >= 0"):
        pyoptc.solve_ocp_qp(**P, feedback_weight=-1.0)


def test_far_away_rows_leave_the_feedback_of_the_lqr():
    """Bounds at 1e3 on every state and control and general rows far away: inactive, their barrier weights
    lambda / s ~ mu / s^2 vanish, and the gains are the LQR's."""
    rng = np.random.default_rng(12)
    N, nx, nu = 8, 4, 2
    P = random_problem(rng, N, nx, nu, rows=False)
    for k in range(N + 1):
        n = nx + (nu if k < N else 0)
        F = np.vstack([np.eye(n), rng.normal(size=(2, n))])
        P["C"][k] = F[:, :nx]
        if k < N:
            P["D"][k] = F[:, nx:]
        P["lg"][k], P["ug"][k] = np.full(n + 2, -1e3), np.full(n + 2, 1e3)
    res = pyoptc.solve_ocp_qp(**P)
    assert res["converged"]
    for K, L in zip(res["feedback"], lqr_gains(P)):
        np.testing.assert_allclose(K, L, atol=1e-8)


def test_stages_without_controls_are_the_dynamics_rollout():
    """nu = 0 with stage rows (an unactuated floating body held by its contacts has no control): the states are
    the rollout of x_{k+1} = A_k x_k + b_k, the loose rows inactive, no crash (the factorization once read an
    empty Quu's diagonal)."""
    rng = np.random.default_rng(11)
    nx, N = 3, 5
    A = [np.eye(nx) + 0.1 * rng.normal(size=(nx, nx)) for _ in range(N)]
    b = [rng.normal(size=nx) for _ in range(N)]
    x_init = rng.normal(size=nx)
    out = pyoptc.solve_ocp_qp(A, [np.zeros((nx, 0))] * N, b, [np.eye(nx)] * (N + 1), [np.zeros((0, nx))] * N,
                              [np.zeros((0, 0))] * N, [np.zeros(nx)] * (N + 1), [np.zeros(0)] * N,
                              [np.eye(nx)] * (N + 1), [np.zeros((nx, 0))] * N, [np.full(nx, -1e3)] * (N + 1),
                              [np.full(nx, 1e3)] * (N + 1), x_init)
    assert out["converged"], out["status"]
    x = [x_init]
    for k in range(N):
        x.append(A[k] @ x[k] + b[k])
    assert np.abs(np.asarray(out["x"]) - np.array(x)).max() < 1e-10 * (1 + np.abs(x).max())


# ------------------------------------------------------------ warm starts from a guessed active set


def held_by(multipliers, threshold=1e-7):
    """The active set qpOASES's multipliers hold: +1 on an active upper bound, -1 on a lower one (equality rows,
    which always hold, 0 as in solve_ocp_qp's convention)."""
    return [np.where(m > threshold, 1, np.where(m < -threshold, -1, 0)) for m in multipliers]


@pytest.mark.parametrize("seed", range(6))
def test_the_returned_active_set_is_the_rows_qpoases_holds(seed):
    P = random_problem(np.random.default_rng(100 + seed), 15, 6, 3, general=(3, 8), state_bounds=True)
    res = pyoptc.solve_ocp_qp(**P)
    _, _, _, multipliers = qpoases(P)
    expected = held_by(multipliers)
    for k, (ours, theirs) in enumerate(zip(res["active_set"], expected)):
        equality = P["lg"][k] == P["ug"][k]
        theirs[equality] = 0
        np.testing.assert_array_equal(ours, theirs, err_msg=f"stage {k}")
    assert any(np.any(a != 0) for a in expected)  # (the problems have active rows)


@pytest.mark.parametrize("seed", range(6))
def test_a_warm_start_from_the_right_active_set_is_the_solution_without_the_interior_point(seed):
    P = random_problem(np.random.default_rng(100 + seed), 15, 6, 3, general=(3, 8), state_bounds=True)
    _, _, _, multipliers = qpoases(P)
    res = pyoptc.solve_ocp_qp(**P, active_set=held_by(multipliers))
    assert res["warm_started"] and res["iterations"] == 0
    assert_matches_qpoases(res, P)
    # one factorization (the held set's), where the interior point takes one per iteration
    cold = pyoptc.solve_ocp_qp(**P)
    assert res["factorizations"] == 1 and cold["factorizations"] >= cold["iterations"] >= 5


@pytest.mark.parametrize("guess", ["free", "upper", "random", "one_flipped"])
def test_a_wrong_guess_still_reaches_the_solution(guess):
    """A guess the active-set updates correct (a few rows off), or one they cannot, after which the interior
    point runs: qpOASES's solution either way."""
    rng = np.random.default_rng(7)
    P = random_problem(rng, 12, 5, 3, general=(2, 6), state_bounds=True)
    sizes = [len(lg) for lg in P["lg"]]
    if guess == "free":
        active = [np.zeros(n, int) for n in sizes]
    elif guess == "upper":
        active = [np.ones(n, int) for n in sizes]
    elif guess == "random":
        active = [rng.integers(-1, 2, n) for n in sizes]
    else:
        _, _, _, multipliers = qpoases(P)
        active = held_by(multipliers)
        k = next(k for k, a in enumerate(active) if np.any(a != 0))
        active[k][np.flatnonzero(active[k])[0]] = 0
    assert_matches_qpoases(pyoptc.solve_ocp_qp(**P, active_set=active), P)


def test_a_row_scaled_by_1e4_has_the_same_solution_and_a_warm_start_still_holds_it():
    """The held rows' weights follow each row's norm: scaling a row's coefficients and bounds by 1e4 leaves the
    solution, divides the row's multiplier by 1e4, and the warm start from the active set still succeeds."""
    P = random_problem(np.random.default_rng(104), 15, 6, 3, general=(3, 8), state_bounds=True)
    res = pyoptc.solve_ocp_qp(**P)
    k = next(k for k, a in enumerate(res["active_set"]) if np.any(a != 0) and k < len(P["D"]))
    row = int(np.flatnonzero(res["active_set"][k])[0])
    scaled = {key: [np.array(v, float, copy=True) for v in P[key]] for key in ("C", "D", "lg", "ug")}
    for key in scaled:
        scaled[key][k][row] *= 1e4
    Q = dict(P, **scaled)
    for result in (pyoptc.solve_ocp_qp(**Q), pyoptc.solve_ocp_qp(**Q, active_set=res["active_set"])):
        assert result["converged"]
        np.testing.assert_allclose(result["u"], res["u"], atol=1e-9)
        assert result["multipliers"][k][row] == pytest.approx(res["multipliers"][k][row] * 1e-4, rel=1e-6)
    assert result["warm_started"]


def test_a_bad_guess_is_refused_by_name():
    P = random_problem(np.random.default_rng(3), 4, 3, 2)
    sizes = [len(lg) for lg in P["lg"]]
    with pytest.raises(ValueError, match="must have 5 stages"):
        pyoptc.solve_ocp_qp(**P, active_set=[np.zeros(n, int) for n in sizes[:-1]])
    with pytest.raises(ValueError, match="stage 1 must have"):
        pyoptc.solve_ocp_qp(**P, active_set=[np.zeros(n + (k == 1), int) for k, n in enumerate(sizes)])
    for bad in (2, 0.5, 2 ** 40, np.nan):  # (not truncated, wrapped or cast)
        with pytest.raises(ValueError, match="other than -1"):
            pyoptc.solve_ocp_qp(**P, active_set=[np.full(n, bad) for n in sizes])
    res = pyoptc.solve_ocp_qp(**P, active_set=[[1.0] * n for n in sizes])  # (1.0 is 1: lists and floats read)
    assert res["converged"]


def pyramid_at_zero_force(N=4, mu=0.5, seed=11):
    """N stages of a force u (3,) on a friction pyramid (|u_x|, |u_y| <= mu u_z and u_z >= 0: five rows for three
    variables) pulled towards a target in the pyramid's polar cone, so that each stage's force is zero with every
    row active: a degenerate vertex (the multipliers are not unique), as at a foot's lift-off in a jump. The
    state x (1,) is a decoupled integrator with a cost."""
    rng = np.random.default_rng(seed)
    G = np.array([[1, 0, -mu], [-1, 0, -mu], [0, 1, -mu], [0, -1, -mu], [0, 0, -1.0]])
    P = dict(A=[np.eye(1)] * N, B=[np.zeros((1, 3))] * N, b=[np.zeros(1)] * N, Q=[], S=[], R=[], q=[], r=[],
             C=[], D=[], lg=[], ug=[], x_init=np.array([0.3]))
    for k in range(N + 1):
        P["Q"].append(np.eye(1)), P["q"].append(np.zeros(1))
        if k < N:
            # the target: a facet's row plus half the last (inside the polar cone: its projection is 0), e.g.
            # (1, 0, -1), whose least-norm multipliers have a wrong sign (-0.28 on the opposite facet)
            target = rng.uniform(0.5, 2.0) * (G[k % 4] + 0.5 * G[4])
            P["S"].append(np.zeros((3, 1))), P["R"].append(np.eye(3)), P["r"].append(-target)
            P["C"].append(np.zeros((5, 1))), P["D"].append(G)
            P["lg"].append(np.full(5, -np.inf)), P["ug"].append(np.zeros(5))
        else:
            P["C"].append(np.zeros((0, 1))), P["lg"].append(np.zeros(0)), P["ug"].append(np.zeros(0))
    return P, G


def test_a_degenerate_vertex_held_whole_is_the_solution_with_multipliers_of_the_right_sign():
    """At a zero force every facet of the pyramid is active: five held rows for three variables. Held whole from
    a warm start, the method of multipliers' multipliers may have wrong signs (the least-norm ones, weighted by
    the held rows' weights, of this vertex do: -0.28 on the second row when -grad = (1, 0, -1)); nonnegative
    ones with the same reaction exist,
    and the solve must find them rather than reject the right active set. So: one factorization, the force
    zero, every multiplier >= 0 and G^T lambda = -grad (the stationarity qpOASES's multipliers satisfy too)."""
    P, G = pyramid_at_zero_force()
    x, u, f, theirs = qpoases(P)
    np.testing.assert_allclose(u, 0.0, atol=1e-12)
    res = pyoptc.solve_ocp_qp(**P, active_set=[np.ones(len(lg), int) for lg in P["lg"]])
    assert res["converged"] and res["warm_started"] and res["factorizations"] == 1, \
        (res["status"], res["warm_started"], res["factorizations"])
    np.testing.assert_allclose(res["u"], u, atol=1e-12)
    np.testing.assert_allclose(res["x"], x, atol=1e-12)
    for k, (ours, qp) in enumerate(zip(res["multipliers"][:-1], theirs)):
        assert ours.min() >= -1e-12, (k, ours)  # (the upper bounds' multipliers: >= 0)
        np.testing.assert_allclose(G.T @ ours, -P["r"][k], atol=1e-10)
        np.testing.assert_allclose(G.T @ qp, -P["r"][k], atol=1e-10)
    # the cold interior point reaches the same force and reaction
    cold = pyoptc.solve_ocp_qp(**P)
    np.testing.assert_allclose(cold["u"], u, atol=1e-9)
