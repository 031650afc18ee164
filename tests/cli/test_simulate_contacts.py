"""``pyoptc simulate`` of a contact plan (pyoptc.cli.simulate_contacts): a hopper (URDF, floating base, one
foot) planned to hop, saved as 'pyoptc plan' saves a plan, executed in the contact simulator by the command as a
user runs it; its report is Solution.track()'s (the same deviations), its files are written, and what a contact
plan cannot do is refused with exit status 2."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from pyoptc import Model
from pyoptc.cli.common import model_source, write_json
from pyoptc.cli.plan import solution_document

from small_problems import hop as hop_problem

HOPPER = """<robot name="hopper">
  <link name="body"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/>
  </inertial></link>
  <link name="leg"><inertial><mass value="0.2"/><inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/>
  </inertial></link>
  <link name="foot"/>
  <joint name="slide" type="prismatic"><parent link="body"/><child link="leg"/><axis xyz="0 0 -1"/>
    <limit lower="-0.1" upper="0.2" effort="200" velocity="10"/></joint>
  <joint name="ankle" type="fixed"><parent link="leg"/><child link="foot"/><origin xyz="0 0 -0.3"/></joint>
</robot>"""


@pytest.fixture(scope="module")
def hop_plan(tmp_path_factory):
    folder = tmp_path_factory.mktemp("hop")
    urdf = folder / "hopper.urdf"
    urdf.write_text(HOPPER)
    sol = hop_problem(Model.from_urdf(str(urdf), floating_base=True)).solve()
    assert sol.success, sol.status
    path = folder / "solution.json"
    write_json(path, solution_document(sol, model_source(str(urdf), HOPPER, floating_base=True)))  # (as 'plan' does)
    return path, sol


def test_simulate_executes_a_contact_plan_as_track_does(hop_plan):
    path, sol = hop_plan
    done = subprocess.run([sys.executable, "-m", "pyoptc", "simulate", str(path), "--json", "--frames", "4"],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    d = sol.track().deviations  # the same law, the same ground, the same run
    assert report["controller"] == "pd-feedforward" and report["steps"] == 1000
    assert report["landing_error"] == pytest.approx(np.linalg.norm(d.landing), rel=1e-9, abs=1e-12)
    assert report["touchdown"]["foot"] == [[pytest.approx(a), pytest.approx(b)] for a, b in d.touchdown["foot"]]
    assert report["slip"]["foot"] == pytest.approx(d.slip["foot"], abs=1e-12)
    assert report["landing_error"] < 1e-3  # (tests/ocp/test_contact_tracking.py: 0.1 mm measured)
    assert Image.open(report["files"]["gif"]).n_frames == 4
    assert Image.open(report["files"]["plot"]).size == (990, 990)
    assert '"forces":{' in open(report["files"]["html"]).read()  # the page draws the contact forces


@pytest.mark.parametrize("extra, message", [
    (["--controller", "computed-torque"], "pd-feedforward"),
    (["--mismatch", "0.1"], "--mismatch"),
    (["--kp", "-1"], "--kp must be > 0"),
    (["--dt", "2"], "longer than the plan"),
])
def test_what_a_contact_plan_cannot_do_is_refused(hop_plan, extra, message, capsys):
    from pyoptc.cli import main

    path, _ = hop_plan
    assert main(["simulate", str(path), "--no-animation", *extra]) == 2
    assert message in capsys.readouterr().err


def test_max_error_is_the_landing_error_in_metres(hop_plan, capsys):
    from pyoptc.cli import main

    path, _ = hop_plan
    assert main(["simulate", str(path), "--no-animation", "--quiet", "--max-error", "1e-9"]) == 1
    assert "from the plan's end, more than --max-error" in capsys.readouterr().err
    assert main(["simulate", str(path), "--no-animation", "--quiet", "--max-error", "0.01"]) == 0
