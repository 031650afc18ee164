"""Regression tests of issue 10 (execution half): simulation and workspace crashes, re-entrant
callbacks, threads, batch memory, CasADi names. Each reproducer of ../shared/repro is rewritten
here as a test that asserts the right behaviour."""
import importlib.metadata as md
import os
import pathlib
import subprocess
import sys
import textwrap
import threading
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import pyoptc
import pyoptc.model.shipped

ROBOTS = pathlib.Path(md.distribution("example-robot-data").locate_file("cmeel.prefix/share/example-robot-data/robots"))


def robot(name):
    return str(next(ROBOTS.rglob(name)))


@pytest.fixture(scope="module")
def arm():
    return pyoptc.Model.from_urdf(pyoptc.model.shipped.path("two_link_arm"))


@pytest.fixture(scope="module")
def panda():
    return pyoptc.Model.from_urdf(robot("panda.urdf"))


def run_isolated(code, timeout=120):
    """Runs `code` in a fresh interpreter (from a temporary folder, so the installed package is
    imported); returns the completed process (a crash shows as a negative return code)."""
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True,
                          timeout=timeout, cwd=pathlib.Path(__file__).parent.parent / "tests" / "data")


# ------------------------------------------------------------------ simulate_batch, B = 0


def test_simulate_batch_with_zero_rollouts_returns_empty_arrays(arm):
    out = pyoptc.simulate_batch(arm, np.zeros((0, arm.nq)), dt=1e-3, steps=3)
    assert out.q.shape == (0, 4, arm.nq) and out.v.shape == out.a.shape == out.tau.shape == (0, 4, arm.nv)
    assert out.energy.shape == (0, 4)
    np.testing.assert_allclose(out.t, [0, 1e-3, 2e-3, 3e-3], rtol=0, atol=1e-15)


def test_simulate_batch_with_zero_torque_tables_returns_empty_arrays(arm):
    out = pyoptc.simulate_batch(arm, np.zeros(arm.nq), dt=1e-3, steps=3, torque=np.zeros((0, 3, arm.nv)))
    assert out.q.shape == (0, 4, arm.nq) and out.tau.shape == (0, 4, arm.nv)


def test_simulate_batch_rollouts_equal_single_simulations(arm, rng):
    q0, tau = rng.normal(size=(5, arm.nq)), rng.normal(size=(5, 10, arm.nv))
    batch = pyoptc.simulate_batch(arm, q0, dt=1e-3, steps=10, torque=tau, threads=3)
    for b in range(5):
        one = pyoptc.simulate(arm, q0[b], dt=1e-3, steps=10, torque=tau[b])
        for name in ("q", "v", "a", "tau", "energy"):
            np.testing.assert_array_equal(getattr(batch, name)[b], getattr(one, name))


def test_simulate_batch_names_the_first_failing_rollout(arm):
    q0 = np.zeros((6, arm.nq))
    tau = np.zeros((6, 5, arm.nv))
    tau[4] = 1e200  # diverges
    tau[2] = 1e200
    with pytest.raises(ValueError, match="rollout 2: simulation diverged"):
        pyoptc.simulate_batch(arm, q0, dt=1e-3, steps=5, torque=tau, threads=4)


SANITIZED = "san" in os.environ.get("LD_PRELOAD", "")  # (ASan / TSan reserve terabytes of address space)


@pytest.mark.skipif(SANITIZED, reason="an address-space limit cannot be set under a sanitizer")
def test_simulate_batch_survives_when_threads_cannot_be_created():
    # 2000 threads in 3 GiB of address space: some cannot start; the others do all the work.
    proc = run_isolated("""
        import resource, numpy as np, pyoptc, pyoptc.model.shipped
        m = pyoptc.Model.from_urdf(pyoptc.model.shipped.path("two_link_arm"))
        q0 = np.linspace(-1, 1, 2000 * 2).reshape(2000, 2)
        serial = pyoptc.simulate_batch(m, q0, dt=1e-3, steps=10, threads=1)
        resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))
        out = pyoptc.simulate_batch(m, q0, dt=1e-3, steps=10, threads=2000)
        assert np.array_equal(out.q, serial.q) and np.array_equal(out.tau, serial.tau)
        print("survived")
    """)
    assert proc.returncode == 0, proc.stderr
    assert "survived" in proc.stdout


@pytest.mark.skipif(SANITIZED, reason="a sanitizer's allocator changes the memory counted")
def test_simulate_batch_peak_memory_is_about_the_output():
    # Results are written into the returned arrays: the peak is the output plus small change
    # (it was ~3.3x the output with per-rollout buffers copied at the end).
    proc = run_isolated("""
        import resource, numpy as np, pyoptc, importlib.metadata as md, pathlib
        robots = pathlib.Path(md.distribution("example-robot-data").locate_file("cmeel.prefix/share/example-robot-data/robots"))
        m = pyoptc.Model.from_urdf(str(next(robots.rglob("panda.urdf"))))
        B = 100_000
        q0 = np.zeros((B, m.nq))
        before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
        out = pyoptc.simulate_batch(m, q0, dt=1e-3, steps=1, method="euler", energy=False)
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
        size = sum(getattr(out, k).nbytes for k in ("q", "v", "a", "tau", "energy"))
        print(peak - before, size)
    """)
    assert proc.returncode == 0, proc.stderr
    grown, size = map(int, proc.stdout.split())
    assert grown < 1.3 * size, (grown, size)


# ------------------------------------------------------------------ re-entrancy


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


class LazyWrench:
    """A wrench whose conversion calls the package on another model (and may change fext)."""

    def __init__(self, model, fext=None):
        self.model, self.fext = model, fext

    def __array__(self, dtype=None, copy=None):
        pyoptc.gravity(self.model, np.zeros(self.model.nq))
        pyoptc.crba(self.model, np.zeros((3, self.model.nq)))
        if self.fext is not None:
            self.fext.clear()
        return np.ones(6)


@pytest.mark.parametrize("algorithm", [pyoptc.rnea, pyoptc.aba])
def test_fext_conversion_may_call_back_into_the_package(algorithm, arm, panda, rng):
    q, v, x = rng.normal(size=panda.nq), rng.normal(size=panda.nv), rng.normal(size=panda.nv)
    ref = algorithm(panda, q, v, x, fext={"panda_hand": np.ones(6)})
    got = algorithm(panda, q, v, x, fext={"panda_hand": LazyWrench(arm)})
    np.testing.assert_array_equal(got, ref)
    fext = {"panda_hand": None, "panda_link3": np.ones(6)}
    fext["panda_hand"] = LazyWrench(arm, fext)  # empties the dict while it is being read
    got = algorithm(panda, q, v, x, fext=fext)
    ref = algorithm(panda, q, v, x, fext={"panda_hand": np.ones(6), "panda_link3": np.ones(6)})
    np.testing.assert_array_equal(got, ref)


# ------------------------------------------------------------------ controllers without joints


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


# ------------------------------------------------------------------ threads


def test_eight_threads_on_one_model_give_the_serial_results(panda, rng):
    N = 400
    q, v, x = rng.normal(size=(N, panda.nq)), rng.normal(size=(N, panda.nv)), rng.normal(size=(N, panda.nv))
    calls = {
        "rnea": lambda: pyoptc.rnea(panda, q, v, x, fext={"panda_hand": np.ones(6)}),
        "aba": lambda: pyoptc.aba(panda, q, v, x),
        "crba": lambda: pyoptc.crba(panda, q),
        "simulate_batch": lambda: pyoptc.simulate_batch(panda, q[:40], dt=1e-3, steps=5, threads=2).q,
    }
    serial = {name: f() for name, f in calls.items()}
    barrier = threading.Barrier(8)

    def worker(k):
        barrier.wait()
        return {name: calls[name]() for name in (list(calls) * 3)[k % 4:k % 4 + 4]}

    with ThreadPoolExecutor(8) as pool:
        for result in pool.map(worker, range(8)):
            for name, value in result.items():
                np.testing.assert_array_equal(value, serial[name])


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


# ------------------------------------------------------------------ CasADi names

ODD_NAMES = ["link_1.0", "arm__ee", "arm::ee", "my link", "2nd_link"]


@pytest.fixture(scope="module")
def odd_model():
    b = pyoptc.ModelBuilder()
    parent = "base"
    for k, name in enumerate(ODD_NAMES):
        b.add_link(name, parent=parent, joint="revolute", axis=[0, 0, 1] if k % 2 else [0, 1, 0], xyz=[0.3, 0, 0.1],
                   mass=1.0 + k, com=[0.2, 0.01, 0], inertia=np.diag([0.01, 0.02, 0.025]))
        parent = name
    return b.build()


def test_symbolic_functions_on_odd_link_names_agree_with_cpp(odd_model, rng):
    import casadi as cs
    import pyoptc.symbolic as ps

    fns = ps.functions(odd_model)
    q = rng.normal(size=odd_model.nq)
    names = set()
    for name in ODD_NAMES:
        pose, jac = fns.frame_pose(name), fns.frame_jacobian(name, "local")
        assert pose.frame == name and name in pose.label and name in jac.label
        names |= {pose.name(), jac.name()}
        np.testing.assert_allclose(np.array(pose(q)), pyoptc.frame_pose(odd_model, q, name), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(np.array(jac(q)), pyoptc.frame_jacobian(odd_model, q, name, "local"),
                                   rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(ps.frame_pose(odd_model, q, name), pyoptc.frame_pose(odd_model, q, name),
                                   rtol=1e-12, atol=1e-12)
    assert len(names) == 2 * len(ODD_NAMES)  # distinct, valid (casadi would have refused them)
    v, a = rng.normal(size=odd_model.nv), rng.normal(size=odd_model.nv)
    fext = {name: rng.normal(size=6) for name in ODD_NAMES[:3]}
    np.testing.assert_allclose(ps.rnea(odd_model, q, v, a, fext=fext), pyoptc.rnea(odd_model, q, v, a, fext=fext),
                               rtol=1e-10, atol=1e-10)
    assert "link_1.0" in fns.rnea_with_forces(ODD_NAMES[:3]).label
    assert isinstance(fns.frame_pose(ODD_NAMES[0]), cs.Function)
    with pytest.raises(ValueError, match="unknown frame 'link_1.1'"):
        fns.frame_pose("link_1.1")


def test_symbolic_functions_refuse_an_empty_argument(arm):
    import pyoptc.symbolic as ps

    fns = ps.functions(arm)
    with pytest.raises(ValueError, match=r"rnea: input a is empty, expected shape \(2, 1\)"):
        fns.rnea([0.3, 0], [0, 0], [])
    with pytest.raises(ValueError, match="input q is empty"):
        fns.frame_pose("tool")(q=[])
    with pytest.raises(ValueError, match=r"a has shape \(0,\)"):
        ps.rnea(arm, [0.3, 0], [0, 0], [])
    np.testing.assert_allclose(np.array(fns.rnea([0.3, 0], [0, 0], [0, 0])).ravel(),
                               pyoptc.rnea(arm, [0.3, 0], [0, 0], [0, 0]), rtol=1e-12)


@pytest.mark.parametrize("urdf", ["allegro_right_hand.urdf", "borinot_flying_arm_2.urdf"])
def test_crosscheck_passes_on_robots_with_dotted_names(urdf):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # (allegro: triangle-inequality warnings)
        model = pyoptc.Model.from_urdf(robot(urdf))
    from pyoptc.symbolic.naming import function_name

    assert any(function_name("frame_pose", name) != "frame_pose_" + name for name in model.frame_names)
    report = pyoptc.crosscheck(model, samples=1)
    assert report.passed, report
