"""pyoptc.impulse_dynamics_derivatives: the analytical derivatives of the impulse dynamics against central finite
differences of pyoptc.impulse_dynamics (q perturbed with pyoptc.integrate), Pinocchio's
computeImpulseDynamicsDerivatives, identities (v_plus is linear in v_minus; the constraint J v_plus = -e J v_minus
holds for every v_minus), batches, and refusals."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import pyoptc
from held_frames import SOLO_FEET, TALOS_SOLES, box_pair, pin_contacts
from oracles import assert_close, robot_pair
from urdfs import MIMIC_SLIDERS

# (robot, frames, kind): as the constrained dynamics' derivatives (test_contact_derivatives.CASES)
CASES = [("solo12", SOLO_FEET, "point"), ("solo12", ["FL_FOOT", "HR_FOOT"], "point"),
         ("talos", TALOS_SOLES, "point"), ("talos", TALOS_SOLES, "surface"), ("ur5", ["tool0"], "point"),
         ("panda", ["panda_hand"], "surface")]
NAMES = ("dvplus_dq", "dvplus_dv", "dimpulse_dq", "dimpulse_dv")


def finite_differences(model, q, v, frames, restitution, kind, h=1e-6):
    """The four derivatives by central differences of impulse_dynamics (batched: nv states per side)."""
    E = np.eye(model.nv)
    qp, qm = pyoptc.integrate(model, q, h * E), pyoptc.integrate(model, q, -h * E)
    out = []
    for (a, b), (c, d) in (((qp, v), (qm, v)), ((q, v + h * E), (q, v - h * E))):
        vp, pp = pyoptc.impulse_dynamics(model, a, b, frames, restitution, kind)
        vm, pm = pyoptc.impulse_dynamics(model, c, d, frames, restitution, kind)
        out.append((((vp - vm) / (2 * h)).T, ((pp - pm).reshape(model.nv, -1) / (2 * h)).T))
    return out[0][0], out[1][0], out[0][1], out[1][1]


@pytest.mark.parametrize("robot, frames, kind", CASES)
@pytest.mark.parametrize("restitution", [0.0, 0.4])
def test_derivatives_equal_finite_differences(robot, frames, kind, restitution, rng):
    pair = robot_pair(robot)
    model = pair.model
    m = len(frames) * (3 if kind == "point" else 6)
    for _ in range(2):
        q, v, _ = pair.random_state(rng)
        got = pyoptc.impulse_dynamics_derivatives(model, q, v, frames, restitution, kind)
        for x, shape in zip(got, [(model.nv, model.nv)] * 2 + [(m, model.nv)] * 2):
            assert x.shape == shape and x.flags.c_contiguous
        for x, expected, what in zip(got, finite_differences(model, q, v, frames, restitution, kind), NAMES):
            assert_close(x, expected, 1e-6, f"{robot} {kind} e={restitution} {what}")


@pytest.mark.parametrize("robot, frames, kind", [CASES[0], CASES[3], CASES[5]])
def test_derivatives_equal_pinocchio(robot, frames, kind, rng):
    pair = robot_pair(robot)
    for restitution in (0.0, 0.7):
        q, v, _ = pair.random_state(rng)
        d = pair.pin.createData()  # (its own: the derivatives leave pair.data unfit for other algorithms)
        models, datas = pin_contacts(pair, frames, kind, d)
        prox = pin.ProximalSettings(1e-14, 0.0, 1)
        pin.impulseDynamics(pair.pin, d, pair.q_to_pin(q), pair.v_to_pin(v), models, datas, restitution, prox)
        pin.computeImpulseDynamicsDerivatives(pair.pin, d, models, datas, restitution, prox)
        # (Pinocchio 4.1's ddq_dv holds the jump's derivative, d(v_plus - v_minus)/dv_minus: the finite
        # differences above fix dvplus_dv as its sum with the identity)
        expected = [pair.v_from_pin(x, axes=(0, 1)) for x in (d.ddq_dq, d.ddq_dv + np.eye(pair.model.nv))]
        expected += [pair.v_from_pin(x, axes=(1,)) for x in (d.dlambda_dq, d.dlambda_dv)]
        got = pyoptc.impulse_dynamics_derivatives(pair.model, q, v, frames, restitution, kind)
        for x, y, what in zip(got, expected, NAMES):
            assert_close(x, y, 1e-8, f"{robot} {kind} e={restitution} pinocchio {what}")


def test_velocity_derivatives_are_the_response_to_unit_velocities(rng):
    """v_plus and the impulses are linear in v_minus: v_plus(v + e_k) - v_plus(v) is column k of dvplus_dv (to
    rounding), and so for the impulses; J dvplus_dv = -e J (the contact law holds for every v_minus)."""
    pair = robot_pair("solo12")
    model, E, e = pair.model, np.eye(pair.model.nv), 0.3
    q, v, _ = pair.random_state(rng)
    _, dvplus_dv, _, dimpulse_dv = pyoptc.impulse_dynamics_derivatives(model, q, v, SOLO_FEET, e)
    vp, p = pyoptc.impulse_dynamics(model, q, v, SOLO_FEET, e)
    VP, P = pyoptc.impulse_dynamics(model, np.tile(q, (model.nv, 1)), v + E, SOLO_FEET, e)
    assert_close(dvplus_dv, (VP - vp).T, 1e-10, "dvplus_dv")
    assert_close(dimpulse_dv, (P - p).reshape(model.nv, -1).T, 1e-10, "dimpulse_dv")
    J = np.vstack([pyoptc.frame_jacobian(model, q, name)[:3] for name in SOLO_FEET])
    assert_close(J @ dvplus_dv, -e * J, 1e-10, "J dvplus_dv")


def test_armature_enters_and_joint_friction_does_not(rng):
    """Solo12 with armature (in M, so in the jump) and viscous + smoothed Coulomb friction (a force over time: no
    share in an impulse; it cancels between the two rnea passes): still central differences of the dynamics."""
    pair = robot_pair("solo12")
    joints = np.r_[np.zeros(6), np.ones(pair.model.nv - 6)]
    model = pair.model.copy_with(joint_friction=True, damping=0.3 * joints, friction=0.2 * joints,
                                 coulomb_smoothing=0.5, armature=0.05 * joints)
    q, v, _ = pair.random_state(rng)
    got = pyoptc.impulse_dynamics_derivatives(model, q, v, SOLO_FEET, 0.3)
    for x, expected, what in zip(got, finite_differences(model, q, v, SOLO_FEET, 0.3, "point"), NAMES):
        assert_close(x, expected, 1e-6, f"armature and friction {what}")


def test_batched_states_equal_single_calls(rng):
    pair = robot_pair("talos")
    states = [pair.random_state(rng)[:2] for _ in range(3)]
    Q, V = (np.array(x) for x in zip(*states))
    batched = pyoptc.impulse_dynamics_derivatives(pair.model, Q, V, TALOS_SOLES, 0.2, "surface")
    assert batched[0].shape == (3, pair.model.nv, pair.model.nv) and batched[2].shape == (3, 12, pair.model.nv)
    for i, (q, v) in enumerate(states):
        for x, y in zip(batched, pyoptc.impulse_dynamics_derivatives(pair.model, q, v, TALOS_SOLES, 0.2, "surface")):
            assert np.array_equal(x[i], y)


def test_redundant_sets_and_bad_input_are_refused(tmp_path, rng):
    box = box_pair(tmp_path)
    q = pyoptc.random_configuration(box.model, rng)
    with pytest.raises(ValueError, match="(?s)impulse_dynamics_derivatives: .*'c0', 'c1', 'c2', 'c3' are redundant.*"
                                         "impulses.*impulse_dynamics by finite differences"):
        pyoptc.impulse_dynamics_derivatives(box.model, q, np.zeros(6), ["c0", "c1", "c2", "c3"])
    m = robot_pair("solo12").model
    q, z = pyoptc.random_configuration(m, rng), np.zeros(m.nv)
    bad_q = q.copy()
    bad_q[3:7] = 0.0
    cases = [
        (lambda: pyoptc.impulse_dynamics_derivatives(m, q, z, ["FL_FOOT", "nope"]), "unknown frame 'nope'"),
        (lambda: pyoptc.impulse_dynamics_derivatives(m, q, z, ["FL_FOOT", "FL_FOOT"]), "listed twice"),
        (lambda: pyoptc.impulse_dynamics_derivatives(m, q, z, []), "no frames"),
        (lambda: pyoptc.impulse_dynamics_derivatives(m, q, z, SOLO_FEET, kind="line"), "unknown contact kind"),
        (lambda: pyoptc.impulse_dynamics_derivatives(m, q, z, SOLO_FEET, 1.5), r"restitution must be in \[0, 1\]"),
        (lambda: pyoptc.impulse_dynamics_derivatives(m, q, np.full(m.nv, np.nan), SOLO_FEET),
         "v_minus contains a non-finite"),
        (lambda: pyoptc.impulse_dynamics_derivatives(m, q[:5], z, SOLO_FEET), "q has shape"),
        (lambda: pyoptc.impulse_dynamics_derivatives(m, bad_q, z, SOLO_FEET), "quaternion"),
    ]
    for call, message in cases:
        with pytest.raises(ValueError, match=message):
            call()
    mimic = pyoptc.Model.from_urdf(MIMIC_SLIDERS, mimic=True, floating_base=True)
    q0 = np.r_[0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, np.zeros(mimic.nq - 7)]
    with pytest.raises(ValueError, match="mimic joints are not supported"):
        pyoptc.impulse_dynamics_derivatives(mimic, q0, np.zeros(mimic.nv), ["a"])
