"""A floating base: the Lie-group step's order, free flight against a rigid-body reference, quaternion
goals of either sign, locked joints on a floating base."""
from __future__ import annotations

import numpy as np
import pytest

import pyoptc
from pyoptc.ocp import Problem
from pyoptc.ocp import rotations as rot
from pyoptc.ocp.methods import discretization

from small_problems import body, COM, G, hopper, INERTIA, quat


def free_flight(N, method="hermite-simpson", form="inverse", omega=(0.3, -0.5, 2.0), T=0.6):
    model = body()
    q0 = np.concatenate([[0.1, 0.2, 1.0], quat([1, 2, 3], 0.4)])
    v0 = np.concatenate([[0.5, -0.3, 2.0], omega])
    prob = Problem(model, N=N, T=T).start(q0, v0).minimize_effort()
    return model, prob, prob.solve(method=method, form=form)


def angular_momentum(model, q, v):
    """World angular momentum about the center of mass: R I_c w (the body's own inertia about its com)."""
    R = rot.quaternion_rotation(q[:, 3:7])
    return np.einsum("kij,jl,kl->ki", R, INERTIA, v[:, 3:6])


def ballistic_error(model, sol):
    """Max distance [m] of the com at the knots from its closed-form flight c0 + c'0 t + g t^2 / 2."""
    c = np.array([pyoptc.center_of_mass(model, q) for q in sol.q])
    R0 = rot.quaternion_rotation(sol.q[0, 3:7])
    c_dot0 = R0 @ (sol.v[0, :3] + np.cross(sol.v[0, 3:6], COM))  # velocity of the com at t = 0
    t = sol.t[:, None]
    return np.abs(c - (c[0] + c_dot0 * t + 0.5 * np.array([0, 0, -G]) * t ** 2)).max()


def test_free_body_flies_ballistically_and_keeps_its_angular_momentum():
    model, prob, sol = free_flight(16)
    assert sol.success, sol.message
    # the com's flight is exact up to the discretization error of the spinning body, O(h^4)
    coarse = ballistic_error(model, sol)
    fine = ballistic_error(model, free_flight(32)[2])
    assert coarse < 1e-6 and fine < coarse / 10, (coarse, fine)
    L = angular_momentum(model, sol.q, sol.v)
    assert np.abs(L - L[0]).max() < 1e-5 * np.linalg.norm(L[0])
    assert np.abs(np.linalg.norm(sol.q[:, 3:7], axis=1) - 1).max() < 1e-9
    assert np.abs(sol.tau).max() == 0.0  # nothing acts on it
    check = sol.verify()
    assert check.rnea_defect < 1e-8 and check.base_residual < 1e-8
    assert check.quaternion_norm_error < 1e-9
    assert np.isnan(check.rollout_q_error) and "no RK4 rollout" in str(check)  # (not "drift nan")
    assert check.boundary_error["start_q"] == 0.0 and check.boundary_error["start_v"] == 0.0  # (fixed, not relaxed)


def rk4(f, x0, t_end, steps=4000):
    """Classical Runge-Kutta with ``steps`` steps: the independent reference (error ~ (t_end / steps)^4)."""
    x, h = np.array(x0, dtype=float), t_end / steps
    for k in range(steps):
        t = k * h
        k1 = f(t, x)
        k2 = f(t + h / 2, x + h / 2 * k1)
        k3 = f(t + h / 2, x + h / 2 * k2)
        k4 = f(t + h, x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


def rigid_body_reference(q0, w0, t_end):
    """Torque-free rigid body: Euler's equations I w' = -w x I w in the body frame and the quaternion
    kinematics q' = q (x) (w, 0) / 2, by RK4."""
    I_inv = np.linalg.inv(INERTIA)

    def f(_, x):
        q, w = x[:4], x[4:]
        dq = 0.5 * rot.quaternion_multiply(q, np.concatenate([w, [0.0]]))
        return np.concatenate([dq, I_inv @ (-np.cross(w, INERTIA @ w))])

    x = rk4(f, np.concatenate([q0, w0]), t_end, steps=500)
    return x[:4] / np.linalg.norm(x[:4]), x[4:]


@pytest.mark.parametrize("method, order", [("trapezoidal", 2), ("hermite-simpson", 4)])
def test_spinning_body_converges_at_the_order_of_the_method(method, order):
    """The torque-free spin solved by the NLP against an independent integration: halving h divides
    the error of the final orientation by about 2^order."""
    errors = []
    for N in (8, 16):
        model, prob, sol = free_flight(N, method=method, omega=(1.0, -2.0, 4.0), T=0.5)
        assert sol.success
        q_ref, w_ref = rigid_body_reference(sol.q[0, 3:7], sol.v[0, 3:6], sol.T)
        errors.append(rot.quaternion_angle(sol.q[-1, 3:7], q_ref))
        assert np.abs(np.linalg.norm(sol.q[:, 3:7], axis=1) - 1).max() < 1e-9
    ratio = errors[0] / errors[1]
    assert 2 ** order * 0.7 < ratio < 2 ** order * 1.5, (errors, ratio)


@pytest.mark.parametrize("method, order", [("trapezoidal", 2), ("hermite-simpson", 4)])
def test_lie_group_step_has_the_order_of_the_method(method, order):
    """The base rotation step alone (the method object's Lie-group step), for a prescribed body rate w(t):
    error against a fine RK4 integration."""
    scheme = discretization(method, 1)
    w = lambda t: np.array([np.sin(3 * t) + 1.0, 2.0 * np.cos(2 * t), 1.5 * t])  # noqa: E731
    q0, T = quat([0.3, -1, 0.5], 0.7), 1.0

    def reference():
        rate = lambda t, q: 0.5 * rot.quaternion_multiply(q, np.concatenate([w(t), [0.0]]))  # noqa: E731
        q = rk4(rate, q0, T, steps=500)
        return q / np.linalg.norm(q)

    def step(N):
        q, h = q0.copy(), T / N
        for k in range(N):
            t = k * h
            rates = [w(t + s * h) for s in [0.0] + [s for _, s in scheme.interior] + [1.0]]
            theta = scheme.rotation_increment(1.0, rates, w(t + h), h)
            q = rot.quaternion_multiply(q, rot.quaternion_exp(theta))
        assert abs(np.linalg.norm(q) - 1) < 1e-12
        return q

    exact = reference()
    errors = [rot.quaternion_angle(step(N), exact) for N in (10, 20, 40)]
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert np.all(ratios > 2 ** order * 0.8) and np.all(ratios < 2 ** order * 1.3), (errors, ratios)


def test_quaternion_exp_is_smooth_at_zero():
    for theta in ([0.0, 0.0, 0.0], [1e-5, 0, 0], [0.3, -0.2, 0.1], [2.0, 1.0, -1.0]):
        theta = np.array(theta)
        q = rot.quaternion_exp(theta)
        angle = np.linalg.norm(theta)
        expected = np.concatenate([np.sin(angle / 2) * theta / angle if angle else np.zeros(3), [np.cos(angle / 2)]])
        assert np.allclose(q, expected, atol=1e-15, rtol=1e-13)
    import casadi as cs
    x = cs.SX.sym("x", 3)
    J = cs.Function("J", [x], [cs.jacobian(rot.quaternion_exp(x), x)])
    assert np.allclose(np.asarray(J([0, 0, 0])), np.vstack([0.5 * np.eye(3), np.zeros((1, 3))]))


def test_quaternion_log_of_rows_is_the_rotation_vector_of_each():
    """The rotation vector of a rotation by angle a about the unit axis n (its quaternion of either sign) is a n,
    a in [0, pi] (a rotation by 2 pi - a about n is one by a about -n); a stack of quaternions gives each row's."""
    rng = np.random.default_rng(7)
    axes = rng.normal(size=(9, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    angles = np.array([0.0, 1e-14, 1e-7, 0.4, 1.5, 3.0, np.pi - 1e-9, 4.0, 6.0])
    quats = np.hstack([np.sin(angles / 2)[:, None] * axes, np.cos(angles / 2)[:, None]])
    quats[::2] *= -1  # (q and -q: one rotation)
    wrapped = np.where(angles > np.pi, angles - 2 * np.pi, angles)[:, None] * axes
    logs = rot.quaternion_log(quats)
    assert logs.shape == (9, 3)
    np.testing.assert_allclose(logs, wrapped, rtol=0, atol=1e-12)
    for quat, log in zip(quats, logs):
        np.testing.assert_array_equal(rot.quaternion_log(quat), log)


def test_forward_and_inverse_forms_reach_the_same_cost_in_free_flight():
    costs = [free_flight(8, form=form)[2] for form in ("inverse", "forward")]
    assert all(s.success for s in costs)
    assert np.abs(costs[0].q - costs[1].q).max() < 1e-8


def test_base_orientation_cost_is_the_integral_of_2_minus_2_cos_angle():
    """A tilted body standing on a flat foot cannot move: the cost term is T * (3 - trace R) = 2 T (1 - cos a)."""
    model, angle, T = body(com=[0.0, 0.0, 0.0]), 0.2, 0.5
    q0 = np.concatenate([[0.0, 0.0, 0.0], quat([1, 0, 0], angle)])
    q0[2] = -pyoptc.frame_pose(model, q0, "foot")[2, 3]
    prob = Problem(model, N=4, T=T).start(q0)
    prob.contact("foot", phases=[(0.0, T)], kind="surface", friction=1.0)
    prob.minimize_contact_forces(1e-3).minimize_base_orientation(1.0)
    sol = prob.solve()
    assert sol.success
    assert sol.cost_terms["base_orientation"] == pytest.approx(2 * T * (1 - np.cos(angle)), rel=1e-9)
    prob.minimize_base_orientation(1.0, orientation=quat([1, 0, 0], angle))  # the reference: the start
    assert prob.solve().cost_terms["base_orientation"] == pytest.approx(0.0, abs=1e-12)


def test_a_floating_base_model_locks_joints():
    b = pyoptc.ModelBuilder("body", mass=1.0, inertia=np.eye(3) * 1e-2)
    b.add_link("arm", "body", joint="revolute", axis=[1, 0, 0], mass=0.5, com=[0, 0.1, 0], inertia=np.eye(3) * 1e-3,
               lower=-1, upper=1)
    b.add_link("hand", "arm", joint="revolute", axis=[0, 0, 1], xyz=[0, 0.2, 0], mass=0.2, com=[0, 0.05, 0],
               inertia=np.eye(3) * 1e-3, lower=-2, upper=2)
    model = b.build(floating_base=True)
    prob = Problem(model, N=4, T=1.0, locked_joints={"arm_to_hand": 0.4})
    reduced = prob.reduced_model
    assert reduced.floating_base and reduced.nq == 8 and prob.joint_names == ["body_to_arm"]
    q = np.concatenate([[0.1, -0.2, 0.3], quat([1, 1, 0], 0.5), [0.3]])
    full = prob.full_configuration(q)
    assert np.array_equal(full[:8], q) and full[8] == 0.4
    v, a = np.linspace(-1, 1, 7), np.linspace(0.5, -0.5, 7)
    # the reduced model moves like the full one with the hand held at 0.4 (RNEA of the free coordinates)
    tau_full = pyoptc.rnea(model, full, np.r_[v, 0.0], np.r_[a, 0.0])
    assert np.allclose(pyoptc.rnea(reduced, q, v, a), tau_full[:7], rtol=1e-12, atol=1e-12)
    assert np.allclose(pyoptc.frame_pose(reduced, q, "hand"), pyoptc.frame_pose(model, full, "hand"), atol=1e-14)


def test_talos_with_its_upper_body_locked_moves_like_the_full_model():
    """locked_joints on a floating base (Talos, example-robot-data): the reduced model's RNEA and sole
    poses are the full model's with the locked joints held (v = a = 0 there)."""
    from oracles import robot_pair
    from pyoptc.model.locking import free_joint_mask

    model = robot_pair("talos").model
    lo, hi = model.lower_position_limit, model.upper_position_limit
    locked = {j: 0.5 * (lo[model.idx_q[k]] + hi[model.idx_q[k]])  # mid-range: not at 0 where R = I hides errors
              for k, j in enumerate(model.joint_names) if "leg" not in j}
    prob = Problem(model, N=4, T=1.0, locked_joints=locked)
    reduced = prob.reduced_model
    assert reduced.floating_base and reduced.nv == 18 and len(prob.joint_names) == 12
    rng = np.random.default_rng(0)
    q = np.concatenate([[0.1, 0.2, 1.0], quat([1, 2, 3], 0.4), 0.3 * rng.normal(size=12)])
    v, a = rng.normal(size=18), rng.normal(size=18)
    full, free = prob.full_configuration(q), free_joint_mask(model, locked)
    v_full, a_full = np.zeros(model.nv), np.zeros(model.nv)
    v_full[free], a_full[free] = v, a
    expected = pyoptc.rnea(model, full, v_full, a_full)[free]
    assert np.abs(pyoptc.rnea(reduced, q, v, a) - expected).max() < 1e-12 * np.abs(expected).max()
    for sole in ("left_sole_link", "right_sole_link"):
        assert np.abs(pyoptc.frame_pose(reduced, q, sole) - pyoptc.frame_pose(model, full, sole)).max() < 1e-14


@pytest.mark.parametrize("method", ["trapezoidal", "hermite-simpson"])
def test_sampled_configuration_passes_through_the_collocation_points(method):
    """Solution.sample's Lie-group interpolation is the one the defects impose: it reaches q_{k+1} at the
    end of each interval (and q_mid at its middle), unit quaternions in between."""
    _, _, sol = free_flight(6, method=method)
    h = sol.T / sol.N
    ends = sol.sample(np.arange(1, sol.N + 1) * h * (1 - 1e-15)).q  # s -> 1 in each interval
    assert np.abs(ends - sol.q[1:]).max() < 1e-8
    if sol.q_mid is not None:
        assert np.abs(sol.sample(sol.t_mid).q - sol.q_mid).max() < 1e-8
    dense = sol.sample(np.linspace(0, sol.T, 97)).q
    assert np.abs(np.linalg.norm(dense[:, 3:7], axis=1) - 1).max() < 1e-12


def test_a_goal_quaternion_of_either_sign_is_the_same_rotation():
    """A whole goal q compares the quaternion by the vector part of quat_goal^-1 (x) quat: -quat is reached."""
    model = hopper()
    q0 = np.concatenate([[0.0, 0.0, 0.3], [0, 0, 0, 1], [0.0]])
    goal = q0.copy()
    goal[3:7] *= -1.0
    prob = Problem(model, N=8, T=1.0).start(q0)
    prob.contact("foot", phases=[(0.0, 0.3), (0.6, 1.0)], friction=0.8)
    prob.goal(goal).minimize_effort(1.0).minimize_contact_forces(1e-3)
    with pytest.warns(UserWarning, match="over-determines"):
        sol = prob.solve()
    assert sol.success
    assert np.abs(sol.q[-1, [0, 1, 2, 7]] - goal[[0, 1, 2, 7]]).max() < 1e-8
    assert rot.quaternion_angle(sol.q[-1, 3:7], goal[3:7]) < 1e-7
