"""pyoptc.crosscheck and the `pyoptc check` command: pass on good models, flag mismatches."""

from __future__ import annotations

import importlib.metadata
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import pyoptc
from pyoptc.cli import main
from pyoptc.analysis import CrosscheckReport, perturbed_mass_model
from robots import find_urdf

DYNAMICS = ["rnea", "rnea (external forces)", "aba", "aba (external forces)", "crba", "gravity",
            "nonlinear_effects", "kinetic_energy", "potential_energy", "center_of_mass", "euler_lagrange vs rnea",
            "rnea_derivatives", "aba_derivatives"]
KINEMATICS = ["integrate", "difference", "frame_pose", "frame_jacobian (world_aligned)", "frame_jacobian (local)", "frame_jacobian (world)"]
MOTION = [f"frame_velocity ({r})" for r in ("world_aligned", "local", "world")] + [
    f"frame_acceleration ({r}{c})" for r in ("world_aligned", "local", "world") for c in ("", ", classical")] + [
    "com_jacobian", "centroidal_momentum_matrix", "centroidal_momentum", "centroidal_momentum_rate"]
STRUCTURE = ["coriolis_matrix", "coriolis_coefficients", "centrifugal_coefficients"] + [
    f"operational_space ({x})" for x in ("Mx", "Vx", "Gx", "J", "Jdot_v")]


def robots_dir() -> Path:
    dist = importlib.metadata.distribution("example-robot-data")
    return Path(dist.locate_file("cmeel.prefix/share/example-robot-data/robots"))


UR5 = str(robots_dir() / "ur_description/urdf/ur5_robot.urdf")
SOLO = str(robots_dir() / "solo_description/robots/solo12.urdf")


def arm(mass2=1.0):
    b = pyoptc.ModelBuilder("base")
    b.add_link("link1", parent="base", joint="revolute", axis=[0, 1, 0], mass=2.0, com=[0.5, 0, 0],
               inertia=np.diag([0.01, 0.17, 0.17]))
    b.add_link("link2", parent="link1", joint="prismatic", axis=[1, 0, 0], xyz=[1.0, 0, 0], mass=mass2,
               com=[0.4, 0, 0], inertia=np.diag([0.005, 0.06, 0.06]))
    b.add_link("tip", parent="link2", xyz=[0.8, 0, 0])
    return b.build()


def test_passes_on_a_good_model_and_prints_a_table():
    report = pyoptc.crosscheck(arm(), samples=3, seed=1)
    assert isinstance(report, CrosscheckReport)
    assert report.passed and not report.failures
    assert {r.name for r in report.rows} == set(DYNAMICS + KINEMATICS + MOTION + STRUCTURE)
    for row in report.rows:
        assert row.max_rel <= 1e-9 and row.max_abs < 1e-9 and row.count >= 3, row
    text = str(report)
    assert "PASSED" in text and "euler_lagrange vs rnea" in text and "max rel err" in text
    assert report["rnea"].passed


def test_floating_base_urdf_passes_and_skips_euler_lagrange():
    model = pyoptc.Model.from_urdf(SOLO, floating_base=True)
    report = pyoptc.crosscheck(model, samples=2, seed=2)
    assert report.passed, str(report)
    assert "floating base" in report["euler_lagrange vs rnea"].skipped
    assert "skipped" in str(report)


def test_flags_a_different_link_mass_on_the_casadi_side():
    report = pyoptc.crosscheck(arm(), samples=3, symbolic_model=arm(mass2=1.05))
    assert not report.passed
    failed = {r.name for r in report.failures}
    assert {"rnea", "aba", "crba", "gravity", "kinetic_energy", "euler_lagrange vs rnea", "rnea_derivatives",
            "aba_derivatives"} <= failed
    assert not failed & set(KINEMATICS)  # the geometry is the same
    assert report["rnea"].max_rel > 1e-3
    assert "FAILED" in str(report) and "FAIL" in str(report).split("\n")[5]


def test_tolerance_decides():
    model = arm()
    assert not pyoptc.crosscheck(model, samples=2, symbolic_model=arm(mass2=1.0 + 1e-7), tol=1e-9).passed
    assert pyoptc.crosscheck(model, samples=2, symbolic_model=arm(mass2=1.0 + 1e-7), tol=1e-3).passed


def test_perturbed_urdf_is_flagged():
    model = pyoptc.Model.from_urdf(UR5)
    perturbed, link = perturbed_mass_model(UR5)
    assert perturbed.frame_mass(link) == pytest.approx(1.01 * model.frame_mass(link))
    report = pyoptc.crosscheck(model, samples=2, symbolic_model=perturbed)
    assert not report.passed and not report["rnea"].passed and report["frame_pose"].passed


def test_bad_arguments():
    with pytest.raises(ValueError, match="samples must be >= 1"):
        pyoptc.crosscheck(arm(), samples=0)
    with pytest.raises(ValueError, match="symbolic_model has nq=1"):
        b = pyoptc.ModelBuilder("base")
        b.add_link("l", parent="base", joint="revolute", mass=1.0, com=[0.1, 0, 0], inertia=np.eye(3) * 0.01)
        pyoptc.crosscheck(arm(), symbolic_model=b.build())
    with pytest.raises(ValueError, match="unknown frame 'hand'"):
        pyoptc.crosscheck(arm(), frames=["hand"])
    with pytest.raises(KeyError, match="no algorithm 'rneaa'"):
        pyoptc.crosscheck(arm(), samples=1)["rneaa"]


def test_cli_exit_status(capsys):
    assert main(["check", UR5, "--samples", "2"]) == 0
    assert "PASSED" in capsys.readouterr().out
    assert main(["check", UR5, "--samples", "2", "--perturb-mass"]) == 1  # the documented self-test
    out = capsys.readouterr().out
    assert "self-test" in out and "FAILED" in out
    assert main(["check", "/no/such/robot.urdf"]) == 2
    assert "error" in capsys.readouterr().err


def test_console_command_exit_status():
    """The real process, as a user runs it (python -m pyoptc.cli is the `pyoptc` entry point)."""
    cmd = [sys.executable, "-m", "pyoptc.cli", "check", SOLO, "--floating-base", "--samples", "1"]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr
    done = subprocess.run(cmd + ["--perturb-mass"], capture_output=True, text=True, timeout=120)
    assert done.returncode == 1 and "FAILED" in done.stdout


# --------------------------------------------------------------------------- dotted link names


@pytest.mark.parametrize("urdf", ["allegro_right_hand.urdf", "borinot_flying_arm_2.urdf"])
def test_crosscheck_passes_on_robots_with_dotted_names(urdf):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # (allegro: triangle-inequality warnings)
        model = pyoptc.Model.from_urdf(find_urdf(urdf))
    from pyoptc.symbolic.naming import function_name

    assert any(function_name("frame_pose", name) != "frame_pose_" + name for name in model.frame_names)
    report = pyoptc.crosscheck(model, samples=1)
    assert report.passed, report
