"""Collision avoidance speed: a Panda reach past obstacles vs the same reach without them.

Problem: the 7-dof Panda (fingers fixed), start [-1.2, 0.4, 0, -1.9, 0, 2.3, 0.8] and goal with the
first joint at +1.2, at rest, T = 3 s, minimum effort, N intervals, Hermite-Simpson, the same
transcription options for every row (``--enforce-between``, default 0: with Hermite-Simpson the
interval's midpoint is a collocation point already, so k = 1 adds the bounds between the points but
no collision row). Rows: the sphere fit of the Panda's collision meshes (from scratch); the reach
without obstacles ("free"); the reach with ``prob.avoid(obstacles, margin=0.02)`` for each setting:
the issue's wall Box((0.1, 0.3, 0.5)) at (0.35, 0, 0.25), which the straight joint-space motion and the
free plan run through (tests/geometry/test_avoid.py), and four more that the free plan (its arm folded
in front of the base) runs through: a low box, a ball, a post, a ball and a block. Columns: build =
transcription [s], solve = IPOPT [s], total = the whole prob.solve() call [s] (the first guess
included), cpu = its process time [s] (steadier than wall time on a shared machine), it = iterations,
min distance = verify()'s exact distance on the meshes [m], then solve and total as ratios to the free
reach's. The free reach is solved once before the timed rows (the process's one-time costs). Compare
rows of one run, as ratios (the issue asks <= 3x for the wall).

    .venv/bin/python benchmarks/bench_geometry.py [--N 20] [--enforce-between 0]
"""
from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))
import pyoptc  # noqa: E402
from pyoptc.geometry import Box, Cylinder, Sphere, load_geometry  # noqa: E402
from pyoptc.geometry import spheres  # noqa: E402
from pyoptc.ocp import Problem  # noqa: E402
from robots import ROBOTS_DIR, panda7_xml, urdf_path  # noqa: E402

START = np.array([-1.2, 0.4, 0.0, -1.9, 0.0, 2.3, 0.8])
GOAL = np.array([1.2, 0.4, 0.0, -1.9, 0.0, 2.3, 0.8])
SETTINGS = {
    "free": [],
    "wall": [Box((0.1, 0.3, 0.5), position=(0.35, 0.0, 0.25))],
    "low box": [Box((0.2, 0.5, 0.2), position=(0.3, 0.0, 0.1))],
    "ball": [Sphere(0.04, position=(0.2, -0.02, 0.15))],
    "post": [Cylinder(0.03, 0.6, position=(0.25, 0.0, 0.3))],
    "ball+block": [Sphere(0.05, position=(0.15, 0.15, 0.25)), Box((0.1, 0.1, 0.3), position=(0.3, -0.1, 0.15))],
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--N", type=int, default=20)
    parser.add_argument("--enforce-between", type=int, default=0)
    args = parser.parse_args()
    warnings.simplefilter("ignore")  # (the plans' resolution hints)
    model = pyoptc.Model.from_urdf(panda7_xml())
    geometry = load_geometry(urdf_path("panda"), package_dirs=[str(ROBOTS_DIR.parent.parent)], visual=False)
    spheres._CACHE.clear()
    t0 = time.perf_counter()
    fit = spheres.fit_spheres(geometry)
    print(f"sphere fit: {time.perf_counter() - t0:.3f} s, {sum(len(s.radii) for s in fit)} spheres "
          f"on {len(fit)} links")

    def reach(obstacles):
        prob = Problem(model, args.N, 3.0).start(START).goal(GOAL).minimize_effort()
        if obstacles:
            prob.avoid(obstacles, margin=0.02, geometry=geometry)
        t0, c0 = time.perf_counter(), time.process_time()
        sol = prob.solve(enforce_between=args.enforce_between)
        return sol, time.perf_counter() - t0, time.process_time() - c0

    reach([])  # (warm-up)
    print(f"{'reach':<11} {'build':>6} {'solve':>6} {'total':>6} {'cpu':>6} {'it':>4} {'min distance':>12} "
          f"{'solve/free':>10} {'total/free':>10}")
    free = None
    for name, obstacles in SETTINGS.items():
        sol, total, cpu = reach(obstacles)
        free = free or (sol.stats.solve_time, total)
        distance = sol.verify().min_distance if obstacles else float("nan")
        print(f"{name:<11} {sol.stats.build_time:6.2f} {sol.stats.solve_time:6.2f} {total:6.2f} {cpu:6.2f} "
              f"{sol.stats.iterations:4d} {distance:12.4f} {sol.stats.solve_time / free[0]:10.2f} "
              f"{total / free[1]:10.2f}" + ("" if sol.success else f"  ({sol.status})"), flush=True)


if __name__ == "__main__":
    main()
