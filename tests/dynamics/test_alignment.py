"""Results do not depend on where the arrays lie in memory.

Every single and batched call must give the same bits whatever the offset of its inputs (q, v,
a / tau, the fext wrenches, torque tables, references) and of `out=` from a 64-byte boundary
(SSE, AVX and AVX-512 packets: 2, 4 and 8 doubles), and whatever the heap addresses of the
model's own buffers (a model unpickled or copied). A batch of equal states gives equal rows:
its rows start at different offsets. (Eigen's loops over dynamic-size vectors start their
vector part at the first aligned element, so a sum formed in them changes its order, and its
last bits, with the address.) Every comparison is np.array_equal: no tolerance.
"""
from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest

import pyoptc
from pyoptc import control
from robots import floating_base, urdf_path

ALIGN = 64  # bytes
SHIFTS = range(ALIGN // 8)  # offsets from an ALIGN-byte boundary, in doubles
N = 6  # states of a batch (its rows start at several offsets: nq, nv are rarely multiples of 8)


def placed(x, shift):
    """A copy of the float64 array x starting `shift` doubles past an ALIGN-byte boundary."""
    x = np.asarray(x, dtype=float)
    buf = np.empty(x.size + 2 * ALIGN // 8)
    start = (-buf.ctypes.data % ALIGN) // 8 + shift
    view = buf[start : start + x.size].reshape(x.shape)
    view[...] = x
    assert view.ctypes.data % ALIGN == 8 * shift
    return view


def shift_patterns(k):
    """Offsets of k buffers: all at one offset, and each alone at every offset (the others at 0)."""
    patterns = {(s,) * k for s in SHIFTS}
    patterns |= {tuple(s if j == b else 0 for j in range(k)) for b in range(k) for s in SHIFTS}
    return sorted(patterns)


def as_tuple(result):
    if isinstance(result, dict):
        return tuple(result[key] for key in sorted(result))
    if isinstance(result, pyoptc.OperationalSpace):
        return (result.Mx, result.Vx, result.Gx, result.J, result.Jdot_v, np.array(result.condition))
    if isinstance(result, pyoptc.SimulationResult):
        return tuple(np.asarray(getattr(result, name)) for name in ("t", "q", "v", "a", "tau", "energy"))
    results = result if isinstance(result, tuple) else (result,)
    return tuple(np.atleast_1d(np.asarray(x, dtype=float)) for x in results)


def assert_identical(got, expected, what):
    got, expected = as_tuple(got), as_tuple(expected)
    assert len(got) == len(expected), what
    for j, (x, y) in enumerate(zip(got, expected)):
        assert x.shape == y.shape, what
        if not np.array_equal(x, y):
            worst = np.argmax(np.abs(x - y))
            raise AssertionError(f"{what}, result {j}: differs by up to {abs(x.flat[worst] - y.flat[worst]):.3g} "
                                 f"(entry {tuple(map(int, np.unravel_index(worst, x.shape)))} of {y.flat[worst]:.6g})")


# --------------------------------------------------------------------------- robots


def load(name):
    model = pyoptc.Model.from_urdf(urdf_path(name), floating_base=floating_base(name))
    # friction (smoothed, so that every velocity has a slope) and armature on: their terms too
    return model.copy_with(damping=0.3, friction=0.2, armature=0.05, joint_friction=True, coulomb_smoothing=0.1)


# Solo12: floating base (nq 19, nv 18); Panda: an arm with prismatic fingers (nv 9); UR5: nv 6,
# where Eigen evaluates small matrix products coefficient by coefficient.
@pytest.fixture(scope="module", params=["solo12", "panda", "ur5"])
def robot(request):
    return load(request.param)


def states(model, n, seed=1):
    rng = np.random.default_rng(seed)
    q = np.array([pyoptc.random_configuration(model, rng) for _ in range(n)])
    return q, rng.normal(size=(n, model.nv)), rng.normal(size=(n, model.nv))


def wrench_link(model):
    return model.frame_names[-1]


# name: (f(model, q, v, a, fext, out) -> result, whether it takes fext)
FUNCTIONS = {
    "rnea": (lambda m, q, v, a, fext, out: pyoptc.rnea(m, q, v, a, fext, out=out), True),
    "aba": (lambda m, q, v, a, fext, out: pyoptc.aba(m, q, v, a, fext, out=out), True),
    "crba": (lambda m, q, v, a, fext, out: pyoptc.crba(m, q, out=out), False),
    "gravity": (lambda m, q, v, a, fext, out: pyoptc.gravity(m, q, out=out), False),
    "nonlinear_effects": (lambda m, q, v, a, fext, out: pyoptc.nonlinear_effects(m, q, v, out=out), False),
    "rnea_derivatives": (lambda m, q, v, a, fext, out: pyoptc.rnea_derivatives(m, q, v, a, fext, out=out), True),
    "aba_derivatives": (lambda m, q, v, a, fext, out: pyoptc.aba_derivatives(m, q, v, a, fext, out=out), True),
    "coriolis_matrix": (lambda m, q, v, a, fext, out: pyoptc.coriolis_matrix(m, q, v, out=out), False),
    "coriolis_coefficients": (lambda m, q, v, a, fext, out: pyoptc.coriolis_coefficients(m, q, out=out), False),
    "centrifugal_coefficients": (lambda m, q, v, a, fext, out: pyoptc.centrifugal_coefficients(m, q, out=out), False),
    "frame_jacobian": (lambda m, q, v, a, fext, out: pyoptc.frame_jacobian(m, q, wrench_link(m), "local", out=out), False),
    "frame_pose": (lambda m, q, v, a, fext, out: pyoptc.frame_pose(m, q, wrench_link(m), out=out), False),
    "joint_friction_torque": (lambda m, q, v, a, fext, out: pyoptc.joint_friction_torque(m, v, out=out), False),
    "integrate": (lambda m, q, v, a, fext, out: pyoptc.integrate(m, q, v, out=out), False),
    "difference": (lambda m, q, v, a, fext, out: pyoptc.difference(m, q, pyoptc.integrate(m, q, 0.3 * v), out=out), False),
}
SINGLE_ONLY = {  # no batch, no out=
    "kinetic_energy": lambda m, q, v, a, fext: pyoptc.kinetic_energy(m, q, v),
    "potential_energy": lambda m, q, v, a, fext: pyoptc.potential_energy(m, q),
    "center_of_mass": lambda m, q, v, a, fext: pyoptc.center_of_mass(m, q),
    "operational_space": lambda m, q, v, a, fext: pyoptc.operational_space(m, q, v, wrench_link(m), damping=1e-3),
    "operational_space_position": lambda m, q, v, a, fext: pyoptc.operational_space(
        m, q, v, wrench_link(m), reference="local", part="position", damping=1e-3),
}


def empty_out(result, takes_tuple, shift):
    if takes_tuple:
        return tuple(placed(np.full_like(x, np.nan), shift) for x in result)
    return placed(np.full_like(result, np.nan), shift)


WRENCH = np.array([3.0, -2.0, 5.0, 0.4, -0.7, 0.2])


def check_every_offset(model, name, q, v, a, expected, patterns):
    """f(model, ...) at the offsets `patterns` of (q, v, a, fext, out), into out= and a new array, is `expected`."""
    f, takes_fext = FUNCTIONS[name]
    for sq, sv, sa, sf, so in patterns:
        fx = {wrench_link(model): placed(WRENCH, sf)} if takes_fext else None
        out = empty_out(expected, isinstance(expected, tuple), so)
        got = f(model, placed(q, sq), placed(v, sv), placed(a, sa), fx, out)
        assert_identical(got, expected, f"{name}: offsets q {sq}, v {sv}, a {sa}, fext {sf}, out {so} (doubles)")
        allocated = f(model, placed(q, sq), placed(v, sv), placed(a, sa), fx, None)  # a new array (any address)
        assert_identical(allocated, expected, f"{name}: offsets q {sq}, v {sv}, a {sa}, fext {sf}, new out")


def reference(model, name, q, v, a):
    f, takes_fext = FUNCTIONS[name]
    fext = {wrench_link(model): WRENCH} if takes_fext else None
    return f(model, placed(q, 0), placed(v, 0), placed(a, 0), fext, None)


@pytest.mark.parametrize("batched", [False, True], ids=["single", "batch"])
@pytest.mark.parametrize("name", list(FUNCTIONS))
def test_every_offset_of_inputs_and_out_gives_the_same_bits(robot, name, batched):
    q, v, a = states(robot, N)
    if not batched:
        q, v, a = q[2], v[2], a[2]
    check_every_offset(robot, name, q, v, a, reference(robot, name, q, v, a), shift_patterns(5))


@pytest.mark.parametrize("name", list(FUNCTIONS))
def test_a_batch_of_equal_states_gives_equal_rows_equal_to_the_single_call(robot, name):
    f, takes_fext = FUNCTIONS[name]
    q, v, a = (x[3] for x in states(robot, N))
    fext = {wrench_link(robot): np.array([1.0, 2.0, -3.0, 0.1, 0.2, 0.3])} if takes_fext else None
    single = as_tuple(f(robot, q, v, a, fext, None))
    for rows in (N, N + 1):  # (both parities of the row count)
        batch = as_tuple(f(robot, np.tile(q, (rows, 1)), np.tile(v, (rows, 1)), np.tile(a, (rows, 1)), fext, None))
        for x, y in zip(batch, single):
            for i in range(rows):
                assert np.array_equal(x[i], y), f"{name}: row {i} of {rows} equal states differs from the single call"


@pytest.mark.parametrize("name", list(SINGLE_ONLY))
def test_single_calls_without_out(robot, name):
    f = SINGLE_ONLY[name]
    q, v, a = (x[1] for x in states(robot, N))
    expected = f(robot, placed(q, 0), placed(v, 0), placed(a, 0), None)
    for sq, sv in shift_patterns(2):
        assert_identical(f(robot, placed(q, sq), placed(v, sv), placed(a, 0), None), expected,
                         f"{name}: offsets q {sq}, v {sv}")


# --------------------------------------------------------------------------- simulation

STEPS = 12


def controllers(model, q_ref, shift):
    nv = model.nv
    fixed = not model.floating_base
    table = np.random.default_rng(5).normal(scale=0.5, size=(STEPS + 1, nv))
    yield "open loop zoh", dict(torque=placed(table, shift))
    yield "open loop linear", dict(torque=placed(table, shift), interpolation="linear", saturate=True)
    if fixed:
        refs = np.tile(q_ref, (STEPS + 1, 1)) + 0.01 * np.arange(STEPS + 1)[:, None]
        kp, kd = placed(np.full(nv, 50.0), shift), placed(np.full(nv, 5.0), shift)
        yield "pd", dict(controller=control.PD(model, placed(refs, shift), kp=kp, kd=kd))
        yield "pd_gravity", dict(controller=control.PDGravity(model, placed(refs, shift), kp=kp, kd=kd))
        yield "computed_torque", dict(controller=control.ComputedTorque(model, placed(refs, shift), kp=kp, kd=kd))
        yield "pd_feedforward", dict(controller=control.PDFeedforward(model, placed(refs, shift), placed(table, shift),
                                                                      kp=kp, kd=kd))


@pytest.mark.parametrize("method", ["euler", "semi_implicit_euler", "rk4", "dopri5"])
def test_simulate_at_every_offset(robot, method):
    q, v, _ = states(robot, 2, seed=7)
    expected = {}
    for shift in SHIFTS:
        for label, source in controllers(robot, q[1], shift):
            got = pyoptc.simulate(robot, placed(q[0], shift), placed(0.1 * v[0], (shift + 1) % len(SHIFTS)),
                                  dt=2e-3, steps=STEPS, method=method, **source)
            if label in expected:
                assert_identical(got, expected[label], f"simulate {method} {label}: offset {shift}")
            else:
                expected[label] = got


def test_simulate_sensitivities_at_every_offset(robot):
    q, v, _ = states(robot, 1, seed=8)
    table = np.random.default_rng(6).normal(scale=0.5, size=(STEPS, robot.nv))
    expected = None
    for shift in SHIFTS:
        got = pyoptc.simulate(robot, placed(q[0], shift), placed(0.1 * v[0], shift), dt=2e-3, steps=STEPS,
                              torque=placed(table, (shift + 3) % len(SHIFTS)), sensitivities=True)
        got = as_tuple(got) + (got.dxN_dx0, got.dxN_dtau)
        if expected is None:
            expected = got
        assert_identical(got, expected, f"simulate sensitivities: offset {shift}")


@pytest.mark.parametrize("method", ["rk4", "dopri5"])
def test_simulate_batch_rows_equal_the_single_rollouts_at_every_offset(robot, method):
    q, v, _ = states(robot, N, seed=9)
    q[3], v[3] = q[0], v[0]  # two equal rollouts (their rows start at other offsets)
    table = np.random.default_rng(4).normal(scale=0.5, size=(STEPS, robot.nv))
    singles = [pyoptc.simulate(robot, q[b], 0.1 * v[b], dt=2e-3, steps=STEPS, torque=table, method=method)
               for b in range(N)]
    for shift in SHIFTS:
        for threads in (1, 2):
            batch = pyoptc.simulate_batch(robot, placed(q, shift), placed(0.1 * v, (shift + 2) % len(SHIFTS)),
                                          dt=2e-3, steps=STEPS, torque=placed(table, (shift + 5) % len(SHIFTS)),
                                          method=method, threads=threads)
            for b in range(N):
                for name in ("q", "v", "a", "tau", "energy"):
                    assert np.array_equal(getattr(batch, name)[b], getattr(singles[b], name)), (
                        f"simulate_batch {method}, rollout {b}, {name}: offset {shift}, threads {threads}")


# --------------------------------------------------------------------------- copied models


def copies(model):
    yield "pickle", pickle.loads(pickle.dumps(model, protocol=pickle.HIGHEST_PROTOCOL))
    yield "copy", copy.copy(model)
    yield "deepcopy", copy.deepcopy(model)
    yield "from_state", pyoptc.Model.from_state(model.to_state())
    yield "copy_with", model.copy_with()


def test_copied_models_give_the_same_bits_at_every_offset(robot):
    """A model unpickled or copied has its buffers at other heap addresses: the same bits."""
    q, v, a = states(robot, N, seed=11)
    expected = {name: (reference(robot, name, q[1], v[1], a[1]), reference(robot, name, q, v, a)) for name in FUNCTIONS}
    singles = {name: f(robot, q[1], v[1], a[1], None) for name, f in SINGLE_ONLY.items()}
    table = np.random.default_rng(2).normal(scale=0.5, size=(STEPS, robot.nv))
    rollout = pyoptc.simulate(robot, q[0], 0.1 * v[0], dt=2e-3, steps=STEPS, torque=table)
    together = [(s,) * 5 for s in SHIFTS]
    for label, other in copies(robot):
        for name, (single, batch) in expected.items():
            check_every_offset(other, name, q[1], v[1], a[1], single, together)
            check_every_offset(other, name, q, v, a, batch, together)
        for name, f in SINGLE_ONLY.items():
            for s in SHIFTS:
                assert_identical(f(other, placed(q[1], s), placed(v[1], s), a[1], None), singles[name],
                                 f"{name} on a {label} model, offset {s}")
        assert_identical(pyoptc.simulate(other, q[0], 0.1 * v[0], dt=2e-3, steps=STEPS, torque=table), rollout,
                         f"simulate on a {label} model")


def test_a_workspace_moved_by_another_model_gives_the_same_bits(robot):
    """Calls on a model of another size in between re-size the thread's workspace (its buffers move)."""
    other = load("ur5" if robot.nv != 6 else "panda")
    q, v, a = states(robot, N, seed=12)
    qo, vo, ao = states(other, N, seed=13)
    for name, (f, _) in FUNCTIONS.items():
        expected = reference(robot, name, q, v, a)
        for _ in range(3):
            f(other, qo, vo, ao, None, None)
            check_every_offset(robot, name, q, v, a, expected, [(0,) * 5])
