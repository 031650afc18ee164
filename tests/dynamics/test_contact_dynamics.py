"""pyoptc.constrained_dynamics and impulse_dynamics against Pinocchio's constraintDynamics / impulseDynamics,
closed forms of over-constrained arms, the minimum-norm forces of redundant sets, the CasADi twin, bad input."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import pyoptc
import pyoptc.symbolic as ps
from held_frames import SOLO_FEET, TALOS_SOLES, box_pair, pin_contacts
from oracles import assert_close, robot_pair

# (robot, frames, kind): Solo12 on four point feet, Talos on its soles as surfaces (and as points), an arm
# pressing its tool on a plane (the tool point held), the Panda's hand held as a surface
CASES = [("solo12", SOLO_FEET, "point"), ("talos", TALOS_SOLES, "surface"), ("talos", TALOS_SOLES, "point"),
         ("ur5", ["tool0"], "point"), ("panda", ["panda_hand"], "surface")]


def pin_constrained(pair, q, v, tau, frames, kind, mu=0.0, iterations=1):
    models, datas = pin_contacts(pair, frames, kind)
    prox = pin.ProximalSettings(1e-14, mu, iterations)
    a = pin.constraintDynamics(pair.pin, pair.data, pair.q_to_pin(q), pair.v_to_pin(v), pair.v_to_pin(tau), models,
                               datas, prox)
    return pair.v_from_pin(a), pair.data.lambda_c.reshape(len(frames), -1).copy()


def pin_impulse(pair, q, v, frames, kind, restitution):
    models, datas = pin_contacts(pair, frames, kind)
    v_plus = pin.impulseDynamics(pair.pin, pair.data, pair.q_to_pin(q), pair.v_to_pin(v), models, datas, restitution,
                                 pin.ProximalSettings(1e-14, 0.0, 1))
    return pair.v_from_pin(v_plus), pair.data.impulse_c.reshape(len(frames), -1).copy()


@pytest.mark.parametrize("robot, frames, kind", CASES)
def test_constrained_dynamics_equals_pinocchio(robot, frames, kind, rng):
    pair = robot_pair(robot)
    for _ in range(3):
        q, v, tau = pair.random_state(rng)
        a, forces = pyoptc.constrained_dynamics(pair.model, q, v, tau, frames, kind)
        a_pin, forces_pin = pin_constrained(pair, q, v, tau, frames, kind)
        assert forces.shape == (len(frames), 3 if kind == "point" else 6)
        assert_close(a, a_pin, 1e-9, f"{robot} a")
        assert_close(forces, forces_pin, 1e-9, f"{robot} forces")


@pytest.mark.parametrize("robot, frames, kind", CASES)
def test_impulse_dynamics_equals_pinocchio(robot, frames, kind, rng):
    pair = robot_pair(robot)
    for restitution in (0.0, 0.5):
        q, v, _ = pair.random_state(rng)
        v_plus, impulses = pyoptc.impulse_dynamics(pair.model, q, v, frames, restitution, kind)
        v_pin, impulses_pin = pin_impulse(pair, q, v, frames, kind, restitution)
        assert_close(v_plus, v_pin, 1e-9, f"{robot} v_plus")
        assert_close(impulses, impulses_pin, 1e-9, f"{robot} impulses")


def test_a_pressing_arm_pushes_on_the_plane_and_the_tool_stays():
    """UR5 at rest, its tool point held, joint torques pushing it down: the environment pushes back up, and the
    gravity-and-torque balance M a + g = tau + J^T f holds with the held point not accelerating."""
    pair = robot_pair("ur5")
    model = pair.model
    q = np.array([0.0, -1.2, 1.6, -1.9, -1.57, 0.0])
    J = pyoptc.frame_jacobian(model, q, "tool0")[:3]
    tau = pyoptc.gravity(model, q) + J.T @ np.array([0.0, 0.0, -30.0])  # hold the arm, push down 30 N
    a, f = pyoptc.constrained_dynamics(model, q, np.zeros(6), tau, ["tool0"])
    assert f[0, 2] > 0 and np.allclose(f[0], [0.0, 0.0, 30.0], atol=1e-9)  # the plane carries the 30 N
    assert np.allclose(a, 0.0, atol=1e-9)


def test_batched_states_equal_single_calls(rng):
    pair = robot_pair("solo12")
    states = [pair.random_state(rng) for _ in range(4)]
    Q, V, T = (np.array(x) for x in zip(*states))
    A, F = pyoptc.constrained_dynamics(pair.model, Q, V, T, SOLO_FEET)
    Vp, P = pyoptc.impulse_dynamics(pair.model, Q, V, SOLO_FEET, 0.2)
    assert A.shape == (4, pair.model.nv) and F.shape == (4, 4, 3) and P.shape == (4, 4, 3)
    for i, (q, v, tau) in enumerate(states):
        a, f = pyoptc.constrained_dynamics(pair.model, q, v, tau, SOLO_FEET)
        vp, p = pyoptc.impulse_dynamics(pair.model, q, v, SOLO_FEET, 0.2)
        assert np.array_equal(A[i], a) and np.array_equal(F[i], f)
        assert np.array_equal(Vp[i], vp) and np.array_equal(P[i], p)


# --------------------------------------------------------------------------- singular and redundant sets


def minimum_norm_reference(pair, q, v, tau, frames):
    """The KKT solution with the minimum-norm forces, from Pinocchio's M, h, Jacobians and classical
    accelerations (numpy's pseudo-inverse of G = J M^-1 J^T)."""
    qp, vp = pair.q_to_pin(q), pair.v_to_pin(v)
    M = pin.crba(pair.pin, pair.data, qp)
    M = np.triu(M) + np.triu(M, 1).T
    h = pin.rnea(pair.pin, pair.data, qp, vp, np.zeros(pair.pin.nv))
    pin.forwardKinematics(pair.pin, pair.data, qp, vp, np.zeros(pair.pin.nv))
    pin.computeJointJacobians(pair.pin, pair.data, qp)
    pin.updateFramePlacements(pair.pin, pair.data)
    ids = [pair.frame_id(f) for f in frames]
    J = np.vstack([pin.getFrameJacobian(pair.pin, pair.data, i, pin.LOCAL_WORLD_ALIGNED)[:3] for i in ids])
    drift = np.concatenate([pin.getFrameClassicalAcceleration(pair.pin, pair.data, i, pin.LOCAL_WORLD_ALIGNED).linear
                            for i in ids])
    Minv = np.linalg.inv(M)
    a_free = Minv @ (pair.v_to_pin(tau) - h)
    G = J @ Minv @ J.T
    lam = -np.linalg.pinv(G, rcond=1e-10, hermitian=True) @ (J @ a_free + drift)
    return pair.v_from_pin(a_free + Minv @ J.T @ lam), lam.reshape(len(frames), 3)


def test_four_corners_of_a_box_the_proximal_solution(tmp_path, rng):
    """12 rows of rank 6: a equals Pinocchio's (proximal), the forces the minimum-norm ones, which carry m g."""
    pair = box_pair(tmp_path)
    corners = ["c0", "c1", "c2", "c3"]
    q, v, tau = pyoptc.random_configuration(pair.model, rng), np.zeros(6), np.zeros(6)
    a, f = pyoptc.constrained_dynamics(pair.model, q, v, tau, corners)
    a_pin, _ = pin_constrained(pair, q, v, tau, corners, "point", mu=1e-3, iterations=200)
    a_ref, f_ref = minimum_norm_reference(pair, q, v, tau, corners)
    assert_close(a, a_pin, 1e-9, "a vs Pinocchio")
    assert_close(a, np.zeros(6), 1e-9, "a")
    assert_close(f, f_ref, 1e-9, "minimum-norm forces")
    assert_close(f.sum(axis=0), [0.0, 0.0, 2.0 * 9.81], 1e-12, "total force")


def test_two_points_per_talos_foot_at_rest(rng):
    """Sole and ankle of each foot held as points (each foot 6 rows of rank 5), the robot moving with the feet at
    rest: a equals Pinocchio's proximal solution, the forces the minimum-norm ones."""
    pair = robot_pair("talos")
    frames = ["left_sole_link", "leg_left_6_link", "right_sole_link", "leg_right_6_link"]
    for _ in range(2):
        q, _, tau = pair.random_state(rng)
        J = np.vstack([pyoptc.frame_jacobian(pair.model, q, f)[:3] for f in frames])
        null = np.linalg.svd(J)[2][np.linalg.matrix_rank(J):].T
        v = null @ rng.normal(size=null.shape[1])  # J v = 0: the feet at rest
        a, f = pyoptc.constrained_dynamics(pair.model, q, v, tau, frames)
        a_pin, _ = pin_constrained(pair, q, v, tau, frames, "point", mu=1e-4, iterations=3000)
        a_ref, f_ref = minimum_norm_reference(pair, q, v, tau, frames)
        assert_close(a, a_pin, 1e-9, "a vs Pinocchio")
        assert_close(a, a_ref, 1e-9, "a vs the minimum-norm KKT solution")
        assert_close(f, f_ref, 1e-9, "minimum-norm forces")


def two_link_arm():
    b = pyoptc.ModelBuilder()
    b.add_link("l1", parent="base", joint="revolute", axis=[0, 0, 1], mass=1.0, com=[0.25, 0, 0],
               inertia=np.diag([0.001, 0.02, 0.02]))
    b.add_link("l2", parent="l1", joint="revolute", axis=[0, 0, 1], xyz=[0.5, 0, 0], mass=0.8, com=[0.2, 0, 0],
               inertia=np.diag([0.001, 0.01, 0.01]))
    b.add_link("tip", parent="l2", xyz=[0.4, 0, 0])
    return b.build(gravity=[0.0, -9.81, 0.0])


def test_more_rows_than_joints_locks_the_arm_with_the_minimum_norm_forces():
    """A planar 2-joint arm with its tip and its elbow held (6 rows, rank 2) at rest cannot move: a = 0, and the
    forces are the minimum-norm f with J^T f = g(q) - tau (closed form: f = J (J^T J)^-1 (g - tau))."""
    model = two_link_arm()
    q, tau = np.array([0.4, 0.9]), np.array([1.5, -0.7])
    a, f = pyoptc.constrained_dynamics(model, q, np.zeros(2), tau, ["tip", "l2"])
    J = np.vstack([pyoptc.frame_jacobian(model, q, name)[:3] for name in ("tip", "l2")])
    f_ref = J @ np.linalg.solve(J.T @ J, pyoptc.gravity(model, q) - tau)
    assert_close(a, np.zeros(2), 1e-9, "a")
    assert_close(f.ravel(), f_ref, 1e-9, "forces")
    assert np.all(f[:, 2] == 0.0)  # nothing out of the plane


def test_constraints_that_cannot_hold_are_refused():
    """The same arm moving: the centripetal accelerations of two held points cannot both be cancelled."""
    with pytest.raises(ValueError, match="(?s)'tip', 'l2'.*cannot all satisfy.*redundant and inconsistent"):
        pyoptc.constrained_dynamics(two_link_arm(), np.array([0.4, 0.9]), np.array([1.0, -2.0]), np.zeros(2),
                                    ["tip", "l2"])


# --------------------------------------------------------------------------- the CasADi twin


@pytest.mark.parametrize("robot, frames, kind", CASES[:2])
def test_casadi_twin_equals_cpp(robot, frames, kind, rng):
    pair = robot_pair(robot)
    fns = ps.functions(pair.model)
    f, g = fns.constrained_dynamics(frames, kind), fns.impulse_dynamics(frames, kind)
    assert f.name_out() == ["a", "forces"] and g.name_in() == ["q", "v_minus", "restitution"]
    q, v, tau = pair.random_state(rng)
    a, forces = pyoptc.constrained_dynamics(pair.model, q, v, tau, frames, kind)
    a_sym, forces_sym = f(q, v, tau)
    assert_close(np.array(a_sym).ravel(), a, 1e-9, "a")
    assert_close(np.array(forces_sym), forces, 1e-9, "forces")
    v_plus, impulses = pyoptc.impulse_dynamics(pair.model, q, v, frames, 0.3, kind)
    v_sym, impulses_sym = g(q, v, 0.3)
    assert_close(np.array(v_sym).ravel(), v_plus, 1e-9, "v_plus")
    assert_close(np.array(impulses_sym), impulses, 1e-9, "impulses")


# --------------------------------------------------------------------------- bad input


def test_bad_input_gives_clear_errors():
    pair = robot_pair("solo12")
    m = pair.model
    q, v, tau = pyoptc.random_configuration(m, np.random.default_rng(1)), np.zeros(m.nv), np.zeros(m.nv)
    cases = [
        (lambda: pyoptc.constrained_dynamics(m, q, v, tau, ["FL_FOOT", "nope"]), "unknown frame 'nope'"),
        (lambda: pyoptc.constrained_dynamics(m, q, v, tau, ["FL_FOOT", "FL_FOOT"]), "'FL_FOOT' is listed twice"),
        (lambda: pyoptc.constrained_dynamics(m, q, v, tau, []), "no frames"),
        (lambda: pyoptc.constrained_dynamics(m, q, v, tau, SOLO_FEET, kind="line"), "unknown contact kind 'line'"),
        (lambda: pyoptc.constrained_dynamics(m, q, np.full(m.nv, np.nan), tau, SOLO_FEET), "v contains a non-finite"),
        (lambda: pyoptc.constrained_dynamics(m, q[:5], v, tau, SOLO_FEET), "q has shape"),
        (lambda: pyoptc.constrained_dynamics(m, q, v, tau, [3]), "frame names"),
        (lambda: pyoptc.impulse_dynamics(m, q, v, SOLO_FEET, restitution=1.5), r"restitution must be in \[0, 1\]"),
        (lambda: pyoptc.impulse_dynamics(m, q, v, SOLO_FEET, restitution=np.nan), "restitution"),
    ]
    for call, message in cases:
        with pytest.raises(ValueError, match=message):
            call()
    ur5 = robot_pair("ur5").model
    with pytest.raises(ValueError, match="'world' is fixed to the world"):
        pyoptc.constrained_dynamics(ur5, np.zeros(6), np.zeros(6), np.zeros(6), ["world"])
    with pytest.raises(ValueError, match="'world' is fixed to the world"):
        ps.functions(ur5).constrained_dynamics(["world"])


def test_plain_symbolic_functions_take_numbers_and_symbols(rng):
    import casadi as cs

    pair = robot_pair("ur5")
    q, v, tau = pair.random_state(rng)
    a, f = ps.constrained_dynamics(pair.model, q, v, tau, ["tool0"])
    a_cpp, f_cpp = pyoptc.constrained_dynamics(pair.model, q, v, tau, ["tool0"])
    assert a.shape == (6,) and f.shape == (1, 3)
    assert_close(a, a_cpp, 1e-9, "a")
    assert_close(f, f_cpp, 1e-9, "forces")
    v_plus, p = ps.impulse_dynamics(pair.model, q, v, ["tool0"], 0.2)
    assert_close(v_plus, pyoptc.impulse_dynamics(pair.model, q, v, ["tool0"], 0.2)[0], 1e-9, "v_plus")
    a_sym, _ = ps.constrained_dynamics(pair.model, cs.SX.sym("q", 6), v, tau, ["tool0"])
    assert isinstance(a_sym, cs.SX) and a_sym.shape == (6, 1)
