"""Trajectory-optimization speed: the Panda reach on pyoptc's CasADi dynamics vs adam-robotics'.

Problem (the same for every row): Panda, 7 arm joints (fingers locked at 0), start at rest at
q0 = [0, -0.785, 0, -2.356, 0, 1.571, 0.785], goal at rest at q0 + [0.8, 0.4, -0.5, 0.6, 0.3,
-0.4, 0.5], T = 1.5 s, minimum integral of tau^T tau, URDF limits.

Every row builds the SAME transcription (pyoptc.ocp, same NLP structure, same IPOPT options);
only the CasADi functions of the dynamics differ: pyoptc.symbolic (rnea / aba) or adam-robotics
(fixed base: the joint block of mass_matrix and bias_force at H = identity; inverse
tau = M a + h, forward a = solve(M, tau - h)), on the Panda URDF with its finger joints made
fixed (adam fails on prismatic joints; this is the same model as pyoptc's locked fingers).

Columns: build = NLP graphs + derivatives + solver creation [s]; it = IPOPT iterations;
solve = the solver call [s]; fun = CasADi function evaluations (sum of t_wall_nlp_*) [s];
ipopt = solve - fun (IPOPT itself: linear algebra and bookkeeping) [s]; cost.

    .venv/bin/python benchmarks/bench_ocp.py                 # main table + levers
    .venv/bin/python benchmarks/bench_ocp.py --N 50 --no-levers
    .venv/bin/python benchmarks/bench_ocp.py --no-adam       # pyoptc rows only
    .venv/bin/python benchmarks/bench_ocp.py --compile-only  # the compile-once-per-robot table only
    .venv/bin/python benchmarks/bench_ocp.py --compile-only --forms forward --enforce-between 1

The compile table (compile=True, pyoptc.ocp.compiled: each kind of block compiled once per robot)
starts from an empty cache: a first solve on the Panda (a new robot: everything compiles), a second
with another N, a third with another N, horizon and goal (nothing compiles), then the compiled and the
uncompiled solve times of the reach at the first N. Columns: compile = generating and compiling C [s]
(wall time, 0: all from the cache); cc cpu = CPU time of the compiler processes [s] (what the
compile costs on an idle machine with one core, whatever the load); build, it, solve, fun, ipopt
as above.

The machine is shared: compare rows of the same run, as ratios.
"""
from __future__ import annotations

import argparse
import re
import resource
import sys
import tempfile
import time
from pathlib import Path

import casadi as cs
import numpy as np

import pyoptc
from pyoptc.ocp import IpoptSolver, Problem, RobotDynamics

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from robots import urdf_path  # noqa: E402

PANDA = Path(urdf_path("panda"))
FINGERS = ("panda_finger_joint1", "panda_finger_joint2")
ARM = [f"panda_joint{i}" for i in range(1, 8)]
Q0 = np.array([0, -0.785, 0, -2.356, 0, 1.571, 0.785])
DQ = np.array([0.8, 0.4, -0.5, 0.6, 0.3, -0.4, 0.5])
T = 1.5


def panda_problem(N: int, horizon: float = T, goal=DQ) -> Problem:
    model = pyoptc.Model.from_urdf(str(PANDA))
    prob = Problem(model, N=N, T=horizon, locked_joints={name: 0.0 for name in FINGERS})
    return prob.start(Q0).goal(Q0 + goal).minimize_effort()


def adam_dynamics() -> RobotDynamics:
    """RobotDynamics from adam-robotics on the Panda URDF with fixed fingers (fixed base, see above)."""
    from adam.casadi import KinDynComputations

    xml = PANDA.read_text()
    for joint in FINGERS:
        xml = re.sub(rf'(<joint name="{joint}" type=")prismatic(")', r"\1fixed\2", xml)
    kd = KinDynComputations(xml, ARM, gravity=np.array([0, 0, -9.81, 0, 0, 0]))
    n, H = len(ARM), cs.SX.eye(4)
    q, v, u = cs.SX.sym("q", n), cs.SX.sym("v", n), cs.SX.sym("u", n)
    M = kd.mass_matrix_fun()(H, q)[6:, 6:]
    h = kd.bias_force_fun()(H, q, cs.SX.zeros(6), v)[6:]
    inverse = cs.Function("adam_inverse", [q, v, u], [cs.mtimes(M, u) + h])
    forward = cs.Function("adam_forward", [q, v, u], [cs.solve(M, u - h)])
    fk = kd.forward_kinematics_fun

    def frame_pose(frame):
        return cs.Function("adam_pose", [q], [fk(frame)(H, q)])

    return RobotDynamics(n, n, forward, inverse, frame_pose)


def run(N, method, form, dynamics=None, problem=None, **options) -> dict:
    """Build and solve once; the timings and results of one row."""
    ipopt = options.pop("ipopt_options", None)
    prob = problem or panda_problem(N)
    started = time.perf_counter()
    tr = prob.transcribe(method, form, casadi_dynamics=dynamics, **options)
    solver = IpoptSolver(ipopt)
    solver.nlpsol(tr)  # (created now, so that the solve below times IPOPT only)
    build = time.perf_counter() - started
    sol = tr.solve(prob.spec(), solver=solver)
    timing = sol.timing
    defect = sol.verify(substeps=2).rnea_defect
    return {"N": N, "method": method, "form": form, "build": build, "it": sol.iterations, "solve": sol.solve_time,
            "fun": timing["nlp_functions"], "ipopt": timing["ipopt"], "cost": sol.cost, "status": sol.status,
            "defect": defect, "compile": tr.compile_time,
            "split": {k: v for k, v in timing.items() if k.startswith("nlp_") and v > 0}}


def row(label, r) -> str:
    return (f"{label:34s} {r['build']:7.2f} {r['it']:4d} {r['solve']:7.3f} {r['fun']:7.3f} {r['ipopt']:7.3f} "
            f"{r['cost']:12.6f}  {r['status']}")


HEADER = f"{'':34s} {'build':>7s} {'it':>4s} {'solve':>7s} {'fun':>7s} {'ipopt':>7s} {'cost':>12s}"


def compiler_cpu() -> float:
    """CPU seconds of the finished child processes so far (the compiler runs)."""
    used = resource.getrusage(resource.RUSAGE_CHILDREN)
    return used.ru_utime + used.ru_stime


def compile_table(N: int, forms, cache: str, enforce_between: int = 0) -> None:
    """Compile once per robot (see the module docstring), Hermite-Simpson, for each form; with
    ``enforce_between`` bounds between the collocation points too (Transcription's option)."""
    between = f", enforce_between={enforce_between}" if enforce_between else ""
    print(f"\nCompile once per robot: Panda reach, Hermite-Simpson{between}, cache {cache} (empty at the start)\n")
    print(f"{'':34s} {'compile':>7s} {'cc cpu':>7s}" + HEADER[34:])
    for form in forms:
        compiled = None
        cases = [(f"{form} N={N} (new robot)", panda_problem(N)),
                 (f"{form} N={2 * N} (another N)", panda_problem(2 * N)),
                 (f"{form} N={N + 10}, T=2, other goal", panda_problem(N + 10, 2.0, -0.5 * DQ))]
        for label, prob in cases:
            cpu = compiler_cpu()
            r = run(prob.collocation.N, "hermite-simpson", form, problem=prob, compile=True, cache_dir=cache,
                    enforce_between=enforce_between)
            compiled = compiled or r
            print(f"{label:34s} {r['compile']:7.2f} {compiler_cpu() - cpu:7.2f}" + row("", r)[34:], flush=True)
        plain = run(N, "hermite-simpson", form, enforce_between=enforce_between)
        print(f"{f'{form} N={N} uncompiled':34s} {0.0:7.2f} {0.0:7.2f}" + row("", plain)[34:], flush=True)
        print(f"{'':34s} compiled / uncompiled: solve {compiled['solve'] / plain['solve']:.2f}, "
              f"function evaluations {compiled['fun'] / plain['fun']:.2f}; costs agree to "
              f"{abs(compiled['cost'] - plain['cost']) / abs(plain['cost']):.1e}", flush=True)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--N", type=int, nargs="+", default=[50, 100])
    parser.add_argument("--no-adam", action="store_true", help="skip the adam-robotics rows")
    parser.add_argument("--no-levers", action="store_true", help="skip the levers table")
    parser.add_argument("--cache", default=None, help="directory for compiled NLPs (default: a fresh temp dir)")
    parser.add_argument("--compile-only", action="store_true", help="only the compile-once-per-robot table")
    parser.add_argument("--forms", nargs="+", default=["inverse", "forward"], help="forms of the compile table")
    parser.add_argument("--enforce-between", type=int, default=0, metavar="K",
                        help="compile table: also bound the interpolation at K points per interval")
    args = parser.parse_args(argv)
    if args.compile_only:
        compile_table(args.N[0], args.forms, args.cache or tempfile.mkdtemp(prefix="pyoptc_bench_"),
                      args.enforce_between)
        return

    adam = None if args.no_adam else adam_dynamics()
    print(f"Panda reach, 7 joints, T = {T} s, minimum effort; casadi {cs.__version__}\n")
    print(HEADER)
    for N in args.N:
        for method in ("trapezoidal", "hermite-simpson"):
            for form in ("forward", "inverse"):
                ours = run(N, method, form)
                print(row(f"N={N} {method} {form} pyoptc", ours), flush=True)
                if adam is not None:
                    theirs = run(N, method, form, dynamics=adam)
                    print(row(f"N={N} {method} {form} adam", theirs), flush=True)
                    agree = abs(ours["cost"] - theirs["cost"]) / abs(theirs["cost"])
                    print(f"{'':34s} solve ratio pyoptc/adam {ours['solve'] / theirs['solve']:.2f}, "
                          f"build ratio {ours['build'] / theirs['build']:.2f}, costs agree to {agree:.1e}; "
                          f"C++ RNEA defect {ours['defect']:.1e}", flush=True)
                print(f"{'':34s} evaluations: " + ", ".join(f"{k} {v * 1e3:.0f} ms" for k, v in ours["split"].items()))

    if args.no_levers:
        return
    N = args.N[0]
    print(f"\nLevers, N = {N} Hermite-Simpson (default: inverse form, Function.map, exact Hessian, MX, no compile)\n")
    print(HEADER)
    cache = args.cache or tempfile.mkdtemp(prefix="pyoptc_bench_")
    levers = [
        ("default (inverse)", dict(form="inverse")),
        ("forward form", dict(form="forward")),
        ("no Function.map (one call each)", dict(form="inverse", use_map=False)),
        ("expand=True (SX)", dict(form="inverse", expand=True)),
        ("limited-memory Hessian", dict(form="inverse", hessian="limited-memory",
                                        ipopt_options={"max_iter": 300})),
        ("compile=True (first: compiles)", dict(form="inverse", compile=True, cache_dir=cache)),
        ("compile=True (cached)", dict(form="inverse", compile=True, cache_dir=cache)),
        ("forward + compile (first)", dict(form="forward", compile=True, cache_dir=cache)),
        ("forward + compile (cached)", dict(form="forward", compile=True, cache_dir=cache)),
    ]
    for label, options in levers:
        form = options.pop("form")
        r = run(N, "hermite-simpson", form, **options)
        extra = f"  (compiled in {r['compile']:.1f} s)" if r["compile"] else ""
        print(row(label, r) + extra, flush=True)
    compile_table(N, args.forms, tempfile.mkdtemp(prefix="pyoptc_bench_"))


if __name__ == "__main__":
    main()
