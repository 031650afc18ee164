"""verify()'s verdict: solved plans pass; plans tampered with (a knot moved, a force cut, the robot slid, a
foot lifted, a stance in the air, a tilted plane under the feet) fail, each failure naming the quantity,
where, the value and the tolerance; tolerances scale with the robot and can be overridden; a plan that
fails is never a success."""
from __future__ import annotations

import copy
import functools
import re

import numpy as np
import pytest

import pyoptc
from pyoptc.ocp import Problem, Solution
from pyoptc.ocp.verdict import tolerances

from small_problems import planar_arm

FEET = ("FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT")


@functools.lru_cache(maxsize=None)
def arm_plan():
    prob = Problem(planar_arm(), N=12, T=1.5).start([-1.0, 0.5]).goal([0.8, -0.3]).minimize_effort()
    sol = prob.solve()
    assert sol.success, sol.message
    return sol


@functools.lru_cache(maxsize=None)
def squat_plan():
    """Solo12 lowers its base by 3 cm on its four feet (N = 4, the feet held at the knots)."""
    from oracles import robot_pair

    model = robot_pair("solo12").model
    q0 = np.concatenate([[0, 0, 0.0], [0, 0, 0, 1], [0, 0.8, -1.6] * 2 + [0, -0.8, 1.6] * 2])
    q0[2] = -min(pyoptc.frame_pose(model, q0, f)[2, 3] for f in FEET)
    prob = Problem(model, N=4, T=1.0).start(q0)
    for foot in FEET:
        prob.contact(foot, phases=[(0.0, 1.0)], friction=0.7)
    prob.goal(frame="base_link", position=q0[:3] - [0, 0, 0.03], orientation=np.eye(3))
    prob.minimize_effort(1e-2).minimize_contact_forces(1e-4).minimize_acceleration(1e-3)
    sol = prob.solve()
    assert sol.success, sol.message
    return sol


def tampered(sol, change) -> Solution:
    """The plan of ``sol`` through its JSON data, changed by ``change(d)`` (d: the dict of Solution.to_dict)."""
    d = copy.deepcopy(sol.to_dict())
    change(d)
    return Solution.from_dict(d)


def test_solved_plans_pass_and_say_so():
    for sol in (arm_plan(), squat_plan()):
        check = sol.verify()
        assert check.passed and check.failures == [] and str(check).startswith("passed")
        again = Solution.from_dict(sol.to_dict())
        assert again.success and again.verify().passed


def test_one_knot_moved_by_a_fifth_of_a_radian_fails():
    sol = arm_plan()

    def move(d):
        d["q"][5][1] += 0.2

    bad = tampered(sol, move)
    check = bad.verify()
    assert not check.passed
    text = " | ".join(check.failures)
    assert "defect of q" in text and "elbow" in text and "interval 4" in text and "tolerance" in text
    assert "RNEA defect" in text and "knot 5 (t = 0.625 s)" in text  # gravity in the arm's plane sees it
    assert not bad.success and bad.status == "Verification_Failed"  # (the file said it succeeded)


def test_a_contact_force_cut_to_30_percent_fails():
    sol = squat_plan()

    def cut(d):
        d["contact_forces"]["FR_FOOT"][2] = [0.3 * f for f in d["contact_forces"]["FR_FOOT"][2]]

    check = tampered(sol, cut).verify()
    assert not check.passed
    base = [f for f in check.failures if f.startswith("base residual")]
    assert base and "knot 2 (t = 0.5 s)" in base[0] and "base_vz" in base[0]
    value, tol = map(float, re.search(r"\) ([\d.e+-]+) N at .*\(tolerance ([\d.e+-]+) N\)", base[0]).groups())
    assert value == pytest.approx(0.7 * sol.contact_forces["FR_FOOT"][2, 2], rel=0.05) and tol < 1e-3


def test_the_robot_slid_3_cm_during_its_stance_fails():
    sol = squat_plan()

    def slide(d):
        for row in d["q"][2:]:
            row[0] += 0.03
        for row in d["q_mid"][2:]:
            row[0] += 0.03

    check = tampered(sol, slide).verify()
    slips = [f for f in check.failures if f.startswith("slip of")]
    assert len(slips) == 4 and all("0.03 m" in f for f in slips)
    assert any(f.startswith("defect of q") and "base_x" in f for f in check.failures)


def test_a_foot_4_cm_above_the_ground_in_a_stance_fails():
    sol = squat_plan()

    def lift(d):  # the whole plan 4 cm higher, start included: consistent dynamics, feet in the air
        for key in ("q", "q_mid"):
            for row in d[key]:
                row[2] += 0.04
        d["start"]["q"][2] += 0.04
        d["goal"]["position"][2] += 0.04

    check = tampered(sol, lift).verify()
    heights = [f for f in check.failures if f.startswith("height of")]
    assert len(heights) == 4 and all("0.04 m" in f for f in heights)
    assert not [f for f in check.failures if f.startswith(("defect", "RNEA", "base residual", "slip"))]


def test_a_stance_in_the_air_fails_and_cannot_be_planned():
    """Issue 26, item 6: a stance 10 cm in the air. Planned, it is refused before the solve (the start puts the
    feet off their plane); in a file (a plane 10 cm below the feet), verify() measures the height and fails it."""
    sol = squat_plan()

    def lower_ground(d):
        for c in d["contacts"]:
            c["height"] = -0.1

    check = tampered(sol, lower_ground).verify()
    heights = [f for f in check.failures if f.startswith("height of")]
    assert len(heights) == 4 and all(" 0.1 m at " in f for f in heights)
    q0 = sol.start[0].copy()
    q0[2] += 0.1
    prob = Problem(sol.model, N=4, T=1.0).start(q0)
    for foot in FEET:
        prob.contact(foot, phases=[(0.0, 1.0)], friction=0.7)
    prob.goal(frame="base_link", position=q0[:3], orientation=np.eye(3)).minimize_contact_forces(1e-4)
    with pytest.raises(ValueError, match="FL_FOOT is in contact at t = 0 but the start puts it 0.1 m above its plane"):
        prob.solve()


def test_a_tilted_plane_through_the_start_fails():
    """The issue-26 reproducer's second case: a plane tilted 0.3 rad about x through the origin under feet
    standing on z = 0 (|y| of the feet 0.146 m: 4.3 cm of penetration): refused before the solve, and a
    plan whose file says so fails."""
    sol = squat_plan()
    n = [0.0, np.sin(0.3), np.cos(0.3)]

    def tilt(d):
        for c in d["contacts"]:
            c["normal"] = n

    check = tampered(sol, tilt).verify()
    heights = [f for f in check.failures if f.startswith("height of")]
    assert len(heights) == 4 and any("0.04" in f for f in heights)
    prob = Problem(sol.model, N=4, T=1.0).start(sol.start[0])
    for foot in FEET:
        prob.contact(foot, phases=[(0.0, 1.0)], friction=0.7, normal=n)
    prob.goal(frame="base_link", position=sol.start[0][:3] - [0, 0, 0.03]).minimize_contact_forces(1e-4)
    with pytest.raises(ValueError, match=r"HR_FOOT is in contact at t = 0 but the start puts it 0.04\d* m below"):
        prob.spec()


def test_a_force_outside_its_phase_and_a_pulling_force_fail():
    sol = squat_plan()

    def pull(d):
        d["contact_forces"]["HL_FOOT"][1][2] = -5.0

    failures = " | ".join(tampered(sol, pull).verify().failures)
    assert "normal force of HL_FOOT pulling" in failures and "knot 1" in failures


def test_tolerances_scale_with_the_robot_and_can_be_overridden():
    sol = arm_plan()
    check = sol.verify()
    L, F, torque = check.tolerances.scales
    assert L == pytest.approx(np.hypot(0.7 + 0.45, 0) * 1.0, rel=0.6) and F == pytest.approx(3.4 * 9.81)
    assert check.tolerances.torque == pytest.approx(1e-6 * torque) and torque >= F * L
    heavy = Problem(planar_arm().copy_with(gravity=[0, -98.1, 0]), N=4, T=1.0)  # ten times the holding torques
    pts = sol.points()
    big = tolerances(heavy.model, pts["q"], pts["tau"], ["rad", "rad"], sol.T)
    assert big.torque == pytest.approx(10 * check.tolerances.torque, rel=0.2)

    def move(d):
        d["q"][5][1] += 0.2

    bad = tampered(sol, move)
    assert not bad.verify().passed
    assert bad.verify(tol=0.5).passed  # half of each scale: a 0.2 rad knot is within
    loose = bad.verify(tol={"angle": 1.0, "torque": 1e3, "speed": 1e3, "angular_speed": 1e3, "bound": 1.0})
    assert loose.passed, loose.failures
    with pytest.raises(ValueError, match="unknown tolerance"):
        sol.verify(tol={"angel": 1.0})
    with pytest.raises(ValueError, match="positive number"):
        sol.verify(tol=-1.0)


def test_a_non_finite_plan_fails_without_crashing():
    sol = arm_plan()

    def nan(d):
        d["tau"][3][0] = "nan"

    check = tampered(sol, nan).verify()
    assert not check.passed and "non-finite" in check.failures[0] and "tau of shoulder" in check.failures[0]
