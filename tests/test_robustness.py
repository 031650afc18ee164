"""Robustness tests for pyoptc: very deep / very wide trees, thread safety, immutability,
aliasing of results, unusual-but-valid array layouts, object lifetimes.
"""

import gc
import math
import threading
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

import pyoptc

try:
    import pinocchio as pin
except ImportError:  # pragma: no cover
    pin = None

DATA = Path(__file__).resolve().parent / "data"
AXES = ("0 0 1", "0 1 0", "1 0 0")


def chain_urdf(n, length=0.02, mass=0.1, inertia=1e-3, jtype="revolute"):
    """Serial chain base -> l1 -> ... -> ln, axes cycling z, y, x; isotropic link inertia
    (keeps the mass matrix reasonably conditioned even for thousands of links)."""
    parts = ['<?xml version="1.0"?>', f'<robot name="chain{n}">',
             '<link name="l0"><inertial><mass value="1"/>'
             '<inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>']
    for i in range(1, n + 1):
        parts.append(
            f'<link name="l{i}"><inertial><origin xyz="0 0 {length / 2}"/><mass value="{mass}"/>'
            f'<inertia ixx="{inertia}" iyy="{inertia}" izz="{inertia}" ixy="0" ixz="0" iyz="0"/>'
            f'</inertial></link>')
        parts.append(
            f'<joint name="j{i}" type="{jtype}"><parent link="l{i - 1}"/><child link="l{i}"/>'
            f'<origin xyz="0 0 {length if i > 1 else 0.0}"/><axis xyz="{AXES[i % 3]}"/>'
            f'<limit lower="-3" upper="3" effort="100" velocity="10"/></joint>')
    parts.append('</robot>')
    return "\n".join(parts)


def star_urdf(n):
    """n single-link branches hanging off one root."""
    parts = ['<?xml version="1.0"?>', '<robot name="star">',
             '<link name="hub"><inertial><mass value="1"/>'
             '<inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>']
    for i in range(n):
        ang = 2 * math.pi * i / n
        parts.append(
            f'<link name="b{i}"><inertial><origin xyz="0.1 0 0"/><mass value="0.2"/>'
            f'<inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial></link>')
        parts.append(
            f'<joint name="s{i}" type="revolute"><parent link="hub"/><child link="b{i}"/>'
            f'<origin xyz="{0.3 * math.cos(ang)} {0.3 * math.sin(ang)} 0" rpy="0 0 {ang}"/>'
            f'<axis xyz="{AXES[i % 3]}"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>')
    parts.append('</robot>')
    return "\n".join(parts)


def _rel(x, y):
    return np.linalg.norm(np.asarray(x) - np.asarray(y)) / max(np.linalg.norm(y), 1e-300)


# --------------------------------------------------------------------------------------
# deep and wide trees
# --------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def deep_model():
    return pyoptc.Model.from_urdf(chain_urdf(2000)), None


def test_deep_chain_2000_loads(deep_model):
    m, _ = deep_model
    assert m.nq == 2000 and m.nv == 2000
    assert len(m.joint_names) == 2000
    assert m.total_mass == pytest.approx(1.0 + 2000 * 0.1, rel=1e-12)


def test_deep_chain_2000_rnea_aba_roundtrip(deep_model):
    m, _ = deep_model
    rng = np.random.default_rng(0)
    q = rng.uniform(-0.3, 0.3, m.nq)
    v = rng.uniform(-0.5, 0.5, m.nv)
    a = rng.uniform(-1.0, 1.0, m.nv)
    tau = pyoptc.rnea(m, q, v, a)
    acc = pyoptc.aba(m, q, v, tau)
    assert np.all(np.isfinite(tau)) and np.all(np.isfinite(acc))
    assert _rel(acc, a) < 1e-6
    # and the other way round (backward error, well conditioned)
    tau2 = rng.uniform(-1.0, 1.0, m.nv)
    assert _rel(pyoptc.rnea(m, q, v, pyoptc.aba(m, q, v, tau2)), tau2) < 1e-6


def test_deep_chain_2000_crba_consistent(deep_model):
    m, _ = deep_model
    rng = np.random.default_rng(1)
    q = rng.uniform(-0.3, 0.3, m.nq)
    v = rng.uniform(-0.5, 0.5, m.nv)
    a = rng.uniform(-1.0, 1.0, m.nv)
    M = np.asarray(pyoptc.crba(m, q))
    assert M.shape == (2000, 2000)
    np.testing.assert_allclose(M, M.T, rtol=0, atol=1e-12 * np.abs(M).max())
    assert np.all(np.diag(M) > 0)
    h = pyoptc.nonlinear_effects(m, q, v)
    tau = pyoptc.rnea(m, q, v, a)
    assert _rel(M @ a + h, tau) < 1e-9
    np.testing.assert_allclose(pyoptc.gravity(m, q), pyoptc.rnea(m, q, np.zeros(m.nv), np.zeros(m.nv)),
                               rtol=1e-12, atol=1e-9)
    assert pyoptc.kinetic_energy(m, q, v) == pytest.approx(0.5 * v @ M @ v, rel=1e-9)


def test_deep_chain_2000_kinematics(deep_model):
    m, _ = deep_model
    q0 = np.zeros(m.nq)
    T = np.asarray(pyoptc.frame_pose(m, q0, "l2000"))
    np.testing.assert_allclose(T[:3, :3], np.eye(3), atol=1e-12)
    np.testing.assert_allclose(T[:3, 3], [0, 0, 1999 * 0.02], atol=1e-9)
    J = np.asarray(pyoptc.frame_jacobian(m, q0, "l2000"))
    assert J.shape == (6, 2000) and np.all(np.isfinite(J))
    # tip Jacobian from finite differences of the tip position on a few joints
    rng = np.random.default_rng(2)
    q = rng.uniform(-0.3, 0.3, m.nq)
    J = np.asarray(pyoptc.frame_jacobian(m, q, "l2000"))
    eps = 1e-6
    for k in (0, 999, 1998):
        dq = np.zeros(m.nq)
        dq[k] = eps
        p1 = pyoptc.frame_pose(m, q + dq, "l2000")[:3, 3]
        p0 = pyoptc.frame_pose(m, q - dq, "l2000")[:3, 3]
        np.testing.assert_allclose((p1 - p0) / (2 * eps), J[:3, k], atol=1e-6)


def test_deep_chain_2000_batched(deep_model):
    m, _ = deep_model
    rng = np.random.default_rng(3)
    Q = rng.uniform(-0.3, 0.3, (4, m.nq))
    V = rng.uniform(-0.5, 0.5, (4, m.nv))
    A = rng.uniform(-1.0, 1.0, (4, m.nv))
    T = np.asarray(pyoptc.rnea(m, Q, V, A))
    assert T.shape == (4, m.nv)
    for i in range(4):
        np.testing.assert_array_equal(T[i], pyoptc.rnea(m, Q[i], V[i], A[i]))
    Acc = np.asarray(pyoptc.aba(m, Q, V, T))
    assert _rel(Acc, A) < 1e-6


@pytest.mark.skipif(pin is None, reason="pinocchio not installed")
def test_deep_chain_300_matches_pinocchio():
    """Pinocchio as oracle on a long chain (its URDF loading is quadratic: keep it at 300)."""
    xml = chain_urdf(300)
    m = pyoptc.Model.from_urdf(xml)
    pm = pin.buildModelFromXML(xml)
    pd = pm.createData()
    assert pm.nv == m.nv == 300
    perm = np.empty(m.nv, dtype=int)
    qperm = np.empty(m.nq, dtype=int)
    for k, name in enumerate(m.joint_names):
        j = pm.joints[pm.getJointId(name)]
        perm[j.idx_v] = int(m.idx_v[k])
        qperm[j.idx_q] = int(m.idx_q[k])
    rng = np.random.default_rng(4)
    q = rng.uniform(-0.5, 0.5, m.nq)
    v = rng.uniform(-0.5, 0.5, m.nv)
    a = rng.uniform(-1.0, 1.0, m.nv)
    tau = np.asarray(pyoptc.rnea(m, q, v, a))
    tau_p = pin.rnea(pm, pd, q[qperm], v[perm], a[perm])
    np.testing.assert_allclose(tau[perm], tau_p, rtol=1e-9, atol=1e-9)
    M = np.asarray(pyoptc.crba(m, q))
    M_p = pin.crba(pm, pd, q[qperm])
    M_p = np.triu(M_p) + np.triu(M_p, 1).T
    np.testing.assert_allclose(M[np.ix_(perm, perm)], M_p, rtol=1e-9, atol=1e-12)


def test_deep_prismatic_chain():
    m = pyoptc.Model.from_urdf(chain_urdf(1000, jtype="prismatic"))
    rng = np.random.default_rng(5)
    q = rng.uniform(-0.1, 0.1, m.nq)
    v = rng.uniform(-0.1, 0.1, m.nv)
    a = rng.uniform(-1.0, 1.0, m.nv)
    assert _rel(pyoptc.aba(m, q, v, pyoptc.rnea(m, q, v, a)), a) < 1e-6


def test_wide_tree_1000_branches():
    m = pyoptc.Model.from_urdf(star_urdf(1000))
    assert m.nq == 1000
    rng = np.random.default_rng(6)
    q = rng.uniform(-1, 1, m.nq)
    v = rng.uniform(-1, 1, m.nv)
    a = rng.uniform(-1, 1, m.nv)
    M = np.asarray(pyoptc.crba(m, q))
    # branches of a fixed-base star are dynamically decoupled: M is diagonal
    assert np.count_nonzero(M - np.diag(np.diag(M))) == 0
    assert _rel(pyoptc.aba(m, q, v, pyoptc.rnea(m, q, v, a)), a) < 1e-10


def test_very_long_and_unicode_names():
    long = "L" * 5000
    uni = "lien_éà_関節"
    xml = f"""<?xml version="1.0" encoding="UTF-8"?>
<robot name="names">
  <link name="base"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="{long}"><inertial><origin xyz="0.1 0 0"/><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j_{long}" type="revolute"><parent link="base"/><child link="{long}"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <link name="{uni}"><inertial><origin xyz="0.1 0 0"/><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j_{uni}" type="revolute"><parent link="{long}"/><child link="{uni}"/><origin xyz="0.2 0 0"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"""
    m = pyoptc.Model.from_urdf(xml)
    assert long in m.frame_names and uni in m.frame_names
    assert f"j_{uni}" in m.joint_names
    T = pyoptc.frame_pose(m, np.zeros(2), uni)
    np.testing.assert_allclose(T[:3, 3], [0.2, 0, 0], atol=1e-14)
    pyoptc.rnea(m, np.zeros(2), np.zeros(2), np.zeros(2), fext={uni: np.ones(6)})
    with pytest.raises(ValueError, match="関節_x"):
        pyoptc.frame_pose(m, np.zeros(2), "関節_x")


def test_unicode_urdf_file(tmp_path):
    f = tmp_path / "ünïcødé robot.urdf"  # non-ASCII path with a space
    f.write_text((DATA / "odd_prismatic.urdf").read_text(), encoding="utf-8")
    m = pyoptc.Model.from_urdf(str(f))
    assert m.nq == 3


# --------------------------------------------------------------------------------------
# thread safety
# --------------------------------------------------------------------------------------
N_THREADS = 8


@pytest.fixture(scope="module")
def mid_model():
    return pyoptc.Model.from_urdf(chain_urdf(60))


def _states(m, n, seed):
    rng = np.random.default_rng(seed)
    return (rng.uniform(-1, 1, (n, m.nq)), rng.uniform(-1, 1, (n, m.nv)),
            rng.uniform(-1, 1, (n, m.nv)))


def test_threads_one_model_rnea_aba(mid_model):
    m = mid_model
    per = 40
    states = [_states(m, per, seed) for seed in range(N_THREADS)]
    expect = []
    for Q, V, A in states:
        taus = [np.array(pyoptc.rnea(m, Q[i], V[i], A[i])) for i in range(per)]
        accs = [np.array(pyoptc.aba(m, Q[i], V[i], taus[i])) for i in range(per)]
        expect.append((taus, accs))
    barrier = threading.Barrier(N_THREADS)

    def work(t):
        barrier.wait(timeout=30)
        Q, V, A = states[t]
        out = []
        for _ in range(3):
            taus = [np.array(pyoptc.rnea(m, Q[i], V[i], A[i])) for i in range(per)]
            accs = [np.array(pyoptc.aba(m, Q[i], V[i], taus[i])) for i in range(per)]
            out.append((taus, accs))
        return out

    with ThreadPoolExecutor(max_workers=N_THREADS) as ex:
        results = list(ex.map(work, range(N_THREADS)))
    for t in range(N_THREADS):
        for taus, accs in results[t]:
            for i in range(per):
                np.testing.assert_array_equal(taus[i], expect[t][0][i])
                np.testing.assert_array_equal(accs[i], expect[t][1][i])


def test_threads_one_model_batched_and_mixed(mid_model):
    """Batched calls (GIL released) racing with 1-D calls, crba and frame queries."""
    m = mid_model
    states = [_states(m, 64, 100 + seed) for seed in range(N_THREADS)]
    seq = []
    for Q, V, A in states:
        seq.append((np.array(pyoptc.rnea(m, Q, V, A)), np.array(pyoptc.crba(m, Q[:8])),
                    np.array(pyoptc.frame_jacobian(m, Q[0], "l60")),
                    np.array(pyoptc.frame_pose(m, Q[1], "l30")),
                    np.array(pyoptc.nonlinear_effects(m, Q, V))))
    barrier = threading.Barrier(N_THREADS)

    def work(t):
        barrier.wait(timeout=30)
        Q, V, A = states[t]
        outs = []
        for _ in range(3):
            if t % 2 == 0:
                tau = np.array(pyoptc.rnea(m, Q, V, A))
            else:
                tau = np.array([pyoptc.rnea(m, Q[i], V[i], A[i]) for i in range(len(Q))])
            outs.append((tau, np.array(pyoptc.crba(m, Q[:8])),
                         np.array(pyoptc.frame_jacobian(m, Q[0], "l60")),
                         np.array(pyoptc.frame_pose(m, Q[1], "l30")),
                         np.array(pyoptc.nonlinear_effects(m, Q, V))))
        return outs

    with ThreadPoolExecutor(max_workers=N_THREADS) as ex:
        results = list(ex.map(work, range(N_THREADS)))
    for t in range(N_THREADS):
        for out in results[t]:
            for got, want in zip(out, seq[t]):
                np.testing.assert_array_equal(got, want)


def test_threads_loading_models_concurrently():
    xml = (DATA / "odd_tree.urdf").read_text()
    ref = pyoptc.Model.from_urdf(xml)
    q = np.linspace(-0.5, 0.5, ref.nq)
    want = np.array(pyoptc.rnea(ref, q, q, q))
    barrier = threading.Barrier(N_THREADS)

    def work(_):
        barrier.wait(timeout=30)
        out = []
        for _ in range(10):
            m = pyoptc.Model.from_urdf(xml)
            out.append(np.array(pyoptc.rnea(m, q, q, q)))
        return out

    with ThreadPoolExecutor(max_workers=N_THREADS) as ex:
        for outs in ex.map(work, range(N_THREADS)):
            for got in outs:
                np.testing.assert_array_equal(got, want)


def test_threads_errors_do_not_poison_other_threads(mid_model):
    """Threads raising ValueError interleaved with threads computing."""
    m = mid_model
    Q, V, A = _states(m, 20, 7)
    want = [np.array(pyoptc.rnea(m, Q[i], V[i], A[i])) for i in range(20)]
    barrier = threading.Barrier(N_THREADS)

    def work(t):
        barrier.wait(timeout=30)
        if t % 2:
            n_err = 0
            for i in range(50):
                try:
                    pyoptc.rnea(m, np.zeros(3), V[0], A[0])
                except ValueError:
                    n_err += 1
            return n_err
        return [np.array(pyoptc.rnea(m, Q[i], V[i], A[i])) for i in range(20)]

    with ThreadPoolExecutor(max_workers=N_THREADS) as ex:
        res = list(ex.map(work, range(N_THREADS)))
    for t, r in enumerate(res):
        if t % 2:
            assert r == 50
        else:
            for got, w in zip(r, want):
                np.testing.assert_array_equal(got, w)


# --------------------------------------------------------------------------------------
# immutability, aliasing, lifetimes
# --------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def tree_model():
    return pyoptc.Model.from_urdf(str(DATA / "odd_tree.urdf"))


PROPS = ["nq", "nv", "joint_names", "frame_names", "floating_base", "lower_position_limit",
         "upper_position_limit", "velocity_limit", "effort_limit", "damping", "friction",
         "gravity", "total_mass", "idx_q", "idx_v"]


@pytest.mark.parametrize("prop", PROPS)
def test_model_property_is_read_only(tree_model, prop):
    value = getattr(tree_model, prop)
    with pytest.raises(AttributeError):
        setattr(tree_model, prop, value)
    with pytest.raises(AttributeError):
        delattr(tree_model, prop)


def test_mutating_returned_arrays_does_not_change_model(tree_model):
    m = tree_model
    q = np.full(m.nq, 0.2)
    tau0 = np.array(pyoptc.rnea(m, q, q, q))
    for prop in ("gravity", "lower_position_limit", "upper_position_limit", "velocity_limit",
                 "effort_limit", "damping", "friction", "idx_q", "idx_v"):
        before = np.array(getattr(m, prop))
        arr = getattr(m, prop)
        try:
            arr[...] = 0  # a read-only array refusing this is fine too
        except (ValueError, TypeError):
            pass
        np.testing.assert_array_equal(getattr(m, prop), before, err_msg=prop)
    names = m.joint_names
    try:
        names.append("bogus")
        names[0] = "bogus"
    except (AttributeError, TypeError):
        pass
    assert "bogus" not in m.joint_names
    fnames = m.frame_names
    try:
        fnames.clear()
    except (AttributeError, TypeError):
        pass
    assert len(m.frame_names) > 0
    np.testing.assert_array_equal(pyoptc.rnea(m, q, q, q), tau0)


def test_results_do_not_alias_each_other(tree_model):
    """A second call must not overwrite the array returned by the first one."""
    m = tree_model
    q1, q2 = np.full(m.nq, 0.1), np.full(m.nq, -0.7)
    v = np.full(m.nv, 0.3)
    t1 = pyoptc.rnea(m, q1, v, v)
    t1_copy = np.array(t1)
    pyoptc.rnea(m, q2, v, v)
    np.testing.assert_array_equal(t1, t1_copy)
    M1 = pyoptc.crba(m, q1)
    M1c = np.array(M1)
    pyoptc.crba(m, q2)
    np.testing.assert_array_equal(M1, M1c)
    J1 = pyoptc.frame_jacobian(m, q1, "l_hand")
    J1c = np.array(J1)
    pyoptc.frame_jacobian(m, q2, "l_hand")
    np.testing.assert_array_equal(J1, J1c)
    T1 = pyoptc.frame_pose(m, q1, "l_hand")
    T1c = np.array(T1)
    pyoptc.frame_pose(m, q2, "l_hand")
    np.testing.assert_array_equal(T1, T1c)
    c1 = pyoptc.center_of_mass(m, q1)
    c1c = np.array(c1)
    pyoptc.center_of_mass(m, q2)
    np.testing.assert_array_equal(c1, c1c)


def test_inputs_are_not_modified(tree_model):
    m = tree_model
    rng = np.random.default_rng(8)
    q, v, a = (rng.uniform(-1, 1, m.nv) for _ in range(3))
    w = rng.uniform(-1, 1, 6)
    fext = {"l_lower": w}
    copies = [x.copy() for x in (q, v, a, w)]
    tau = pyoptc.rnea(m, q, v, a, fext=fext)
    pyoptc.aba(m, q, v, tau, fext=fext)
    pyoptc.crba(m, q)
    pyoptc.frame_jacobian(m, q, "r_hand")
    for x, c in zip((q, v, a, w), copies):
        np.testing.assert_array_equal(x, c)
    assert list(fext) == ["l_lower"] and fext["l_lower"] is w


def test_floating_base_quaternion_input_not_normalized_in_place():
    m = pyoptc.Model.from_urdf(str(DATA / "odd_tree.urdf"), floating_base=True)
    q = np.zeros(m.nq)
    q[3:7] = [0.0, 0.0, 0.0, 2.0]  # not unit: normalized before use, but not in the caller's array
    q_copy = q.copy()
    v = np.zeros(m.nv)
    tau = pyoptc.rnea(m, q, v, v)
    np.testing.assert_array_equal(q, q_copy)
    q_unit = q.copy()
    q_unit[3:7] = [0, 0, 0, 1.0]
    np.testing.assert_allclose(tau, pyoptc.rnea(m, q_unit, v, v), atol=1e-12)


def test_unusual_array_layouts_give_same_results(tree_model):
    m = tree_model
    rng = np.random.default_rng(9)
    Q, V, A = (rng.uniform(-1, 1, (5, m.nv)) for _ in range(3))
    want = np.array(pyoptc.rnea(m, Q, V, A))
    want_M = np.array(pyoptc.crba(m, Q[0]))
    # non-contiguous 1-D views
    big = np.zeros((3, 2 * m.nq))
    big[0, ::2], big[1, ::2], big[2, ::2] = Q[0], V[0], A[0]
    np.testing.assert_array_equal(pyoptc.rnea(m, big[0, ::2], big[1, ::2], big[2, ::2]), want[0])
    np.testing.assert_array_equal(pyoptc.crba(m, big[0, ::2]), want_M)
    # reversed views
    np.testing.assert_array_equal(pyoptc.rnea(m, Q[0][::-1][::-1], V[0], A[0]), want[0])
    # read-only arrays
    ro = [x.copy() for x in (Q[0], V[0], A[0])]
    for x in ro:
        x.setflags(write=False)
    np.testing.assert_array_equal(pyoptc.rnea(m, *ro), want[0])
    # Python lists
    np.testing.assert_array_equal(pyoptc.rnea(m, list(Q[0]), list(V[0]), list(A[0])), want[0])
    # Fortran-ordered and transposed-view batches
    QF, VF, AF = (np.asfortranarray(x) for x in (Q, V, A))
    np.testing.assert_array_equal(pyoptc.rnea(m, QF, VF, AF), want)
    QT = np.ascontiguousarray(Q.T).T  # a transposed view
    np.testing.assert_array_equal(pyoptc.rnea(m, QT, V, A), want)
    # every other row of a bigger batch
    QQ = np.repeat(Q, 2, axis=0)
    VV = np.repeat(V, 2, axis=0)
    AA = np.repeat(A, 2, axis=0)
    np.testing.assert_array_equal(pyoptc.rnea(m, QQ[::2], VV[::2], AA[::2]), want)


def test_empty_batch(tree_model):
    m = tree_model
    Z = np.zeros((0, m.nv))
    assert np.asarray(pyoptc.rnea(m, Z, Z, Z)).shape == (0, m.nv)
    assert np.asarray(pyoptc.aba(m, Z, Z, Z)).shape == (0, m.nv)
    assert np.asarray(pyoptc.crba(m, Z)).shape == (0, m.nv, m.nv)
    assert np.asarray(pyoptc.gravity(m, Z)).shape == (0, m.nv)
    assert np.asarray(pyoptc.nonlinear_effects(m, Z, Z)).shape == (0, m.nv)


def test_large_but_finite_inputs_stay_finite(tree_model):
    m = tree_model
    q = np.full(m.nq, 1e6)
    v = np.full(m.nv, 1e3)
    a = np.full(m.nv, 1e3)
    for out in (pyoptc.rnea(m, q, v, a), pyoptc.crba(m, q), pyoptc.frame_pose(m, q, "r_hand"),
                pyoptc.frame_jacobian(m, q, "r_hand"), pyoptc.aba(m, q, v, a)):
        assert np.all(np.isfinite(out))


def test_results_outlive_the_model():
    m = pyoptc.Model.from_urdf(str(DATA / "odd_tree.urdf"))
    q = np.full(m.nq, 0.4)
    tau = pyoptc.rnea(m, q, q, q)
    M = pyoptc.crba(m, q)
    J = pyoptc.frame_jacobian(m, q, "head")
    names = m.joint_names
    g = m.gravity
    keep = [np.array(x) for x in (tau, M, J, g)]
    del m
    gc.collect()
    _ = [np.zeros(10000) for _ in range(100)]  # churn the allocator
    for x, k in zip((tau, M, J, g), keep):
        np.testing.assert_array_equal(x, k)
    assert len(names) == 6


def test_model_outlives_builder_and_file(tmp_path):
    b = pyoptc.ModelBuilder()
    b.add_link("link1", parent="base", joint="revolute", axis=[0, 0, 1], origin=np.eye(4),
               mass=1.0, com=[0.5, 0, 0], inertia=np.diag([0, 0.1, 0.1]))
    m = b.build(floating_base=False, gravity=[0, 0, -9.81])
    del b
    gc.collect()
    assert m.nq == 1
    M = np.asarray(pyoptc.crba(m, np.zeros(1)))
    assert M.shape == (1, 1) and M[0, 0] > 0

    f = tmp_path / "r.urdf"
    f.write_text((DATA / "odd_prismatic.urdf").read_text())
    m2 = pyoptc.Model.from_urdf(str(f))
    f.unlink()
    gc.collect()
    assert np.all(np.isfinite(pyoptc.rnea(m2, np.zeros(3), np.zeros(3), np.zeros(3))))


def test_many_models_created_and_dropped():
    xml = (DATA / "odd_tree.urdf").read_text()
    for _ in range(200):
        m = pyoptc.Model.from_urdf(xml)
        pyoptc.rnea(m, np.zeros(m.nq), np.zeros(m.nv), np.zeros(m.nv))
    gc.collect()


def test_many_errors_in_a_row_leave_the_module_usable(tree_model):
    m = tree_model
    for _ in range(500):
        with pytest.raises(ValueError):
            pyoptc.rnea(m, np.zeros(1), np.zeros(m.nv), np.zeros(m.nv))
        with pytest.raises(pyoptc.URDFError):
            pyoptc.Model.from_urdf("<robot name='x'><link name='a'></robot")
    assert np.all(np.isfinite(pyoptc.rnea(m, np.zeros(m.nq), np.zeros(m.nv), np.zeros(m.nv))))


def test_very_deep_chain_10000_in_a_thread_subprocess():
    """10000 links, loaded and evaluated in a non-main thread (no recursion blow-up).
    Runs in a fresh interpreter so that a stack overflow fails this test only."""
    import subprocess
    import sys
    code = (
        "import sys, threading, numpy as np, pyoptc\n"
        f"sys.path.insert(0, {str(Path(__file__).resolve().parent)!r})\n"
        "from test_robustness import chain_urdf\n"
        "out = []\n"
        "def work():\n"
        "    m = pyoptc.Model.from_urdf(chain_urdf(10000))\n"
        "    q = np.full(m.nq, 0.01)\n"
        "    tau = pyoptc.rnea(m, q, q, q)\n"
        "    a = pyoptc.aba(m, q, q, tau)\n"
        "    tau2 = pyoptc.rnea(m, q, q, a)\n"  # backward error: well conditioned at any depth
        "    out.append((m.nq, bool(np.all(np.isfinite(tau)) and np.all(np.isfinite(a))),\n"
        "                float(np.linalg.norm(tau2 - tau) / np.linalg.norm(tau))))\n"
        "t = threading.Thread(target=work); t.start(); t.join()\n"
        "print(out)\n"
        "assert out and out[0][0] == 10000 and out[0][1] and out[0][2] < 1e-8, out\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, (f"returncode {proc.returncode}\nstdout: {proc.stdout[-2000:]}\n"
                                  f"stderr: {proc.stderr[-3000:]}")
