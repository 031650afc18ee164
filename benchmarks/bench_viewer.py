"""The viewer with meshes: page size and build times for the Panda and Talos (example-robot-data's visual
meshes through package://).

Each robot moves some joints for 2 s, drawn at 121 times, beside a box, a sphere and the floor
(HalfSpace). Columns: triangles in the URDF's visual meshes; load = pyoptc.geometry.load_geometry (reading
the meshes) [s]; parts = skeleton() with the meshes (tessellation, world poses) [s]; page = write_html
(decimation to PAGE_FACES, encoding) [s] and its size [MiB]; GIF = write_gif of 30 frames (GIF_FACES) [s];
stick GIF = the same GIF without meshes [s]. One run on a shared machine: compare within a row.

    .venv/bin/python benchmarks/bench_viewer.py [--out DIR]
"""
from __future__ import annotations

import argparse
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))
import pyoptc  # noqa: E402
from pyoptc.geometry import Box, HalfSpace, Sphere, load_geometry  # noqa: E402
from pyoptc.viz.animation import skeleton, write_gif  # noqa: E402
from pyoptc.viz.html_viewer import PAGE_FACES, write_html  # noqa: E402
from robots import ROBOTS_DIR, URDFS  # noqa: E402

ROBOTS = ("panda", "talos_reduced")
OBSTACLES = {"box": Box((0.1, 0.6, 0.5), position=(0.6, 0.0, 0.25)), "ball": Sphere(0.08, position=(0.0, 0.5, 0.4)),
             "floor": HalfSpace((0.0, 0.0, 1.0), 0.0)}


def motion(model, floating: bool, K: int = 121):
    """t (K,), q (K, nq): the first joints swinging (a floating base standing 1 m up)."""
    t = np.linspace(0.0, 2.0, K)
    q = np.zeros((K, model.nq))
    first = 7 if floating else 0
    if floating:
        q[:, 2], q[:, 6] = 1.0, 1.0
    q[:, first] = 0.8 * np.sin(t)
    q[:, first + 1] = 0.5 * t
    q[:, first + 3] = -1.5 + 0.3 * t
    return t, q


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=None, help="folder for the pages and GIFs (default: a temporary one)")
    args = parser.parse_args()
    out = Path(args.out or tempfile.mkdtemp(prefix="bench_viewer_"))
    out.mkdir(parents=True, exist_ok=True)
    print(f"page budget {PAGE_FACES} triangles; files in {out}")
    print(f"{'robot':14s} {'triangles':>9s} {'load':>6s} {'parts':>6s} {'page':>6s} {'MiB':>6s} {'GIF':>6s} {'stick GIF':>9s}")
    for name in ROBOTS:
        path, floating = URDFS[name]
        path = str(ROBOTS_DIR / path)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # (the Panda's mimic finger)
            model = pyoptc.Model.from_urdf(path, floating_base=floating)
        t, q = motion(model, floating)
        tau = np.zeros((len(t), model.nv))
        names = [f"v{i}" for i in range(model.nv)]
        start = time.perf_counter()
        geometry = load_geometry(path, package_dirs=[str(ROBOTS_DIR.parent.parent)])
        loaded = time.perf_counter()
        sk = skeleton(model, t, q, geometry=geometry, obstacles=OBSTACLES)
        built = time.perf_counter()
        page = write_html(sk, out / f"{name}.html", t, tau, names)
        written = time.perf_counter()
        write_gif(sk, out / f"{name}.gif", frames=30)
        animated = time.perf_counter()
        write_gif(skeleton(model, t, q, meshes=False), out / f"{name}_stick.gif", frames=30)
        stick = time.perf_counter()
        faces = sum(len(g.shape.faces) for g in geometry.visual if hasattr(g.shape, "faces"))
        print(f"{name:14s} {faces:9d} {loaded - start:6.2f} {built - loaded:6.2f} {written - built:6.2f} "
              f"{page.stat().st_size / 2**20:6.2f} {animated - written:6.2f} {stick - animated:9.2f}")


if __name__ == "__main__":
    main()
