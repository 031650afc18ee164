"""How a legged solve's iterations depend on round-off: multiple shooting's solve with its QPs perturbed in their last
bits, one seed a run.

A build, a CPU or a BLAS kernel changes the last bits of each Gauss-Newton QP (ShootingTranscription.qp), and the
solver's path may move with them; one run's iteration count is then one draw. Here each iteration's Q, S, R (or
--fields) are multiplied by 1 + 1e-15 n, n standard normal from the seed (seed 0: unperturbed), on a fresh Problem
of bench_legged.py's tasks, and each run's iterations, factorizations, solve time and cost are printed, then their
spread. Measured 2026-12-25 (docs/speed.md): the Solo12 jump 27-35 iterations in 13 of 16 seeds and 52-59 in 3
with the interior point on Gauss-Newton's Hessian alone, 28-32 in 16 of 16 with the structured secant in its tail
(pyoptc.ocp.shooting.secant); the trot (16), the squat (9) and the SQP did not move.

    .venv/bin/python benchmarks/bench_legged_roundoff.py --tasks jump --seeds 16
    .venv/bin/python benchmarks/bench_legged_roundoff.py --tasks jump,trot --solver sqp --fields Q,S,R,q,r
"""
from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path
from unittest import mock

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_legged import TASKS  # noqa: E402

from pyoptc.ocp.shooting.transcription import ShootingTranscription  # noqa: E402


def perturbed_qp(seed: int, fields: list[str], scale: float):
    """ShootingTranscription.qp with its stages' ``fields`` multiplied by 1 + scale n (seed 0: as it is)."""
    rng, qp = np.random.default_rng(seed), ShootingTranscription.qp

    def wrapped(self, *args, **kwargs):
        out = qp(self, *args, **kwargs)
        if not seed:
            return out
        st = out.stages
        return out._replace(stages=dict(st, **{key: st[key] * (1 + scale * rng.standard_normal(np.shape(st[key])))
                                              for key in fields}))
    return wrapped


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--tasks", default="jump", help="comma-separated: " + ", ".join(TASKS))
    parser.add_argument("--seeds", type=int, default=8, help="runs per task (seed 0 unperturbed)")
    parser.add_argument("--solver", default="interior-point", choices=["interior-point", "sqp"])
    parser.add_argument("--fields", default="Q,S,R", help="the QP's stage arrays perturbed (Q, S, R, q, r, A, B)")
    parser.add_argument("--scale", type=float, default=1e-15, help="relative size of the perturbation")
    args = parser.parse_args(argv)
    fields = args.fields.split(",")
    for task in args.tasks.split(","):
        factory, N = TASKS[task]
        rows = []
        for seed in range(args.seeds):
            prob = factory(N, 10.0)[0]
            with mock.patch.object(ShootingTranscription, "qp", perturbed_qp(seed, fields, args.scale)), \
                    warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)  # (the plan's resolution warnings: not measured here)
                sol = prob.solve(method="multiple-shooting", solver=args.solver)
            rows.append((sol.iterations, sol.stats.solver["qp_factorizations"], sol.solve_time, sol.cost))
            print(f"{task} seed {seed:3d}: {sol.status}, {sol.iterations} iterations, {rows[-1][1]} factorizations, "
                  f"{sol.solve_time:.3f} s, cost {sol.cost:.9g}", flush=True)
        its = np.array([r[0] for r in rows])
        costs = np.array([r[3] for r in rows])
        print(f"{task}: iterations {its.min()}-{its.max()} (median {np.median(its):g}), costs spread "
              f"{np.ptp(costs):.1e}; {args.solver}, {','.join(fields)} x (1 + {args.scale:g} n)")


if __name__ == "__main__":
    main()
