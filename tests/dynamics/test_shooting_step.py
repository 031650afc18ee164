"""pyoptc.shooting_step / shooting_step_derivatives: the Euler step of the constrained dynamics closed on the contact
manifold (the held frames' position projection along M^-1 G^T, the touching frames' impulse) and its Jacobians.
Oracles: central differences of the step (Solo12 stance with 4 and 2 feet, liftoff, touchdown, flight; Talos
soles), the same chain rule without the correction's curvature failing that check, Pinocchio for the held frames'
placements, the touching frames' velocities, the constrained dynamics and the metric of the correction; refusals,
batches and repeats."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import pyoptc
from held_frames import SOLO_FEET, TALOS_SOLES, box_pair, pin_contacts
from oracles import robot_pair

H = 0.01  # [s] the interval of the tests (the Solo12 jump's knots are 10 ms apart)
TWO = ["FL_FOOT", "HR_FOOT"]

# (robot, held over the interval, touching at its end, kind)
CASES = [("solo12", SOLO_FEET, SOLO_FEET, "point"),  # stance, four feet
         ("solo12", TWO, TWO, "point"),  # stance, a trot's diagonal pair
         ("solo12", SOLO_FEET, [], "point"),  # liftoff
         ("solo12", [], SOLO_FEET, "point"),  # touchdown
         ("solo12", [], [], "point"),  # flight
         ("talos", TALOS_SOLES, TALOS_SOLES, "surface"),  # double support
         ("talos", TALOS_SOLES[:1], TALOS_SOLES, "surface")]  # the right sole touching down
IDS = ["solo-stance4", "solo-stance2", "solo-liftoff", "solo-touchdown", "solo-flight", "talos-double",
       "talos-touchdown"]

#: the Jacobians' bound on max|D - D_fd| / max(1, max|D_fd|), central differences with eps = 1e-6 (measured 1e-11 ..
#: 4e-9 on these states; 1e-3 .. 5e-2 without the curvature term). The states' velocities are not those of held
#: frames at rest (an SQP's knots are free variables until it converges): the drift is O(h |J v|) then, O(h^2)
#: at rest, and the curvature term with it.
TOLERANCE = 1e-7


#: Solo12's standing joint angles [rad] (example-robot-data's reference posture: legs bent, knees out)
SOLO_STANDING = [0.0, 0.8, -1.6] * 2 + [0.0, -0.8, 1.6] * 2


def state(pair, rng):
    """A posture near the robot's standing one (Solo12's, Talos' zero posture; 0.3 rad of random tangent
    displacement), velocities N(0, 0.25) [rad/s | m/s] and the torques of zero free acceleration
    (nonlinear_effects) plus N(0, 0.01) [N m]: the drift of the Euler step comes from the velocities, as in a
    plan. (Random configurations put Solo12's legs where the held feet need 1e2 rad/s^2 and the projection has no
    solution near q~: test_redundant_and_unreachable_projections_are_refused.)"""
    model = pair.model
    q0 = np.r_[0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 1.0, SOLO_STANDING if model.nv == 18 else np.zeros(model.nq - 7)]
    q = pyoptc.integrate(model, q0, 0.3 * rng.normal(size=model.nv))
    v = 0.5 * rng.normal(size=model.nv)
    return q, v, pyoptc.nonlinear_effects(model, q, v) + 0.1 * rng.normal(size=model.nv)


def finite_differences(model, q, v, tau, held, touching, kind, eps=1e-6):
    """(dx1_dx, dx1_dtau) by central differences of shooting_step, x perturbed in the tangent space (one batch)."""
    nv = model.nv
    E = eps * np.eye(3 * nv)
    Q = np.vstack([pyoptc.integrate(model, np.tile(q, (3 * nv, 1)), s * E[:, :nv]) for s in (1, -1)])
    V = np.vstack([v + s * E[:, nv:2 * nv] for s in (1, -1)])
    T = np.vstack([tau + s * E[:, 2 * nv:] for s in (1, -1)])
    q1, v1 = pyoptc.shooting_step(model, Q, V, T, H, held, touching, kind)[:2]
    q_ref, v_ref = pyoptc.shooting_step(model, q, v, tau, H, held, touching, kind)[:2]
    dx = np.hstack([pyoptc.difference(model, np.tile(q_ref, (len(q1), 1)), q1), v1 - v_ref])
    D = ((dx[:3 * nv] - dx[3 * nv:]) / (2 * eps)).T
    return D[:, :2 * nv], D[:, 2 * nv:]


def relative(x, reference):
    return np.abs(x - reference).max() / max(1.0, np.abs(reference).max())


def rows(model, q, frames, kind):
    """G(q): the frames' world-aligned contact rows (3 | 6 each)."""
    r = 3 if kind == "point" else 6
    return np.vstack([pyoptc.frame_jacobian(model, q, f, "world_aligned")[:r] for f in frames])


def jacobians_without_curvature(model, q, v, tau, held, touching, kind):
    """(dx1_dx, dx1_dtau) by the chain rule of shooting_step with d(B mu)/dq~ left out: what a step holding B fixed
    would differentiate (the prototype's check measured 5e-5 for it on the jump against 7e-10 with the term)."""
    nv = model.nv
    I, Z = np.eye(nv), np.zeros((nv, nv))
    a = pyoptc.constrained_dynamics(model, q, v, tau, held, kind)[0]
    a_q, a_v, a_tau = pyoptc.constrained_dynamics_derivatives(model, q, v, tau, held, kind)[:3]
    v_t = v + H * a
    q_t = pyoptc.integrate(model, q, H * v_t)
    E0, E1 = pyoptc.integrate_derivatives(model, q, H * v_t)
    dv_t = np.hstack([H * a_q, I + H * a_v, H * a_tau])
    dq_t = H * E1 @ dv_t + np.hstack([E0, Z, Z])
    q1 = pyoptc.shooting_step(model, q, v, tau, H, held, touching, kind)[0]
    D0, D1 = pyoptc.integrate_derivatives(model, q_t, pyoptc.difference(model, q_t, q1))
    K = D1 @ np.linalg.solve(pyoptc.crba(model, q_t), rows(model, q_t, held, kind).T)
    G1 = rows(model, q1, held, kind)
    KS = K @ np.linalg.inv(G1 @ K)
    dq1 = (I - KS @ G1) @ D0 @ dq_t
    dq1[:, :nv] += KS @ rows(model, q, held, kind)
    dv1 = dv_t
    if touching:
        dvplus_dq, dvplus_dv = pyoptc.impulse_dynamics_derivatives(model, q1, v_t, touching, 0.0, kind)[:2]
        dv1 = dvplus_dq @ dq1 + dvplus_dv @ dv_t
    D = np.vstack([dq1, dv1])
    return D[:, :2 * nv], D[:, 2 * nv:]


@pytest.mark.parametrize("robot, held, touching, kind", CASES, ids=IDS)
def test_jacobians_equal_central_differences(robot, held, touching, kind, rng):
    pair = robot_pair(robot)
    model, nv = pair.model, pair.model.nv
    m = len(held) * (3 if kind == "point" else 6)
    q, v, tau = state(pair, rng)
    got = pyoptc.shooting_step_derivatives(model, q, v, tau, H, held, touching, kind)
    for x, shape in zip(got, [(2 * nv, 2 * nv), (2 * nv, nv), (nv, 2 * nv), (nv, nv), (m, 2 * nv), (m, nv)]):
        assert x.shape == shape and x.flags.c_contiguous
    fd_x, fd_tau = finite_differences(model, q, v, tau, held, touching, kind)
    assert relative(got[0], fd_x) < TOLERANCE, relative(got[0], fd_x)
    assert relative(got[1], fd_tau) < TOLERANCE, relative(got[1], fd_tau)
    # a and lambda: those of constrained_dynamics_derivatives (aba_derivatives in flight)
    if held:
        d = pyoptc.constrained_dynamics_derivatives(model, q, v, tau, held, kind)
        expected = (np.hstack(d[:2]), d[2], np.hstack(d[3:5]), d[5])
    else:
        d = pyoptc.aba_derivatives(model, q, v, tau)
        expected = (np.hstack(d[:2]), d[2], np.zeros((0, 2 * nv)), np.zeros((0, nv)))
    for x, y in zip(got[2:], expected):
        np.testing.assert_array_equal(x, y)
    if held:  # the check fails without the curvature d(B mu)/dq~ of the correction
        no_x, no_tau = jacobians_without_curvature(model, q, v, tau, held, touching, kind)
        assert max(relative(no_x, fd_x), relative(no_tau, fd_tau)) > 100 * TOLERANCE


@pytest.mark.parametrize("robot, held, touching, kind", CASES, ids=IDS)
def test_step_against_pinocchio(robot, held, touching, kind, rng):
    """Held frames at q1 where they were at q (pin.framesForwardKinematics), J(q1) v1 = 0 for the touching frames
    (pin.getFrameJacobian), a and the forces those of pin.constraintDynamics, the correction q1 (-) q~ in
    M(q~)^-1 range(G(q~)^T) (pin.crba), and the flight's plain semi-implicit Euler step."""
    pair = robot_pair(robot)
    model, pm, data = pair.model, pair.pin, pair.pin.createData()
    q, v, tau = state(pair, rng)
    q1, v1, a, forces = pyoptc.shooting_step(model, q, v, tau, H, held, touching, kind)
    assert forces.shape == (len(held), 3 if kind == "point" else 6)

    def placements(x):
        pin.framesForwardKinematics(pm, data, pair.q_to_pin(x))
        return [data.oMf[pair.frame_id(f)].copy() for f in held]

    for start, end in zip(placements(q), placements(q1)):
        assert np.abs(end.translation - start.translation).max() < 1e-12
        if kind == "surface":
            assert np.abs(end.rotation - start.rotation).max() < 1e-12
    pin.computeJointJacobians(pm, data, pair.q_to_pin(q1))
    pin.updateFramePlacements(pm, data)
    r = 3 if kind == "point" else 6
    for f in touching:
        J = pin.getFrameJacobian(pm, data, pair.frame_id(f), pin.LOCAL_WORLD_ALIGNED)[:r]
        assert np.abs(J @ pair.v_to_pin(v1)).max() < 1e-12 * max(1.0, np.abs(v1).max())

    v_t = v + H * a
    q_t = pyoptc.integrate(model, q, H * v_t)
    if not held:  # (to rounding: the core may fuse v + h a into one multiply-add)
        np.testing.assert_array_equal(a, pyoptc.aba(model, q, v, tau))
        np.testing.assert_allclose(q1, q_t, rtol=1e-14, atol=1e-15)
        if not touching:
            np.testing.assert_allclose(v1, v_t, rtol=1e-14, atol=1e-15)
        return
    d = pm.createData()
    models, datas = pin_contacts(pair, held, kind, d)
    a_pin = pin.constraintDynamics(pm, d, pair.q_to_pin(q), pair.v_to_pin(v), pair.v_to_pin(tau), models, datas,
                                   pin.ProximalSettings(1e-14, 0.0, 1))
    np.testing.assert_allclose(a, pair.v_from_pin(a_pin), rtol=0, atol=1e-9 * max(1.0, np.abs(a).max()))
    lam = d.lambda_c.reshape(len(held), -1)
    np.testing.assert_allclose(forces, lam, rtol=0, atol=1e-9 * max(1.0, np.abs(lam).max()))
    # M w = G^T mu for some mu: M w has no component off range(G^T) (least squares residual)
    w = pair.v_to_pin(pyoptc.difference(model, q_t, q1))
    assert np.abs(w).max() > 1e-8  # (a correction to check: the Euler step drifts)
    M = pin.crba(pm, pm.createData(), pair.q_to_pin(q_t))
    M = np.triu(M) + np.triu(M, 1).T
    pin.computeJointJacobians(pm, data, pair.q_to_pin(q_t))
    pin.updateFramePlacements(pm, data)
    G = np.vstack([pin.getFrameJacobian(pm, data, pair.frame_id(f), pin.LOCAL_WORLD_ALIGNED)[:r] for f in held])
    Mw = M @ w
    mu = np.linalg.lstsq(G.T, Mw, rcond=None)[0]
    assert np.abs(Mw - G.T @ mu).max() < 1e-9 * np.abs(Mw).max()


def test_batches_equal_single_calls_and_repeats_are_bit_identical(rng):
    pair = robot_pair("talos")
    model = pair.model
    states = [state(pair, rng) for _ in range(3)]
    Q, V, T = (np.array(x) for x in zip(*states))
    args = (H, TALOS_SOLES[:1], TALOS_SOLES, "surface")
    step, der = pyoptc.shooting_step(model, Q, V, T, *args), pyoptc.shooting_step_derivatives(model, Q, V, T, *args)
    assert step[0].shape == (3, model.nq) and step[3].shape == (3, 1, 6) and der[0].shape == (3, 2 * model.nv,
                                                                                            2 * model.nv)
    for i, (q, v, tau) in enumerate(states):
        for x, y in zip(step + der, pyoptc.shooting_step(model, q, v, tau, *args) +
                        pyoptc.shooting_step_derivatives(model, q, v, tau, *args)):
            np.testing.assert_array_equal(x[i], y)
    for x, y in zip(der, pyoptc.shooting_step_derivatives(model, Q, V, T, *args)):
        np.testing.assert_array_equal(x, y)
    # the derivatives' step is the step's
    for x, y in zip(step, pyoptc.shooting_step(model, Q, V, T, *args)):
        np.testing.assert_array_equal(x, y)


def at_offset(x, shift):
    """A copy of x starting `shift` doubles past a 64-byte boundary (as tests/dynamics/test_alignment.py)."""
    buf = np.empty(x.size + 16)
    view = buf[(-buf.ctypes.data % 64) // 8 + shift:][:x.size].reshape(x.shape)
    view[...] = x
    return view


def test_results_do_not_depend_on_where_the_inputs_lie(rng):
    """Same bits at every offset of q, v and tau from a 64-byte boundary, and equal rows for a batch of equal
    states (its rows start at different offsets)."""
    pair = robot_pair("solo12")
    model = pair.model
    q, v, tau = state(pair, rng)
    args = (H, TWO, SOLO_FEET, "point")
    expected = pyoptc.shooting_step(model, q, v, tau, *args) + pyoptc.shooting_step_derivatives(model, q, v, tau,
                                                                                                 *args)
    for shifts in [(s, s, s) for s in range(8)] + [(1, 0, 0), (0, 3, 0), (0, 0, 5)]:
        x = [at_offset(y, s) for y, s in zip((q, v, tau), shifts)]
        got = pyoptc.shooting_step(model, *x, *args) + pyoptc.shooting_step_derivatives(model, *x, *args)
        for a, b in zip(got, expected):
            np.testing.assert_array_equal(a, b)
    batch = [np.tile(y, (5, 1)) for y in (q, v, tau)]
    for rows, single in zip(pyoptc.shooting_step_derivatives(model, *batch, *args), expected[4:]):
        for row in rows:
            np.testing.assert_array_equal(row, single)


def test_bad_input_is_refused_by_name(tmp_path, rng):
    pair = robot_pair("solo12")
    m = pair.model
    q, v, tau = state(pair, rng)
    bad_q = q.copy()
    bad_q[3:7] = 0.0
    cases = [
        (lambda: pyoptc.shooting_step(m, q, v, tau, 0.0, SOLO_FEET), "h must be positive and finite"),
        (lambda: pyoptc.shooting_step(m, q, v, tau, -H, SOLO_FEET), "h must be positive and finite"),
        (lambda: pyoptc.shooting_step(m, q, v, tau, np.nan, SOLO_FEET), "h must be positive and finite"),
        (lambda: pyoptc.shooting_step_derivatives(m, q, v, tau, np.inf, []), "h must be positive and finite"),
        (lambda: pyoptc.shooting_step(m, q, v, tau, H, ["FL_FOOT", "nope"]), "unknown frame 'nope'"),
        (lambda: pyoptc.shooting_step(m, q, v, tau, H, SOLO_FEET, ["nope"]), "unknown frame 'nope'"),
        (lambda: pyoptc.shooting_step(m, q, v, tau, H, ["FL_FOOT", "FL_FOOT"]), "listed twice"),
        (lambda: pyoptc.shooting_step_derivatives(m, q, v, tau, H, [], ["HL_FOOT", "HL_FOOT"]), "listed twice"),
        (lambda: pyoptc.shooting_step(m, q, v, tau, H, SOLO_FEET, kind="line"), "unknown contact kind"),
        (lambda: pyoptc.shooting_step(m, q, np.full(m.nv, np.nan), tau, H, SOLO_FEET), "v contains a non-finite"),
        (lambda: pyoptc.shooting_step_derivatives(m, q, v, np.r_[tau[:-1], np.inf], H, SOLO_FEET),
         "tau contains a non-finite"),
        (lambda: pyoptc.shooting_step(m, q[:5], v, tau, H, SOLO_FEET), "q has shape"),
        (lambda: pyoptc.shooting_step(m, bad_q, v, tau, H, SOLO_FEET), "quaternion"),
        (lambda: pyoptc.shooting_step(m, np.tile(q, (2, 1)), np.tile(v, (3, 1)), tau, H, SOLO_FEET), "batch"),
    ]
    for call, message in cases:
        with pytest.raises(ValueError, match=message):
            call()


def test_redundant_and_unreachable_projections_are_refused(tmp_path):
    """A box held at its four corners (12 rows on 6 dofs: G M^-1 G^T singular), and a UR5 whose held tool the
    Euler step swings so far (2 rad of each joint in 10 ms) that no correction along M^-1 G^T brings it back: each
    a ValueError naming it, never NaN."""
    box = box_pair(tmp_path)
    q = np.r_[0.0, 0.0, 0.3, 0.0, 0.0, 0.0, 1.0]
    corners = ["c0", "c1", "c2", "c3"]
    with pytest.raises(ValueError, match="(?s)'c0', 'c1', 'c2', 'c3' are redundant.*not unique"):
        pyoptc.shooting_step(box.model, q, np.r_[0.0, 0.0, -1.0, 0.0, 0.0, 0.0], np.zeros(6), H, corners)
    ur5 = robot_pair("ur5").model
    q = np.array([0.3, -1.2, 1.5, -0.4, 1.1, 0.2])
    v = np.full(6, 200.0)
    with pytest.raises(ValueError, match="(?s)'tool0' did not converge.*smaller h"):
        pyoptc.shooting_step(ur5, q, v, np.zeros(6), H, ["tool0"])


def test_threads_give_the_same_bits_and_the_first_failing_states_error():
    """shooting_step_derivatives(threads=) on a batch of 16 Solo12 stance states: the same arrays to the bit on 1, 2, 3
    and all cores; with states 5 and 11 made unreachable (the UR5's swing of the test above, here the feet's: 200
    rad/s on every joint), the error is state 5's, as a serial loop raises it, on any number of threads;
    threads < 0 is refused by name."""
    pair = robot_pair("solo12")
    model = pair.model
    rng = np.random.default_rng(5)
    Q, V, T = (np.array(x) for x in zip(*[state(pair, rng) for _ in range(16)]))
    args = (H, SOLO_FEET, SOLO_FEET, "point")
    serial = pyoptc.shooting_step_derivatives(model, Q, V, T, *args, threads=1)
    for threads in (2, 3, 0):
        for a, b in zip(serial, pyoptc.shooting_step_derivatives(model, Q, V, T, *args, threads=threads)):
            np.testing.assert_array_equal(a, b)
    V[[5, 11]] = 200.0
    with pytest.raises(ValueError) as first:
        pyoptc.shooting_step(model, Q[5], V[5], T[5], *args)
    for threads in (1, 2, 3, 0):
        with pytest.raises(ValueError) as raised:
            pyoptc.shooting_step_derivatives(model, Q, V, T, *args, threads=threads)
        assert str(raised.value) == str(first.value)
    with pytest.raises(ValueError, match="threads must be >= 0"):
        pyoptc.shooting_step_derivatives(model, Q, V, T, *args, threads=-1)
