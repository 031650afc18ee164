"""The stick-figure geometry (pyoptc.viz.animation) against frame_pose, and the self-contained HTML page
(pyoptc.viz.html_viewer) in real headless Chromium: it loads without errors, the slider position in
the URL is applied, and screenshots at two slider positions differ."""
from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import pyoptc
from pyoptc import models as shipped
from pyoptc.viz.animation import effector_frame, skeleton
from pyoptc.viz.html_viewer import write_html
from browser import chromium, needs_chromium, page_of



def swing(K: int = 41):
    """The shipped arm7 swinging its shoulder and elbow: t (K,), q (K, 7)."""
    model = pyoptc.Model.from_urdf(shipped.path("arm7"))
    t = np.linspace(0.0, 2.0, K)
    q = np.zeros((K, 7))
    q[:, 0] = 1.2 * t
    q[:, 1] = 0.8 * np.sin(1.5 * t)
    q[:, 3] = 1.4 * t / 2.0
    return model, t, q


def test_skeleton_points_are_the_frame_origins():
    model, t, q = swing(5)
    sk = skeleton(model, t, q, goal=[0.3, 0.2, 0.5])
    assert sk.names[0] == model.root_link and sk.names[sk.effector] == "tool" == effector_frame(model)
    for i, name in enumerate(sk.names):
        for k in range(len(t)):
            assert np.allclose(sk.points[k, i], pyoptc.frame_pose(model, q[k], name)[:3, 3], atol=1e-12)
    # a chain: every point but the root is the child of one segment, and the segments link
    # consecutive joints at the link lengths of the URDF (0.15 base, then 0.19 / 0.21 ...)
    assert sorted(sk.segments[:, 1].tolist()) == list(range(1, len(sk.names)))
    lengths = np.linalg.norm(sk.points[0, sk.segments[:, 1]] - sk.points[0, sk.segments[:, 0]], axis=1)
    assert np.allclose(lengths, [0.15, 0.19, 0.21, 0.19, 0.21, 0.19, 0.08, 0.05], atol=1e-12)
    centre, half = sk.bounds()
    assert np.all(np.abs(sk.points - centre).max(axis=(0, 1)) <= half)


def test_page_is_self_contained_and_holds_the_trajectory(tmp_path):
    model, t, q = swing()
    sk = skeleton(model, t, q)
    tau = pyoptc.gravity(model, q)
    page = write_html(sk, tmp_path / "p.html", t, tau, model.joint_names, model.effort_limit, title="a <b> test")
    text = page.read_text()
    assert not re.search(r"<script[^>]*\bsrc=|<link[^>]*href=|https?://", text)  # nothing to fetch
    assert "a &lt;b&gt; test" in text
    data = json.loads(re.search(r'<script id="data" type="application/json">(.*?)</script>', text, re.S).group(1))
    assert np.allclose(data["points"], sk.points, atol=1e-5) and np.allclose(data["torque"]["tau"], tau, atol=1e-6)
    assert data["torque"]["limits"] == [float(x) for x in model.effort_limit]


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    folder = tmp_path_factory.mktemp("viewer")
    model, t, q = swing()
    sk = skeleton(model, t, q, goal=[0.3, 0.2, 0.5])
    return write_html(sk, folder / "motion.html", t, pyoptc.gravity(model, q), model.joint_names,
                      model.effort_limit, title="swing"), len(t)


@needs_chromium
def test_page_runs_in_chromium_without_errors(page, tmp_path):
    path, K = page
    done = chromium(tmp_path, path.as_uri() + "?t=0.5", "--dump-dom")
    assert done.returncode == 0, done.stderr[-2000:]
    dom = done.stdout
    assert 'data-ready="yes"' in dom and 'data-errors="yes"' not in dom and '<div id="errors"></div>' in dom, dom[-2000:]
    assert f'data-frame="{round(0.5 * (K - 1))}"' in dom  # the URL's slider position was applied
    assert "Uncaught" not in done.stderr
    turned = chromium(tmp_path, path.as_uri() + "?t=0.5&drag=100,-20", "--dump-dom").stdout
    az, el = (float(x) for x in re.search(r'data-view="([^"]+)"', dom).group(1).split(","))
    az2, el2 = (float(x) for x in re.search(r'data-view="([^"]+)"', turned).group(1).split(","))
    assert (az2 - az, el2 - el) == pytest.approx((1.0, -0.2), abs=1e-3)  # 0.01 rad per pixel


@needs_chromium
def test_errors_in_the_page_are_seen(page, tmp_path):
    """The check above can fail: a page whose script throws is reported."""
    path, _ = page
    broken = tmp_path / "broken.html"
    broken.write_text(path.read_text().replace('"segments":', '"segments_renamed":'))
    dom = chromium(tmp_path, broken.as_uri(), "--dump-dom").stdout
    assert 'data-errors="yes"' in dom and 'data-ready="yes"' not in dom


@needs_chromium
def test_screenshots_at_two_slider_positions_differ(page, tmp_path):
    path, _ = page
    shots = []
    for query in ("t=0", "t=1", "t=0&drag=120,40"):
        png = tmp_path / f"shot_{len(shots)}.png"
        done = chromium(tmp_path, path.as_uri() + f"?{query}", f"--screenshot={png}")
        assert done.returncode == 0 and png.is_file(), done.stderr[-2000:]
        shots.append(np.asarray(Image.open(png).convert("RGB"), dtype=float))
    assert shots[0].shape == (640, 1040, 3)
    scene = (slice(40, 560), slice(10, 540))  # the 3-D canvas
    assert np.abs(shots[0][scene] - shots[1][scene]).mean() > 0.5  # the arm moved
    # the same instant seen after a mouse drag (the page's own mouse handlers): the view turned,
    # the torque plots beside it did not change
    assert np.abs(shots[0][scene] - shots[2][scene]).mean() > 0.5
    plots = (slice(60, 600), slice(560, 990))  # beside the scene
    assert shots[0][plots].min() < 100  # drawn (dark curves and labels), not blank
    assert np.abs(shots[0][plots] - shots[2][plots]).max() == 0
    assert np.abs(shots[0][plots] - shots[1][plots]).max() > 0  # the time cursor moved


def test_solution_to_html_and_animate(tmp_path):
    from pyoptc.ocp import Problem

    model = pyoptc.Model.from_urdf(shipped.path("two_link_arm"))
    target = np.array([1.2, 0.0, 0.9])
    sol = Problem(model, N=12, T=2.0).start([-np.pi / 2, 0.0]).goal(frame="tool", position=target) \
        .minimize_effort().solve()
    assert sol.success
    text = sol.to_html(tmp_path / "s.html").read_text()
    data = json.loads(re.search(r'<script id="data" type="application/json">(.*?)</script>', text, re.S).group(1))
    assert data["names"][data["effector"]] == "tool"
    assert np.allclose(data["points"][-1][data["effector"]], target, atol=1e-5)
    assert np.allclose(data["goal"], target) and np.allclose(data["torque"]["tau"], sol.points()["tau"], atol=1e-6)
    gif = Image.open(sol.animate(tmp_path / "s.gif", frames=3, size=200))
    assert gif.n_frames == 3 and gif.size == (200, 200)


def test_a_floating_base_plan_shows_its_actuated_joints_under_their_own_names(tmp_path):
    """The hopper (a floating base + one prismatic leg): the page plots the one actuated column (not the base's
    six rows, which no motor drives) under the leg's name, in N (a prismatic joint's force, not N m); the
    names are drawn in full (the page measured and sliced them to 10 characters before)."""
    from small_problems import hopper
    from pyoptc.ocp import Problem

    model = hopper()
    q0 = np.concatenate([[0.0, 0.0, 0.3], [0, 0, 0, 1], [0.0]])
    prob = Problem(model, N=4, T=0.4).start(q0).goal(frame="body", position=[0.0, 0.0, 0.29])
    prob.contact("foot", phases=[(0.0, 0.4)], friction=0.8)
    sol = prob.minimize_effort(1.0).minimize_contact_forces(1e-3).solve()
    assert sol.success, sol.message
    data = page_of(sol.to_html(tmp_path / "hop.html"))["torque"]
    assert data["joint_names"] == ["body_to_leg"] and data["units"] == ["N"]
    assert np.allclose(data["tau"], sol.points()["tau"][:, 6:], atol=1e-6) and data["limits"] == [200.0]
    template = (Path(pyoptc.__file__).parent / "viz" / "viewer_template.html").read_text()
    assert ".slice(0, 10)" not in template and "measureText" in template
    with pytest.raises(ValueError, match="columns but 2 names"):
        write_html(skeleton(model, sol.t, sol.q), tmp_path / "x.html", sol.t, sol.tau, ["a", "b"])


def test_locked_joints_are_drawn_fixed_on_the_chain(tmp_path):
    """A plan with locked joints is drawn on the full model: each locked link stays on its own segment of the
    chain at its locked angle (on the reduced model the merged links hung from one body origin, a fan)."""
    from pyoptc.ocp import Problem
    from robots import ROBOTS_DIR

    ur5 = pyoptc.Model.from_urdf(str(ROBOTS_DIR / "ur_description/urdf/ur5_robot.urdf"))
    locked = {"wrist_2_joint": 0.7, "wrist_3_joint": -0.4}
    prob = Problem(ur5, N=6, T=1.0, locked_joints=locked)
    prob.start([0.0, -1.2, 1.5, -1.8]).goal([0.4, -1.0, 1.2, -1.5]).minimize_effort()
    sol = prob.solve()
    assert sol.success, sol.message
    from pyoptc.viz.animation import solution_skeleton

    sk = solution_skeleton(sol, samples=5)
    parent = {sk.names[c]: sk.names[p] for p, c in sk.segments}
    assert parent["wrist_3_link"] == "wrist_2_link" and parent["wrist_2_link"] == "wrist_1_link"
    full = sol.full_q(sol.sample(sk.t).q)
    for i, name in enumerate(sk.names):
        assert np.allclose(sk.points[:, i], pyoptc.frame_pose(ur5, full, name)[:, :3, 3], atol=1e-12)
    data = page_of(sol.to_html(tmp_path / "ur5.html"))
    assert data["torque"]["joint_names"] == sol.joint_names and data["torque"]["units"] == ["N m"] * 4
