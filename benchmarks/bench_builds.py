"""Speed of builds of the core against one another, as ratios measured in one run (not a test): the
native developer build against the wheel's levels (x86_64_v3, x86_64_v2), each in its own Python.

    .venv/bin/python benchmarks/bench_builds.py --build native=.venv/bin/python \\
        --build v3=/tmp/wheel-venv/bin/python --build v2=/tmp/wheel-venv/bin/python:v2 [--rounds 8]

Each --build is NAME=PYTHON[:PYOPTC_ISA]; the first is the reference of the ratios. Every build runs
in a worker process of its interpreter (the same script, --worker), kept alive across rounds; a round
asks each worker in turn to time every case once, so the builds share the machine's moments of load,
and each figure is the best of its rounds. Cases: rnea, aba, crba, rnea_derivatives, aba_derivatives
for one state (a Python call) and per state of a batch of 200 (C++ loop, out= reused), and
pyoptc.simulate (1000 RK4 steps, 1 kHz) per step; robots from example-robot-data (installed in every
interpreter: pip install example-robot-data). Target of the wheel: every ratio <= 1.10.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROBOTS = {"ur5": ("ur5", False), "panda": ("panda", False), "solo12": ("solo12", True),
          "talos": ("talos_full", True)}
ALGOS = ("rnea", "aba", "crba", "rnea_derivatives", "aba_derivatives")
BATCH = 200


def cases(pyoptc, robots):
    """{(robot, case): (callable, states per call)} for the worker."""
    sys.path.insert(0, str(HERE.parent / "tests"))
    from robots import ROBOTS_DIR, URDFS

    rng = np.random.default_rng(0)
    out = {}
    for name, (key, floating) in robots.items():
        model = pyoptc.Model.from_urdf(str(ROBOTS_DIR / URDFS[key][0]), floating_base=floating)
        q = rng.uniform(-1, 1, (BATCH, model.nq))  # (these robots have no continuous joints)
        if model.floating_base:
            q[:, 3:7] /= np.linalg.norm(q[:, 3:7], axis=1, keepdims=True)
        v, a = rng.normal(size=(BATCH, model.nv)), rng.normal(size=(BATCH, model.nv))
        for algo in ALGOS:
            f = getattr(pyoptc, algo)
            args = (model, q, v, a) if algo != "crba" else (model, q)
            one = (model,) + tuple(x[0] for x in args[1:])
            reused = f(*args)  # (the batch's outputs, reused as out=)
            out[name, algo] = (lambda f=f, one=one: f(*one), 1)
            out[name, algo + " batch"] = (lambda f=f, args=args, o=reused: f(*args, out=o), BATCH)
        if not model.floating_base:
            q0, v0 = q[0], np.zeros(model.nv)
            out[name, "simulate step"] = (lambda m=model, q0=q0, v0=v0: pyoptc.simulate(
                m, q0, v0, dt=1e-3, steps=1000, method="rk4"), 1000)
    return out


def worker() -> None:
    """Time every case once per line read from stdin; answer one JSON line {case: seconds per state}."""
    import time

    import pyoptc

    table = cases(pyoptc, ROBOTS)
    print(json.dumps({"build": Path(pyoptc._core.__file__).parent.name}), flush=True)
    for _ in sys.stdin:
        times = {}
        for (robot, case), (f, per) in table.items():
            f()  # (warm)
            n, t0 = 0, time.perf_counter()
            while True:  # about 20 ms of calls
                f()
                n += 1
                elapsed = time.perf_counter() - t0
                if elapsed > 0.02:
                    break
            times[f"{robot}|{case}"] = elapsed / n / per
        print(json.dumps(times), flush=True)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", action="append", required=True, help="NAME=PYTHON[:PYOPTC_ISA]; the first is the reference")
    ap.add_argument("--rounds", type=int, default=8)
    args = ap.parse_args()
    workers = {}
    for spec in args.build:
        name, _, rest = spec.partition("=")
        python, _, isa = rest.partition(":")
        env = dict(os.environ)
        env.pop("PYOPTC_ISA", None)
        if isa:
            env["PYOPTC_ISA"] = isa
        proc = subprocess.Popen([python, __file__, "--worker"], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                text=True, env=env, cwd="/")
        loaded = json.loads(proc.stdout.readline())["build"]
        print(f"{name}: {python} loads the {loaded} build", flush=True)
        workers[name] = proc
    best: dict[str, dict[str, float]] = {name: {} for name in workers}
    for r in range(args.rounds):
        for name, proc in workers.items():
            proc.stdin.write("go\n")
            proc.stdin.flush()
            for case, t in json.loads(proc.stdout.readline()).items():
                best[name][case] = min(best[name].get(case, np.inf), t)
        print(f"round {r + 1}/{args.rounds}", file=sys.stderr, flush=True)
    for proc in workers.values():
        proc.stdin.close()
        proc.wait()
    names = list(workers)
    ref = names[0]
    print(f"{'robot':7s} {'case':24s} " + " ".join(f"{n + ' us':>12s}" for n in names)
          + "".join(f" {n + '/' + ref:>12s}" for n in names[1:]))
    ratios = {n: [] for n in names[1:]}
    for case in best[ref]:
        robot, what = case.split("|")
        line = f"{robot:7s} {what:24s} " + " ".join(f"{best[n][case] * 1e6:12.3f}" for n in names)
        for n in names[1:]:
            ratios[n].append(best[n][case] / best[ref][case])
            line += f" {ratios[n][-1]:12.2f}"
        print(line)
    for n in names[1:]:
        x = np.array(ratios[n])
        print(f"{n}/{ref}: geometric mean {np.exp(np.log(x).mean()):.3f}, max {x.max():.2f}")


if __name__ == "__main__":
    if "--worker" in sys.argv:
        worker()
    else:
        main()
