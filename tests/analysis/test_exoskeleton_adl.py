"""examples/exoskeleton_adl.py: the ICAR 2005 finding (Rosen et al.) on the shipped human arm.

For every planned activity of daily living, the RMS gravitational torque exceeds the RMS
inertial + centrifugal + Coriolis torque at the shoulder (the three joints together) and at the
elbow; the decomposition of each plan sums to the planned torques; the 0.5 kg cup raises the
gravity torques.
"""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from oracles import assert_close

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "exoskeleton_adl.py"


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    spec = importlib.util.spec_from_file_location("exoskeleton_adl", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    out = tmp_path_factory.mktemp("adl")
    return module.main(["--N", "12", "--out", str(out), "--no-plots"]), out


def test_gravity_dominates_shoulder_and_elbow(results):
    res, _out = results
    assert len(res) >= 4
    for name, (_model, sol, d, ratio) in res.items():
        assert sol.success, name
        for group in ("shoulder", "elbow"):
            gravity, dynamic = ratio[group]
            assert gravity > dynamic, f"{name}, {group}: gravity {gravity:.3f} <= inertial + Coriolis {dynamic:.3f}"


def test_decomposition_of_the_plans(results):
    res, out = results
    for name, (model, sol, d, _ratio) in res.items():
        assert_close(d.total, sol.tau, 1e-6, f"{name}: rnea of the plan = planned torque")
        assert_close(d.gravity + d.inertial + d.coriolis, d.total, 1e-9, name)
        assert (out / f"{name}.csv").stat().st_size > 0
    cup, empty = res["drink_from_cup_0.5kg"][2], res["drink_from_cup"][2]
    assert np.all(cup.peaks()["gravity"][[0, 3]] > empty.peaks()["gravity"][[0, 3]])
