"""pyoptc.shooting_rollout: FDDP's closed-loop rollout of an SQP step over a multiple-shooting trajectory, in one C++
call. Oracles: the same rollout written in Python from the step (pyoptc.shooting_step, constrained_dynamics / aba,
integrate, difference: the loop the SQP ran before, knot by knot), over a Solo12 schedule with stance, liftoff,
flight and touchdown; FDDP's identity (the new gaps are (1 - alpha) times the old, none at a full step); refusals."""

from __future__ import annotations

import numpy as np
import pytest

import pyoptc
from held_frames import SOLO_FEET
from oracles import robot_pair

H = 0.01  # [s] the intervals (the Solo12 jump's)
TWO = ["FL_FOOT", "HR_FOOT"]
#: the intervals' frames: held over interval k, touching at its end (stance, stance on two feet, liftoff, flight,
#: touchdown, stance); the last knot's dynamics hold HELD[-1]
HELD = [SOLO_FEET, SOLO_FEET, TWO, TWO, [], [], [], SOLO_FEET]
TOUCHING = [SOLO_FEET, TWO, TWO, [], [], [], SOLO_FEET]


def python_rollout(model, x_start, X, U, dX, dU, alpha, gains, gaps, held, touching, act, tau_max):
    """The rollout knot by knot from the step (rollout.py's formula, pyoptc.ocp.shooting before it moved to C++)."""
    nq, nv = model.nq, model.nv
    K = len(X)

    def tangent(xa, xb):
        return np.r_[pyoptc.difference(model, xa[:nq], xb[:nq]), xb[nq:] - xa[nq:]]

    def plus(x, d):
        return np.r_[pyoptc.integrate(model, x[:nq], d[:nv]), x[nq:] + d[nv:]]

    Xn, Un, A, forces, new_gaps = (np.zeros_like(X), np.zeros_like(U), np.zeros((K, nv)),
                                   np.zeros((K, 3 * max(map(len, held)))), np.zeros_like(gaps))
    X_bar = np.array([plus(x, alpha * d) for x, d in zip(X, dX)])
    Xn[0] = X_bar[0]
    new_gaps[0] = tangent(x_start, Xn[0])
    for k in range(K):
        Un[k] = np.clip(U[k] + alpha * dU[k] + gains[k] @ tangent(X_bar[k], Xn[k]), -tau_max, tau_max)
        tau = np.zeros(nv)
        tau[act] = Un[k]
        q, v = Xn[k, :nq], Xn[k, nq:]
        if k == K - 1:
            if held[k]:
                A[k], f = pyoptc.constrained_dynamics(model, q, v, tau, held[k])
            else:
                A[k], f = pyoptc.aba(model, q, v, tau), np.zeros((0, 3))
            forces[k, :f.size] = f.ravel()
            break
        q1, v1, A[k], f = pyoptc.shooting_step(model, q, v, tau, H, held[k], touching[k])
        forces[k, :f.size] = f.ravel()
        x1 = np.r_[q1, v1]
        Xn[k + 1] = plus(x1, (1 - alpha) * gaps[k + 1]) if alpha < 1 else x1
        new_gaps[k + 1] = tangent(x1, Xn[k + 1])
    return Xn, Un, A, forces, new_gaps


def trajectory(pair, rng):
    """A Solo12 trajectory of K knots near its standing posture (0.1 rad, 0.05 rad/s of noise, the torques of zero
    free acceleration), a step, gains and gaps of the SQP's sizes."""
    model = pair.model
    nv, K = model.nv, len(HELD)
    standing = np.r_[0.0, 0.0, 0.3, 0.0, 0.0, 0.0, 1.0, [0.0, 0.8, -1.6] * 2 + [0.0, -0.8, 1.6] * 2]
    Q = pyoptc.integrate(model, np.tile(standing, (K, 1)), 0.1 * rng.normal(size=(K, nv)))
    V = 0.05 * rng.normal(size=(K, nv))
    X = np.hstack([Q, V])
    act = np.arange(6, nv)
    U = pyoptc.nonlinear_effects(model, Q, V)[:, act]
    x_start = np.r_[pyoptc.integrate(model, X[0, :model.nq], 1e-3 * rng.normal(size=nv)), X[0, model.nq:]]
    dX, dU = 1e-2 * rng.normal(size=(K, 2 * nv)), 0.1 * rng.normal(size=(K, len(act)))
    gains, gaps = 0.1 * rng.normal(size=(K, len(act), 2 * nv)), 1e-3 * rng.normal(size=(K, 2 * nv))
    return model, x_start, X, U, dX, dU, gains, gaps, act


@pytest.mark.parametrize("alpha", [1.0, 0.5, 0.125])
def test_rollout_is_the_python_formula_and_closes_the_gaps_by_alpha(alpha, rng):
    pair = robot_pair("solo12")
    model, x_start, X, U, dX, dU, gains, gaps, act = trajectory(pair, rng)
    tau_max = np.full(len(act), 2.0)  # (some torques clipped)
    got = pyoptc.shooting_rollout(model, x_start, X, U, dX, dU, alpha, gains.reshape(len(X), -1), gaps, H, HELD,
                                  TOUCHING, list(act), tau_max)
    expected = python_rollout(model, x_start, X, U, dX, dU, alpha, gains, gaps, HELD, TOUCHING, act, tau_max)
    assert np.any(np.abs(got[1]) == 2.0)  # the clip acted
    for name, x, y in zip(("x", "u", "a", "forces", "gaps"), got, expected):
        assert x.shape == y.shape, name
        np.testing.assert_allclose(x, y, rtol=1e-10, atol=1e-10 * max(1.0, np.abs(y).max()), err_msg=name)
    # FDDP: the gaps shrink to (1 - alpha) g (to the round-off of (x (+) d) (-) x at the states' size), none at a
    # full step
    new_gaps = got[4]
    np.testing.assert_allclose(new_gaps[1:], (1 - alpha) * gaps[1:], rtol=0, atol=1e-14 * np.abs(got[0]).max())
    if alpha == 1.0:  # (the velocities' exactly; the base's log of a unit rotation is ~1e-20)
        assert not np.any(new_gaps[1:, model.nv:])
    # the held frames' forces fill their rows, zeros after (flight: none)
    assert not np.any(got[3][4:7]) and not np.any(got[3][2:4, 6:]) and np.all(np.any(got[3][[0, 1, 7]], axis=1))
    # repeats are bit-identical
    for x, y in zip(got, pyoptc.shooting_rollout(model, x_start, X, U, dX, dU, alpha, gains.reshape(len(X), -1),
                                                 gaps, H, HELD, TOUCHING, list(act), tau_max)):
        np.testing.assert_array_equal(x, y)


def test_an_unactuated_body_in_flight_and_a_single_knot(rng):
    """nu = 0 (no torques, no gains: the body falls as the steps say) over flight intervals, and K = 1 (no interval:
    the knot's dynamics only), each against the Python formula."""
    pair = robot_pair("solo12")
    model, x_start, X, _, dX, _, _, gaps, _ = trajectory(pair, rng)
    K, none = len(X), np.zeros((len(X), 0))
    for held, touching, k in (([[]] * K, [[]] * (K - 1), K), ([SOLO_FEET], [], 1)):
        got = pyoptc.shooting_rollout(model, x_start, X[:k], none[:k], dX[:k], none[:k], 0.5, none[:k], gaps[:k], H,
                                      held, touching, [], np.zeros(0))
        expected = python_rollout(model, x_start, X[:k], none[:k], dX[:k], none[:k], 0.5, np.zeros((k, 0, 36)),
                                  gaps[:k], held, touching, np.zeros(0, int), np.zeros(0))
        for x, y in zip(got, expected):
            assert x.shape == y.shape
            np.testing.assert_allclose(x, y, rtol=1e-10, atol=1e-10 * max(1.0, np.abs(y).max(initial=0.0)))


def test_bad_input_is_refused_by_name(rng):
    pair = robot_pair("solo12")
    model, x_start, X, U, dX, dU, gains, gaps, act = trajectory(pair, rng)
    G, K = gains.reshape(len(X), -1), len(X)
    tau_max = np.full(len(act), np.inf)

    def call(**change):
        args = dict(model=model, x_start=x_start, x=X, u=U, dx=dX, du=dU, alpha=0.5, gains=G, gaps=gaps, h=H,
                    held=HELD, touching=TOUCHING, actuated=list(act), tau_max=tau_max)
        args.update(change)
        return pyoptc.shooting_rollout(**args)

    call()  # (infinite torque limits: none)
    bad_q = X.copy()
    bad_q[2, 3:7] = 0.0
    nan = dX.copy()
    nan[3, 4] = np.nan
    cases = [
        (dict(alpha=0.0), r"alpha must be in \(0, 1\]"), (dict(alpha=1.5), r"alpha must be in \(0, 1\]"),
        (dict(alpha=np.nan), r"alpha must be in \(0, 1\]"),
        (dict(h=0.0), "h must be positive and finite"),
        (dict(x=X[:, :-1]), "x has shape"), (dict(x=bad_q), "quaternion"),
        (dict(dx=nan), "dx contains a non-finite"),
        (dict(u=U[:-1]), "u must have K = 8 rows"), (dict(gains=gains[:, :, :-1].reshape(K, -1)), "gains has shape"),
        (dict(gaps=gaps[:-1]), "gaps must have K = 8 rows"),
        (dict(held=HELD[:-1]), "held has 7 frame sets, expected 8"),
        (dict(touching=TOUCHING + [[]]), "touching has 8 frame sets, expected 7"),
        (dict(held=HELD[:-1] + [["FL_FOOT", "nope"]]), "unknown frame 'nope'"),
        (dict(touching=[["FL_FOOT", "FL_FOOT"]] + TOUCHING[1:]), "listed twice"),
        (dict(actuated=list(act[:-1]) + [18]), r"actuated must be distinct velocity indices in \[0, nv = 18\)"),
        (dict(actuated=list(act[:-1]) + [6]), "actuated must be distinct"),
        (dict(tau_max=-tau_max), "tau_max must be nu = 12 limits >= 0"),
        (dict(tau_max=np.full(len(act), np.nan)), "tau_max must be nu = 12 limits >= 0"),
        (dict(kind="line"), "unknown contact kind"),
    ]
    for change, message in cases:
        with pytest.raises(ValueError, match=message):
            call(**change)


def test_a_state_the_step_refuses_is_a_value_error_naming_it(rng):
    """A knot so far off that the held feet cannot be brought back (a 1e3 rad/s joint velocity): the step's own
    ValueError, not NaN."""
    pair = robot_pair("solo12")
    model, x_start, X, U, dX, dU, gains, gaps, act = trajectory(pair, rng)
    dU = dU + 1e6  # (clipped to 1e6 N m: the legs fly off in 10 ms)
    with pytest.raises(ValueError, match="shooting_step: the position projection .* did not converge"):
        pyoptc.shooting_rollout(model, x_start, X, U, dX, dU, 1.0, gains.reshape(len(X), -1), gaps, H, HELD,
                                TOUCHING, list(act), np.full(len(act), 1e6))
