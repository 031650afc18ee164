"""Size and speed of the CasADi dynamics graphs: pyoptc.symbolic vs adam-robotics and urdf2casadi.

    .venv/bin/python benchmarks/bench_symbolic.py [--repeat N]

For the UR5 and the Panda (example-robot-data; the Panda without its prismatic fingers, which
adam cannot load and urdf2casadi's serial chain leaves out) it prints, for the fixed-base
inverse dynamics (rnea) and forward dynamics (aba):

- ``n_instructions()`` of the SX functions and the ratio pyoptc / min(adam, urdf2casadi);
- numeric evaluation time per state (one casadi map over N states, no JIT), microseconds;
- the largest deviation of each library from the C++ pyoptc result (same state, rel. to max(1, |tau|)).

How the others are called (see shared/bench/README.md): adam KinDynComputations with gravity
-9.81; fixed base by H = identity and zero base velocity, rnea = M[6:, 6:] a + h[6:] from
mass_matrix and bias_force, aba = solve(M[6:, 6:], tau - h[6:]) (adam's own aba is floating-base,
a different problem, shown for information). urdf2casadi: URDFparser(func_opts={"jit": False}),
the chain from the root link to the last link, get_inverse_dynamics_rnea / get_forward_dynamics_aba.
pyoptc: pyoptc.symbolic.functions(model).rnea / .aba as built (casadi option cse=True), and the
same graphs built without cse.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import casadi as cs
import numpy as np

import pyoptc
import pyoptc.symbolic as ps

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from robots import urdf_path  # noqa: E402

GRAVITY = [0.0, 0.0, -9.81]


def panda_without_fingers(path: Path) -> str:
    """Path of a copy of the Panda URDF without the finger links and joints."""
    tree = ET.parse(path)
    root = tree.getroot()
    for element in list(root):
        if "finger" in element.get("name", ""):
            root.remove(element)
    out = os.path.join(tempfile.mkdtemp(prefix="pyoptc_bench_"), "panda_no_fingers.urdf")
    tree.write(out)
    return out


def movable_joints(path: str) -> list[str]:
    return [j.get("name") for j in ET.parse(path).getroot().findall("joint") if j.get("type") != "fixed"]


# --------------------------------------------------------------------------- the three libraries


def pyoptc_functions(model, cse=True):
    fns = ps.Functions(model, {"cse": cse})
    return fns.rnea, fns.aba


def adam_functions(path: str):
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        from adam.casadi import KinDynComputations

        kd = KinDynComputations(path, movable_joints(path), gravity=np.array(GRAVITY + [0.0, 0.0, 0.0]))
    n = kd.NDoF
    H = np.eye(4)
    q, v, a, tau = (cs.SX.sym(s, n) for s in ("q", "v", "a", "tau"))
    M = kd.mass_matrix(H, q)[6:, 6:]
    h = kd.bias_force(H, q, np.zeros(6), v)[6:]
    rnea = cs.Function("adam_rnea", [q, v, a], [cs.mtimes(M, a) + h])
    aba = cs.Function("adam_aba", [q, v, tau], [cs.solve(M, tau - h)])
    aba_floating = cs.Function("adam_aba_floating", [q, v, tau], [kd.aba(H, q, np.zeros(6), v, tau)[6:]])
    return rnea, aba, aba_floating


def urdf2casadi_functions(path: str, root: str, tip: str):
    from urdf2casadi import urdfparser

    parser = urdfparser.URDFparser(func_opts={"jit": False})
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        parser.from_file(path)
        return (parser.get_inverse_dynamics_rnea(root, tip, gravity=GRAVITY),
                parser.get_forward_dynamics_aba(root, tip, gravity=GRAVITY))


# --------------------------------------------------------------------------- measurements


def eval_time_us(f: cs.Function, states, repeat: int) -> float:
    """Best-of-`repeat` time per state of one serial map over all states [us]."""
    N = states[0].shape[1]
    fm = f.map(N, "serial")
    best = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        fm(*states)
        best = min(best, time.perf_counter() - t)
    return best / N * 1e6


def deviation(f: cs.Function, states, reference) -> float:
    got = np.array(f.map(states[0].shape[1], "serial")(*states)).T
    return float(np.max(np.abs(got - reference)) / max(1.0, np.max(np.abs(reference))))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--states", type=int, default=2000, help="states per timing map (default 2000)")
    parser.add_argument("--repeat", type=int, default=7, help="timing rounds, best kept (default 7)")
    args = parser.parse_args()
    cases = [
        ("UR5", urdf_path("ur5")),
        ("Panda (no fingers)", panda_without_fingers(Path(urdf_path("panda")))),
    ]
    rng = np.random.default_rng(0)
    rows = []
    for name, path in cases:
        model = pyoptc.Model.from_urdf(path, gravity=GRAVITY)
        n = model.nv
        q, v, x = (rng.uniform(-np.pi, np.pi, (args.states, n)), rng.normal(size=(args.states, n)),
                   rng.normal(size=(args.states, n)))
        states = [q.T, v.T, x.T]
        reference = {"rnea": pyoptc.rnea(model, q, v, x), "aba": pyoptc.aba(model, q, v, x)}
        mine = dict(zip(("rnea", "aba"), pyoptc_functions(model)))
        mine_nocse = dict(zip(("rnea", "aba"), pyoptc_functions(model, cse=False)))
        adam_rnea, adam_aba, adam_aba_floating = adam_functions(path)
        adam = {"rnea": adam_rnea, "aba": adam_aba}
        u2c = dict(zip(("rnea", "aba"), urdf2casadi_functions(path, model.frame_names[0], model.frame_names[-1])))
        for alg in ("rnea", "aba"):
            libs = {"pyoptc": mine[alg], "pyoptc (no cse)": mine_nocse[alg], "adam": adam[alg], "urdf2casadi": u2c[alg]}
            counts = {k: f.n_instructions() for k, f in libs.items()}
            times = {k: eval_time_us(f, states, args.repeat) for k, f in libs.items()}
            errors = {k: deviation(f, states, reference[alg]) for k, f in libs.items()}
            rows.append((name, alg, counts, times, errors))
        rows.append((name, "aba (adam floating)", {"adam": adam_aba_floating.n_instructions()}, {}, {}))

    libs = ["pyoptc", "pyoptc (no cse)", "adam", "urdf2casadi"]
    print("\nn_instructions() of the SX functions (smaller is better); ratio = pyoptc / min(adam, urdf2casadi)\n")
    head = f"{'robot':<20} {'algorithm':<9}" + "".join(f"{k:>17}" for k in libs) + f"{'ratio':>8}{'ratio (no cse)':>16}"
    print(head)
    print("-" * len(head))
    for name, alg, counts, _, _ in rows:
        if alg.startswith("aba (adam"):
            continue
        best_other = min(counts["adam"], counts["urdf2casadi"])
        print(f"{name:<20} {alg:<9}" + "".join(f"{counts[k]:>17d}" for k in libs)
              + f"{counts['pyoptc'] / best_other:>8.3f}{counts['pyoptc (no cse)'] / best_other:>16.3f}")
    for name, alg, counts, _, _ in rows:
        if alg.startswith("aba (adam"):
            print(f"(adam's own floating-base aba, not comparable, on {name}: {counts['adam']} instructions)")

    print(f"\nnumeric evaluation, microseconds per state (casadi map over {args.states} states, serial, no JIT)\n")
    head = f"{'robot':<20} {'algorithm':<9}" + "".join(f"{k:>17}" for k in libs)
    print(head)
    print("-" * len(head))
    for name, alg, _, times, _ in rows:
        if times:
            print(f"{name:<20} {alg:<9}" + "".join(f"{times[k]:>17.2f}" for k in libs))

    print("\nlargest deviation from the C++ pyoptc result, max |x - x_c++| / max(1, max |x_c++|)\n")
    print(head)
    print("-" * len(head))
    for name, alg, _, _, errors in rows:
        if errors:
            print(f"{name:<20} {alg:<9}" + "".join(f"{errors[k]:>17.1e}" for k in libs))


if __name__ == "__main__":
    main()
