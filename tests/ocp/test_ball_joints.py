"""Ball joints in the OCP: each joint's quaternion integrated on its Lie group like the floating base's.

Oracles: MuJoCo's own RK4 on its ball joint (a spherical pendulum moving freely), the C++ simulator's
RK4 (a free-floating body with a ball-jointed arm), the conservation of momentum without gravity, and
the methods' orders (2 trapezoidal, 4 Hermite-Simpson) measured on the plans' rollout drift.
"""
import warnings

import numpy as np
import pytest

import pyoptc
from pyoptc.ocp import Problem, Solution

mujoco = pytest.importorskip("mujoco")

PENDULUM = """<mujoco><option gravity="0 0 -9.81" integrator="RK4" timestep="1e-4"/>
<worldbody><body name="rod" pos="0 0 1"><joint name="ball" type="ball"/>
<geom type="capsule" fromto="0 0 0 0 0 -0.5" size="0.02" mass="0"/>
<body name="bob" pos="0 0 -0.5"><geom type="sphere" size="0.05" mass="1"/></body></body></worldbody></mujoco>"""


def quaternion(angle, axis):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    return np.r_[np.sin(angle / 2) * axis, np.cos(angle / 2)]


def arm_with_ball(floating: bool, gravity):
    """A body, an arm on a ball joint, a hand on a revolute joint."""
    b = pyoptc.ModelBuilder(mass=2.0, com=[0, 0, 0], inertia=np.diag([0.02, 0.03, 0.04]))
    b.add_link("arm", parent="base", joint="spherical", xyz=[0.2, 0, 0], mass=0.5, com=[0.15, 0, 0],
               inertia=np.diag([1e-3, 4e-3, 4e-3]))
    b.add_link("hand", parent="arm", joint="revolute", axis=[0, 0, 1], xyz=[0.3, 0, 0], mass=1.0,
               com=[0.1, 0, 0], inertia=np.diag([1e-2, 2e-2, 2e-2]))
    return b.build(floating_base=floating, gravity=gravity)


@pytest.mark.parametrize("method, tol", [("trapezoidal", 5e-3), ("hermite-simpson", 1e-5)])
def test_free_spherical_pendulum_equals_mujoco(method, tol):
    """Minimum effort from a moving start with no goal: tau = 0, the free motion, which must end where
    MuJoCo's RK4 (dt = 1e-4) takes its ball joint (measured: 3e-7 Hermite-Simpson, N = 40)."""
    model = pyoptc.Model.from_mjcf(PENDULUM)
    q0, v0 = quaternion(0.6, [1, 0, 0]), np.array([0.0, 1.5, 2.0])
    sol = Problem(model, 40, 1.0, method=method).start(q0, v0).minimize_effort(1.0).solve()
    assert sol.success, sol.message
    assert np.abs(sol.tau).max() < 1e-6
    m = mujoco.MjModel.from_xml_string(PENDULUM)
    d = mujoco.MjData(m)
    d.qpos[:], d.qvel[:] = pyoptc.mjcf.to_mujoco_qpos(model, q0), pyoptc.mjcf.to_mujoco_qvel(model, q0, v0)
    for _ in range(10000):
        mujoco.mj_step(m, d)
    q_mujoco = pyoptc.mjcf.from_mujoco_qpos(model, d.qpos)
    q_mujoco *= np.sign(q_mujoco @ sol.q[-1])  # (q and -q: the same rotation)
    assert np.abs(sol.q[-1] - q_mujoco).max() < tol
    assert np.abs(np.linalg.norm(sol.q, axis=1) - 1).max() < 1e-8  # unit to the tolerance of the defects


@pytest.mark.parametrize("method, order", [("trapezoidal", 2), ("hermite-simpson", 4)])
def test_orders_with_a_ball_joint(method, order):
    """A reach to a goal quaternion and hand angle under gravity: the plan's end against the C++ RK4
    rollout of its own torques shrinks by ~2^order per halving of h (measured: 4.2, 4.1 trapezoidal;
    14.5, 12.2 Hermite-Simpson at N = 10, 20, 40)."""
    model = arm_with_ball(False, [0, 0, -9.81])
    q0, goal = np.array([0, 0, 0, 1, 0.0]), np.r_[quaternion(1.2, [0, 0.6, 0.8]), 0.7]
    drift = []
    for N in (10, 20, 40):
        sol = (Problem(model, N, 1.0, method=method).start(q0).goal(goal)
               .minimize_effort(1.0).minimize_acceleration(0.01).solve())
        assert sol.success, sol.message
        assert np.abs(sol.q[-1] - goal).max() < 1e-9
        q_rollout, _ = sol.rollout(substeps=40)
        drift.append(np.abs(q_rollout[-1] - sol.q[-1]).max())
    rates = np.array(drift[:-1]) / np.array(drift[1:])
    assert np.all(rates > 0.7 * 2 ** order), drift


def test_floating_base_and_ball_joint_conserve_momentum():
    """Without gravity a free-floating body whose arm swings on a ball joint keeps its momentum; the
    plan to where the C++ simulator's torque-free motion goes needs no torque and keeps h_G (both
    quaternions integrated; measured: tau 2.7e-5, h_G 1.3e-7 with Hermite-Simpson, N = 20)."""
    model = arm_with_ball(True, [0, 0, 0])
    q0 = np.zeros(model.nq)
    q0[6] = q0[10] = 1.0
    v0 = np.array([0.1, -0.2, 0.05, 0.3, -0.2, 0.4, 1.0, -0.5, 0.8, -1.2])
    sim = pyoptc.simulate(model, q0, v0, dt=1e-4, steps=10000, method="rk4")
    h0 = pyoptc.centroidal_momentum(model, q0, v0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # (a free body without contacts is warned: it can only fall)
        sol = (Problem(model, 20, 1.0, method="hermite-simpson").start(q0, v0)
               .goal(sim.q[-1], final_velocity="free").minimize_effort(1.0).solve())
    assert sol.success, sol.message
    h = np.array([pyoptc.centroidal_momentum(model, q, v) for q, v in zip(sol.q, sol.v)])
    assert np.abs(h - h0).max() < 2e-6
    assert np.abs(sol.tau).max() < 5e-4
    assert np.abs(sol.v[-1] - sim.v[-1]).max() < 5e-4
    for k in model.quaternion_indices:
        assert np.abs(np.linalg.norm(sol.q[:, k:k + 4], axis=1) - 1).max() < 1e-10


def test_names_files_and_bad_input(tmp_path):
    model = arm_with_ball(False, [0, 0, -9.81])
    prob = Problem(model, 10, 1.0)
    assert prob.ball_joints == ["base_to_arm"]
    assert prob.q_names == ["base_to_arm_qx", "base_to_arm_qy", "base_to_arm_qz", "base_to_arm_qw", "arm_to_hand"]
    assert prob.v_names == ["base_to_arm_wx", "base_to_arm_wy", "base_to_arm_wz", "arm_to_hand"]
    with pytest.raises(ValueError, match=r"quaternion q\[0:4\] = \[base_to_arm_qx.*unit norm"):
        prob.start([0, 0, 0, 2.0, 0])
    sol = prob.start([0, 0, 0, 1.0, 0]).goal(np.r_[quaternion(0.5, [1, 0, 0]), 0.2]).minimize_effort().solve()
    assert sol.success
    sol.to_json(tmp_path / "plan.json")
    back = Solution.from_json(tmp_path / "plan.json", model=model)
    assert back.spec.ball_joints == ("base_to_arm",) and back.layout.rotations == [(0, 0)]
    assert np.array_equal(back.sample([0.37]).q, sol.sample([0.37]).q)
    sol.to_csv(tmp_path / "plan.csv")
    header = (tmp_path / "plan.csv").read_text().splitlines()[0].split(",")
    assert header[2:7] == [f"q_base_to_arm_q{c}" for c in "xyz"] + ["q_base_to_arm_qw", "q_arm_to_hand"]
    assert len(header) == 2 + 5 + 3 * 4
    with pytest.raises(ValueError, match="enforce_between is not available"):
        prob.solve(enforce_between=2)
