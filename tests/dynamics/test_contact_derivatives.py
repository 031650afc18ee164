"""pyoptc.constrained_dynamics_derivatives: the analytical derivatives of the constrained dynamics against central
finite differences of pyoptc.constrained_dynamics (q perturbed with pyoptc.integrate), CasADi's AD of the symbolic
twin, Pinocchio's computeConstraintDynamicsDerivatives, identities (the dynamics are affine in tau, constrained
accelerations do not move the held frames), batches, and refusals."""

from __future__ import annotations

import casadi as cs
import numpy as np
import pinocchio as pin
import pytest

import pyoptc
import pyoptc.symbolic as ps
from held_frames import SOLO_FEET, TALOS_SOLES, box_pair, pin_contacts
from oracles import assert_close, robot_pair
from urdfs import MIMIC_SLIDERS

# (robot, frames, kind): Solo12 on four and on two feet, Talos on its soles as points and as surfaces, an arm
# holding its tool point, the Panda's hand held as a surface
CASES = [("solo12", SOLO_FEET, "point"), ("solo12", ["FL_FOOT", "HR_FOOT"], "point"),
         ("talos", TALOS_SOLES, "point"), ("talos", TALOS_SOLES, "surface"), ("ur5", ["tool0"], "point"),
         ("panda", ["panda_hand"], "surface")]
NAMES = ("da_dq", "da_dv", "da_dtau", "dlambda_dq", "dlambda_dv", "dlambda_dtau")


def finite_differences(model, q, v, tau, frames, kind, h=1e-6):
    """The six derivatives by central differences of constrained_dynamics (batched: 2 nv states per argument)."""
    nv, E = model.nv, np.eye(model.nv)
    out = []
    for which in ("q", "v", "tau"):
        if which == "q":
            plus, minus = pyoptc.integrate(model, q, h * E), pyoptc.integrate(model, q, -h * E)
            args_p, args_m = (plus, v, tau), (minus, v, tau)
        elif which == "v":
            args_p, args_m = (q, v + h * E, tau), (q, v - h * E, tau)
        else:
            args_p, args_m = (q, v, tau + h * E), (q, v, tau - h * E)
        ap, fp = pyoptc.constrained_dynamics(model, *args_p, frames, kind)
        am, fm = pyoptc.constrained_dynamics(model, *args_m, frames, kind)
        out.append(((ap - am) / (2 * h)).T)
        out.append(((fp - fm).reshape(nv, -1) / (2 * h)).T)
    return out[0], out[2], out[4], out[1], out[3], out[5]


@pytest.mark.parametrize("robot, frames, kind", CASES)
def test_derivatives_equal_finite_differences(robot, frames, kind, rng):
    pair = robot_pair(robot)
    model = pair.model
    for _ in range(2):
        q, v, tau = pair.random_state(rng)
        got = pyoptc.constrained_dynamics_derivatives(model, q, v, tau, frames, kind)
        m = len(frames) * (3 if kind == "point" else 6)
        for x, shape in zip(got, [(model.nv, model.nv)] * 3 + [(m, model.nv)] * 3):
            assert x.shape == shape and x.flags.c_contiguous
        for x, expected, what in zip(got, finite_differences(model, q, v, tau, frames, kind), NAMES):
            assert_close(x, expected, 1e-6, f"{robot} {kind} {what}")


def test_joint_damping_enters_as_in_the_dynamics(rng):
    """The Panda with its URDF damping applied (joint_friction=True, b = 0.3 N m s/rad): dtau/dv carries b."""
    pair = robot_pair("panda")
    with pytest.warns(UserWarning, match="mimics"):
        model = pyoptc.Model.from_urdf(pair.path, joint_friction=True)
    assert np.max(model.damping) > 0
    q, v, tau = pair.random_state(rng)
    got = pyoptc.constrained_dynamics_derivatives(model, q, v, tau, ["panda_hand"], "surface")
    for x, expected, what in zip(got, finite_differences(model, q, v, tau, ["panda_hand"], "surface"), NAMES):
        assert_close(x, expected, 1e-6, f"damped panda {what}")


def casadi_derivatives(model, frames, kind):
    """casadi.jacobian of the symbolic twin's (a, forces.ravel()), d/dq along integrate (its tangent map at 0)."""
    fns = ps.functions(model)
    q, v, tau, d = (cs.SX.sym(n, k) for n, k in (("q", model.nq), ("v", model.nv), ("tau", model.nv),
                                                  ("d", model.nv)))
    a, forces = fns.constrained_dynamics(frames, kind)(q, v, tau)
    lam = cs.reshape(forces.T, -1, 1)  # row-major: frame by frame
    T = cs.substitute(cs.jacobian(fns.integrate(q, d), d), d, cs.DM.zeros(model.nv))
    outs = [cs.mtimes(cs.jacobian(y, q), T) for y in (a, lam)] + [cs.jacobian(y, x) for x in (v, tau) for y in (a, lam)]
    f = cs.Function("cdd", [q, v, tau], outs)
    return lambda *x: [np.array(y) for y in f(*x)]


@pytest.mark.parametrize("robot, frames, kind", [CASES[0], CASES[3], CASES[4]])
def test_derivatives_equal_casadi_ad(robot, frames, kind, rng):
    pair = robot_pair(robot)
    ad = casadi_derivatives(pair.model, frames, kind)
    q, v, tau = pair.random_state(rng)
    dq_a, dq_l, dv_a, dv_l, dt_a, dt_l = ad(q, v, tau)
    got = pyoptc.constrained_dynamics_derivatives(pair.model, q, v, tau, frames, kind)
    for x, expected, what in zip(got, (dq_a, dv_a, dt_a, dq_l, dv_l, dt_l), NAMES):
        assert_close(x, expected, 1e-9, f"{robot} {kind} casadi {what}")


@pytest.mark.parametrize("robot, frames, kind", [CASES[0], CASES[3], CASES[5]])
def test_derivatives_equal_pinocchio(robot, frames, kind, rng):
    pair = robot_pair(robot)
    q, v, tau = pair.random_state(rng)
    d = pair.pin.createData()  # (its own: the derivatives leave pair.data unfit for Pinocchio's other algorithms)
    models, datas = pin_contacts(pair, frames, kind, d)
    pin.constraintDynamics(pair.pin, d, pair.q_to_pin(q), pair.v_to_pin(v), pair.v_to_pin(tau), models, datas,
                           pin.ProximalSettings(1e-14, 0.0, 1))
    pin.computeConstraintDynamicsDerivatives(pair.pin, d, models, datas)
    expected = [pair.v_from_pin(x, axes=(0, 1)) for x in (d.ddq_dq, d.ddq_dv, d.ddq_dtau)]
    expected += [pair.v_from_pin(x, axes=(1,)) for x in (d.dlambda_dq, d.dlambda_dv, d.dlambda_dtau)]
    got = pyoptc.constrained_dynamics_derivatives(pair.model, q, v, tau, frames, kind)
    for x, y, what in zip(got, expected, NAMES):
        assert_close(x, y, 1e-8, f"{robot} {kind} pinocchio {what}")


def test_torque_derivatives_are_the_response_to_unit_torques(rng):
    """The dynamics are affine in tau: a(tau + e_k) - a(tau) is column k of da_dtau (to rounding), and so for the
    forces; the response moves no held frame (J da_dtau = 0) and da_dtau is symmetric (M^-1 - Y G^-1 Y^T)."""
    pair = robot_pair("solo12")
    model, E = pair.model, np.eye(pair.model.nv)
    q, v, tau = pair.random_state(rng)
    _, _, da_dtau, _, _, dlambda_dtau = pyoptc.constrained_dynamics_derivatives(model, q, v, tau, SOLO_FEET)
    a, f = pyoptc.constrained_dynamics(model, q, v, tau, SOLO_FEET)
    A, F = pyoptc.constrained_dynamics(model, np.tile(q, (model.nv, 1)), np.tile(v, (model.nv, 1)), tau + E, SOLO_FEET)
    assert_close(da_dtau, (A - a).T, 1e-10, "da_dtau")
    assert_close(dlambda_dtau, (F - f).reshape(model.nv, -1).T, 1e-10, "dlambda_dtau")
    J = np.vstack([pyoptc.frame_jacobian(model, q, name)[:3] for name in SOLO_FEET])
    assert_close(J @ da_dtau, np.zeros((12, model.nv)), 1e-10, "J da_dtau")
    assert_close(da_dtau, da_dtau.T, 1e-10, "da_dtau symmetric")


def test_batched_states_equal_single_calls(rng):
    pair = robot_pair("solo12")
    states = [pair.random_state(rng) for _ in range(3)]
    Q, V, T = (np.array(x) for x in zip(*states))
    batched = pyoptc.constrained_dynamics_derivatives(pair.model, Q, V, T, SOLO_FEET)
    assert batched[0].shape == (3, 18, 18) and batched[3].shape == (3, 12, 18)
    for i, (q, v, tau) in enumerate(states):
        for x, y in zip(batched, pyoptc.constrained_dynamics_derivatives(pair.model, q, v, tau, SOLO_FEET)):
            assert np.array_equal(x[i], y)


def test_redundant_sets_and_bad_input_are_refused(tmp_path, rng):
    box = box_pair(tmp_path)
    q = pyoptc.random_configuration(box.model, rng)
    with pytest.raises(ValueError, match="(?s)'c0', 'c1', 'c2', 'c3' are redundant.*finite differences"):
        pyoptc.constrained_dynamics_derivatives(box.model, q, np.zeros(6), np.zeros(6), ["c0", "c1", "c2", "c3"])
    m = robot_pair("solo12").model
    q, z = pyoptc.random_configuration(m, rng), np.zeros(m.nv)
    cases = [
        (lambda: pyoptc.constrained_dynamics_derivatives(m, q, z, z, ["FL_FOOT", "nope"]), "unknown frame 'nope'"),
        (lambda: pyoptc.constrained_dynamics_derivatives(m, q, z, z, ["FL_FOOT", "FL_FOOT"]), "listed twice"),
        (lambda: pyoptc.constrained_dynamics_derivatives(m, q, z, z, []), "no frames"),
        (lambda: pyoptc.constrained_dynamics_derivatives(m, q, z, z, SOLO_FEET, kind="line"), "unknown contact kind"),
        (lambda: pyoptc.constrained_dynamics_derivatives(m, q, z, np.full(m.nv, np.nan), SOLO_FEET),
         "tau contains a non-finite"),
        (lambda: pyoptc.constrained_dynamics_derivatives(m, q[:5], z, z, SOLO_FEET), "q has shape"),
    ]
    for call, message in cases:
        with pytest.raises(ValueError, match=message):
            call()
    mimic = pyoptc.Model.from_urdf(MIMIC_SLIDERS, mimic=True, floating_base=True)
    q0 = np.r_[0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, np.zeros(mimic.nq - 7)]
    with pytest.raises(ValueError, match="mimic joints are not supported"):
        pyoptc.constrained_dynamics_derivatives(mimic, q0, np.zeros(mimic.nv), np.zeros(mimic.nv), ["a"])
