"""What the verification that every successful solve runs (Solution.verify and its warnings, judged()) costs, next to
the solve, on the legged tasks of bench_legged.py; and the contact forces of a plan as one batch of fext wrenches
(pyoptc.ocp.contacts.contact_fext of the stacked configurations, pyoptc.rnea with one wrench (N, 6) per state)
against the same numbers point by point (contact_fext and rnea per point, how verify() did it before), in one run.
A measurement, not part of pyoptc: nothing in pyoptc may import it.

Columns: task (method, N); solve [s] (the solver call of prob.solve()); verify [ms] (the median of --repeat runs of
verify() + quality_warnings() on the plan, as judged() runs them) and its share of the solve; RNEA with the contact
forces at the plan's points: per point [ms], batch [ms], their ratio, and whether the two agree bit for bit.

    .venv/bin/python benchmarks/bench_verify.py
    .venv/bin/python benchmarks/bench_verify.py --tasks jump --repeat 9

The machine is shared: compare the columns of one row, as ratios.
"""
from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "examples"))
import legged_common as lc  # noqa: E402

import pyoptc  # noqa: E402
from pyoptc.ocp import verification  # noqa: E402
from pyoptc.ocp.contacts import contact_fext  # noqa: E402

#: task -> (Problem factory, method): crocoddyl's state regularization (weight 10) as in bench_legged.py
TASKS = {
    "jump": (lambda: lc.jump_problem(59, timing="crocoddyl", posture=10.0), "multiple-shooting"),
    "trot": (lambda: lc.trot_problem(56, posture=10.0), "multiple-shooting"),
    "squat": (lambda: lc.squat_problem(40, posture=10.0), "multiple-shooting"),
    "squat-hs": (lambda: lc.squat_problem(10, posture=10.0), "hermite-simpson"),
}


def median_time(f, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        started = time.perf_counter()
        f()
        times.append(time.perf_counter() - started)
    return float(np.median(times))


def residual_per_point(model, pts) -> np.ndarray:
    return np.array([pyoptc.rnea(model, pts["q"][i], pts["v"][i], pts["a"][i],
                                 fext=contact_fext(model, pts["q"][i], {k: f[i] for k, f in pts["contact_forces"].items()}))
                     for i in range(len(pts["t"]))])


def residual_batch(model, pts) -> np.ndarray:
    return pyoptc.rnea(model, pts["q"], pts["v"], pts["a"], fext=contact_fext(model, pts["q"], pts["contact_forces"]))


def run(task: str, repeat: int) -> str:
    factory, method = TASKS[task]
    prob, model = factory()[:2]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # (the plans' quality warnings: not what is measured)
        sol = prob.solve(method=method)
        verify = median_time(lambda: verification.quality_warnings(sol, check=verification.verify(sol)), repeat)
    model, pts = sol.model, sol.points()
    point, batch = median_time(lambda: residual_per_point(model, pts), repeat), median_time(
        lambda: residual_batch(model, pts), repeat)
    same = np.array_equal(residual_per_point(model, pts), residual_batch(model, pts))
    return (f"{task + ' (' + method + ', N = ' + str(sol.N) + ')':38s} {sol.solve_time:7.2f} {verify * 1e3:9.1f} "
            f"{100 * verify / sol.solve_time:6.1f}% {point * 1e3:9.2f} {batch * 1e3:8.2f} {point / batch:6.1f}x "
            f"{'yes' if same else 'NO':>5s}   ({sol.status}, verify {'passed' if sol.verify().passed else 'FAILED'})")


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", default=",".join(TASKS), help=f"comma-separated, of {', '.join(TASKS)}")
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args(argv)
    print(f"{'task':38s} {'solve':>7s} {'verify':>9s} {'share':>7s} {'per pt':>9s} {'batch':>8s} {'ratio':>7s} "
          f"{'same':>5s}")
    for task in args.tasks.split(","):
        print(run(task, args.repeat), flush=True)


if __name__ == "__main__":
    main()
