"""Collision avoidance speed: a Panda reach around a wall vs the same reach without it.

Problem: the 7-dof Panda (fingers fixed), start [-1.2, 0.4, 0, -1.9, 0, 2.3, 0.8] and goal with the
first joint at +1.2, at rest, T = 3 s, minimum effort, N intervals, Hermite-Simpson; the wall
Box((0.1, 0.3, 0.5)) at (0.35, 0, 0.25), which the straight joint-space motion and the reach without
it run through (tests/geometry/test_avoid.py). Rows: the sphere fit of the Panda's collision meshes (from scratch);
the reach without the wall; the reach with ``prob.avoid([wall], margin=0.02)``. Columns: build =
transcription [s], solve = IPOPT [s], total = the whole prob.solve() call [s] (the first guess
included), it = iterations, min distance = verify()'s exact distance on the meshes [m]. The machine is shared:
compare rows of one run, as ratios (the issue asks <= 3x).

    .venv/bin/python benchmarks/bench_geometry.py [--N 20]
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))
import pyoptc  # noqa: E402
from pyoptc.geometry import Box, load_geometry  # noqa: E402
from pyoptc.geometry import spheres  # noqa: E402
from pyoptc.ocp import Problem  # noqa: E402
from robots import ROBOTS_DIR, panda7_xml, urdf_path  # noqa: E402

START = np.array([-1.2, 0.4, 0.0, -1.9, 0.0, 2.3, 0.8])
GOAL = np.array([1.2, 0.4, 0.0, -1.9, 0.0, 2.3, 0.8])
WALL = Box((0.1, 0.3, 0.5), position=(0.35, 0.0, 0.25))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--N", type=int, default=20)
    args = parser.parse_args()
    model = pyoptc.Model.from_urdf(panda7_xml())
    geometry = load_geometry(urdf_path("panda"), package_dirs=[str(ROBOTS_DIR.parent.parent)], visual=False)
    spheres._CACHE.clear()
    t0 = time.perf_counter()
    fit = spheres.fit_spheres(geometry)
    print(f"sphere fit: {time.perf_counter() - t0:.3f} s, {sum(len(s.radii) for s in fit)} spheres "
          f"on {len(fit)} links")
    print(f"{'reach':<12} {'build':>7} {'solve':>7} {'total':>7} {'it':>4} {'min distance':>13}")
    times, totals = {}, {}
    for name, wall in (("free", False), ("wall", True)):
        prob = Problem(model, args.N, 3.0).start(START).goal(GOAL).minimize_effort()
        if wall:
            prob.avoid([WALL], margin=0.02, geometry=geometry)
        t0 = time.perf_counter()
        sol = prob.solve(enforce_between=1 if wall else 0)
        totals[name] = time.perf_counter() - t0
        build, times[name] = sol.stats.build_time, sol.stats.solve_time
        distance = sol.verify().min_distance if wall else float("nan")
        print(f"{name:<12} {build:7.2f} {times[name]:7.2f} {totals[name]:7.2f} {sol.stats.iterations:4d} "
              f"{distance:13.4f}" + ("" if sol.success else "  (failed)"))
    print(f"wall / free: solve time {times['wall'] / times['free']:.2f}, total {totals['wall'] / totals['free']:.2f}")


if __name__ == "__main__":
    main()
