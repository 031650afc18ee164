"""The legged examples (examples/legged_common.py): Solo12 jump and Talos squat solve, verify, and
the forward and inverse forms agree; the shared checks are checked against Pinocchio."""
import sys
from pathlib import Path

import numpy as np
import pytest

import pyoptc

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "examples"))
import legged_common as lc  # noqa: E402

pin = pytest.importorskip("pinocchio")

JUMP_N = 20    # 0.05 s knots: the phase boundaries 0.4 and 0.6 s are knots
SQUAT_N = 10
TOL = 1e-6
# [m] slip and penetration of a foot at the midpoints (the integration error of these N; 0.08 and 1.2 mm
# measured): at the knots, TOL
JUMP_MIDPOINT_SLIP = 2e-4
SQUAT_MIDPOINT_SLIP = 2e-3


def pinocchio_model(legged):
    return pin.buildModelFromUrdf(str(legged.urdf), pin.JointModelFreeFlyer())


@pytest.mark.parametrize("legged", [lc.solo12_jump(), lc.talos_squat()], ids=["solo12", "talos"])
def test_standing_configuration_puts_the_feet_on_the_ground(legged):
    """q0 from the SRDF state: joints as the SRDF says, feet at z = 0 by Pinocchio's kinematics,
    Pinocchio reading its joints in its own order."""
    model, q0 = lc.load(legged)
    rmodel = pinocchio_model(legged)
    data = rmodel.createData()
    state = lc.srdf_state(legged.srdf, legged.state)
    names = list(model.joint_names)
    qp = np.zeros(rmodel.nq)
    qp[:7] = q0[:7]
    for j in range(2, rmodel.njoints):
        name = rmodel.names[j]
        qp[rmodel.joints[j].idx_q] = q0[7 + names.index(name)]
        if name in state:
            assert q0[7 + names.index(name)] == state[name][0]
    pin.framesForwardKinematics(rmodel, data, qp)
    heights = [data.oMf[rmodel.getFrameId(foot)].translation[2] for foot in legged.feet]
    assert min(heights) == pytest.approx(0.0, abs=1e-12)
    assert max(heights) < 1e-6  # symmetric robots: every foot touches
    assert q0[2] > 0.1


def test_motion_quality_sees_a_wrong_force():
    """The independent check can fail: a standing robot held by forces that do (not) balance it."""
    legged = lc.solo12_jump()
    model, q0 = lc.load(legged)
    K = 3
    t = np.array([0.0, 0.1, 0.2])
    q, v, a = np.tile(q0, (K, 1)), np.zeros((K, model.nv)), np.zeros((K, model.nv))
    # static balance by least squares: g(q) = S^T tau + sum J_c^T f, unknowns tau (12) and f (4 x 3)
    J = np.vstack([pyoptc.frame_jacobian(model, q0, foot)[:3] for foot in legged.feet])  # world_aligned
    A = np.hstack([np.vstack([np.zeros((6, 12)), np.eye(12)]), J.T])
    x, *_ = np.linalg.lstsq(A, pyoptc.gravity(model, q0), rcond=None)
    tau = np.tile(x[:12], (K, 1))
    forces = {foot: np.tile(x[12 + 3 * i:15 + 3 * i], (K, 1)) for i, foot in enumerate(legged.feet)}
    good = lc.motion_quality(model, legged, t, q, v, a, tau, forces)
    assert good["dynamics"] < 1e-9 and good["slip"] == 0 and good["penetration"] < 1e-12
    bad = lc.motion_quality(model, legged, t, q, v, a, tau, {k: 1.1 * f for k, f in forces.items()})
    assert bad["dynamics_base"] > 0.1 * 9.81 * 0.1  # 10 % of the weight of a 2.5 kg robot is missing
    sideways = {k: f + [100.0, 0.0, 0.0] for k, f in forces.items()}
    assert lc.motion_quality(model, legged, t, q, v, a, tau, sideways)["cone"] > 50.0


def check_solution(prob, model, q0, legged, sol, goal_shift, midpoint_slip):
    """midpoint_slip [m]: the bound on a foot's slip and penetration at the Hermite-Simpson midpoints, where
    the contacts are not held (DIRCON: the integration error); at the knots they are (motion_quality)."""
    assert sol.success, sol.status
    ver = sol.verify()
    assert ver.rnea_defect <= TOL and ver.base_residual <= TOL and ver.quaternion_norm_error <= 1e-9, ver
    for frame, c in ver.contact.items():
        assert c["cone_margin"] >= -TOL and c["normal_force_min"] >= -TOL, (frame, c)
        assert c["slip"] <= midpoint_slip and c["penetration"] <= midpoint_slip, (frame, c)
    quality = lc.motion_quality(model, legged, **lc.full_trajectory(model, prob, sol))
    assert quality["dynamics"] <= TOL, quality
    for key in ("slip", "penetration", "lift", "cone", "unilateral", "force_in_flight"):
        assert quality[key] <= TOL, (key, quality)
    assert np.allclose(quality["final_base"], q0[:3] + goal_shift, atol=TOL)
    return quality


@pytest.fixture(scope="module")
def jump():
    prob, model, q0, legged = lc.jump_problem(JUMP_N)
    return prob, model, q0, legged, prob.solve(form="inverse")


def test_solo12_jump(jump):
    prob, model, q0, legged, sol = jump
    check_solution(prob, model, q0, legged, sol, [lc.JUMP_LENGTH, 0.0, 0.0], JUMP_MIDPOINT_SLIP)
    flight = ~lc.in_contact(legged, sol.t)
    assert flight.any()
    for foot in legged.feet:  # it really jumps: no force on any foot during the flight
        assert np.all(sol.contact_forces[foot][flight] == 0.0)


def test_solo12_jump_executed_in_the_contact_simulator_lands_where_planned(jump):
    """sol.track(): the planned torques plus joint PD (kp = CONTACT_KP), the feet point contacts with mu = 0.7 in
    pyoptc.simulate. Measured with this plan (N = 20, dt = 1 ms): the base ends 24 mm from the planned end (the
    example's N = 50 plan: 3.2 mm), the front feet touch down within 8 ms of the plan, 2 and 11 mm from where it puts
    them. The hind feet carry almost nothing in the plan's landing (it holds them on the ground with ~0 force until
    t = 0.9 s), so in the run they land late or stay up: not checked. The bound is the issue's 5 cm: this plan's
    error between its 0.05 s knots (0.8 N on the base) is what the joint PD cannot remove; the front feet's
    landing within 2 cm and 20 ms."""
    prob, model, q0, legged, sol = jump
    run = sol.track()
    d = run.deviations
    assert np.linalg.norm(d.landing) < 0.05, str(d)
    assert np.linalg.norm(run.q[-1, :3] - (q0[:3] + [lc.JUMP_LENGTH, 0.0, 0.0])) < 0.05
    for foot in ("FL_FOOT", "FR_FOOT"):
        (planned, executed), = d.touchdown[foot]
        assert abs(executed - planned) < 0.02 and d.foot_landing[foot][0] < 0.02, str(d)
    flight = (run.t > 0.45) & (run.t < 0.55)  # it jumps: no foot on the ground mid-flight
    assert not run.contact_active[flight].any()
    before = run.t < 0.35  # the feet carry the robot before the push (the plan unloads FR_FOOT to ~0 at 0.35 s)
    assert np.all(run.contact_forces[before, :, 2].sum(axis=1) > 0.5 * model.total_mass * 9.81)


def test_solo12_jump_forward_form_same_cost(jump):
    prob, model, q0, legged, inverse = jump
    forward = prob.solve(form="forward", guess=inverse)
    check_solution(prob, model, q0, legged, forward, [lc.JUMP_LENGTH, 0.0, 0.0], JUMP_MIDPOINT_SLIP)
    assert forward.cost == pytest.approx(inverse.cost, rel=1e-6)


@pytest.fixture(scope="module")
def squat():
    prob, model, q0, legged = lc.squat_problem(SQUAT_N)
    return prob, model, q0, legged, prob.solve(form="inverse")


def test_talos_squat(squat):
    prob, model, q0, legged, sol = squat
    quality = check_solution(prob, model, q0, legged, sol, [0.0, 0.0, -lc.SQUAT_DEPTH], SQUAT_MIDPOINT_SLIP)
    assert np.isfinite(quality["dynamics"])  # the locked rows are skipped, the others checked
    for foot in legged.feet:
        assert sol.contact_forces[foot].shape == (SQUAT_N + 1, 6)
    # at rest at both ends: the vertical impulse of the soles is the weight's, m g T (Pinocchio's
    # mass), by Simpson's rule on the knots and midpoints (the quadrature of Hermite-Simpson)
    fz = sum(f[:, 2] for f in sol.contact_forces.values())
    fz_mid = sum(f[:, 2] for f in sol.contact_forces_mid.values())
    impulse = np.sum(np.diff(sol.t) / 6 * (fz[:-1] + 4 * fz_mid + fz[1:]))
    weight = pin.computeTotalMass(pinocchio_model(legged)) * 9.81
    assert impulse == pytest.approx(weight * legged.T, rel=1e-3)


def test_talos_squat_sampled_through_its_knots_also_from_json(squat, tmp_path):
    """The soles are held at the knots with a velocity slack in the Simpson quadrature of q (DIRCON): its
    angular rows turn the base, so Solution.sample's Lie-group step takes it (velocity_slack_mid) to reach
    each knot's and midpoint's quaternion, also for a plan read back from JSON."""
    prob, model, q0, legged, sol = squat
    assert sol.velocity_slack_mid.shape == (SQUAT_N, sol.v.shape[1])
    assert np.abs(sol.velocity_slack_mid[:, 3:6]).max() > 1e-6  # (a base turning slack: the check can fail)
    path = tmp_path / "squat.json"
    sol.to_json(path)
    loaded = type(sol).from_json(path, model=sol.model)
    h = sol.T / sol.N
    for plan in (sol, loaded):
        ends = plan.sample(np.arange(1, plan.N + 1) * h * (1 - 1e-15)).q  # s -> 1 in each interval
        assert np.abs(ends - sol.q[1:]).max() < 1e-9
        assert np.abs(plan.sample(sol.t_mid).q - sol.q_mid).max() < 1e-9


def test_talos_squat_forward_form_same_cost(squat):
    prob, model, q0, legged, inverse = squat
    forward = prob.solve(form="forward", guess=inverse)
    check_solution(prob, model, q0, legged, forward, [0.0, 0.0, -lc.SQUAT_DEPTH], SQUAT_MIDPOINT_SLIP)
    assert forward.cost == pytest.approx(inverse.cost, rel=1e-6)


def test_examples_run_from_another_folder(tmp_path):
    """The example scripts' command line: small N, --out, run from a folder that is not the repo."""
    import subprocess

    script = Path(__file__).resolve().parents[2] / "examples" / "legged_solo12_jump.py"
    done = subprocess.run([sys.executable, str(script), "--N", "10", "--out", str(tmp_path / "out"),
                           "--no-animation"], cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "cost" in done.stdout and (tmp_path / "out" / "solo12_jump.png").stat().st_size > 10_000
