"""pyoptc.solve_ocp_qp (a Riccati interior point in C++) against HPIPM (CasADi's conic plugin: the same method,
BLASFEO's generic build) on random linear-quadratic OCPs of the legged SQP subproblem's size, in one run.

Problems (tests/ocp_qp_problems.random_problem): convex stage costs with cross terms, rows holding at a random
trajectory: general rows, bounds on every control and state, a terminal state equality. Sizes: the Solo12
jump's SQP subproblem (N = 59, nx = 36, nu = 12, 10-15 general rows a stage) and a small arm-like one. The
two solutions are compared first (objective and the largest difference of x, u); then the best of --repeat
solves of each, and the interior-point iterations; "warm": pyoptc warm started from its own solution's active set
(``active_set=``, what an SQP near convergence or a receding horizon gives it; its Riccati factorizations).

    .venv/bin/python benchmarks/bench_ocp_qp.py

The machine is shared: compare the rows of one run, as ratios.
"""
from __future__ import annotations

import argparse
import contextlib
import io
import sys
import time
from pathlib import Path

import casadi as cs
import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))
import pyoptc  # noqa: E402
from ocp_qp_problems import random_problem, stacked  # noqa: E402

SIZES = {"legged SQP (N 59, nx 36, nu 12)": (59, 36, 12, (10, 16)), "arm (N 50, nx 14, nu 7)": (50, 14, 7, (0, 3))}


def hpipm(P):
    """HPIPM on the same problem: its stage layout, every row a general one (no box: CasADi's HPIPM writes
    unbounded boxes as +-inf = 1e8, whose rounding stops it converging)."""
    H, g, A, lba, uba, off, N, nx, nu = stacked(P)
    ng = [len(P["lg"][k]) for k in range(N + 1)]
    # HPIPM's row order: per stage the dynamics (k < N), then the stage's rows (x_0 = x_init first at stage 0)
    order, r = [], 0
    start = np.arange(A.shape[0] - nx, A.shape[0])
    for k in range(N + 1):
        if k < N:
            order.append(np.arange(r, r + nx))
            r += nx
        if k == 0:
            order.append(start)
        order.append(np.arange(r, r + ng[k]))
        r += ng[k]
    rows = np.concatenate(order)
    ng[0] += nx
    A, lba, uba = A[rows], lba[rows], uba[rows]
    opts = {"N": N, "nx": [nx] * (N + 1), "nu": [nu] * N + [0], "ng": ng, "error_on_fail": False, "inf": 1e4,
            "hpipm": {"iter_max": 100, "res_g_max": 1e-10, "res_b_max": 1e-10, "res_d_max": 1e-10, "res_m_max": 1e-10}}
    hs, As = cs.sparsify(cs.DM(H)).sparsity(), cs.sparsify(cs.DM(A)).sparsity()
    with contextlib.redirect_stdout(io.StringIO()):
        solver = cs.conic("qp", "hpipm", {"h": hs, "a": As}, opts)
    args = dict(h=cs.DM(hs, cs.sparsify(cs.DM(H)).nonzeros()), g=g,
                a=cs.DM(As, cs.sparsify(cs.DM(A)).nonzeros()), lba=lba, uba=uba)

    def solve():
        with contextlib.redirect_stdout(io.StringIO()):
            sol = solver(**args)
        z = np.asarray(sol["x"]).ravel()
        return z, solver.stats()

    return solve, off, nx, nu, H, g


def best(f, repeat):
    t = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = f()
        t = min(t, time.perf_counter() - t0)
    return t, out


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--problems", type=int, default=3, help="random problems per size")
    args = parser.parse_args(argv)
    print(f"{'':34s} {'pyoptc [ms]':>12s} {'it':>4s} {'HPIPM [ms]':>11s} {'it':>4s} {'ratio':>6s} | {'warm [ms]':>10s} "
          f"{'fact':>4s} | {'|d objective|':>13s} {'|d x, u|':>9s}")
    for name, (N, nx, nu, general) in SIZES.items():
        for seed in range(args.problems):
            P = random_problem(np.random.default_rng(seed), N, nx, nu, general=general, state_bounds=True)
            t_ours, res = best(lambda: pyoptc.solve_ocp_qp(**P), args.repeat)
            solve, off, nx_, nu_, H, g = hpipm(P)
            t_theirs, (z, stats) = best(solve, args.repeat)
            t_warm, warm = best(lambda: pyoptc.solve_ocp_qp(**P, active_set=res["active_set"]), args.repeat)
            ours = np.zeros_like(z)
            for k, o in enumerate(off):
                ours[o:o + nx] = res["x"][k]
                if k < N:
                    ours[o + nx:o + nx + nu] = res["u"][k]
            f = lambda v: 0.5 * v @ H @ v + g @ v  # noqa: E731
            print(f"{name + f' #{seed}':34s} {1e3 * t_ours:12.2f} {res['iterations']:4d} {1e3 * t_theirs:11.2f} "
                  f"{stats['iter_count']:4d} {t_ours / t_theirs:6.2f} | {1e3 * t_warm:10.2f} {warm['factorizations']:4d} | "
                  f"{abs(f(ours) - f(z)):13.1e} {np.abs(ours - z).max():9.1e}  ({res['status']}; HPIPM "
                  f"{stats['return_status']}; warm: {'held' if warm['warm_started'] else 'interior point'}, |d u| "
                  f"{np.abs(warm['u'] - res['u']).max():.0e})", flush=True)


if __name__ == "__main__":
    main()
