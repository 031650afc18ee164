"""pyoptc.solve_ocp_qp on the SQP subproblems of the legged benchmarks, replayed: a QP solver change measured on
fixed QPs, apart from the SQP's path.

The multiple-shooting SQP's path moves with round-off (a warm start or a polish that succeeds or fails on the last
bits changes the next QP), so two builds of the QP solver compared through whole SQP solves differ by 10-20 % in
their factorizations for reasons unrelated to the change. Here the QPs are fixed: each task's SQP (bench_legged.py's
TASKS: the Solo12 jump, the Talos squat, the Solo12 trot, at crocoddyl's posture weight 10 and at 1 and 100) is
solved once and its subproblems are recorded (with the active-set guesses the SQP passed); then they are solved
again, as the SQP solved them. Per task: QPs, Riccati factorizations, warm starts, QPs not converged, the best of
--repeat replays, and the worst objective error against a cold solve at tolerance 1e-12 (relative to 1 + |J|).

    .venv/bin/python benchmarks/bench_sqp_qps.py --save /tmp/qps.npz      # record and replay
    .venv/bin/python benchmarks/bench_sqp_qps.py --load /tmp/qps.npz      # the same QPs, on another build

The .npz holds arrays only (read with allow_pickle=False; ~360 MB for the 203 QPs of the default tasks). Times are
of one machine and one run: compare builds in alternating runs.
"""
from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path
from unittest import mock

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import pyoptc  # noqa: E402
import pyoptc.ocp.shooting.sqp as sqp  # noqa: E402
from bench_legged import TASKS  # noqa: E402  (task -> (problem factory (N, posture), N): the same problems)

LISTS = ("A", "B", "b", "Q", "S", "R", "q", "r", "C", "D", "lg", "ug")


def record(tasks, postures) -> dict[str, list[dict]]:
    """{task posture: [the keyword arguments of each solve_ocp_qp call of its SQP]}."""
    recorded = {}
    for task in tasks:
        for posture in postures:
            calls = []

            def capture(**kw):
                calls.append({k: [np.array(a) for a in v] if isinstance(v, list) else np.array(v) if isinstance(
                    v, np.ndarray) else v for k, v in kw.items()})  # (copies: a snapshot of each call's data)
                return pyoptc.solve_ocp_qp(**kw)

            with mock.patch.object(sqp, "solve_ocp_qp", capture), warnings.catch_warnings():
                warnings.simplefilter("ignore")
                factory, N = TASKS[task]
                sol = factory(N, posture)[0].solve(method="multiple-shooting")
            recorded[f"{task} {posture:g}"] = calls
            print(f"recorded {task} (posture {posture:g}): {sol.status}, {len(calls)} QPs")
    return recorded


def save(path: str, recorded: dict[str, list[dict]]) -> None:
    arrays = {}
    for name, calls in recorded.items():
        for i, kw in enumerate(calls):
            key = f"{name}/{i}"
            arrays[f"{key}/x_init"] = np.asarray(kw["x_init"], float)
            for field in LISTS:
                for k, a in enumerate(kw[field]):
                    arrays[f"{key}/{field}/{k}"] = np.asarray(a, float)
            if kw.get("active_set") is not None:
                for k, a in enumerate(kw["active_set"]):
                    arrays[f"{key}/active_set/{k}"] = np.asarray(a, float)
            for option in ("tolerance", "feedback_weight"):
                arrays[f"{key}/{option}"] = np.asarray(kw[option], float)
    np.savez_compressed(path, **arrays)


def load(path: str) -> dict[str, list[dict]]:
    with np.load(path, allow_pickle=False) as data:
        entries: dict = {}
        for key in data.files:
            name, i, field, *k = key.split("/")
            entry = entries.setdefault(name, {}).setdefault(int(i), {})
            if k:
                entry.setdefault(field, {})[int(k[0])] = data[key]
            else:
                entry[field] = data[key] if field == "x_init" else float(data[key])
    recorded = {}
    for name, calls in entries.items():
        recorded[name] = []
        for i in sorted(calls):
            kw = {f: [v[k] for k in sorted(v)] if isinstance(v, dict) else v for f, v in calls[i].items()}
            recorded[name].append(kw)
    return recorded


def replay(calls, repeat: int) -> dict:
    reference = []
    for kw in calls:  # (a cold solve at a tighter tolerance)
        tight = {k: v for k, v in kw.items() if k != "active_set"} | {"tolerance": 1e-12}
        reference.append(pyoptc.solve_ocp_qp(**tight)["objective"])
    best = np.inf
    for _ in range(repeat):
        started = time.perf_counter()
        outs = [pyoptc.solve_ocp_qp(**kw) for kw in calls]
        best = min(best, time.perf_counter() - started)
    return dict(qps=len(calls), factorizations=sum(o["factorizations"] for o in outs),
                warm=sum(o["warm_started"] for o in outs), failed=sum(not o["converged"] for o in outs), time=best,
                error=max(abs(o["objective"] - J) / (1 + abs(J)) for o, J in zip(outs, reference)))


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--tasks", default="jump,squat,trot")
    parser.add_argument("--postures", default="1,10,100", help="posture weights (crocoddyl's: 10)")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--save", help="record the QPs into this .npz, then replay them")
    parser.add_argument("--load", help="replay the QPs of this .npz (recorded by --save)")
    args = parser.parse_args(argv)
    if args.load:
        recorded = load(args.load)
    else:
        recorded = record(args.tasks.split(","), [float(p) for p in args.postures.split(",")])
        if args.save:
            save(args.save, recorded)
    print(f"{'task posture':<16}{'QPs':>5}{'fact.':>7}{'warm':>6}{'failed':>7}{'time [s]':>10}"
          "  |d objective| / (1 + |J|)")
    total = dict(qps=0, factorizations=0, warm=0, failed=0, time=0.0, error=0.0)
    for name, calls in recorded.items():
        row = replay(calls, args.repeat)
        print(f"{name:<16}{row['qps']:>5}{row['factorizations']:>7}{row['warm']:>6}{row['failed']:>7}"
              f"{row['time']:>10.3f}  {row['error']:.1e}")
        for key in total:
            total[key] = max(total[key], row[key]) if key == "error" else total[key] + row[key]
    print(f"{'all':<16}{total['qps']:>5}{total['factorizations']:>7}{total['warm']:>6}{total['failed']:>7}"
          f"{total['time']:>10.3f}  {total['error']:.1e}")


if __name__ == "__main__":
    main()
