"""Random linear-quadratic OCPs for pyoptc.solve_ocp_qp's tests and benchmark (benchmarks/bench_ocp_qp.py): a
problem whose rows hold at a random trajectory, and the same problem stacked on [x_0 u_0 x_1 ... x_N] for a
solver that does not see the stages, and qpOASES's solution of it (the oracle). No test logic here."""

import numpy as np


def random_problem(rng, N, nx, nu, rows=True, general=(0, 4), state_bounds=False):
    """A random convex OCP QP (the keywords of pyoptc.solve_ocp_qp) whose rows hold at a random trajectory
    (strictly, or exactly for equalities): per stage general rows (a random count in ``general``), bounds on
    the controls, on the states too if ``state_bounds``, and one terminal state equality (``rows``)."""
    A = [np.eye(nx) + 0.3 * rng.normal(size=(nx, nx)) / np.sqrt(nx) for _ in range(N)]
    A = [a / max(1.0, np.abs(np.linalg.eigvals(a)).max()) for a in A]  # (stable: the states stay O(1) over N)
    B = [rng.normal(size=(nx, nu)) / np.sqrt(nu) for _ in range(N)]
    b = [0.1 * rng.normal(size=nx) for _ in range(N)]
    x_init = 0.3 * rng.normal(size=nx)
    xs, us = [x_init], [0.3 * rng.normal(size=nu) for _ in range(N)]
    for k in range(N):
        xs.append(A[k] @ xs[k] + B[k] @ us[k] + b[k])
    P = dict(A=A, B=B, b=b, Q=[], S=[], R=[], q=[], r=[], C=[], D=[], lg=[], ug=[], x_init=x_init)
    for k in range(N + 1):
        last = k == N
        n = nx + (0 if last else nu)
        M = rng.normal(size=(n, n))
        H = M @ M.T / n + 0.05 * np.eye(n)
        P["Q"].append(H[:nx, :nx])
        P["q"].append(rng.normal(size=nx))
        if not last:
            P["S"].append(H[nx:, :nx])
            P["R"].append(H[nx:, nx:])
            P["r"].append(rng.normal(size=nu))
        ng = int(rng.integers(*general)) if rows else 0
        F = rng.normal(size=(ng, n))
        if rows and not last:  # bounds on the controls (one nonzero per row)
            F = np.vstack([F, np.eye(n)[nx:]])
        if rows and state_bounds and k > 0:
            F = np.vstack([F, np.eye(n)[:nx]])
        if rows and last:  # a terminal state equality
            F = np.vstack([F, rng.normal(size=(1, n))])
        z = np.concatenate([xs[k], [] if last else us[k]])
        v = F @ z
        lo, hi = v - rng.uniform(0.05, 0.5, len(v)), v + rng.uniform(0.05, 0.5, len(v))
        side = rng.integers(0, 3, len(v))  # 0 two-sided, 1 upper only, 2 lower only
        lo[side == 1], hi[side == 2] = -np.inf, np.inf
        if rows and last:
            lo[-1] = hi[-1] = v[-1]
        P["C"].append(F[:, :nx])
        if not last:
            P["D"].append(F[:, nx:])
        P["lg"].append(lo)
        P["ug"].append(hi)
    return P


def stacked(P):
    """The QP on [x_0 u_0 x_1 ... x_N]: (H, g, A, lba, uba, offsets, N, nx, nu)."""
    N, nx, nu = len(P["A"]), len(P["x_init"]), P["B"][0].shape[1]
    off = [k * (nx + nu) for k in range(N + 1)]
    n = N * (nx + nu) + nx
    H, g, rows, lo, hi = np.zeros((n, n)), np.zeros(n), [], [], []
    for k in range(N + 1):
        o, w = off[k], nx + (nu if k < N else 0)
        H[o:o + nx, o:o + nx], g[o:o + nx] = P["Q"][k], P["q"][k]
        F = np.zeros((len(P["lg"][k]), n))
        F[:, o:o + nx] = P["C"][k]
        if k < N:
            H[o + nx:o + w, o + nx:o + w], H[o + nx:o + w, o:o + nx] = P["R"][k], P["S"][k]
            H[o:o + nx, o + nx:o + w], g[o + nx:o + w] = P["S"][k].T, P["r"][k]
            F[:, o + nx:o + w] = P["D"][k]
            dyn = np.zeros((nx, n))
            dyn[:, o:o + nx], dyn[:, o + nx:o + w] = P["A"][k], P["B"][k]
            dyn[:, off[k + 1]:off[k + 1] + nx] -= np.eye(nx)
            rows.append(dyn), lo.append(-P["b"][k]), hi.append(-P["b"][k])
        rows.append(F), lo.append(P["lg"][k]), hi.append(P["ug"][k])
    start = np.zeros((nx, n))
    start[:, :nx] = np.eye(nx)
    rows.append(start), lo.append(P["x_init"]), hi.append(P["x_init"])
    return H, g, np.vstack(rows), np.concatenate(lo), np.concatenate(hi), off, N, nx, nu


def qpoases(P):
    """(x, u, objective, the stage rows' multipliers) by qpOASES on the stacked QP."""
    import casadi as cs

    H, g, A, lba, uba, off, N, nx, nu = stacked(P)
    solver = cs.conic("qp", "qpoases", {"h": cs.Sparsity.dense(*H.shape), "a": cs.Sparsity.dense(*A.shape)},
                      {"printLevel": "none", "error_on_fail": False})
    sol = solver(h=H, g=g, a=A, lba=lba, uba=uba)
    if not solver.stats()["success"]:
        raise RuntimeError("qpOASES failed on the reference problem")
    z, lam = np.asarray(sol["x"]).ravel(), np.asarray(sol["lam_a"]).ravel()
    multipliers, r = [], 0  # the rows of A: per stage [dynamics (k < N), the stage's rows], then the start
    for k in range(N + 1):
        r += nx if k < N else 0
        multipliers.append(lam[r:r + len(P["lg"][k])])
        r += len(P["lg"][k])
    return (np.array([z[o:o + nx] for o in off]), np.array([z[o + nx:o + nx + nu] for o in off[:-1]]),
            float(sol["cost"]), multipliers)
