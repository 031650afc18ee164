"""Very deep and very wide trees: 2000-link chains (rnea/aba round trip, crba, kinematics, batched),
a 300-link chain against Pinocchio, prismatic chains, a 1000-branch star, long and unicode names,
5000 bodies, and chains of 5000-10000 links loaded and evaluated in threads with small stacks (in a
fresh interpreter, so that a stack overflow fails one test only).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import pyoptc
from isolation import run_isolated
from oracles import assert_close, relative_error
from robots import DATA
from urdfs import chain_urdf, chain_xml, star_urdf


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
    assert relative_error(acc, a) < 1e-6
    # and the other way round (backward error, well conditioned)
    tau2 = rng.uniform(-1.0, 1.0, m.nv)
    assert relative_error(pyoptc.rnea(m, q, v, pyoptc.aba(m, q, v, tau2)), tau2) < 1e-6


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
    assert relative_error(M @ a + h, tau) < 1e-9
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
    assert relative_error(Acc, A) < 1e-6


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
    assert relative_error(pyoptc.aba(m, q, v, pyoptc.rnea(m, q, v, a)), a) < 1e-6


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
    assert relative_error(pyoptc.aba(m, q, v, pyoptc.rnea(m, q, v, a)), a) < 1e-10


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


def test_very_deep_chain_10000_in_a_thread_subprocess():
    """10000 links, loaded and evaluated in a non-main thread (no recursion blow-up).
    Runs in a fresh interpreter so that a stack overflow fails this test only."""
    import subprocess
    import sys
    code = (
        "import sys, threading, numpy as np, pyoptc\n"
        f"sys.path.insert(0, {str(Path(__file__).resolve().parents[1])!r})\n"
        "from urdfs import chain_urdf\n"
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


def random_tree(n, rng):
    b = pyoptc.ModelBuilder()
    names = ["base"]
    for i in range(n):
        parent = names[rng.integers(len(names))]
        axis = rng.normal(size=3)
        b.add_link(f"b{i}", parent=parent, joint=["revolute", "prismatic"][i % 7 == 3], axis=axis,
                   xyz=rng.normal(size=3) * 0.1, rpy=rng.normal(size=3), mass=rng.uniform(0.1, 2),
                   com=rng.normal(size=3) * 0.05, inertia=np.diag(rng.uniform(0.01, 0.02, 3)))
        names.append(f"b{i}")
    return b.build()


def test_long_chain_in_a_small_stack_thread():
    """hardening/deep_chain_stack_overflow.py: 5000 links in a thread with a 256 KiB stack
    overflowed the stack while urdfdom's link tree was released."""
    out = run_isolated(f"""
        import threading, numpy as np, pyoptc
        xml = {chain_xml(5000)!r}
        result = []
        def load():
            m = pyoptc.Model.from_urdf(xml)
            q = np.full(m.nq, 0.01)
            result.append((m.nv, float(np.sum(pyoptc.aba(m, q, q, q)))))
            # refused after urdfdom built the tree: released without recursion too
            for bad in [xml.replace('<mass value="1.0"/>', '<mass value="nan"/>'),
                        xml.replace('<inertia ixx="0.01"', '<inertia ixx="-1"')]:
                try:
                    pyoptc.Model.from_urdf(bad)
                except pyoptc.URDFError as e:
                    result.append(type(e).__name__)
        threading.stack_size(256 * 1024)
        t = threading.Thread(target=load); t.start(); t.join()
        print(result[0][0], np.isfinite(result[0][1]), *result[1:])
    """)
    assert out.split() == ["5000", "True", "URDFError", "URDFError"]


@pytest.mark.parametrize("kind", ["chain", "tree"])
def test_5000_bodies_evaluate(kind):
    rng = np.random.default_rng(5)
    m = pyoptc.Model.from_urdf(chain_xml(5000)) if kind == "chain" else random_tree(5000, rng)
    assert m.nv == 5000
    q, v, a = rng.normal(size=m.nq) * 0.1, rng.normal(size=m.nv) * 0.1, rng.normal(size=m.nv)
    tau = pyoptc.rnea(m, q, v, a)
    assert np.all(np.isfinite(tau))
    assert_close(pyoptc.aba(m, q, v, tau), a, rtol=1e-5, what="aba(rnea) = a")  # a 5000-link chain: cond(M) ~ 1e10
    M = pyoptc.crba(m, q)
    assert_close(M @ a + pyoptc.nonlinear_effects(m, q, v), tau, rtol=1e-9, what="M a + h = tau")
