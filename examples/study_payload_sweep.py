"""A study at scale: 100 minimum-effort reaches of the Panda, payload mass x hand goal.

The study is examples/study_payload_sweep.yaml (a base problem and a sweep: 10 payload masses,
0 to 4.5 kg held 10 cm past the hand, x 10 hand positions; N = 20, fingers locked). Every problem
is solved by pyoptc.studies.solve_many on a process pool (or a Dask cluster) into --out; a re-run
resumes where it stopped. Then the sweep is plotted: the peak shoulder torque |tau| of
panda_joint2 and the cost against the payload mass, one line per goal, failed solves marked.

    .venv/bin/python examples/study_payload_sweep.py [--out payload_sweep] [--workers 2]
    .venv/bin/python examples/study_payload_sweep.py --scheduler tcp://HOST:8786
    (the same solves from the command line: pyoptc study examples/study_payload_sweep.yaml --out payload_sweep)
"""
from __future__ import annotations

import argparse
import csv
import time
from pathlib import Path

import numpy as np

from pyoptc.studies import solve_many
from pyoptc.ocp import Solution
from pyoptc.studies import Study

STUDY = Path(__file__).resolve().with_suffix(".yaml")
SHOULDER = "panda_joint2"


def plot(out: Path, ids, params, path: Path) -> None:
    """Peak |tau| of the shoulder and the cost against payload mass, one line per goal position."""
    from matplotlib.figure import Figure

    with open(out / "results.csv", newline="") as f:
        rows = {row["id"]: row for row in csv.DictReader(f)}
    goals = list(dict.fromkeys(tuple(p["goal.position"]) for p in params))
    fig = Figure(figsize=(11, 4.5), constrained_layout=True)
    ax_tau, ax_cost = fig.subplots(1, 2)
    for g, goal in enumerate(goals):
        mass, peak, cost, failed = [], [], [], []
        for i, p in zip(ids, params):
            if tuple(p["goal.position"]) != goal:
                continue
            sol = Solution.from_json(out / "solutions" / f"{i}.json") if (out / "solutions" / f"{i}.json").exists() else None
            m = p["robot.payload.mass"]
            if sol is None or rows[i]["success"] != "True":
                failed.append(m)
                continue
            mass.append(m)
            peak.append(np.abs(sol.tau[:, sol.joint_names.index(SHOULDER)]).max())
            cost.append(sol.cost)
        label = f"goal {goal}"
        line, = ax_tau.plot(mass, peak, "o-", ms=3, lw=1, label=label)
        ax_cost.plot(mass, cost, "o-", ms=3, lw=1, color=line.get_color())
        for m in failed:
            ax_tau.axvline(m, color=line.get_color(), ls=":", lw=0.8)
    ax_tau.set_xlabel("payload mass [kg]")
    ax_tau.set_ylabel(f"peak |tau| of {SHOULDER} [N m]")
    ax_tau.set_title("shoulder torque across the sweep (dotted: a failed solve)", fontsize=9)
    ax_cost.set_xlabel("payload mass [kg]")
    ax_cost.set_ylabel("cost: integral of tau^T tau dt [N^2 m^2 s]")
    ax_cost.set_yscale("log")
    ax_tau.legend(fontsize=6, ncol=2)
    for ax in (ax_tau, ax_cost):
        ax.grid(alpha=0.3)
    fig.savefig(path, dpi=120)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default="payload_sweep", help="output folder (resumed if it exists)")
    parser.add_argument("--workers", type=int, help="worker processes (default: one per core)")
    parser.add_argument("--scheduler", help="Dask scheduler address, e.g. tcp://10.0.0.5:8786")
    args = parser.parse_args(argv)

    study = Study.load(STUDY)
    ids, problems, params = study.problems()
    print(f"{len(problems)} problems from {STUDY.name}: {problems[0].describe().splitlines()[0]}")
    executor = client = None
    if args.scheduler:
        from dask.distributed import Client

        client = Client(args.scheduler)
        executor = client.get_executor()
    started = time.perf_counter()
    results = list(solve_many(problems, ids, executor=executor, out=args.out, params=params,
                              workers=args.workers))
    elapsed = time.perf_counter() - started
    if client is not None:
        client.close()
    failed = [r for r in results if not r.success]
    print(f"{len(results) - len(failed)} of the {len(results)} attempted succeeded in {elapsed:.1f} s "
          f"({len(results) / max(elapsed, 1e-9):.2f} problems/s), {len(failed)} failed, "
          f"{len(problems) - len(results)} done before")
    for r in failed:
        print(f"  {r.id} {params[int(r.id)]}: {r.status}")
    figure = Path(args.out) / "payload_sweep.png"
    plot(Path(args.out), ids, params, figure)
    print(f"table: {Path(args.out) / 'results.csv'}; plot: {figure}")


if __name__ == "__main__":
    main()
