"""The joint controllers evaluated in C++ inside simulate (pyoptc.control): PD + gravity reaches its set
point, every law is the documented one, computed torque tracks a reference (with and without model
mismatch) and converges from an initial error, a Python callback implementing PD equals the C++
one, saturation keeps the torque within the effort limits; Python controllers may call back into
the package (also from simulate_batch and from threads) and their errors propagate unchanged; the
rules on models without joints are the library's.
"""
from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import pyoptc
from oracles import assert_close
from pyoptc.control import PD, ComputedTorque, PDGravity
from robots import Q_PANDA, panda7_xml


KP = np.r_[[200.0] * 4, [30.0] * 3]  # N m / rad


KD = np.r_[[20.0] * 4, [1.0] * 3]  # N m s / rad


def test_pd_gravity_reaches_set_point(panda7):
    q0 = Q_PANDA + 0.2
    r = pyoptc.simulate(panda7, q0, np.zeros(7), dt=1e-3, t_final=3.0, controller=PDGravity(panda7, Q_PANDA, kp=KP, kd=KD))
    assert np.abs(r.q[-1] - Q_PANDA).max() < 1e-5
    assert np.abs(r.v[-1]).max() < 1e-4
    assert_close(r.tau[-1], pyoptc.gravity(panda7, r.q[-1]), 1e-3, "holding torque = gravity")
    # plain PD (no gravity compensation) settles with a steady-state error of about g / Kp
    r_pd = pyoptc.simulate(panda7, q0, np.zeros(7), dt=1e-3, t_final=3.0, controller=PD(panda7, Q_PANDA, kp=KP, kd=KD))
    assert np.abs(r_pd.q[-1] - Q_PANDA).max() > 1e-2
    e_pd = Q_PANDA - r_pd.q[-1]
    assert_close(KP * e_pd, pyoptc.gravity(panda7, r_pd.q[-1]), 1e-4, "PD at rest: Kp e = g(q)")


def test_controller_laws_are_the_documented_ones(panda7, rng):
    """tau[k] recorded by the C++ controllers equals the law evaluated on the recorded state."""
    q0, v0 = Q_PANDA + 0.1 * rng.normal(size=7), 0.1 * rng.normal(size=7)
    qr, vr, ar = Q_PANDA, 0.05 * rng.normal(size=7), 0.2 * rng.normal(size=7)
    kp, kd = 30.0 + rng.uniform(size=7), 3.0 + rng.uniform(size=7)
    heavy = pyoptc.Model.from_urdf(panda7_xml(1.3))
    cases = {
        "pd": (PD(panda7, qr, vr, kp=kp, kd=kd), lambda q, v: kp * (qr - q) + kd * (vr - v)),
        "pd_gravity": (PDGravity(panda7, qr, vr, kp=kp, kd=kd),
                       lambda q, v: kp * (qr - q) + kd * (vr - v) + pyoptc.gravity(panda7, q)),
        "computed_torque": (ComputedTorque(panda7, qr, vr, ar, kp=kp, kd=kd),
                            lambda q, v: pyoptc.rnea(panda7, q, v, ar + kp * (qr - q) + kd * (vr - v))),
        "computed_torque, mismatched model": (
            ComputedTorque(heavy, qr, vr, ar, kp=kp, kd=kd),
            lambda q, v: pyoptc.rnea(heavy, q, v, ar + kp * (qr - q) + kd * (vr - v))),
    }
    for name, (ctrl, law) in cases.items():
        r = pyoptc.simulate(panda7, q0, v0, dt=1e-3, steps=30, controller=ctrl)
        for k in range(31):
            assert_close(r.tau[k], law(r.q[k], r.v[k]), 1e-12, f"{name}, tau[{k}]")
    # default kd of ComputedTorque: critically damped 2 sqrt(kp)
    r = pyoptc.simulate(panda7, q0, v0, dt=1e-3, steps=5, controller=ComputedTorque(panda7, qr, kp=100.0))
    assert_close(r.tau[0], pyoptc.rnea(panda7, q0, v0, 100.0 * (qr - q0) + 20.0 * (0 - v0)), 1e-12, "default kd")


def sine_reference(t, amplitude=0.3, freq=0.5):
    w = 2 * np.pi * freq
    s, c = np.sin(w * t)[:, None], np.cos(w * t)[:, None]
    return Q_PANDA + amplitude * s, amplitude * w * c * np.ones(7), -amplitude * w * w * s * np.ones(7)


def test_computed_torque_tracks_a_reference_trajectory(panda7):
    """Nominal model: error stays small (zero-order hold at 1 kHz); a controller model with
    30 % heavier links (Lynch & Park, sec. 11.4: computed torque needs the model) tracks clearly worse."""
    dt, T = 1e-3, 2.0
    t = np.arange(round(T / dt) + 1) * dt
    qr, vr, ar = sine_reference(t)
    kp = 400.0
    nominal = ComputedTorque(panda7, qr, vr, ar, kp=kp, kd=40.0)
    r = pyoptc.simulate(panda7, qr[0], vr[0], dt=dt, t_final=T, controller=nominal)
    err_nominal = np.abs(r.q - qr).max()
    assert err_nominal < 1e-3, err_nominal
    assert np.ptp(r.q, axis=0).min() > 0.5  # it really moved along the reference
    heavy = pyoptc.Model.from_urdf(panda7_xml(1.3))
    r_mis = pyoptc.simulate(panda7, qr[0], vr[0], dt=dt, t_final=T,
                            controller=ComputedTorque(heavy, qr, vr, ar, kp=kp, kd=40.0))
    err_mismatch = np.abs(r_mis.q - qr).max()
    assert err_mismatch > 10 * err_nominal, (err_nominal, err_mismatch)
    assert err_mismatch < 0.1  # still stable: feedback corrects the model error


def test_computed_torque_from_an_initial_error_converges(panda7):
    """Set point with an initial error: e'' + kd e' + kp e = 0 (nominal model)."""
    kp, kd = 100.0, 20.0  # critically damped, e(t) = e0 (1 + w t) e^{-w t}, w = 10
    e0 = 0.05
    r = pyoptc.simulate(panda7, Q_PANDA - e0, np.zeros(7), dt=1e-3, t_final=1.0,
                        controller=ComputedTorque(panda7, Q_PANDA, kp=kp, kd=kd))
    exact = e0 * (1 + 10 * r.t) * np.exp(-10 * r.t)
    # zero-order hold over dt: agreement to O(dt)
    assert np.abs((Q_PANDA - r.q) - exact[:, None]).max() < 5e-3 * e0 * 10


@pytest.mark.parametrize("reference", ["set_point", "trajectory"])
def test_python_callback_equals_cpp_pd(panda7, reference, rng):
    dt, steps = 1e-3, 200
    t = np.arange(steps + 1) * dt
    if reference == "set_point":
        qr, vr = np.tile(Q_PANDA, (steps + 1, 1)), np.zeros((steps + 1, 7))
        ctrl = PD(panda7, Q_PANDA, kp=KP, kd=KD)
    else:
        qr, vr, _ = sine_reference(t)
        ctrl = PD(panda7, qr, vr, kp=KP, kd=KD)
    times = []

    def callback(tk, q, v):
        times.append(tk)
        k = int(round(tk / dt))
        return KP * (qr[k] - q) + KD * (vr[k] - v)

    q0 = Q_PANDA + 0.1 * rng.normal(size=7)
    for method in ("rk4", "semi_implicit_euler"):
        times.clear()
        r_cpp = pyoptc.simulate(panda7, q0, dt=dt, steps=steps, controller=ctrl, method=method)
        r_py = pyoptc.simulate(panda7, q0, dt=dt, steps=steps, controller=callback, method=method)
        assert_close(r_py.q, r_cpp.q, 1e-12, f"{method}: callback vs C++ PD")
        assert_close(r_py.tau, r_cpp.tau, 1e-12, f"{method}: tau")
        # called once per step, at t = k dt (and at the final state for the last row)
        np.testing.assert_allclose(times, t, rtol=0, atol=1e-12)


def test_saturation_keeps_torque_within_effort_limits(panda7):
    effort = panda7.effort_limit
    np.testing.assert_array_equal(effort, [87, 87, 87, 87, 12, 12, 12])
    kp, kd = 3 * KP, 2 * KD
    q0 = Q_PANDA + 0.5
    ctrl = PDGravity(panda7, Q_PANDA, kp=kp, kd=kd)
    free = pyoptc.simulate(panda7, q0, dt=1e-3, t_final=1.0, controller=ctrl)
    assert np.any(np.abs(free.tau) > effort)  # the law alone exceeds the limits
    r = pyoptc.simulate(panda7, q0, dt=1e-3, t_final=1.0, controller=ctrl, saturate=True)
    assert np.all(np.abs(r.tau) <= effort)
    assert np.any(np.abs(r.tau) == effort)  # saturation was active
    # the same as a callback returning the clipped law, without saturate
    def clipped(t, q, v):
        return np.clip(kp * (Q_PANDA - q) - kd * v + pyoptc.gravity(panda7, q), -effort, effort)

    r_py = pyoptc.simulate(panda7, q0, dt=1e-3, t_final=1.0, controller=clipped)
    assert_close(r.q, r_py.q, 1e-12, "saturate=True vs clipped callback")
    # open-loop torque is clipped too
    r_open = pyoptc.simulate(panda7, Q_PANDA, dt=1e-3, steps=5, torque=np.full(7, 1e3), saturate=True)
    np.testing.assert_array_equal(r_open.tau, np.tile(effort, (6, 1)))


def test_python_controller_may_call_simulate_aba_rnea_on_other_models(arm, panda):
    # A look-ahead controller: nested simulate / aba / rnea on a smaller model inside the outer
    # simulation (it re-sized the outer simulation's workspace: heap overflow).
    seen = []

    def look_ahead(t, q, v):
        pyoptc.simulate(arm, np.zeros(arm.nq), dt=1e-3, steps=2)
        seen.append(pyoptc.aba(arm, [0.1, 0.2], [0, 0], [1, 2]))
        pyoptc.rnea(panda, q, v, np.zeros(panda.nv))
        return -2.0 * v

    got = pyoptc.simulate(panda, 0.1 * np.ones(panda.nq), dt=1e-3, steps=20, controller=look_ahead)
    ref = pyoptc.simulate(panda, 0.1 * np.ones(panda.nq), dt=1e-3, steps=20, controller=lambda t, q, v: -2.0 * v)
    for name in ("q", "v", "a", "tau", "energy"):
        np.testing.assert_array_equal(getattr(got, name), getattr(ref, name))
    np.testing.assert_array_equal(seen[0], seen[-1])


def test_python_controller_in_simulate_batch_may_call_back(arm, panda):
    def controller(t, q, v):
        pyoptc.gravity(arm, np.zeros(arm.nq))  # (another model, nested)
        return pyoptc.gravity(panda, q) - 3.0 * v

    q0 = 0.1 * np.arange(3 * panda.nq).reshape(3, panda.nq) / panda.nq
    got = pyoptc.simulate_batch(panda, q0, dt=1e-3, steps=5, controller=controller, threads=4)
    for b in range(3):
        one = pyoptc.simulate(panda, q0[b], dt=1e-3, steps=5, controller=pyoptc.control.PDGravity(panda, q0[b], kp=0, kd=3))
        np.testing.assert_allclose(got.q[b], one.q, rtol=1e-13, atol=1e-13)


def test_python_controller_error_propagates_unchanged(arm):
    def broken(t, q, v):
        raise KeyError("from the controller")

    with pytest.raises(KeyError, match="from the controller"):
        pyoptc.simulate(arm, np.zeros(2), dt=1e-3, steps=3, controller=broken)
    with pytest.raises(KeyError, match="from the controller"):
        pyoptc.simulate_batch(arm, np.zeros((2, 2)), dt=1e-3, steps=3, controller=broken)


@pytest.mark.parametrize("law", ["PD", "PDGravity", "ComputedTorque"])
def test_joint_controllers_on_a_model_without_joints(law):
    m = pyoptc.Model.from_urdf('<robot name="r"><link name="base"/></robot>')
    controller = getattr(pyoptc.control, law)(m, np.zeros(0))
    out = pyoptc.simulate(m, [], dt=1e-3, steps=3, controller=controller)
    assert out.q.shape == (4, 0) and out.tau.shape == (4, 0)


def test_controller_and_saturation_rules_are_the_librarys(arm):
    with pytest.raises(ValueError, match="kp must be finite and >= 0"):
        pyoptc.control.PD(arm, np.zeros(2), kp=[1.0, -1.0])
    with pytest.raises(ValueError, match=r"kd has shape \(3,\), expected \(2,\)"):
        pyoptc.control.PD(arm, np.zeros(2), kd=[1.0, 1.0, 1.0])
    ctrl = pyoptc.control.PD(arm, np.zeros((7, 2)))
    with pytest.raises(ValueError, match="the controller's reference has 7 rows; this simulation has 4 knots"):
        pyoptc.simulate(arm, np.zeros(2), dt=1e-3, steps=3, controller=ctrl)
    limited = pyoptc.simulate(arm, np.zeros(2), dt=1e-3, steps=3, torque=[1e6, -1e6], saturate=True)
    np.testing.assert_array_equal(limited.tau[0], [60.0, -30.0])  # the URDF's effort limits
    free = pyoptc.Model.from_urdf('<robot name="r"><link name="a"/><link name="b"><inertial><mass value="1"/>'
                                  '<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>'
                                  '<joint name="j" type="continuous"><parent link="a"/><child link="b"/></joint></robot>')
    unclipped = pyoptc.simulate(free, [0.0], dt=1e-3, steps=3, torque=[1e6], saturate=True)  # no limit: none applied
    np.testing.assert_array_equal(unclipped.tau[:, 0], 1e6)


def test_threads_running_python_controllers_that_call_back(arm, panda):
    def controller(t, q, v):
        pyoptc.rnea(arm, [0, 0], [0, 0], [0, 0])  # (another model, nested)
        return pyoptc.gravity(panda, q) - 2.0 * v

    q0 = np.full(panda.nq, 0.2)
    ref = pyoptc.simulate(panda, q0, dt=1e-3, steps=10, controller=controller)
    with ThreadPoolExecutor(8) as pool:
        outs = list(pool.map(lambda _: pyoptc.simulate(panda, q0, dt=1e-3, steps=10, controller=controller), range(8)))
    for out in outs:
        np.testing.assert_array_equal(out.q, ref.q)
