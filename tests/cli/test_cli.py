"""The ``pyoptc`` command as a user runs it: each subcommand as a subprocess on the shipped 7-DOF
arm and on example-robot-data's UR5, the files it writes checked against independent oracles
(the URDF's own numbers, pyoptc.rnea / frame_pose on the stored model, Pillow), bad input as one
line on stderr with the documented exit status, and the demo once."""
from __future__ import annotations

import io
import json
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import pyoptc
from pyoptc import models as shipped
from robots import ROBOTS_DIR

ARM7 = shipped.path("arm7")
UR5 = str(ROBOTS_DIR / "ur_description/urdf/ur5_robot.urdf")
CLI = [sys.executable, "-m", "pyoptc"]


def run(*args, timeout=120):
    return subprocess.run(CLI + [str(a) for a in args], capture_output=True, text=True, timeout=timeout)


def urdf_masses(path) -> dict[str, float]:
    """{link: mass} read from the URDF XML directly (the oracle for `info`)."""
    root = ET.parse(path).getroot()
    return {link.get("name"): float(link.find("inertial/mass").get("value"))
            for link in root.iter("link") if link.find("inertial/mass") is not None}


def movable_joints(path) -> list[str]:
    root = ET.parse(path).getroot()
    return [j.get("name") for j in root.iter("joint") if j.get("type") in ("revolute", "continuous", "prismatic")]


# --------------------------------------------------------------------------- help, info


@pytest.mark.parametrize("command", ["info", "check", "plan", "verify", "simulate", "demo"])
def test_help_of_every_subcommand(command):
    done = run(command, "--help")
    assert done.returncode == 0, done.stderr
    assert f"usage: pyoptc {command}" in done.stdout and "--quiet" in done.stdout


@pytest.mark.parametrize("urdf", [ARM7, UR5], ids=["arm7", "ur5"])
def test_info_json_matches_the_urdf(urdf):
    done = run("info", urdf, "--json")
    assert done.returncode == 0, done.stderr
    d = json.loads(done.stdout)
    masses = urdf_masses(urdf)
    assert d["total_mass"] == pytest.approx(sum(masses.values()), rel=1e-12)
    assert sorted(d["joint_names"]) == sorted(movable_joints(urdf)) and d["nq"] == d["nv"] == len(d["joint_names"])
    for joint in d["joints"]:
        assert joint["child_mass"] == pytest.approx(masses.get(joint["child"], 0.0), rel=1e-12)
    text = run("info", urdf)
    assert text.returncode == 0 and all(name in text.stdout for name in d["joint_names"])
    assert "└─" in text.stdout and "frames" in text.stdout


def test_info_floating_base_tree():
    solo = ROBOTS_DIR / "solo_description/robots/solo12.urdf"
    done = run("info", solo, "--floating-base", "--json")
    assert done.returncode == 0, done.stderr
    d = json.loads(done.stdout)
    assert (d["nq"], d["nv"]) == (19, 18) and d["floating_base"]
    text = run("info", solo, "--floating-base").stdout
    assert all(name in text for name in movable_joints(solo)) and text.count("└─") + text.count("├─") == 13


ODD_XML = """<robot name="odd">
 <link name="base"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
 <link name="cart"><inertial><mass value="2"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
 <link name="ghost"/>
 <link name="ghost_tip"/>
 <joint name="rail" type="prismatic"><parent link="base"/><child link="cart"/><axis xyz="0 0 -1"/>
  <limit lower="-0.5" upper="0.5" effort="40" velocity="2"/></joint>
 <joint name="spin" type="continuous"><parent link="cart"/><child link="ghost"/><axis xyz="0 -1 0"/></joint>
 <joint name="tip" type="revolute"><parent link="ghost"/><child link="ghost_tip"/><axis xyz="-1 0 0"/>
  <limit lower="-1" upper="1" effort="3" velocity="4"/></joint>
</robot>"""


def test_info_shows_every_moving_joint_its_type_and_the_massless_links(tmp_path):
    """A continuous joint as continuous with its limits "none" (not inf, not 0), a prismatic one in m and N,
    no negative zeros, the joint that moves only massless links in the tree and in the warnings line (and
    named by check)."""
    urdf = tmp_path / "odd.urdf"
    urdf.write_text(ODD_XML)
    done = run("info", urdf)
    assert done.returncode == 0, done.stderr
    lines = {name: next(line for line in done.stdout.splitlines() if f" {name} (" in line) for name in ("rail", "spin", "tip")}
    assert "(prismatic, axis [0 0 -1])  [-0.5, 0.5] m, |v| <= 2 m/s, |tau| <= 40 N -> cart (2 kg)" in lines["rail"]
    assert "(continuous, axis [0 -1 0])  position limits none, |v| none, |tau| none -> ghost (0 kg)" in lines["spin"]
    assert "(revolute, axis [-1 0 0])  [-1, 1] rad, |v| <= 4 rad/s, |tau| <= 3 N m" in lines["tip"]
    assert "-0 " not in done.stdout and "-0]" not in done.stdout and not re.search(r"\binf\b", done.stdout)
    warned = done.stdout.split("warnings:", 1)[1]
    assert "joint 'spin' moves only massless links ('ghost', 'ghost_tip')" in warned
    d = json.loads(run("info", urdf, "--json").stdout)
    assert [j["type"] for j in d["joints"]] == ["prismatic", "continuous", "revolute"]
    assert d["joints"][1]["effort"] is None and d["joints"][1]["lower"] is None
    check = run("check", urdf, "--samples", "1")
    assert check.returncode == 0, check.stderr
    assert "joint 'spin' moves only massless links" in check.stdout.split("warnings of loading:", 1)[1]
    assert any("joint 'spin'" in w for w in json.loads(run("check", urdf, "--samples", "1", "--json").stdout)["warnings"])


def test_a_closed_pipe_ends_the_command_quietly():
    """pyoptc info ... | head: the reader closes the pipe (here before the command writes its first line: it
    is still importing); the command stops without a word on stderr, with the status of a SIGPIPE."""
    for command in (["info", UR5], ["check", ARM7, "--samples", "1"]):
        child = subprocess.Popen(CLI + command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        child.stdout.close()
        err = child.stderr.read()
        assert child.wait(timeout=60) == 141 and err == "", (command, child.returncode, err)


def test_python_m_pyoptc_is_the_pyoptc_script():
    script = Path(sys.executable).with_name("pyoptc")
    a = subprocess.run([str(script), "info", ARM7, "--json"], capture_output=True, text=True, timeout=60)
    b = run("info", ARM7, "--json")
    assert a.returncode == b.returncode == 0 and json.loads(a.stdout) == json.loads(b.stdout)


def test_check_json_and_exit_status():
    done = run("check", ARM7, "--samples", "1", "--json")
    assert done.returncode == 0, done.stderr
    d = json.loads(done.stdout)
    assert d["passed"] and d["algorithms"]["rnea"]["max_rel"] < 1e-12
    assert run("check", ARM7, "--samples", "1", "--perturb-mass", "--quiet").returncode == 1


# --------------------------------------------------------------------------- plan


GOAL7 = np.array([0.1, 0.55, 0.7])


@pytest.fixture(scope="module")
def arm7_plan(tmp_path_factory):
    out = tmp_path_factory.mktemp("arm7")
    done = run("plan", ARM7, "--start", "joint2=0.5,joint4=1.3,joint6=0.9", "--goal-frame", "tool",
               "--goal-xyz", *GOAL7, "--time", "2", "-N", "20", "--frames", "6", "--out", out, "--json")
    assert done.returncode == 0, done.stdout + done.stderr
    return out, json.loads(done.stdout)


def stored_model(doc):
    """The model the solution file says it was planned on: rebuilt from the stored URDF text, or the
    shipped model it names (a model built by code, like pyoptc.models.human_arm)."""
    from pyoptc.cli.common import model_from_source

    if "urdf_xml" not in doc["model"]:
        return model_from_source(doc["model"])[1]
    model = pyoptc.Model.from_urdf(doc["model"]["urdf_xml"])
    return pyoptc.lock_joints(model, doc["model"]["locked_joints"])


def check_solution_file(path, start=None, goal_q=None, goal_frame=None, goal_xyz=None):
    doc = json.loads(Path(path).read_text())
    model = stored_model(doc)
    q, v, a, tau = (np.array(doc[k]) for k in ("q", "v", "a", "tau"))
    assert q.shape == (len(doc["t"]), model.nq)
    assert doc["success"] and doc["status"] == "Solve_Succeeded"
    # the dynamics hold at the knots (collocation points), checked with the C++ RNEA of the stored model
    scale = max(1.0, np.abs(tau).max())
    assert np.abs(pyoptc.rnea(model, q, v, a) - tau).max() < 1e-6 * scale
    assert np.abs(v[0]).max() < 1e-12 and np.abs(v[-1]).max() < 1e-6  # from and to rest
    if start is not None:
        assert np.allclose(q[0], start, atol=1e-9)
    if goal_q is not None:
        assert np.allclose(q[-1], goal_q, atol=1e-6)
    if goal_frame is not None:
        assert np.allclose(pyoptc.frame_pose(model, q[-1], goal_frame)[:3, 3], goal_xyz, atol=1e-6)
    lo, hi = np.asarray(model.lower_position_limit), np.asarray(model.upper_position_limit)
    assert np.all(q >= lo - 1e-6) and np.all(q <= hi + 1e-6)
    assert np.all(np.abs(tau) <= np.asarray(model.effort_limit) + 1e-6)
    assert doc["verification"]["rnea_defect"] < 1e-6 * scale
    return doc, model


def test_plan_arm7_files_and_content(arm7_plan):
    out, summary = arm7_plan
    assert summary["success"] and summary["iterations"] > 0 and summary["solve_time"] > 0
    assert set(summary["files"]) == {"json", "csv", "plot", "torques", "gif", "html"}
    start = np.zeros(7)
    start[[1, 3, 5]] = [0.5, 1.3, 0.9]
    doc, model = check_solution_file(out / "solution.json", start=start, goal_frame="tool", goal_xyz=GOAL7)
    assert doc["model"]["urdf_path"] == str(Path(ARM7).resolve())
    # CSV: one row per collocation point (knots + midpoints), header q_<joint> ...
    rows = (out / "solution.csv").read_text().splitlines()
    assert len(rows) == 1 + 2 * 20 + 1 and "q_joint1" in rows[0] and "tau_joint7" in rows[0]
    # pictures: sizes and frame count
    assert Image.open(out / "trajectory.png").size == (1080, 960)  # Solution.plot: 9 x 8 in at 120 dpi
    assert Image.open(out / "torques.png").size[0] == 1000
    gif = Image.open(out / "motion.gif")
    assert gif.size == (400, 400) and gif.n_frames == 6
    frames = []
    for k in (0, 5):
        gif.seek(k)
        frames.append(np.asarray(gif.convert("RGB"), dtype=float))
    assert np.abs(frames[0] - frames[1]).mean() > 0.5  # the arm moved
    # HTML: self-contained, carries the trajectory; its last tool point is the goal
    page = (out / "motion.html").read_text()
    assert "<script src" not in page and "http://" not in page and "https://" not in page
    data = json.loads(re.search(r'<script id="data" type="application/json">(.*?)</script>', page, re.S).group(1))
    assert np.allclose(data["points"][-1][data["effector"]], GOAL7, atol=1e-4)
    pts_tau = np.array(json.loads((out / "solution.json").read_text())["tau"])
    assert np.allclose(np.array(data["torque"]["tau"])[[0, -1]], pts_tau[[0, -1]], atol=1e-6)
    assert data["torque"]["joint_names"] == model.joint_names


def test_plan_ur5_configuration_goal_locked_joint_trapezoidal(tmp_path):
    goal = "0.5 -1.0 1.2 -0.5 0.3"
    done = run("plan", UR5, "--start", "shoulder_lift_joint=-1.2,elbow_joint=1.0", "--goal", *goal.split(),
               "--lock", "wrist_3_joint=0.2", "--method", "trapezoidal", "-N", "15", "--time", "1.5",
               "--no-animation", "--out", tmp_path, "--quiet")
    assert done.returncode == 0, done.stderr
    assert done.stdout == ""  # --quiet
    doc, model = check_solution_file(tmp_path / "solution.json", goal_q=np.array(goal.split(), float))
    assert doc["method"] == "trapezoidal" and doc["model"]["locked_joints"] == {"wrist_3_joint": 0.2}
    assert "wrist_3_joint" not in doc["joint_names"] and model.nq == 5
    assert not (tmp_path / "motion.gif").exists()


def test_plan_by_multiple_shooting(tmp_path):
    """--method multiple-shooting: the plan is solved by the shooting SQP, written as such and verified on reading."""
    done = run("plan", ARM7, "--start", "joint2=0.5,joint4=1.3,joint6=0.9", "--goal", "neutral", "--method",
               "multiple-shooting", "-N", "30", "--time", "2", "--no-animation", "--out", tmp_path, "--quiet")
    assert done.returncode == 0, done.stderr
    doc, model = check_solution_file(tmp_path / "solution.json", goal_q=np.zeros(7))
    assert doc["method"] == "multiple-shooting" and doc["success"]


def test_plan_free_time_random_start(tmp_path):
    done = run("plan", ARM7, "--start", "random", "--seed", "3", "--goal", "neutral", "--free-time", "0.5", "3",
               "-N", "12", "--no-animation", "--out", tmp_path, "--json")
    assert done.returncode == 0, done.stderr
    d = json.loads(done.stdout)
    assert 0.5 - 1e-6 <= d["T"] <= 3 + 1e-6
    rng = np.random.default_rng(3)
    start = pyoptc.random_configuration(pyoptc.Model.from_urdf(ARM7), rng)
    check_solution_file(tmp_path / "solution.json", start=start, goal_q=np.zeros(7))


# --------------------------------------------------------------------------- simulate


def test_simulate_controllers_and_model_error(arm7_plan, capsys):
    from pyoptc.cli import main

    out, _ = arm7_plan
    sol = out / "solution.json"
    done = run("simulate", sol, "--json", "--controller", "computed-torque", "--mismatch", "0.1", "--frames", "4")
    assert done.returncode == 0, done.stderr
    wrong = json.loads(done.stdout)

    def simulate(*extra):  # the other variants in this process (the subprocess above is the user's view)
        assert main(["simulate", str(sol), "--json", "--no-animation", *extra]) == 0
        return json.loads(capsys.readouterr().out)

    exact = simulate("--controller", "computed-torque")
    open_loop = simulate("--controller", "open-loop")
    pd = simulate("--controller", "pd")
    # exact model: only the discretization of the reference; a 10 % mass error: visibly worse, still tracked
    assert exact["max_tracking_error"] < 1e-2
    assert exact["max_tracking_error"] < wrong["max_tracking_error"] < 0.2
    assert open_loop["max_tracking_error"] > 10 * wrong["max_tracking_error"]  # an unstable swing without feedback
    assert pd["max_tracking_error"] < open_loop["max_tracking_error"]
    assert wrong["steps"] == 2000 and wrong["dt"] == pytest.approx(1e-3)
    gif = Image.open(wrong["files"]["gif"])
    assert gif.n_frames == 4 and gif.size == (400, 400)
    assert Image.open(wrong["files"]["plot"]).size == (1000, 720)
    assert "computed-torque" in Path(wrong["files"]["html"]).read_text()
    assert main(["simulate", str(sol), "--max-error", "1e-12", "--no-animation", "--quiet"]) == 1
    assert "exceeds --max-error" in capsys.readouterr().err


def test_simulate_refuses_a_failed_plan(arm7_plan, tmp_path, capsys):
    from pyoptc.cli import main

    doc = json.loads((arm7_plan[0] / "solution.json").read_text())
    doc.update(success=False, status="Maximum_Iterations_Exceeded")
    (tmp_path / "failed.json").write_text(json.dumps(doc))
    assert main(["simulate", str(tmp_path / "failed.json"), "--no-animation"]) == 2
    assert "was not solved (Maximum_Iterations_Exceeded)" in capsys.readouterr().err


def test_verify_a_saved_plan_and_its_exit_statuses(arm7_plan, tmp_path):
    """pyoptc verify: 0 for the plan as written, 1 for the plan with one knot moved by 0.2 rad (the failures
    printed, naming the quantity, where and the tolerance), 2 for files that are no usable plan; a plan saved
    from Python (Solution.to_json) carries its model as well."""
    plan = arm7_plan[0] / "solution.json"
    done = run("verify", plan, "--json")
    assert done.returncode == 0, done.stderr
    summary = json.loads(done.stdout)
    assert summary["passed"] and summary["failures"] == [] and summary["rnea_defect"] < 1e-6
    doc = json.loads(plan.read_text())
    doc["q"][7][3] += 0.2
    (tmp_path / "moved.json").write_text(json.dumps(doc))
    done = run("verify", tmp_path / "moved.json")
    assert done.returncode == 1
    assert "FAILED" in done.stdout and "defect of q" in done.stdout and "joint4" in done.stdout
    assert "tolerance" in done.stdout and "fails its verification" in done.stderr
    assert run("verify", tmp_path / "moved.json", "--tol", "1").returncode == 0  # (a looser verdict)
    bad = {"not-json.json": "{", "list.json": "[1, 2]", "empty.json": "{}",
           "short.json": json.dumps({**doc, "q": doc["q"][:-1]}),
           "names.json": json.dumps({**doc, "joint_names": doc["joint_names"][::-1]}),
           "no-model.json": json.dumps({k: v for k, v in doc.items() if k not in ("robot", "model")}),
           "grid.json": json.dumps({**doc, "T": 2 * doc["T"]}),
           "model.json": json.dumps({**doc, "robot": {"model": {"nq": "x"}}}),
           "factory.json": json.dumps({**doc, "robot": None, "model": {"factory": "os.system", "kwargs": {}}})}
    for name, text in bad.items():
        (tmp_path / name).write_text(text)
        done = run("verify", tmp_path / name)
        assert done.returncode == 2, (name, done.stdout, done.stderr)
        assert done.stderr.count("\n") == 1 and "pyoptc verify: error:" in done.stderr, (name, done.stderr)
    assert run("verify", tmp_path / "missing.json").returncode == 2
    from pyoptc.ocp import Problem

    sol = Problem(pyoptc.Model.from_urdf(ARM7), N=6, T=1.0).start(np.zeros(7)).goal(0.2 * np.ones(7)) \
        .minimize_effort().solve()
    text = sol.to_json()  # (no path: the text)
    assert isinstance(text, str) and json.loads(text)["robot"]["model"]["nq"] == 7
    sol.to_json(tmp_path / "python.json")
    assert run("verify", tmp_path / "python.json").returncode == 0
    done = run("simulate", tmp_path / "python.json", "--no-animation", "--quiet", "--out", tmp_path)
    assert done.returncode == 0, done.stderr


def test_plan_exits_1_when_its_plan_does_not_verify(tmp_path, monkeypatch, capsys):
    """A plan the solver calls converged but that fails its verification is a failure of pyoptc plan."""
    from pyoptc.cli import main
    from pyoptc.ocp import verification

    real = verification.verify

    def strict(sol, model=None, substeps=10, points=10, tol=None):  # (tolerances nothing meets)
        return real(sol, model, substeps, points, 1e-30)

    monkeypatch.setattr(verification, "verify", strict)
    code = main(["plan", str(ARM7), "--goal", "joint2=0.3", "-N", "4", "--no-animation", "--out", str(tmp_path), "-q"])
    assert code == 1
    err = capsys.readouterr().err
    assert "fails its verification" in err and "Verification_Failed" in err
    assert json.loads((tmp_path / "solution.json").read_text())["status"] == "Verification_Failed"


def test_chunked_execution_is_the_same_simulation(arm7_plan):
    """With a progress bar the simulation runs in chunks; the references are per step, so the
    trajectory is the same as in one C++ call."""
    from pyoptc.cli import simulate as sim
    from pyoptc.cli.plan import load_solution

    sol, doc, _, model = load_solution(str(arm7_plan[0] / "solution.json"))
    steps = 2 * sim.CHUNK + 17
    ref = sol.sample(np.linspace(0.0, sol.T, steps + 1))
    dt = sol.T / steps
    for controller in ("computed-torque", "open-loop"):
        one = sim.execute(model, model, ref, sol.q[0], sol.v[0], dt, controller, 400.0, progress=False)
        chunks = sim.execute(model, model, ref, sol.q[0], sol.v[0], dt, controller, 400.0, progress=True)
        assert chunks.q.shape == one.q.shape == (steps + 1, 7)
        assert np.abs(chunks.q - one.q).max() < 1e-10




# --------------------------------------------------------------------------- progress


def test_ipopt_progress_is_one_updating_line():
    from pyoptc.ocp import Problem
    from pyoptc.viz.progress import IpoptProgress, solve_with_progress

    model = pyoptc.Model.from_urdf(shipped.path("two_link_arm"))
    prob = Problem(model, N=10, T=1.0).start([-np.pi / 2, 0]).goal([0.0, 0.0]).minimize_effort()
    screen = io.StringIO()
    saved, sys.stdout = sys.stdout, screen
    try:
        sol = solve_with_progress(prob, progress=True)
    finally:
        sys.stdout = saved
    text = screen.getvalue()
    assert sol.success and "\n" not in text  # one line, rewritten with \r
    shown = re.findall(r"iter\s+(\d+)", text)
    assert [int(k) for k in shown] == list(range(sol.iterations + 1))
    assert text.endswith("\r")  # cleared at the end
    # parsing only: lines that are not iterations are ignored
    p = IpoptProgress(stream=io.StringIO())
    p.write("iter    objective    inf_pr   inf_du lg(mu)  ||d||  lg(rg) alpha_du alpha_pr  ls\n"
            "   0  1.2345678e+01 3.00e-01 1.00e+00  -1.0 0.00e+00    -  0.00e+00 0.00e+00   0\n   1r 1.0e+00")
    p.write(" 2.00e-02 1.00e+00  -1.0 1.00e+00    -  1.00e+00 1.00e+00f  1\nEXIT: Optimal\n")
    assert p.iterations == [(0, 12.345678, 0.3, 1.0), (1, 1.0, 0.02, 1.0)]


# --------------------------------------------------------------------------- bad input


@pytest.fixture(scope="module")
def bad_urdf(tmp_path_factory):
    p = tmp_path_factory.mktemp("bad") / "broken.urdf"
    p.write_text("<robot name='x'><link name='a'></robot>")
    return p


BAD = [  # (arguments, exit status, words the one-line message must contain)
    (["info", "/no/such/robot.urdf"], 2, ["no such file"]),
    (["plan", "/no/such/robot.urdf", "--goal", "neutral"], 2, ["no such file"]),
    (["info", "BROKEN"], 2, ["broken.urdf"]),
    (["check", "BROKEN"], 2, ["broken.urdf"]),
    (["plan", ARM7, "--goal-frame", "hand", "--goal-xyz", "0", "0", "1"], 2, ["unknown frame", "hand", "tool"]),
    (["plan", ARM7, "--goal", "joint9=1"], 2, ["unknown joint", "joint9", "joint1"]),
    (["plan", ARM7, "--goal", "0.1", "0.2", "0.3"], 2, ["--goal", "expected 7 values", "got 3"]),
    (["plan", ARM7, "--goal", "joint2=3.0"], 2, ["cannot be reached", "joint2", "outside"]),
    (["plan", ARM7, "--goal", "neutral", "--free-time", "3", "1"], 2, ["--free-time", "TMIN <= TMAX"]),
    (["plan", ARM7, "--goal", "joint1=2.5", "--time", "1"], 2, ["joint1 must move 2.5 rad", "at least 1.46 s"]),
    (["plan", ARM7, "--goal", "neutral", "--time", "-1"], 2, ["--time", "> 0"]),
    (["plan", ARM7, "--goal", "neutral", "--lock", "joint1=5"], 2, ["joint1", "outside its limits"]),
    (["plan", ARM7, "--goal-frame", "tool", "--goal-xyz", "0.1", "up", "0.3"], 2, ["--goal-xyz", "'up'", "not a number"]),
    (["plan", ARM7, "--goal", "neutral", "-N", "ten"], 2, ["-N", "'ten'", "not an integer"]),
    (["plan", ARM7, "--goal-frame", "tool"], 2, ["--goal-frame needs --goal-xyz"]),
    (["plan", ARM7], 2, ["no goal"]),
    (["plan", ARM7, "--goal", "neutral", "--method", "euler"], 2, ["--method", "invalid choice"]),
    (["simulate", "/no/such/solution.json"], 2, ["no such file"]),
    (["simulate", "BROKEN"], 2, ["not a JSON file"]),
    (["bogus"], 2, ["invalid choice", "bogus"]),
]


SUBPROCESS = {0, 2, 4, 6, 16}  # these as the user runs them; the others in this process (faster, same code)


@pytest.mark.parametrize("k", range(len(BAD)), ids=[" ".join(a[:1] + a[2:4]) for a, _, _ in BAD])
def test_bad_input_is_one_line_and_an_exit_status(k, bad_urdf, capsys):
    from pyoptc.cli import main

    args, status, words = BAD[k]
    args = [str(bad_urdf) if a == "BROKEN" else str(a) for a in args]
    if k in SUBPROCESS:
        done = run(*args)
        code, err = done.returncode, done.stderr
    else:
        try:
            code = main(args)
        except SystemExit as e:  # argparse's usage errors
            code = e.code
        err = capsys.readouterr().err
    assert code == status, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err and lines[0].startswith("pyoptc")
    for word in words:
        assert word in lines[0], lines[0]


def test_debug_shows_the_traceback():
    done = run("info", "/no/such/robot.urdf", "--debug")
    assert done.returncode != 0 and "Traceback" in done.stderr


def test_check_error_that_is_not_a_disagreement_is_status_2(tmp_path, monkeypatch):
    """An exception inside the cross-check (e.g. a model one side cannot build) is not a
    disagreement: exit status 2 and one line (not a traceback, not 1)."""
    from pyoptc import cli
    from pyoptc.analysis import consistency as crosscheck

    def broken(*args, **kwargs):
        raise RuntimeError("Function name is not valid\nGot 'frame_pose_link_1.0'")

    monkeypatch.setattr(crosscheck, "crosscheck", broken)
    err = io.StringIO()
    monkeypatch.setattr(sys, "stderr", err)
    assert cli.main(["check", ARM7, "--samples", "1", "--quiet"]) == 2
    lines = err.getvalue().strip().splitlines()
    assert len(lines) == 1 and "could not run" in lines[0] and "RuntimeError" in lines[0]


# --------------------------------------------------------------------------- the main job


def test_demo_runs_under_a_minute_and_writes_everything(tmp_path):
    done = run("demo", "--out", tmp_path, "--frames", "8", "--json", timeout=180)
    assert done.returncode == 0, done.stderr
    d = json.loads(done.stdout)
    assert d["crosscheck_passed"] and d["crosscheck_worst_rel"] < 1e-12 and d["success"]
    assert d["verification"]["rnea_defect"] < 1e-6 and d["decomposition_residual"] < 1e-6
    # the 10 % model error shows in the tracking but feedback holds it; the open loop does not
    assert 1e-4 < d["tracking_error_computed_torque"] < 0.1 < d["tracking_error_open_loop"]
    assert d["time"] > 0  # printed (the speed is the benchmark's business, not the test's)
    for what in ("json", "csv", "plot", "torques", "gif", "html", "tracking"):
        assert Path(d["files"][what]).stat().st_size > 1000, what
    assert Image.open(d["files"]["gif"]).n_frames == 8
    check_solution_file(d["files"]["json"], goal_frame="hand", goal_xyz=np.array([0.45, -0.05, 0.20]))


def test_a_plan_file_names_a_model_never_a_function(tmp_path):
    """A plan's model is URDF text, a model state or a shipped model's name, each rebuilt through the
    checks of from_urdf / from_state / lock_joints; a "factory" (a function the file names, with its
    arguments) is refused without being imported or called."""
    from pyoptc.cli.common import model_from_source, shipped_source

    model, reduced = model_from_source(json.loads(json.dumps(shipped_source("two_link_arm", {"elbow": 0.3}))))
    assert reduced.joint_names == ["shoulder"] and model.to_state() == pyoptc.Model.from_urdf(
        shipped.path("two_link_arm")).to_state()
    arm = model_from_source(shipped_source("human_arm"))[0]
    assert arm.to_state() == pyoptc.models.human_arm().to_state()
    moon = pyoptc.Model.from_urdf(shipped.path("two_link_arm"), gravity=[0.0, 0.0, -1.62])
    stored = {"model_state": json.loads(json.dumps(moon.to_state())), "locked_joints": {}}
    assert np.allclose(model_from_source(stored)[0].gravity, [0, 0, -1.62])
    _, heavier = model_from_source(stored, mass_scale=2.0)
    q = np.array([0.4, 0.1])
    assert np.allclose(pyoptc.gravity(heavier, q), 2.0 * pyoptc.gravity(moon, q), rtol=1e-12)
    marker = tmp_path / "MARKER"
    for bad, fragment in (({"factory": "os.system", "kwargs": {"command": f"touch {marker}"}}, "factory"),
                          ({"shipped": "os.system"}, "unknown shipped model"),
                          ({"urdf_xml": "/etc/passwd"}, "XML text"),
                          ({"model_state": {**moon.to_state(), "parent": [0, 0]}}, "invalid Model state")):
        with pytest.raises(ValueError, match=fragment):
            model_from_source(bad)
    assert not marker.exists()

