"""Legged trajectory optimization, pyoptc vs crocoddyl in one run: the Solo12 jump, the Talos squat, the Solo12 trot.

Tasks (examples/legged_common.py, shared with the examples and the tests; crocoddyl's side in
benchmarks/croc_legged.py, run as a subprocess in its own virtual environment ``.venv-croc``: its wheel
needs pin 4.0.0 and example-robot-data 5, pyoptc's environment has newer ones):
- jump: crocoddyl's createJumpingProblem setting (its quadrupedal_gaits example) on Solo12: 0.1 s on
  four feet, 0.4 s of flight, landing 0.3 m ahead, 0.01 s knots; pyoptc: the same timing, N = 59, exact
  point contacts (mu = 0.7), the base at rest at the goal.
- squat: Talos, upper body locked at half_sitting, both soles (6D contacts), the base 0.15 m lower at
  rest after 1.5 s, N = 40 (crocoddyl has no squat example: croc_legged.py writes one with its action
  models).
- trot (--tasks trot): createTrottingProblem's timing, four contact switches, N = 56.
crocoddyl: FDDP from its usual warm start (xs = x0, us = quasiStatic), the median of --repeat solves
on fresh solvers. pyoptc: ``prob.solve(...)`` on a fresh Problem for each variant (--variants, e.g.
``ipopt``, ``ipopt-gn`` (hessian="gauss-newton"), ``fatrop``, ``shooting`` (method="multiple-shooting": the
exact-contact Euler step, crocoddyl's transcription, pyoptc's method for these tasks, solved by its default from
the first guess, the interior point: one Riccati factorization an iteration), ``shooting-sqp`` (the same
transcription solved by its SQP, solver="sqp"); the default is both shooting rows). "first" is the wall time of
that first solve (transcription, derivatives, solver creation and solve), "second" the median solve of --seconds
more fresh Problems of the same task (the transcription and solver rebuilt, CasADi's caches warm), as
crocoddyl's is the median of --repeat solves: the issue's target is second / crocoddyl's solve, printed as
"second" in the ratios.

Columns: build [s] (crocoddyl: the shooting problem and solver; pyoptc: first - solve); solve [s]; it =
iterations; ok = converged; then the plan's quality at the knots, checked for both with Pinocchio
(legged_common.motion_quality(oracle="pinocchio")): dyn = max |rnea(q, v, a, f_ext) - [0; tau]| [N, N m]
(crocoddyl: its forward-dynamics acceleration; impulse nodes skipped), slip = a foot's horizontal drift
during a stance [m], cone = max(|f_t| - mu f_z, 0) [N], dx / dz = base displacement reached [m]. pyoptc
rows also print sol.verify()'s verdict. The objectives share crocoddyl's state regularization (its
weights and its weight 10 by default, ``--posture``: legged_common.regularize_state) and differ in the rest
(crocoddyl's penalties on the cone, the feet and the CoM vs pyoptc's effort, force and acceleration
integrals and hard contact rows): compare motions, not costs.

    .venv/bin/python benchmarks/bench_legged.py                          # jump + squat, multiple shooting (seconds)
    .venv/bin/python benchmarks/bench_legged.py --tasks jump --variants ipopt,fatrop,ipopt-gn --seconds 1  # minutes
    .venv/bin/python benchmarks/bench_legged.py --tasks jump,squat,trot --no-second

The machine is shared: compare rows of the same run, as ratios.
"""
from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "examples"))
import legged_common as lc  # noqa: E402

CROC_PYTHON = HERE.parent / ".venv-croc" / "bin" / "python"

#: task -> (pyoptc problem factory (N, posture), N); posture: crocoddyl's state-regularization weight
#: (legged_common.regularize_state; 0: none)
TASKS = {
    "jump": (lambda N, posture=0.0: lc.jump_problem(N, timing="crocoddyl", posture=posture), 59),
    "squat": (lambda N, posture=0.0: lc.squat_problem(N, posture=posture), 40),
    "trot": (lambda N, posture=0.0: lc.trot_problem(N, posture=posture), 56),
}

#: crocoddyl's state-regularization weight in its examples and in croc_legged.py's squat
CROCODDYL_POSTURE = 10.0

#: variant -> keyword arguments of Problem.solve
VARIANTS = {
    "ipopt": {},
    "ipopt-gn": {"hessian": "gauss-newton"},
    "fatrop": {"solver": "fatrop"},
    "ipopt-compiled": {"compile": True},
    "shooting": {"method": "multiple-shooting"},  # pyoptc.ocp.shooting: exact-contact Euler, its interior point
    "shooting-sqp": {"method": "multiple-shooting", "solver": "sqp"},  # the same transcription, its SQP
}


def run_pyoptc(task: str, variant: str, seconds: int, cache: str, posture: float = CROCODDYL_POSTURE) -> dict:
    factory, N = TASKS[task]
    options = dict(VARIANTS[variant])
    if options.get("compile"):
        options["cache_dir"] = cache
    times, splits = [], []
    for _ in range(1 + seconds):
        prob, model, q0, legged = factory(N, posture)  # a fresh Problem each time
        started = time.perf_counter()
        sol = prob.solve(**options)
        times.append((time.perf_counter() - started, sol.solve_time))
        splits.append(sol.timing)
    traj = lc.full_trajectory(model, prob, sol)
    quality = lc.motion_quality(model, legged, **traj, oracle="pinocchio")
    verdict = sol.verify()
    (first, solve), timing = times[0], splits[0]
    out = dict(label=f"pyoptc {variant}", build=first - solve, solve=solve, it=sol.iterations, ok=sol.success,
               dx=float(quality["final_base"][0] - q0[0]), dz=float(quality["final_base"][2] - q0[2]),
               note=f"{sol.status}; verify: {verdict.verdict()[:80]}, rnea {verdict.rnea_defect:.1e}; solve split: "
                    f"functions {timing['functions']:.2f} s, derivatives {timing['derivatives']:.2f} s, solver "
                    f"{timing['solver']:.2f} s",
               **quality)
    if seconds:
        later = [solve for _, solve in times[1:]]
        out["second"] = float(np.median(later))
        out["note"] += (f"; {seconds} more fresh Problems: solve median {out['second']:.2f} s "
                        f"{np.round(later, 3).tolist()}")
    return out


def run_crocoddyl(task: str, repeat: int) -> dict | None:
    """crocoddyl's plan of the task in its own environment, checked here with Pinocchio; None if unavailable."""
    if not CROC_PYTHON.exists():
        print(f"(no crocoddyl row: {CROC_PYTHON} missing; see the docstring)")
        return None
    factory, N = TASKS[task]
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "croc.npz"
        done = subprocess.run([str(CROC_PYTHON), str(HERE / "croc_legged.py"), task, str(out), "--repeat", str(repeat),
                               "--N", str(N), "--robots", str(lc.robots_dir())], capture_output=True, text=True)
        if done.returncode != 0:
            print(f"(no crocoddyl row: it failed: {done.stderr.strip()[-500:]})")
            return None
        d = dict(np.load(out))
    _, model, q0, legged = factory(N)
    # crocoddyl's joints (its reduced model's for Talos) into pyoptc's full model: locked joints at q0, at rest
    names, theirs = list(model.joint_names), list(d["joints"])
    cols = [names.index(j) for j in theirs]
    K = len(d["t"])
    q = np.tile(q0, (K, 1))
    v, a = np.zeros((K, model.nv)), np.zeros((K, model.nv))
    tau = np.full((K, model.nv - 6), np.nan)
    q[:, :7], v[:, :6], a[:, :6] = d["q"][:, :7], d["v"][:, :6], d["a"][:, :6]
    q[:, [7 + c for c in cols]], v[:, [6 + c for c in cols]] = d["q"][:, 7:], d["v"][:, 6:]
    a[:, [6 + c for c in cols]], tau[:, cols] = d["a"][:, 6:], d["tau"]
    a[~np.isfinite(d["a"]).all(axis=1)] = np.nan  # (impulse and terminal nodes: no acceleration)
    forces = {foot: d["forces"][:, i] for i, foot in enumerate(d["feet"])}
    t = d["t"]
    quality = lc.motion_quality(model, legged, t, q, v, a, tau, forces, oracle="pinocchio")
    solves, iterations = d["solve_times"], d["iterations"]
    return dict(label=f"crocoddyl {d['version']} FDDP", build=float(np.median(d["build_times"])),
                solve=float(np.median(solves)), it=int(np.median(iterations)), ok=bool(d["converged"]),
                dx=float(quality["final_base"][0] - q[0, 0]), dz=float(quality["final_base"][2] - q[0, 2]),
                note=f"gaps {float(d['ffeas']):.1e}; solves {np.round(solves, 3).tolist()} s; start differs from "
                     f"pyoptc's q0 by {float(np.abs(q[0] - q0).max()):.1e}", **quality)


HEADER = (f"{'':24s} {'build':>7s} {'solve':>7s} {'it':>4s} {'ok':>3s} | {'dyn':>8s} {'slip':>8s} {'cone':>8s} "
          f"{'dx':>7s} {'dz':>7s}")


def print_row(r: dict, croc: dict | None) -> None:
    ratio = "" if croc is None or r is croc else \
        f"  (x croc: build {r['build'] / croc['build']:.1f}, solve {r['solve'] / croc['solve']:.1f}, " + \
        (f"second {r['second'] / croc['solve']:.1f}, " if "second" in r else "") + \
        f"it {r['it'] / max(croc['it'], 1):.1f})"
    print(f"{r['label']:24s} {r['build']:7.2f} {r['solve']:7.2f} {r['it']:4d} {'yes' if r['ok'] else 'NO':>3s} | "
          f"{r['dynamics']:8.1e} {r['slip']:8.1e} {r['cone']:8.1e} {r['dx']:7.3f} {r['dz']:7.3f}{ratio}", flush=True)
    print(f"{'':24s}   {r['note']}", flush=True)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--tasks", default="jump,squat", help=f"comma-separated, of {', '.join(TASKS)}")
    parser.add_argument("--variants", default="shooting,shooting-sqp",
                        help=f"pyoptc rows, comma-separated, of {', '.join(VARIANTS)}")
    parser.add_argument("--seconds", type=int, default=3,
                        help="more fresh Problems solved after the first (their median is the 'second' solve)")
    parser.add_argument("--no-second", action="store_true", help="no more fresh Problems (--seconds 0)")
    parser.add_argument("--no-croc", action="store_true", help="skip the crocoddyl rows")
    parser.add_argument("--repeat", type=int, default=5, help="crocoddyl solves per task (the median is shown)")
    parser.add_argument("--posture", type=float, default=CROCODDYL_POSTURE,
                        help="weight of crocoddyl's state regularization in pyoptc's problems (crocoddyl's own: "
                             f"{CROCODDYL_POSTURE:g}; 0: none, the rows of docs/speed before 2026-12-24)")
    args = parser.parse_args(argv)
    tasks, variants = args.tasks.split(","), args.variants.split(",")
    for name, known in ((tasks, TASKS), (variants, VARIANTS)):
        unknown = [x for x in name if x not in known]
        if unknown:
            parser.error(f"unknown {unknown}: choose from {', '.join(known)}")
    if args.seconds < 0:
        parser.error(f"--seconds must be >= 0, got {args.seconds}")

    import casadi

    print(f"casadi {casadi.__version__}; plans checked with Pinocchio at the knots")
    cache = tempfile.mkdtemp(prefix="pyoptc_legged_")
    for task in tasks:
        print(f"\n{task}, N = {TASKS[task][1]}\n{HEADER}", flush=True)
        croc = None if args.no_croc else run_crocoddyl(task, args.repeat)
        if croc is not None:
            print_row(croc, croc)
        for variant in variants:
            print_row(run_pyoptc(task, variant, 0 if args.no_second else args.seconds, cache, args.posture), croc)


if __name__ == "__main__":
    main()
