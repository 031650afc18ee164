"""Legged trajectory optimization: the Solo12 jump and the Talos squat, pyoptc vs crocoddyl.

Problems (examples/legged_common.py, shared with the examples and the tests):
- Solo12 jump: four point feet, mu = 0.7, stance [0, 0.4] s, flight, stance [0.6, 1.0] s; the base
  lands 0.3 m ahead at rest; cost 1e-2 integral |tau|^2 dt + 1e-4 integral sum |f|^2 dt + 1e-3
  integral |a|^2 dt; N = 50.
- Talos squat: both soles (surface contacts), upper body locked at half_sitting, base 0.15 m lower
  at rest after 1.5 s; N = 40 (pyoptc only).

pyoptc rows: inverse and forward forms, uncompiled and compiled (Hermite-Simpson, IPOPT).
crocoddyl row: the same jump with crocoddyl's box-FDDP on its contact forward-dynamics action
models (benchmarks/croc_solo12_jump.py, run in its own virtual environment .venv-croc: its wheel
needs example-robot-data 5 and pin 4.0.0 — with pin 4.1.0 its Python bindings corrupt memory).

Columns: build = NLP graphs + derivatives + solver creation (pyoptc; with compile, the C compile
too) or building the shooting problem and solver (crocoddyl) [s]; solve [s]; it = iterations;
cost = the solver's own objective (the two formulations differ: compare `effort`). Motion
quality, measured the same way for both at the knots with pyoptc's C++ core
(legged_common.motion_quality): dyn = max |rnea(q, v, a, f_ext) - [0; tau]| [N, N m]
(a: crocoddyl's forward-dynamics acceleration, pyoptc's knot accelerations), slip = horizontal
drift of a foot during a stance [m], pen = depth of a foot below the ground at any knot [m],
lift = |z| of a foot in stance [m], cone = max(|f_t| - mu f_z, 0) [N], effort = integral |tau|^2
dt [N^2 m^2 s], dx = base x displacement reached [m].

    .venv/bin/python benchmarks/bench_legged.py                # everything (minutes)
    .venv/bin/python benchmarks/bench_legged.py --no-compiled --no-talos
    .venv/bin/python benchmarks/bench_legged.py --N 20 --N-talos 16   # quick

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

from pyoptc.ocp import IpoptSolver

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "examples"))
import legged_common as lc  # noqa: E402

CROC_PYTHON = HERE.parent / ".venv-croc" / "bin" / "python"


def run_pyoptc(which: str, N: int, form: str, compile: bool, cache: str) -> dict:
    build_problem = lc.jump_problem if which == "jump" else lc.squat_problem
    prob, model, q0, legged = build_problem(N)
    options = dict(compile=True, cache_dir=cache) if compile else {}
    started = time.perf_counter()
    tr = prob.transcribe(form=form, **options)
    solver = IpoptSolver()
    solver.nlpsol(tr)  # (created now, so that the solve below times IPOPT only)
    build = time.perf_counter() - started
    sol = tr.solve(prob.spec(), solver=solver)
    traj = lc.full_trajectory(model, prob, sol)
    quality = lc.motion_quality(model, legged, **traj)
    ver = sol.verify()
    return dict(label=f"pyoptc {form}{' compiled' if compile else ''}", build=build, solve=sol.solve_time,
                it=sol.iterations, cost=sol.cost, ok=sol.success, status=sol.status,
                dx=float(quality["final_base"][0] - q0[0]), dz=float(quality["final_base"][2] - q0[2]),
                verify=ver, **quality)


def run_crocoddyl(N: int) -> dict | None:
    """The crocoddyl jump in its own environment; its solution checked here. None if unavailable."""
    if not CROC_PYTHON.exists():
        print(f"(no crocoddyl row: {CROC_PYTHON} missing; see the docstring)")
        return None
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "croc.npz"
        done = subprocess.run([str(CROC_PYTHON), str(HERE / "croc_solo12_jump.py"), str(out), "--N", str(N),
                               "--robots", str(lc.robots_dir())],
                              capture_output=True, text=True)
        if done.returncode != 0:
            print(f"(no crocoddyl row: it failed: {done.stderr.strip()[-500:]})")
            return None
        d = dict(np.load(out))
    legged = lc.solo12_jump()
    model, q0 = lc.load(legged)
    # joints in pyoptc's order (Pinocchio's may differ): permute q, v, a, tau columns
    theirs = list(d["joints"])
    perm = [theirs.index(j) for j in model.joint_names]
    q = np.concatenate([d["q"][:, :7], d["q"][:, 7:][:, perm]], axis=1)
    v = np.concatenate([d["v"][:, :6], d["v"][:, 6:][:, perm]], axis=1)
    a = np.concatenate([d["a"][:, :6], d["a"][:, 6:][:, perm]], axis=1)
    tau = d["tau"][:, perm]
    forces = {foot: d["forces"][:, i] for i, foot in enumerate(d["feet"])}
    # The impulse node (touch-down) is instantaneous: the pre-impact node (t_land, flight velocity)
    # and the post-impact one (same t and q, v after the impulse) are both knots; the dynamics check
    # skips the impulse node (no acceleration). Effort with crocoddyl's piecewise-constant controls:
    # sum |u_k|^2 (t_k+1 - t_k) over the running nodes (the impulse node lasts 0 s).
    t = d["t"]
    quality = lc.motion_quality(model, legged, t, q, v, a, tau, forces)
    quality["effort"] = float(np.sum(np.nansum(tau[:-1] ** 2, axis=1) * np.diff(t)))
    return dict(label=f"crocoddyl {d['version']} box-FDDP", build=float(d["build_time"]),
                solve=float(d["solve_time"]), it=int(d["iterations"]), cost=float(d["cost"]),
                ok=bool(d["converged"]), status=f"gaps {float(d['ffeas']):.1e}",
                dx=float(quality["final_base"][0] - q[0, 0]), dz=float(quality["final_base"][2] - q[0, 2]),
                start_gap=float(np.abs(q[0] - q0).max()), **quality)


HEADER = (f"{'':30s} {'build':>7s} {'solve':>7s} {'it':>4s} {'cost':>10s} {'ok':>3s} | {'dyn':>8s} {'slip':>8s} "
          f"{'pen':>8s} {'lift':>8s} {'cone':>8s} {'effort':>9s} {'dx':>7s} {'dz':>7s}")


def row(r: dict) -> str:
    return (f"{r['label']:30s} {r['build']:7.2f} {r['solve']:7.2f} {r['it']:4d} {r['cost']:10.4g} "
            f"{'yes' if r['ok'] else 'NO':>3s} | {r['dynamics']:8.1e} {r['slip']:8.1e} {r['penetration']:8.1e} "
            f"{r['lift']:8.1e} {r['cone']:8.1e} {r['effort']:9.4g} {r['dx']:7.3f} {r['dz']:7.3f}")


def print_row(r: dict) -> None:
    print(row(r), flush=True)
    if "verify" in r:
        v = r["verify"]
        print(f"{'':30s}   sol.verify(): rnea {v.rnea_defect:.1e}, base {getattr(v, 'base_residual', float('nan')):.1e}, "
              f"|quat|-1 {getattr(v, 'quaternion_norm_error', float('nan')):.1e}; {r['status']}", flush=True)
    else:
        print(f"{'':30s}   {r['status']}; start differs from pyoptc's q0 by {r['start_gap']:.1e}", flush=True)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--N", type=int, default=50, help="intervals of the Solo12 jump")
    parser.add_argument("--N-talos", type=int, default=40, help="intervals of the Talos squat")
    parser.add_argument("--no-compiled", action="store_true", help="skip the compile=True rows")
    parser.add_argument("--no-croc", action="store_true", help="skip the crocoddyl row")
    parser.add_argument("--no-talos", action="store_true", help="skip the Talos squat")
    parser.add_argument("--no-jump", action="store_true", help="skip the Solo12 jump")
    args = parser.parse_args(argv)

    import casadi

    print(f"casadi {casadi.__version__}; pyoptc: Hermite-Simpson + IPOPT; every row's knots checked with pyoptc's C++ core")
    cache = tempfile.mkdtemp(prefix="pyoptc_legged_")
    variants = [("inverse", False), ("forward", False)] + ([] if args.no_compiled else
                                                          [("inverse", True), ("forward", True)])
    if not args.no_jump:
        print(f"\nSolo12 jump {lc.JUMP_LENGTH} m, N = {args.N}, mu = {lc.MU}\n{HEADER}", flush=True)
        if not args.no_croc:
            croc = run_crocoddyl(args.N)
            if croc is not None:
                print_row(croc)
        for form, compiled in variants:
            print_row(run_pyoptc("jump", args.N, form, compiled, cache))
    if not args.no_talos:
        print(f"\nTalos squat {lc.SQUAT_DEPTH} m, N = {args.N_talos}, upper body locked\n{HEADER}", flush=True)
        for form, compiled in variants:
            print_row(run_pyoptc("squat", args.N_talos, form, compiled, cache))

if __name__ == "__main__":
    main()
