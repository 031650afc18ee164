"""pyoptc.simulate(..., record_every=m) and simulate(..., sensitivities=True).

- record_every: the recorded rows are exactly the full run's rows at knots 0, m, 2m, ... and the
  last (bit for bit); energy there equals the independent energy functions; bad m is refused.
- sensitivities: dxN_dx0 and dxN_dtau against central finite differences of whole rollouts (q
  perturbed on the manifold, q (+) d), for explicit Euler, semi-implicit Euler and RK4, on a
  fixed-base arm and a floating-base quadruped, both with viscous + smooth Coulomb friction and
  rotor inertia; linear interpolation of the torque table; saturation; refusals.
"""
from __future__ import annotations

import numpy as np
import pytest

import pyoptc
from oracles import assert_close, ominus, oplus
from robots import ROBOTS_DIR
from pyoptc.control import PD

PANDA = str(ROBOTS_DIR / "panda_description/urdf/panda.urdf")
SOLO = str(ROBOTS_DIR / "solo_description/robots/solo12.urdf")
METHODS = ("euler", "semi_implicit_euler", "rk4")


@pytest.fixture(scope="module")
def panda():
    m = pyoptc.Model.from_urdf(PANDA)
    n = m.nv
    return m.copy_with(damping=np.linspace(0.2, 2, n), friction=np.linspace(0.1, 1, n),
                       armature=np.linspace(0.05, 0.45, n), joint_friction=True, coulomb_smoothing=0.5)


@pytest.fixture(scope="module")
def solo():
    m = pyoptc.Model.from_urdf(SOLO, floating_base=True)
    return m.copy_with(damping=0.3, friction=0.2, armature=0.01, joint_friction=True, coulomb_smoothing=0.8)


def start(model, rng):
    q = pyoptc.random_configuration(model, rng)
    return q, rng.normal(size=model.nv)


# --------------------------------------------------------------------------- record_every


@pytest.mark.parametrize("method", ["rk4", "semi_implicit_euler", "dopri5"])
@pytest.mark.parametrize("every", [1, 3, 7, 40, 1000])
def test_record_every_keeps_the_rows_of_the_full_run(panda, method, every, rng):
    steps, dt = 40, 2e-3
    q0, v0 = start(panda, rng)
    tau = rng.normal(size=(steps, panda.nv))
    full = pyoptc.simulate(panda, q0, v0, dt=dt, steps=steps, torque=tau, method=method)
    part = pyoptc.simulate(panda, q0, v0, dt=dt, steps=steps, torque=tau, method=method, record_every=every)
    knots = sorted(set(range(0, steps + 1, every)) | {steps})
    assert part.t.shape == (len(knots),) and part.q.shape == (len(knots), panda.nq)
    np.testing.assert_allclose(part.t, np.array(knots) * dt, rtol=0, atol=1e-15)
    for name in ("q", "v", "a", "tau", "energy"):
        np.testing.assert_array_equal(getattr(part, name), getattr(full, name)[knots], err_msg=name)


def test_record_every_in_batches(panda, rng):
    q0 = np.stack([start(panda, rng)[0] for _ in range(3)])
    full = pyoptc.simulate_batch(panda, q0, dt=1e-3, steps=10)
    part = pyoptc.simulate_batch(panda, q0, dt=1e-3, steps=10, record_every=4)
    assert part.q.shape == (3, 4, panda.nq) and part.energy.shape == (3, 4)
    np.testing.assert_array_equal(part.t, full.t[[0, 4, 8, 10]])
    for name in ("q", "v", "a", "tau", "energy"):
        np.testing.assert_array_equal(getattr(part, name), getattr(full, name)[:, [0, 4, 8, 10]], err_msg=name)


def test_recorded_energy_equals_the_energy_functions_floating_base(solo, rng):
    """The energy recorded from ABA's joint placements equals kinetic_energy + potential_energy."""
    q0, v0 = start(solo, rng)
    r = pyoptc.simulate(solo, q0, v0, dt=2e-3, steps=30, torque=rng.normal(size=solo.nv), record_every=4)
    for q, v, e in zip(r.q, r.v, r.energy):
        expected = pyoptc.kinetic_energy(solo, q, v) + pyoptc.potential_energy(solo, q)
        assert e == pytest.approx(expected, rel=1e-13, abs=1e-13)
    assert np.all(np.isnan(pyoptc.simulate(solo, q0, v0, steps=3, energy=False).energy))


@pytest.mark.parametrize("bad", [0, -2, 2.5, "3", True, None])
def test_record_every_refused(panda, bad):
    q0 = np.zeros(panda.nq)
    for call in (lambda: pyoptc.simulate(panda, q0, steps=3, record_every=bad),
                 lambda: pyoptc.simulate_batch(panda, np.stack([q0, q0]), steps=3, record_every=bad)):
        with pytest.raises(ValueError, match="record_every"):
            call()


# --------------------------------------------------------------------------- sensitivities


def final_state(model, q0, v0, tau, qN_nominal, **kw):
    r = pyoptc.simulate(model, q0, v0, torque=tau, **kw)
    return np.concatenate([ominus(model, r.q[-1], qN_nominal), r.v[-1]])


def check_against_finite_differences(model, q0, v0, tau, rows, h=1e-6, rtol=2e-6, **kw):
    """dxN_dx0 (all columns) and dxN_dtau (the given table rows) against central differences."""
    nv = model.nv
    r = pyoptc.simulate(model, q0, v0, torque=tau, sensitivities=True, **kw)
    tau = np.asarray(tau, dtype=float)
    R = 1 if tau.ndim == 1 else tau.shape[0]
    assert r.dxN_dx0.shape == (2 * nv, 2 * nv) and r.dxN_dtau.shape == (2 * nv, R, nv)
    qN = r.q[-1]

    def x(q, v, t):
        return final_state(model, q, v, t, qN, **kw)

    E = np.eye(nv)
    fd_q = np.column_stack([(x(oplus(model, q0, h * e), v0, tau) - x(oplus(model, q0, -h * e), v0, tau)) / (2 * h)
                            for e in E])
    fd_v = np.column_stack([(x(q0, v0 + h * e, tau) - x(q0, v0 - h * e, tau)) / (2 * h) for e in E])
    assert_close(r.dxN_dx0, np.hstack([fd_q, fd_v]), rtol, "dxN_dx0")
    for row in rows:
        cols = []
        for e in E:
            dt = np.zeros_like(tau)
            if tau.ndim == 1:
                dt[:] = h * e
            else:
                dt[row] = h * e
            cols.append((x(q0, v0, tau + dt) - x(q0, v0, tau - dt)) / (2 * h))
        assert_close(r.dxN_dtau[:, row, :], np.column_stack(cols), rtol, f"dxN_dtau row {row}")
    return r


@pytest.mark.parametrize("method", METHODS)
def test_sensitivities_fixed_base(panda, method, rng):
    steps = 15
    q0, v0 = start(panda, rng)
    tau = 5 * rng.normal(size=(steps, panda.nv))
    check_against_finite_differences(panda, q0, v0, tau, rows=[0, 7, steps - 1], dt=4e-3, steps=steps, method=method)


@pytest.mark.parametrize("method", METHODS)
def test_sensitivities_floating_base(solo, method, rng):
    steps = 12
    q0, v0 = start(solo, rng)
    v0[3:6] *= 3  # a tumbling base: the quaternion moves a lot
    tau = rng.normal(size=(steps + 1, solo.nv))
    r = check_against_finite_differences(solo, q0, v0, tau, rows=[0, 5, steps], dt=5e-3, steps=steps, method=method)
    # the extra last row acts only at the recorded final knot: no effect on the final state
    np.testing.assert_array_equal(r.dxN_dtau[:, steps, :], 0.0)


def test_sensitivities_linear_interpolation_and_constant_torque(solo, panda, rng):
    steps = 10
    q0, v0 = start(solo, rng)
    tau = rng.normal(size=(steps + 1, solo.nv))
    check_against_finite_differences(solo, q0, v0, tau, rows=[0, 4, steps], dt=5e-3, steps=steps,
                                     interpolation="linear")
    q0, v0 = start(panda, rng)
    r = check_against_finite_differences(panda, q0, v0, rng.normal(size=panda.nv), rows=[0], dt=5e-3, steps=steps)
    # a constant torque is the sum over a per-step table holding the same rows
    per_step = pyoptc.simulate(panda, q0, v0, dt=5e-3, steps=steps, torque=np.tile(r.tau[0], (steps, 1)),
                               sensitivities=True)
    assert_close(r.dxN_dtau[:, 0, :], per_step.dxN_dtau.sum(axis=1), 1e-12, "constant = sum of rows")
    assert_close(r.dxN_dx0, per_step.dxN_dx0, 1e-13, "same rollout, same dxN_dx0")


def test_sensitivities_with_saturation(panda, rng):
    """Clipped torques have slope 0; the others pass: FD (away from the limits) agrees."""
    steps = 8
    q0, v0 = start(panda, rng)
    limit = panda.effort_limit
    tau = np.where(rng.random((steps, panda.nv)) < 0.5, 3.0, 0.3) * limit * rng.choice([-1, 1], (steps, panda.nv))
    r = check_against_finite_differences(panda, q0, v0, tau, rows=[0, 3, steps - 1], dt=4e-3, steps=steps,
                                         saturate=True)
    clipped = np.abs(tau) > limit
    assert clipped.any() and (~clipped).any()
    np.testing.assert_array_equal(r.dxN_dtau[:, clipped], 0.0)
    assert np.all(np.abs(r.dxN_dtau[panda.nv:, ~clipped]).max(axis=0) > 0)


def test_sensitivities_of_a_free_body_closed_form():
    """A free rigid body without gravity, not spinning: it moves as p_N = p_0 + T R v_lin
    (T = steps dt), R_N = R_0, v_N = v_0, exactly for every method. Then, in the tangent space:
    d p_N / d p_0 = I, d p_N / d theta_0 = -T [v_lin]x, d theta_N / d theta_0 = I,
    d p_N / d v_lin = T I, d v_N / d v_lin = I, and d v_lin,N / d force = T / m I."""
    b = pyoptc.ModelBuilder(mass=2.0, inertia=np.diag([0.1, 0.2, 0.3]))
    model = b.build(floating_base=True, gravity=[0.0, 0.0, 0.0])
    assert model.nv == 6
    q0 = np.array([0.1, 0.2, 0.3, 0.0, 0.0, np.sin(0.3), np.cos(0.3)])
    v_lin = np.array([1.0, -0.5, 0.2])
    v0 = np.append(v_lin, np.zeros(3))
    dt, steps = 1e-2, 5
    T = steps * dt
    skew = np.array([[0, -v_lin[2], v_lin[1]], [v_lin[2], 0, -v_lin[0]], [-v_lin[1], v_lin[0], 0]])
    for method in METHODS:
        r = pyoptc.simulate(model, q0, v0, dt=dt, steps=steps, method=method, sensitivities=True)
        J = r.dxN_dx0
        assert_close(J[:6, :3], np.vstack([np.eye(3), np.zeros((3, 3))]), 1e-12, f"{method} d q_N / d p_0")
        assert_close(J[:3, 3:6], -T * skew, 1e-12, f"{method} d p_N / d theta_0")
        assert_close(J[3:6, 3:6], np.eye(3), 1e-12, f"{method} d theta_N / d theta_0")
        assert_close(J[6:, :6], np.zeros((6, 6)), 1e-12, f"{method} d v_N / d q_0")
        assert_close(J[:3, 6:9], T * np.eye(3), 1e-12, f"{method} d p_N / d v_lin")
        assert_close(J[6:, 6:9], np.vstack([np.eye(3), np.zeros((3, 3))]), 1e-12, f"{method} d v_N / d v_lin")
        assert r.dxN_dtau.shape == (12, 1, 6)  # torque None: one (zero) row, a constant wrench
        assert_close(r.dxN_dtau[6:9, 0, 0:3], T / 2.0 * np.eye(3), 1e-12, f"{method} d v_N / d force")


def test_sensitivities_refused(panda):
    q0 = np.zeros(panda.nq)
    with pytest.raises(ValueError, match="(?i)sensitivities.*open-loop|controller"):
        pyoptc.simulate(panda, q0, steps=3, controller=PD(panda.copy_with(joint_friction=False), q0),
                        sensitivities=True)
    with pytest.raises(ValueError, match="(?i)sensitivities.*controller"):
        pyoptc.simulate(panda, q0, steps=3, controller=lambda t, q, v: np.zeros(panda.nv), sensitivities=True)
    with pytest.raises(ValueError, match="(?i)sensitivities.*dopri5"):
        pyoptc.simulate(panda, q0, steps=3, method="dopri5", sensitivities=True)
    r = pyoptc.simulate(panda, q0, steps=3)
    assert r.dxN_dx0 is None and r.dxN_dtau is None


@pytest.mark.parametrize("shared", [True, False], ids=["shared-table", "table-per-rollout"])
def test_batched_sensitivities_are_each_rollouts_own(solo, shared, rng):
    """simulate_batch(..., sensitivities=True) on 2 threads: rollout b's Jacobians are those of
    simulate(..., sensitivities=True) from its own start and table (which the tests above check
    against finite differences), bit for bit."""
    B, steps = 5, 30
    q0 = np.array([start(solo, rng)[0] for _ in range(B)])
    v0 = 0.3 * rng.normal(size=(B, solo.nv))
    tau = rng.normal(size=(steps, solo.nv)) if shared else rng.normal(size=(B, steps, solo.nv))
    tau[..., :6] = 0.0
    batch = pyoptc.simulate_batch(solo, q0, v0, dt=2e-3, steps=steps, torque=tau, threads=2, sensitivities=True)
    assert batch.dxN_dx0.shape == (B, 2 * solo.nv, 2 * solo.nv)
    assert batch.dxN_dtau.shape == (B, 2 * solo.nv, steps, solo.nv)
    for b in range(B):
        one = pyoptc.simulate(solo, q0[b], v0[b], dt=2e-3, steps=steps, torque=tau if shared else tau[b],
                              sensitivities=True)
        assert np.array_equal(batch.dxN_dx0[b], one.dxN_dx0) and np.array_equal(batch.dxN_dtau[b], one.dxN_dtau)
        assert np.array_equal(batch.q[b], one.q)
    assert not np.array_equal(batch.dxN_dx0[0], batch.dxN_dx0[1])  # (rollouts differ)
    plain = pyoptc.simulate_batch(solo, q0, v0, dt=2e-3, steps=steps, torque=tau)
    assert plain.dxN_dx0 is None and plain.dxN_dtau is None


def test_batched_sensitivities_refuse_a_controller_naming_the_rollout(panda):
    q0 = np.zeros((3, panda.nq))
    with pytest.raises(ValueError, match="rollout 0: .*[Ss]ensitivities.*controller"):
        pyoptc.simulate_batch(panda, q0, steps=3, controller=PD(panda.copy_with(joint_friction=False), q0[0]),
                              sensitivities=True)
