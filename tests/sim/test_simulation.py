"""C++ forward-dynamics simulation: pyoptc.simulate / simulate_batch and the C++ controllers.

What is checked (each against an independent reference, never against itself):

- a pendulum against its analytic small-angle solution (free, and damped with rotor inertia),
  a block with Coulomb friction against its closed form;
- convergence orders measured from errors at dt, dt/2, dt/4 against a tight dopri5 reference:
  RK4 ~ 4, explicit and semi-implicit Euler ~ 1;
- energy on a 7-DOF arm (the Panda with its fingers fixed): conserved by RK4 without friction and
  torque (with rotor inertia too), E - tau.q conserved under a constant torque, strictly decreasing
  with friction;
- the C++ loop equals a plain Python loop over pyoptc.aba (same method, same step) to round-off;
- floating base (Solo12): energy, unit quaternion, the centre of mass falls as a parabola, dopri5
  agrees with RK4;
- batched rollouts equal single ones; the controllers (PD, PD + gravity, computed torque with and
  without model mismatch, saturation) and a Python callback implementing the same law;
- bad input raises ValueError naming the problem.
"""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

import pyoptc
from oracles import assert_close
from robots import Q_PANDA, urdf_path
from pyoptc.control import PD, ComputedTorque, PDGravity
from pyoptc.sim import SimulationResult

PANDA = urdf_path("panda")
SOLO = urdf_path("solo12")
G = 9.81

# ----------------------------------------------------------------------------- models








def pendulum(mass=1.0, l=0.5, Ic=0.02, damping=0.0, friction=0.0):
    """One link on a revolute joint about y, COM at distance l below the pivot (q = 0 hangs down).
    Inertia about the pivot: Ic + m l^2."""
    b = pyoptc.ModelBuilder()
    b.add_link("link", parent="base", joint="revolute", axis=[0, 1, 0], mass=mass, com=[0, 0, -l],
               inertia=np.diag([Ic, Ic, 1e-3]), damping=damping, friction=friction, effort=5.0)
    return b.build()


def double_pendulum():
    b = pyoptc.ModelBuilder()
    b.add_link("l1", parent="base", joint="revolute", axis=[0, 1, 0], mass=1.0, com=[0, 0, -0.5],
               inertia=np.diag([0.02, 0.02, 0.001]))
    b.add_link("l2", parent="l1", joint="revolute", axis=[0, 1, 0], xyz=[0, 0, -1.0], mass=0.7,
               com=[0, 0, -0.4], inertia=np.diag([0.01, 0.01, 0.001]))
    return b.build()




# ----------------------------------------------------------------------------- result layout


def test_result_layout_and_recorded_quantities(panda7, rng):
    q0, v0 = Q_PANDA + 0.1 * rng.normal(size=7), rng.normal(size=7)
    steps, dt = 20, 2e-3
    tau = rng.normal(size=(steps, 7))
    r = pyoptc.simulate(panda7, q0, v0, dt=dt, steps=steps, torque=tau)
    assert isinstance(r, SimulationResult)
    assert r.method == "rk4"
    assert r.t.shape == (steps + 1,) and r.q.shape == (steps + 1, 7) and r.v.shape == (steps + 1, 7)
    assert r.a.shape == (steps + 1, 7) and r.tau.shape == (steps + 1, 7) and r.energy.shape == (steps + 1,)
    for x in (r.t, r.q, r.v, r.a, r.tau, r.energy):
        assert isinstance(x, np.ndarray) and x.dtype == np.float64
    np.testing.assert_allclose(r.t, dt * np.arange(steps + 1), rtol=0, atol=1e-15)
    np.testing.assert_array_equal(r.q[0], q0)
    np.testing.assert_array_equal(r.v[0], v0)
    np.testing.assert_array_equal(r.tau[:steps], tau)  # zero-order hold: tau[k] acted over step k
    for k in range(steps + 1):
        assert_close(r.a[k], pyoptc.aba(panda7, r.q[k], r.v[k], r.tau[k]), 1e-13, f"a[{k}]")
        e = pyoptc.kinetic_energy(panda7, r.q[k], r.v[k]) + pyoptc.potential_energy(panda7, r.q[k])
        assert r.energy[k] == pytest.approx(e, rel=1e-13)
    # t_final instead of steps; (steps + 1) rows: the extra last row is only recorded
    r2 = pyoptc.simulate(panda7, q0, v0, dt=dt, t_final=steps * dt, torque=np.vstack([tau, tau[-1:] * 2]))
    np.testing.assert_array_equal(r2.q, r.q)
    np.testing.assert_array_equal(r2.tau[-1], tau[-1] * 2)
    # v0 defaults to zero, torque to zero
    r3 = pyoptc.simulate(panda7, q0, dt=dt, steps=3)
    np.testing.assert_array_equal(r3.v[0], np.zeros(7))
    np.testing.assert_array_equal(r3.tau, np.zeros((4, 7)))


# ----------------------------------------------------------------------------- analytic references


@pytest.mark.parametrize("method", ["rk4", "dopri5"])
def test_pendulum_small_angle(method):
    """theta(t) = theta0 cos(w t), w^2 = m g l / (Ic + m l^2); amplitude 1e-3 rad, so the
    nonlinearity shifts w by theta0^2 / 16 = 6e-8 (relative)."""
    mass, l, Ic = 1.0, 0.5, 0.02
    m = pendulum(mass, l, Ic)
    w = math.sqrt(mass * G * l / (Ic + mass * l * l))
    th0, dt = 1e-3, 1e-3
    r = pyoptc.simulate(m, [th0], [0.0], dt=dt, t_final=5.0, method=method)
    exact = th0 * np.cos(w * r.t)
    assert np.abs(r.q[:, 0] - exact).max() < 1e-5 * th0
    assert np.abs(r.v[:, 0] + th0 * w * np.sin(w * r.t)).max() < 1e-5 * th0 * w


def test_damped_pendulum_with_rotor_inertia():
    """(I + Ia) th'' + b th' + m g l th = 0: th = e^{-gt} (th0 cos(wd t) + g th0 / wd sin(wd t))."""
    mass, l, Ic, b, arm = 1.0, 0.5, 0.02, 0.15, 0.08
    m = pendulum(mass, l, Ic, damping=b).copy_with(armature=arm, joint_friction=True)
    I = Ic + mass * l * l + arm
    gamma, w2 = b / (2 * I), mass * G * l / I
    wd = math.sqrt(w2 - gamma**2)
    th0 = 1e-3
    r = pyoptc.simulate(m, [th0], [0.0], dt=1e-3, t_final=5.0)
    t = r.t
    exact = np.exp(-gamma * t) * (th0 * np.cos(wd * t) + gamma * th0 / wd * np.sin(wd * t))
    assert np.abs(r.q[:, 0] - exact).max() < 1e-5 * th0
    # without the armature the period differs: the armature really is in the dynamics
    r0 = pyoptc.simulate(m.copy_with(armature=0.0), [th0], [0.0], dt=1e-3, t_final=5.0)
    assert np.abs(r0.q[:, 0] - exact).max() > 0.1 * th0


def test_block_with_coulomb_friction():
    """A horizontal prismatic joint (gravity normal to it), mass m, Coulomb c, v0 > 0: constant
    deceleration c / m until it stops at t* = m v0 / c, then rests (|v| within c dt / m)."""
    mass, c, v0 = 2.0, 1.0, 1.0
    b = pyoptc.ModelBuilder()
    b.add_link("slider", parent="base", joint="prismatic", axis=[1, 0, 0], mass=mass, com=[0, 0, 0],
               inertia=np.eye(3) * 0.01, friction=c)
    m = b.build().copy_with(joint_friction=True)
    dt = 1e-3
    r = pyoptc.simulate(m, [0.0], [v0], dt=dt, t_final=3.0)
    t_stop = mass * v0 / c
    moving = r.t < t_stop - dt
    decel = c / mass
    np.testing.assert_allclose(r.q[moving, 0], v0 * r.t[moving] - 0.5 * decel * r.t[moving] ** 2, rtol=0, atol=1e-12)
    np.testing.assert_allclose(r.v[moving, 0], v0 - decel * r.t[moving], rtol=0, atol=1e-12)
    after = r.t > t_stop + dt
    assert np.abs(r.v[after, 0]).max() <= decel * dt * (1 + 1e-9)
    # explicit integration of sign(v) chatters around v = 0 (RK4 creeps at about decel dt / 6):
    # the block stays within decel dt (T - t*) of where it stopped
    assert np.abs(r.q[after, 0] - 0.5 * v0 * t_stop).max() < decel * dt * (3.0 - t_stop)


# ----------------------------------------------------------------------------- convergence orders


def fitted_order(dts, errors):
    return np.polyfit(np.log(dts), np.log(errors), 1)[0]


def trajectory_errors(model, q0, v0, t_final, method, dts):
    """Max error over the knots of (q, v) against dopri5 at rtol 1e-13 on the same grid."""
    errors = []
    for dt in dts:
        ref = pyoptc.simulate(model, q0, v0, dt=dt, t_final=t_final, method="dopri5", rtol=1e-13, atol=1e-14)
        r = pyoptc.simulate(model, q0, v0, dt=dt, t_final=t_final, method=method)
        errors.append(np.abs(np.hstack([r.q - ref.q, r.v - ref.v])).max())
    return np.array(errors)


@pytest.mark.parametrize(
    "method, dts, t_final, lo, hi",
    [
        ("rk4", [0.01, 0.005, 0.0025], 2.0, 3.7, 4.3),
        ("euler", [5e-4, 2.5e-4, 1.25e-4], 1.0, 0.8, 1.2),
        ("semi_implicit_euler", [5e-4, 2.5e-4, 1.25e-4], 1.0, 0.8, 1.2),
    ],
)
def test_convergence_order_double_pendulum(method, dts, t_final, lo, hi):
    m = double_pendulum()
    errors = trajectory_errors(m, [0.8, 0.3], [0.0, 0.0], t_final, method, dts)
    p = fitted_order(dts, errors)
    assert lo < p < hi, f"{method}: fitted order {p:.3f} from errors {errors}"


def test_convergence_order_panda_with_friction_and_torque(panda7, rng):
    """RK4 order 4 on the 7-DOF arm with rotor inertia, viscous + smooth Coulomb friction and a
    linearly interpolated torque sequence (defined on the coarsest grid, refined by repetition)."""
    m = panda7.copy_with(armature=0.1, damping=0.5, friction=0.3, coulomb_smoothing=0.1, joint_friction=True)
    q0, v0 = Q_PANDA, rng.normal(size=7)
    T, dts = 0.5, [0.01, 0.005, 0.0025]
    knots = np.linspace(0, T, 6)
    table = rng.normal(size=(6, 7)) * 5
    errors, ref = [], None
    for dt in dts:
        t = np.arange(round(T / dt) + 1) * dt
        tau = np.column_stack([np.interp(t, knots, table[:, j]) for j in range(7)])
        # linear interpolation on each grid gives the same piecewise-linear tau(t)
        r = pyoptc.simulate(m, q0, v0, dt=dt, t_final=T, torque=tau, interpolation="linear")
        ref = pyoptc.simulate(m, q0, v0, dt=dt, t_final=T, torque=tau, interpolation="linear",
                              method="dopri5", rtol=1e-13, atol=1e-14)
        errors.append(np.abs(np.hstack([r.q - ref.q, r.v - ref.v])).max())
    p = fitted_order(dts, errors)
    assert 3.7 < p < 4.3, f"rk4 on Panda: order {p:.3f}, errors {errors}"


def test_dopri5_adapts_within_a_coarse_step():
    m = double_pendulum()
    fine = pyoptc.simulate(m, [0.8, 0.3], [0, 0], dt=0.001, t_final=1.0, method="dopri5", rtol=1e-12, atol=1e-13)
    coarse = pyoptc.simulate(m, [0.8, 0.3], [0, 0], dt=0.1, t_final=1.0, method="dopri5", rtol=1e-10, atol=1e-12)
    assert coarse.substeps > 10  # several accepted substeps per step of 0.1 s
    assert_close(coarse.q[-1], fine.q[-1], 1e-7, "dopri5 dt=0.1 vs dt=0.001")
    rk4 = pyoptc.simulate(m, [0.8, 0.3], [0, 0], dt=0.1, t_final=1.0)
    assert np.abs(rk4.q[-1] - fine.q[-1]).max() > 1e-4  # RK4 at the same coarse step is far off


# ----------------------------------------------------------------------------- energy


def test_energy_conserved_rk4_panda(panda7, rng):
    q0, v0 = Q_PANDA + 0.3 * rng.normal(size=7), rng.normal(size=7)
    r = pyoptc.simulate(panda7, q0, v0, dt=5e-4, t_final=1.0)
    kinetic0 = pyoptc.kinetic_energy(panda7, q0, v0)
    assert kinetic0 > 0.5 and np.abs(r.v[-1] - v0).max() > 0.1  # it really moves
    drift = np.abs(r.energy - r.energy[0]).max()
    assert drift < 1e-7 * abs(r.energy[0]), f"energy drift {drift:.2e} J of {r.energy[0]:.3f} J"
    # RK4 drift shrinks ~ dt^4: at 4x the step it is much larger
    r4 = pyoptc.simulate(panda7, q0, v0, dt=2e-3, t_final=1.0)
    assert np.abs(r4.energy - r4.energy[0]).max() > 20 * drift


def test_energy_conserved_with_rotor_inertia(panda7, rng):
    """The recorded energy includes 1/2 armature v^2: then it is conserved."""
    m = panda7.copy_with(armature=np.linspace(0.05, 0.3, 7))
    q0, v0 = Q_PANDA, 2 * rng.normal(size=7)
    r = pyoptc.simulate(m, q0, v0, dt=5e-4, t_final=1.0)
    assert np.abs(r.energy - r.energy[0]).max() < 1e-7 * abs(r.energy[0])
    rotor = 0.5 * np.sum(m.armature * r.v**2, axis=1)
    assert np.ptp(rotor) > 1e-2  # the rotor energy changes a lot; the total does not


def test_semi_implicit_euler_keeps_energy_bounded():
    """Symplectic Euler: the pendulum's energy error stays bounded (O(dt)) over many periods, while
    explicit Euler pumps energy in."""
    m = pendulum()
    kw = dict(dt=1e-2, t_final=30.0)
    semi = pyoptc.simulate(m, [1.0], [0.0], method="semi_implicit_euler", **kw)
    explicit = pyoptc.simulate(m, [1.0], [0.0], method="euler", **kw)
    swing = np.ptp(semi.energy - semi.energy[0])
    e0 = semi.energy[0] - pyoptc.potential_energy(m, [0.0])  # energy above the rest position
    assert swing < 0.05 * e0
    half = len(semi.t) // 2  # no secular growth: the second half is no worse than the first
    assert np.abs(semi.energy[half:] - semi.energy[0]).max() < 1.5 * np.abs(semi.energy[:half] - semi.energy[0]).max()
    assert explicit.energy[-1] - explicit.energy[0] > 0.5 * e0


def test_energy_balance_under_constant_torque(panda7, rng):
    """dE/dt = v . tau; for a constant tau, E - tau . q is conserved."""
    tau = rng.normal(size=7) * np.r_[[3.0] * 4, [0.2] * 3]  # N m (the wrist is light)
    r = pyoptc.simulate(panda7, Q_PANDA, np.zeros(7), dt=5e-4, t_final=1.0, torque=tau)
    invariant = r.energy - r.q @ tau
    assert np.ptp(r.energy) > 0.1
    assert np.abs(invariant - invariant[0]).max() < 1e-7 * max(1.0, abs(invariant[0]))


@pytest.mark.parametrize("eps", [0.0, 0.05], ids=["sign", "tanh"])
def test_energy_decreases_monotonically_with_friction(panda7, eps, rng):
    m = panda7.copy_with(damping=0.5, friction=0.3, armature=0.05, joint_friction=True, coulomb_smoothing=eps)
    q0, v0 = Q_PANDA + 0.3 * rng.normal(size=7), 2 * rng.normal(size=7)
    r = pyoptc.simulate(m, q0, v0, dt=1e-3, t_final=1.0)
    dE = np.diff(r.energy)
    assert np.all(dE < 0), f"energy rises at steps {np.flatnonzero(dE >= 0)}"
    assert r.energy[0] - r.energy[-1] > 1.0
    # the dissipated energy equals the friction work: integral of v . F(v) (trapezoid)
    F = m.damping * r.v + m.friction * (np.tanh(r.v / eps) if eps > 0 else np.sign(r.v))
    power = np.sum(r.v * F, axis=1)
    work = np.sum(0.5 * (power[1:] + power[:-1])) * 1e-3
    assert r.energy[0] - r.energy[-1] == pytest.approx(work, rel=1e-2 if eps == 0 else 1e-4)
    # the same model with friction switched off conserves energy
    r0 = pyoptc.simulate(m.copy_with(joint_friction=False), q0, v0, dt=1e-3, t_final=1.0)
    assert np.abs(r0.energy - r0.energy[0]).max() < 1e-5 * abs(r0.energy[0])


# ----------------------------------------------------------------------------- C++ = Python loop


def python_rollout(model, q0, v0, dt, steps, tau, method, interpolation="zoh"):
    """The integrators written plainly in Python over pyoptc.aba (fixed base: dq/dt = v).
    tau: (steps + 1, nv), tau[k] at knot k."""
    q, v = np.array(q0, dtype=float), np.array(v0, dtype=float)
    qs, vs = [q], [v]
    for k in range(steps):
        if method == "euler":
            a = pyoptc.aba(model, q, v, tau[k])
            q, v = q + dt * v, v + dt * a
        elif method == "semi_implicit_euler":
            a = pyoptc.aba(model, q, v, tau[k])
            v = v + dt * a
            q = q + dt * v
        elif method == "rk4":
            if interpolation == "zoh":
                t0, tm, t1 = tau[k], tau[k], tau[k]
            else:
                t0, tm, t1 = tau[k], 0.5 * tau[k] + 0.5 * tau[k + 1], tau[k + 1]
            k1q, k1v = v, pyoptc.aba(model, q, v, t0)
            k2q, k2v = v + 0.5 * dt * k1v, pyoptc.aba(model, q + 0.5 * dt * k1q, v + 0.5 * dt * k1v, tm)
            k3q, k3v = v + 0.5 * dt * k2v, pyoptc.aba(model, q + 0.5 * dt * k2q, v + 0.5 * dt * k2v, tm)
            k4q, k4v = v + dt * k3v, pyoptc.aba(model, q + dt * k3q, v + dt * k3v, t1)
            q = q + dt / 6 * (k1q + 2 * k2q + 2 * k3q + k4q)
            v = v + dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
        qs.append(q)
        vs.append(v)
    return np.array(qs), np.array(vs)


@pytest.mark.parametrize(
    "method, interpolation",
    [("euler", "zoh"), ("semi_implicit_euler", "zoh"), ("rk4", "zoh"), ("rk4", "linear")],
)
def test_cpp_equals_python_loop(panda7, method, interpolation, rng):
    m = panda7.copy_with(armature=0.1, damping=0.4, friction=0.2, joint_friction=True)
    q0, v0 = Q_PANDA + 0.2 * rng.normal(size=7), rng.normal(size=7)
    steps, dt = 60, 2e-3
    tau = rng.normal(size=(steps + 1, 7)) * 4
    r = pyoptc.simulate(m, q0, v0, dt=dt, steps=steps, torque=tau, method=method, interpolation=interpolation)
    q, v = python_rollout(m, q0, v0, dt, steps, tau, method, interpolation)
    assert_close(r.q, q, 1e-12, f"{method} q")
    assert_close(r.v, v, 1e-12, f"{method} v")


# ----------------------------------------------------------------------------- floating base


@pytest.fixture(scope="module")
def solo_spinning(solo):
    rng = np.random.default_rng(7)
    q0 = pyoptc.random_configuration(solo, rng)
    q0[:3] = [0.1, -0.2, 0.5]
    v0 = rng.normal(size=solo.nv)
    v0[:6] = [0.5, -0.3, 1.0, 2.0, -1.0, 3.0]  # thrown upwards and spinning about all axes
    return q0, v0


def test_floating_base_free_fall(solo, solo_spinning):
    q0, v0 = solo_spinning
    dt = 1e-3
    r = pyoptc.simulate(solo, q0, v0, dt=dt, t_final=0.5)
    # energy conserved (gravity on, no torque)
    assert np.abs(r.energy - r.energy[0]).max() < 1e-8 * abs(r.energy[0])
    # quaternion stays unit
    assert np.abs(np.linalg.norm(r.q[:, 3:7], axis=1) - 1).max() < 1e-14
    # the base really rotates (more than 1 rad) and falls
    R0, R1 = (pyoptc.frame_pose(solo, r.q[k], solo.root_link)[:3, :3] for k in (0, -1))
    assert np.arccos(np.clip((np.trace(R0.T @ R1) - 1) / 2, -1, 1)) > 1.0
    # the centre of mass moves on a parabola with acceleration g
    com = np.array([pyoptc.center_of_mass(solo, q) for q in r.q])
    for axis, g in enumerate(solo.gravity):
        c2, c1, c0 = np.polyfit(r.t, com[:, axis], 2)
        assert 2 * c2 == pytest.approx(g, abs=1e-6)
        assert np.abs(np.polyval([c2, c1, c0], r.t) - com[:, axis]).max() < 1e-9


def test_floating_base_friction_dissipates(solo, solo_spinning):
    """Joint friction (viscous + smooth Coulomb) and rotor inertia on the legs: the energy falls at
    every step; switched off, it is conserved (with the rotors' energy counted)."""
    q0, v0 = solo_spinning
    m = solo.copy_with(damping=0.1, friction=0.05, armature=0.01, coulomb_smoothing=0.01, joint_friction=True)
    r = pyoptc.simulate(m, q0, v0, dt=1e-3, t_final=0.5)
    assert np.all(np.diff(r.energy) < 0)
    r0 = pyoptc.simulate(m.copy_with(joint_friction=False), q0, v0, dt=1e-3, t_final=0.5)
    assert np.abs(r0.energy - r0.energy[0]).max() < 1e-8 * abs(r0.energy[0])


def test_floating_base_dopri5_agrees_with_rk4(solo, solo_spinning):
    q0, v0 = solo_spinning
    rk4 = pyoptc.simulate(solo, q0, v0, dt=5e-4, t_final=0.3)
    dp5 = pyoptc.simulate(solo, q0, v0, dt=5e-4, t_final=0.3, method="dopri5", rtol=1e-11, atol=1e-12)
    assert_close(dp5.q, rk4.q, 1e-8, "dopri5 vs rk4 q")
    assert_close(dp5.v, rk4.v, 1e-8, "dopri5 vs rk4 v")
    assert np.abs(np.linalg.norm(dp5.q[:, 3:7], axis=1) - 1).max() < 1e-14


def test_floating_base_rk4_order(solo, solo_spinning):
    q0, v0 = solo_spinning
    dts = [0.01, 0.005, 0.0025]
    errors = trajectory_errors(solo, q0, v0, 0.3, "rk4", dts)
    assert 3.7 < fitted_order(dts, errors) < 4.3, errors


# ----------------------------------------------------------------------------- batched rollouts












# ----------------------------------------------------------------------------- controllers

















# ----------------------------------------------------------------------------- bad input


BAD = {
    "dt zero": (lambda m: pyoptc.simulate(m, Q_PANDA, dt=0.0, steps=10), r"\bdt\b"),
    "dt negative": (lambda m: pyoptc.simulate(m, Q_PANDA, dt=-1e-3, steps=10), r"\bdt\b"),
    "dt negative with t_final": (lambda m: pyoptc.simulate(m, Q_PANDA, dt=-1e-3, t_final=1.0), r"\bdt\b"),
    "dt nan": (lambda m: pyoptc.simulate(m, Q_PANDA, dt=float("nan"), steps=10), r"\bdt\b"),
    "steps zero": (lambda m: pyoptc.simulate(m, Q_PANDA, steps=0), r"steps"),
    "steps negative": (lambda m: pyoptc.simulate(m, Q_PANDA, steps=-3), r"steps"),
    "steps fractional": (lambda m: pyoptc.simulate(m, Q_PANDA, steps=2.5), r"steps"),
    "neither steps nor t_final": (lambda m: pyoptc.simulate(m, Q_PANDA), r"steps.*t_final|t_final.*steps"),
    "both steps and t_final": (lambda m: pyoptc.simulate(m, Q_PANDA, steps=3, t_final=1.0), r"steps.*t_final|t_final.*steps"),
    "t_final not a multiple of dt": (lambda m: pyoptc.simulate(m, Q_PANDA, dt=1e-3, t_final=0.0105), r"t_final"),
    "t_final zero": (lambda m: pyoptc.simulate(m, Q_PANDA, dt=1e-3, t_final=0.0), r"t_final"),
    "t_final nan": (lambda m: pyoptc.simulate(m, Q_PANDA, dt=1e-3, t_final=float("nan")), r"t_final"),
    "t_final inf": (lambda m: pyoptc.simulate(m, Q_PANDA, dt=1e-3, t_final=float("inf")), r"t_final"),
    "q0 size": (lambda m: pyoptc.simulate(m, np.zeros(6), steps=3), r"q0.*shape|shape.*q0"),
    "q0 2-D in simulate": (lambda m: pyoptc.simulate(m, np.zeros((2, 7)), steps=3), r"q0"),
    "v0 size": (lambda m: pyoptc.simulate(m, Q_PANDA, np.zeros(8), steps=3), r"v0.*shape|shape.*v0"),
    "torque size": (lambda m: pyoptc.simulate(m, Q_PANDA, steps=3, torque=np.zeros(6)), r"torque"),
    "torque rows": (lambda m: pyoptc.simulate(m, Q_PANDA, steps=3, torque=np.zeros((7, 7))), r"torque.*rows"),
    "torque 3-D in simulate": (lambda m: pyoptc.simulate(m, Q_PANDA, steps=3, torque=np.zeros((2, 3, 7))), r"torque"),
    "q_ref size": (lambda m: pyoptc.simulate(m, Q_PANDA, steps=3, controller=PD(m, np.zeros(6))), r"q_ref"),
    "v_ref size": (lambda m: pyoptc.simulate(m, Q_PANDA, steps=3, controller=PD(m, Q_PANDA, np.zeros(3))), r"v_ref"),
    "q_ref rows": (lambda m: pyoptc.simulate(m, Q_PANDA, steps=3, controller=PD(m, np.zeros((9, 7)))),
                   r"(q_ref|reference).*rows|rows.*(q_ref|reference)"),
    "a_ref rows": (lambda m: pyoptc.simulate(m, Q_PANDA, steps=3,
                                             controller=ComputedTorque(m, Q_PANDA, a_ref=np.zeros((2, 7))))
                   , r"(a_ref|reference).*rows|rows.*(a_ref|reference)"),
    "kp size": (lambda m: PD(m, Q_PANDA, kp=np.ones(3)), r"kp"),
    "kp negative": (lambda m: PD(m, Q_PANDA, kp=-1.0), r"kp"),
    "kp nan (scalar)": (lambda m: PD(m, Q_PANDA, kp=float("nan")), r"kp"),
    "kd inf (scalar)": (lambda m: PDGravity(m, Q_PANDA, kd=float("inf")), r"kd"),
    "kp nan (array)": (lambda m: ComputedTorque(m, Q_PANDA, kp=np.full(7, np.nan), kd=1.0), r"kp"),
    "q0 nan": (lambda m: pyoptc.simulate(m, np.full(7, np.nan), steps=3), r"q0.*(finite|nan)"),
    "v0 inf": (lambda m: pyoptc.simulate(m, Q_PANDA, np.r_[np.zeros(6), np.inf], steps=3), r"v0.*(finite|inf)"),
    "torque nan": (lambda m: pyoptc.simulate(m, Q_PANDA, steps=3, torque=np.full((3, 7), np.nan)), r"torque.*(finite|nan)"),
    "unknown method": (lambda m: pyoptc.simulate(m, Q_PANDA, steps=3, method="rk45"), r"method.*rk45|rk45.*method"),
    "unknown interpolation": (lambda m: pyoptc.simulate(m, Q_PANDA, steps=3, torque=np.zeros(7), interpolation="cubic"),
                              r"interpolation"),
    "torque and controller": (lambda m: pyoptc.simulate(m, Q_PANDA, steps=3, torque=np.zeros(7), controller=PD(m, Q_PANDA)),
                              r"torque.*controller|controller.*torque"),
    "controller not callable": (lambda m: pyoptc.simulate(m, Q_PANDA, steps=3, controller=42), r"controller"),
    "callback returns the wrong size": (lambda m: pyoptc.simulate(m, Q_PANDA, steps=3, controller=lambda t, q, v: np.zeros(3)),
                                        r"controller.*shape|shape.*controller"),
    "callback returns nan": (lambda m: pyoptc.simulate(m, Q_PANDA, steps=3, controller=lambda t, q, v: np.full(7, np.nan)),
                             r"controller.*finite"),
    "controller model of another size": (
        lambda m: pyoptc.simulate(pyoptc.Model.from_urdf(PANDA), np.zeros(9), steps=3, controller=PD(m, Q_PANDA)),
        r"controller.*nv|nv.*controller"),
    "rtol zero": (lambda m: pyoptc.simulate(m, Q_PANDA, steps=3, method="dopri5", rtol=0.0), r"rtol"),
    "diverging state": (lambda m: pyoptc.simulate(pendulum(), [3.0], [1e200], dt=1.0, steps=30), r"diverge|finite"),
    # a step far too large for RK4 on the arm: the message must say that the simulation diverged
    "diverging rk4 on the arm": (lambda m: pyoptc.simulate(m, Q_PANDA, np.full(7, 5.0), dt=0.05, steps=200),
                                 r"diverge"),
    "diverging euler on the arm": (lambda m: pyoptc.simulate(m, Q_PANDA, np.full(7, 5.0), dt=0.05, steps=200,
                                                             method="euler"), r"diverge"),
    "batch without a batch axis": (lambda m: pyoptc.simulate_batch(m, Q_PANDA, steps=3), r"simulate_batch|\(B"),
    "batch sizes disagree": (lambda m: pyoptc.simulate_batch(m, np.zeros((2, 7)), np.zeros((3, 7)), steps=3), r"disagree|rows"),
    "batch torque rollouts disagree": (
        lambda m: pyoptc.simulate_batch(m, np.zeros((2, 7)), steps=3, torque=np.zeros((3, 3, 7))), r"torque.*rollouts"),
    "batch torque rows": (lambda m: pyoptc.simulate_batch(m, np.zeros((2, 7)), steps=3, torque=np.zeros((2, 9, 7))),
                          r"torque.*rows"),
    "batch q0 nan": (lambda m: pyoptc.simulate_batch(m, np.full((2, 7), np.nan), steps=3), r"q0.*finite"),
    "batch unknown method": (lambda m: pyoptc.simulate_batch(m, np.zeros((2, 7)), steps=3, method="midpoint"), r"method"),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_input(case, panda7):
    call, pattern = BAD[case]
    with pytest.raises(ValueError, match=f"(?is){pattern}"):
        call(panda7)


def test_bad_input_floating_base(solo):
    q = pyoptc.random_configuration(solo, np.random.default_rng(0))
    # (PD and PDGravity act on the joints of a floating-base model: tests/sim/test_contact_simulation.py)
    with pytest.raises(ValueError, match="(?i)fixed-base|floating"):
        ComputedTorque(solo, q)
    with pytest.raises(ValueError, match="(?i)quaternion"):
        pyoptc.simulate(solo, np.zeros(solo.nq), steps=3)
    with pytest.raises(ValueError, match="(?i)quaternion"):
        pyoptc.simulate_batch(solo, np.zeros((2, solo.nq)), steps=3)
    with pytest.raises(ValueError, match="(?i)controller.*nq|nq.*controller"):
        pyoptc.simulate(solo, q, steps=3, controller=PD(pyoptc.Model.from_urdf(SOLO), np.zeros(12)))


def test_steps_beyond_the_int_range_are_refused(panda7):
    """2**32 + 3 steps (hundreds of GB of output) must be refused, not silently run as 3 steps."""
    for call in (lambda: pyoptc.simulate(panda7, Q_PANDA, dt=1e-3, steps=2**32 + 3),
                 lambda: pyoptc.simulate_batch(panda7, np.tile(Q_PANDA, (2, 1)), dt=1e-3, steps=2**32 + 3)):
        with pytest.raises((ValueError, MemoryError)):
            r = call()
            print("returned knots:", r.t.shape)


def test_steps_overflowing_int_do_not_crash():
    """2**31 + 5 steps (negative as a C int) must raise ValueError, not crash (fresh interpreter)."""
    code = (
        "import pyoptc, numpy as np\n"
        "b = pyoptc.ModelBuilder()\n"
        "b.add_link('l', parent='base', joint='revolute', axis=[0, 1, 0], mass=1.0, com=[0, 0, -0.5],"
        " inertia=np.eye(3) * 0.01)\n"
        "m = b.build()\n"
        "try:\n"
        "    pyoptc.simulate(m, [0.1], dt=1e-3, steps=2**31 + 5)\n"
        "except (ValueError, MemoryError) as e:\n"
        "    print(type(e).__name__, e)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, f"interpreter died with code {out.returncode}: {out.stderr[-500:]}"
    assert "Error" in out.stdout, out.stdout


def test_saturate_takes_unbounded_and_unspecified_effort_limits():
    """inf (no limit) and a URDF-style effort of 0 ("not specified", as in pyoptc.ocp) clip nothing."""
    m = pyoptc.ModelBuilder()
    m.add_link("l", parent="base", joint="revolute", axis=[0, 1, 0], mass=1.0, com=[0, 0, -0.5],
               inertia=np.eye(3) * 0.01)  # no effort limit: inf
    model = m.build()
    assert np.isinf(model.effort_limit[0])
    run = pyoptc.simulate(model, [0.1], steps=3, torque=[1e3], saturate=True)
    assert np.all(run.tau == 1e3)
    batch = pyoptc.simulate_batch(model, [[0.1], [0.2]], steps=3, torque=[1e3], saturate=True)
    assert np.all(batch.tau == 1e3)
    b = pyoptc.ModelBuilder()
    b.add_link("l", parent="base", joint="revolute", axis=[0, 1, 0], mass=1.0, com=[0, 0, -0.5],
               inertia=np.eye(3) * 0.01, joint_name="unspecified_joint", effort=0.0)
    run = pyoptc.simulate(b.build(), [0.1], steps=3, torque=[5.0], saturate=True)
    assert np.all(run.tau == 5.0)
