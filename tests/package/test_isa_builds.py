"""The real builds of an installed wheel (pyoptc/_isa/x86_64_v2, x86_64_v3, ...): the one chosen by
default is the best this CPU runs, PYOPTC_ISA loads the one it names, and every build gives the same
results to round-off (not bit for bit: FMA contracts a*b+c into one rounding in the v3 build) and
the same bits on every repeat. Each build runs in its own interpreter (one process loads one
pyoptc._core). Skipped where fewer than two builds this CPU runs are installed: the developer build
(run.sh) is one native build; scripts/test_wheel.sh runs these in a fresh venv with the wheel."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest

import pyoptc
from pyoptc import _cpu as cpu

BUILDS = [b for b in cpu.find_builds(pyoptc.__path__)
          if cpu.cpu_flags() is not None and not cpu.missing(b.required, cpu.cpu_flags())]
pytestmark = pytest.mark.skipif(len(BUILDS) < 2, reason="fewer than two builds of the core this CPU runs "
                                                        "(a native developer build): scripts/test_wheel.sh runs these")

# Results of one build, twice each (in one process): printed as the build's name, then saved to OUT.
COMPUTE = r"""
import json, sys
from pathlib import Path
import numpy as np
import pyoptc
from pyoptc import models

robots = {"arm7": pyoptc.Model.from_urdf(models.path("arm7")), "human_arm": models.human_arm(),
          "two_link": pyoptc.Model.from_urdf(models.path("two_link_arm")),
          "tree_floating": pyoptc.Model.from_urdf(sys.argv[2], floating_base=True)}
def results():
    rng = np.random.default_rng(7)
    out = {}
    for name, m in robots.items():
        q = np.array([pyoptc.random_configuration(m, rng) for _ in range(20)])
        v, a = rng.normal(size=(2, 20, m.nv))
        out[name + " rnea"] = pyoptc.rnea(m, q, v, a)
        out[name + " aba"] = pyoptc.aba(m, q, v, a)
        out[name + " crba"] = pyoptc.crba(m, q)
        out[name + " rnea_derivatives"] = np.stack(pyoptc.rnea_derivatives(m, q, v, a))
        out[name + " aba_derivatives"] = np.stack(pyoptc.aba_derivatives(m, q, v, a))
        if not m.floating_base:
            sim = pyoptc.simulate(m, q[0], v[0], dt=1e-3, steps=200, method="rk4")
            out[name + " simulate"] = np.concatenate([sim.q, sim.v], axis=1)
    return out
first, second = results(), results()
same = all(np.array_equal(first[k], second[k]) for k in first)
np.savez(sys.argv[1], **first)
print(json.dumps({"build": Path(pyoptc._core.__file__).parent.name, "deterministic": same}))
"""


def run_build(isa: str | None, out: Path) -> dict:
    env = {k: v for k, v in os.environ.items() if k != "PYOPTC_ISA"}
    if isa is not None:
        env["PYOPTC_ISA"] = isa
    tree = Path(__file__).resolve().parents[1] / "data" / "odd_tree.urdf"
    proc = subprocess.run([sys.executable, "-c", COMPUTE, str(out), str(tree)], capture_output=True, text=True,
                          env=env, cwd=tempfile.gettempdir(), timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_the_default_is_the_best_build_this_cpu_runs(tmp_path):
    assert run_build(None, tmp_path / "default.npz")["build"] == BUILDS[0].name


def test_every_build_forced_loads_and_agrees_with_the_others_to_round_off(tmp_path):
    results = {}
    for build in BUILDS:
        info = run_build(build.name.split("_")[-1], tmp_path / f"{build.name}.npz")  # PYOPTC_ISA=v2, v3, ...
        assert info["build"] == build.name
        assert info["deterministic"], f"{build.name}: two runs of the same inputs differ"
        results[build.name] = dict(np.load(tmp_path / f"{build.name}.npz"))
    reference, *others = results
    for other in others:
        for key, x in results[reference].items():
            y = results[other][key]
            scale = max(1.0, np.abs(x).max())
            tol = (1e-9 if key.endswith("simulate") else 1e-11) * scale  # (200 RK4 steps accumulate round-off)
            assert np.abs(x - y).max() <= tol, f"{key}: {reference} vs {other} differ by {np.abs(x - y).max():.2e}"
