"""Hardening of the model side (issue 10): URDF loading, model rules, input conversion,
quaternions, singular mass matrices, numerical edge cases.

Each reproducer of /work/shared/repro (bug2_icub_psd.py, hardening/*.py) is a test here,
asserting the right behaviour. Crashes (segfault, stack overflow) are run in a fresh
interpreter so that a regression fails the test instead of killing the suite.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import textwrap
import threading
import time
import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import pyoptc
import pyoptc.models
import pyoptc.symbolic as ps
from pyoptc.symbolic.aba import SINGULAR_PIVOT_RATIO, check_mass_matrix

from oracles import assert_close, make_pair
from robots import ROBOTS_DIR

DATA = Path(__file__).resolve().parent / "data"


def run_isolated(script, timeout=120):
    """Run `script` in a fresh interpreter (from a temporary folder, so the installed package
    is imported); return its stdout; fail on a crash or a non-zero exit."""
    proc = subprocess.run([sys.executable, "-"], input=textwrap.dedent(script), capture_output=True, text=True,
                          timeout=timeout, cwd=tempfile.gettempdir())
    assert proc.returncode == 0, f"exit {proc.returncode}\nstdout: {proc.stdout[-2000:]}\nstderr: {proc.stderr[-2000:]}"
    return proc.stdout


def link_xml(name, mass=1.0, inertia=(1, 1, 1, 0, 0, 0), com=(0, 0, 0)):
    ixx, iyy, izz, ixy, ixz, iyz = inertia
    return (f'<link name="{name}"><inertial><origin xyz="{com[0]} {com[1]} {com[2]}"/><mass value="{mass}"/>'
            f'<inertia ixx="{ixx}" iyy="{iyy}" izz="{izz}" ixy="{ixy}" ixz="{ixz}" iyz="{iyz}"/></inertial></link>')


def chain_xml(n, geometry=False):
    s = ['<robot name="chain"><link name="base"/>']
    shape = ('<visual><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.02" length="0.1"/></geometry>'
             '<material name="grey"><color rgba="0.5 0.5 0.5 1"/></material></visual>'
             '<collision><geometry><mesh filename="package://chain/link.stl" scale="1 1 1"/></geometry></collision>')
    for i in range(1, n + 1):
        link = link_xml(f"l{i}", 1.0, (0.01, 0.01, 0.01, 0, 0, 0), (0, 0, 0.05))
        if geometry:
            link = link.replace("</link>", shape + "</link>")
        s.append(link + f'<joint name="j{i}" type="continuous"><parent link="{"base" if i == 1 else f"l{i-1}"}"/>'
                        f'<child link="l{i}"/><origin xyz="0 0 0.1"/><axis xyz="{i % 2} {1 - i % 2} 0"/></joint>')
    return "".join(s) + "</robot>"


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


# =========================================================================== 1. URDF loading
# --------------------------------------------------------------------------- inertia round-off


def test_icub_roundoff_inertia_loads():
    """bug2_icub_psd.py: an inertia of zero with round-off in one product is not an error."""
    urdf = """<robot name="r"><link name="base"/>
    <link name="l"><inertial><mass value="0.2675"/><origin xyz="0.008 0 0.0553"/>
    <inertia ixx="0" ixy="0" ixz="1.35525e-20" iyy="0" iyz="0" izz="0"/></inertial></link>
    <joint name="j" type="continuous"><parent link="base"/><child link="l"/><axis xyz="0 0 1"/></joint></robot>"""
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # and no warning either
        m = pyoptc.Model.from_urdf(urdf)
    assert m.nv == 1 and m.warnings == []


def test_axis_within_round_off_of_a_coordinate_axis_is_that_axis(rng):
    """Exporters write cos(pi/2) = 6.1e-17 for 0 (iCub's URDF): such an axis is taken as +-e_k exactly,
    so its joint takes the coordinate-axis paths. A real tilt (1e-9) stays. Dynamics as Pinocchio's."""
    axes = ["0 1 6.12323e-17", "-1 1.22465e-16 0", "1e-9 0 1"]
    links = "".join(f'<link name="l{i}"><inertial><origin xyz="0.05 0.01 0.02"/><mass value="1"/>'
                    f'<inertia ixx="0.01" iyy="0.02" izz="0.03" ixy="0.001" ixz="0" iyz="0"/></inertial></link>'
                    for i in range(4))
    joints = "".join(f'<joint name="j{i}" type="revolute"><parent link="l{i}"/><child link="l{i + 1}"/>'
                     f'<origin xyz="0.1 0.02 0.3" rpy="0.2 0.1 -0.3"/><axis xyz="{axis}"/>'
                     f'<limit lower="-3" upper="3" effort="10" velocity="3"/></joint>' for i, axis in enumerate(axes))
    urdf = f'<robot name="r">{links}{joints}</robot>'
    m = pyoptc.Model.from_urdf(urdf)
    assert [list(a.ravel()) for a in m.body_axes[:2]] == [[0, 1, 0], [-1, 0, 0]]
    assert m.body_axes[2].ravel()[0] == pytest.approx(1e-9, rel=1e-6)
    pm = pin.buildModelFromXML(urdf)
    pd = pm.createData()
    for _ in range(5):
        q, v, a = rng.uniform(-3, 3, 3), rng.normal(size=3), rng.normal(size=3)
        Mp = pin.crba(pm, pd, q)
        assert_close(pyoptc.crba(m, q), np.triu(Mp) + np.triu(Mp, 1).T, what="crba")
        assert_close(pyoptc.rnea(m, q, v, a), pin.rnea(pm, pd, q, v, a), what="rnea")


@pytest.mark.parametrize("floating", [False, True])
def test_icub_matches_pinocchio(floating, rng):
    pair = make_pair(str(ROBOTS_DIR / "icub_description/robots/icub.urdf"), floating, "icub")
    for _ in range(3):
        q, v, a = pair.random_state(rng)
        qp, vp, ap = pair.q_to_pin(q), pair.v_to_pin(v), pair.v_to_pin(a)
        assert_close(pyoptc.rnea(pair.model, q, v, a), pair.v_from_pin(pin.rnea(pair.pin, pair.data, qp, vp, ap)),
                     what="icub rnea")
        assert_close(pyoptc.crba(pair.model, q), pair.v_from_pin(pin.crba(pair.pin, pair.data, qp), axes=(0, 1)),
                     what="icub crba")


def test_reduce_model_point_mass_links():
    """hardening/reduce_model_point_mass.py: locking a joint of point-mass links (Io - m c c^T
    recomputed with round-off ~1e-17) is not an error, for any random chain."""
    from pyoptc.ocp import Problem

    rng = np.random.default_rng(3)
    for _ in range(30):
        b = pyoptc.ModelBuilder()
        for k in range(3):
            b.add_link(f"l{k}", parent="base" if k == 0 else f"l{k-1}", joint="revolute", axis=[0, 0, 1],
                       xyz=[rng.uniform(0.2, 1), 0, 0], rpy=rng.uniform(-3, 3, 3), mass=rng.uniform(0.5, 5),
                       com=rng.uniform(-1, 1, 3), inertia=np.zeros((3, 3)))
        m = b.build()
        Problem(m, N=4, T=1.0, locked_joints={"l0_to_l1": 0.3})


# --------------------------------------------------------------------------- non-physical inertias


@pytest.mark.parametrize("robot, link", [("tiago_description/robots/tiago.urdf", "base_antenna_left_link"),
                                         ("romeo_description/urdf/romeo_laas_small.urdf", "body")])
def test_nonphysical_inertia_refused_then_repaired(robot, link):
    path = str(ROBOTS_DIR / robot)
    with pytest.raises(pyoptc.URDFError, match=rf"link '{link}': inertia is not positive semi-definite.*"
                                               r"Model.from_urdf\(\.\.\., repair_inertia=True\)"):
        pyoptc.Model.from_urdf(path)
    with pytest.warns(UserWarning) as record:
        m = pyoptc.Model.from_urdf(path, repair_inertia=True)
    assert any(str(w.message).startswith(f"link '{link}': inertia repaired") for w in record)
    repaired = [w for w in m.warnings if "inertia repaired" in w]
    names = [w.split("'")[1] for w in repaired]
    assert link in names and len(names) == len(set(names))  # one warning per link
    q = np.zeros(m.nq)
    M = pyoptc.crba(m, q)
    assert np.all(np.isfinite(M)) and np.linalg.eigvalsh(M).min() >= -1e-12 * np.abs(M).max()  # PSD


def physical(I, tol=1e-12):
    l = np.linalg.eigvalsh(I)
    return l[0] >= -tol and l[0] + l[1] >= l[2] - tol


@pytest.mark.parametrize("inertia", [
    [[0.0735, 0.0157, -0.0166], [0.0157, 0.0568, 0.0191], [-0.0166, 0.0191, -0.0008]],  # negative moment
    [[1e-8, 5e-8, 0], [5e-8, 1e-8, 0], [0, 0, 9e-8]],  # products larger than the moments (antenna)
    [[0.001, 0, 0], [0, 0.001, 0], [0, 0, 0.01]],  # triangle inequality only (pr2 sensor mount)
])
def test_repaired_inertia_is_the_nearest_physical_one(inertia):
    I = np.array(inertia)
    with pytest.warns(UserWarning, match="inertia repaired"):
        m = pyoptc.ModelBuilder("base", mass=1.0, inertia=I, repair_inertia=True).build()
    mass, h, R = m.root_inertia
    assert mass == 1.0 and np.all(h == 0)
    assert physical(R) and np.allclose(R, R.T, rtol=0, atol=1e-15)
    distance = np.linalg.norm(R - I)
    assert distance <= np.linalg.norm(I) * 0.5  # close to the original
    # No physical inertia is closer: random ones near I (random axes, and I's own axes).
    rng = np.random.default_rng(0)
    _, V = np.linalg.eigh(I)
    for k in range(3000):
        d = rng.exponential(np.abs(np.linalg.eigvalsh(I)).max(), 3) * rng.integers(0, 2, 3)  # faces too
        lam = np.array([d[1] + d[2], d[0] + d[2], d[0] + d[1]])
        Q = V if k % 2 else np.linalg.qr(rng.normal(size=(3, 3)))[0]
        X = Q @ np.diag(lam) @ Q.T
        assert np.linalg.norm(X - I) >= distance - 1e-15
    # Without repair_inertia: an error (negative moment) or a warning (triangle only), never silent.
    if np.linalg.eigvalsh(I).min() < 0:
        with pytest.raises(pyoptc.URDFError, match="repair_inertia=True"):
            pyoptc.ModelBuilder("base", mass=1.0, inertia=I).build()
    else:
        with pytest.warns(UserWarning, match="triangle inequality"):
            pyoptc.ModelBuilder("base", mass=1.0, inertia=I).build()


# --------------------------------------------------------------------------- geometry


GEOMETRY_DEFECTS = {
    "plane_implicit": [("planeLink", "collision", "Unknown geometry type 'plane'")],
    "concave_box": [("box", "visual", "Parser found 4 elements but 3 expected"),
                    ("box", "collision", "Unknown geometry type 'cdf'")],  # (lid's name-only material is fine)
}


@pytest.mark.parametrize("name", list(GEOMETRY_DEFECTS))
def test_geometry_defects_are_ignored_with_one_warning_each(name):
    """pybullet_data-style files: geometry urdfdom refuses is ignored, one warning per element."""
    path = str(DATA / "geometry" / f"{name}.urdf")
    with pytest.warns(UserWarning) as record:
        m = pyoptc.Model.from_urdf(path)
    ours = [str(w.message) for w in record if "ignored (dynamics does not use geometry)" in str(w.message)]
    assert m.warnings == ours
    assert len(ours) == len(GEOMETRY_DEFECTS[name])
    for message, (link, element, reason) in zip(ours, GEOMETRY_DEFECTS[name]):
        assert message.startswith(f'link "{link}": <{element}> ignored') and reason in message, message
    if m.nv:  # the dynamics are Pinocchio's (which never reads geometry)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # (the same warnings again)
            pair = make_pair(path, False, name)
        rng = np.random.default_rng(1)
        q, v, a = pair.random_state(rng)
        assert_close(pyoptc.rnea(m, q, v, a),
                     pair.v_from_pin(pin.rnea(pair.pin, pair.data, pair.q_to_pin(q), pair.v_to_pin(v), pair.v_to_pin(a))))


def test_defective_robot_material_is_ignored_with_a_warning():
    xml = ('<robot name="r"><material name="bad"><color rgba="1 x 1 1"/></material>'
           '<material name="ok"><color rgba="1 1 1 1"/></material>'
           '<link name="base"><visual><geometry><box size="1 1 1"/></geometry><material name="ok"/></visual></link></robot>')
    with pytest.warns(UserWarning, match='robot <material name="bad"> ignored'):
        m = pyoptc.Model.from_urdf(xml)
    assert len(m.warnings) == 1  # the visual naming "ok" is fine


def test_dynamics_defects_are_still_errors_when_geometry_is_bad():
    text = (DATA / "geometry" / "concave_box.urdf").read_text().replace('<mass value="2.0"/>', '<mass value="x"/>')
    with pytest.raises(pyoptc.URDFError, match="mass"):
        pyoptc.Model.from_urdf(text)


# --------------------------------------------------------------------------- console_bridge


def test_other_threads_logging_during_parse_is_not_an_error():
    """hardening/from_urdf_spurious_error_with_pinocchio_thread.py: Pinocchio logging parse
    errors through console_bridge in another thread does not fail a valid URDF here."""
    good = (ROBOTS_DIR / "panda_description/urdf/panda.urdf").read_text()
    bad = good.replace('<mass value="', '<mass value="x', 1)
    stop = time.monotonic() + 1.5
    pin_calls = [0]

    def pin_loop():
        while time.monotonic() < stop:
            try:
                pin.buildModelFromXML(bad)
            except Exception:
                pass
            pin_calls[0] += 1

    thread = threading.Thread(target=pin_loop)
    thread.start()
    loads, failures = 0, []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        while time.monotonic() < stop:
            try:
                pyoptc.Model.from_urdf(good)
            except pyoptc.URDFError as e:
                failures.append(str(e))
            loads += 1
    thread.join()
    assert pin_calls[0] > 10 and loads > 10
    assert failures == []
    with pytest.raises(pyoptc.URDFError, match="mass"):  # our own parse errors are still caught
        pyoptc.Model.from_urdf(bad)


# --------------------------------------------------------------------------- deep nesting, big files


def test_error_message_of_a_file_with_thousands_of_errors_is_bounded():
    xml = chain_xml(3000).replace('<mass value="1.0"/>', '<mass value="nan"/>')
    with pytest.raises(pyoptc.URDFError, match=r"mass \[nan\].*\.\.\. \(\d+ more\)$") as e:
        pyoptc.Model.from_urdf(xml)
    assert len(str(e.value)) < 2000


def test_deep_nesting_refused_quickly():
    """hardening/urdf_deep_nesting_slow.py: 16000 levels took 44 s before the refusal."""
    n = 16000
    xml = '<robot name="r"><link name="base">' + "<visual>" * n + "</visual>" * n + "</link></robot>"
    with pytest.raises(pyoptc.URDFError, match="nested deeper than 100 levels"):  # (the scan before parsing)
        pyoptc.Model.from_urdf(xml)
    # Depth in comments, CDATA and attribute values does not count; ordinary nesting loads.
    ok = ('<robot name="r"><!-- <a><b><c> --><link name="base"><inertial><mass value="1"/>'
          '<inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>'
          '<gazebo><plugin name="p"><x a="&lt;y&gt; <z>"><![CDATA[<<<<]]></x></plugin></gazebo></robot>')
    assert pyoptc.Model.from_urdf(ok).total_mass == 1.0


def test_several_megabyte_urdf_loads_in_bounded_time():
    xml = chain_xml(8000, geometry=True)
    assert len(xml) > 4e6
    m = pyoptc.Model.from_urdf(xml)  # (its load time is measured by benchmarks/bench_scale.py, not asserted)
    assert m.nv == 8000 and len(m.frame_names) == 8001


# --------------------------------------------------------------------------- long chains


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


# --------------------------------------------------------------------------- huge numbers


FUZZ_NONFINITE = sorted(Path("/work/shared/repro/hardening/fuzz-nonfinite").glob("*.urdf"))


def test_huge_values_refused_naming_the_link():
    """hardening/urdf_huge_values_load_nonfinite.py: a merged inertia overflowing to inf."""
    xml = """<robot name="r"><link name="base"/>
    <joint name="j" type="continuous"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/></joint>
    <link name="a"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
    <joint name="f" type="fixed"><parent link="a"/><child link="b"/><origin xyz="XYZ 0 0"/></joint>
    <link name="b"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
    </robot>"""
    with pytest.raises(pyoptc.URDFError, match=r"joint 'f': origin \[1e\+200, 0, 0\] is beyond 1e50 m"):
        pyoptc.Model.from_urdf(xml.replace("XYZ", "1e200"))
    m = pyoptc.Model.from_urdf(xml.replace("XYZ", "1e40"))  # large but finite dynamics
    assert np.all(np.isfinite(pyoptc.rnea(m, [0.1], [1.0], [1.0])))
    b = pyoptc.ModelBuilder()
    with pytest.raises(pyoptc.URDFError, match="link 'x': mass 1e\\+300 kg"):
        b.add_link("x", parent="base", mass=1e300)


@pytest.mark.skipif(not FUZZ_NONFINITE, reason="fuzz-nonfinite reproducers not present")
@pytest.mark.parametrize("path", FUZZ_NONFINITE, ids=lambda p: p.name)
def test_fuzz_nonfinite_refused_or_finite(path):
    try:
        m = pyoptc.Model.from_urdf(str(path))
    except pyoptc.URDFError as e:
        assert "1e50" in str(e) and ("link '" in str(e) or "joint '" in str(e))
        return
    q = np.zeros(m.nq)
    assert np.all(np.isfinite(pyoptc.rnea(m, q, np.ones(m.nv), np.ones(m.nv))))


# =========================================================================== 2. model rules


def test_copy_with_on_a_model_without_joints():
    """hardening/copy_with_zero_dof.py: minCoeff() of an empty vector segfaulted."""
    out = run_isolated("""
        import pyoptc
        m = pyoptc.Model.from_urdf('<robot name="r"><link name="base"/></robot>')
        c = m.copy_with(armature=0.01, damping=[], friction=0.0)
        print(c.nv, list(c.armature))
    """)
    assert out.split() == ["0", "[]"]


def test_copy_with_rules():
    m = pyoptc.Model.from_urdf(str(ROBOTS_DIR / "ur_description/urdf/ur5_robot.urdf"))
    with pytest.raises(ValueError, match="damping must be finite and >= 0"):
        m.copy_with(damping=-1.0)
    with pytest.raises(ValueError, match="armature has shape"):
        m.copy_with(armature=np.ones(3))
    with pytest.raises(ValueError, match="coulomb_smoothing must be finite and >= 0"):
        m.copy_with(coulomb_smoothing=-0.1)
    with pytest.raises(ValueError, match="gravity must be finite, at most 1e50"):  # would overflow in rnea
        m.copy_with(gravity=[0, 0, -1e300])
    with pytest.raises(ValueError, match="friction must be finite and >= 0 \\(at most 1e50\\)"):
        m.copy_with(friction=1e300)
    c = m.copy_with(damping=np.float32(0.5), armature=np.int64(2), joint_friction=True)
    assert np.all(c.damping == 0.5) and np.all(c.armature == 2.0) and c.joint_friction and not m.joint_friction
    f = pyoptc.Model.from_urdf(str(ROBOTS_DIR / "ur_description/urdf/ur5_robot.urdf"), floating_base=True)
    assert np.all(f.copy_with(friction=1.0).friction == [0] * 6 + [1] * 6)  # the free-flyer has no motor
    assert pyoptc.Model.from_urdf(str(ROBOTS_DIR / "ur_description/urdf/ur5_robot.urdf"),
                                  joint_friction=True).joint_friction


# =========================================================================== 3. input conversion


def test_byte_order_alignment_and_strides_give_the_same_numbers():
    """hardening/bigendian_wrong_numbers.py"""
    m = pyoptc.Model.from_urdf(pyoptc.models.path("two_link_arm"))
    q, v, a = np.array([0.3, -0.7]), np.array([0.1, 0.2]), np.array([1.0, -1.0])
    expected = pyoptc.rnea(m, q, v, a)
    raw = np.zeros(17, dtype=np.uint8)
    unaligned = raw[1:17].view(np.float64)
    unaligned[:] = q
    assert not unaligned.flags.aligned
    strided = np.array([0.3, 9.0, -0.7])[::2]
    for variant in [q.astype(">f8"), unaligned, strided, q.astype(np.float32).astype(">f4"), [0.3, -0.7]]:
        assert_close(pyoptc.rnea(m, variant, v, a), expected, rtol=1e-7, what=str(np.asarray(variant).dtype))
    batch = np.stack([q, q]).astype(">f8")
    assert_close(pyoptc.rnea(m, batch, v, a), np.stack([expected, expected]))
    with pytest.raises(ValueError, match=r"q contains a non-finite value \(nan at q\[0\]\)"):
        pyoptc.rnea(m, np.array([np.nan, 0.0], ">f8"), v, a)


def test_unclear_errors_are_clear():
    """hardening/unclear_errors.py (the C++ entry points)."""
    path = pyoptc.models.path("two_link_arm")
    xml = Path(path).read_text()
    m = pyoptc.Model.from_urdf(path)
    assert pyoptc.Model.from_urdf(xml.encode()).nv == 2  # bytes XML
    assert pyoptc.Model.from_urdf(str(path).encode()).nv == 2  # bytes path
    assert pyoptc.Model.from_urdf(Path(path)).nv == 2
    with pytest.raises(ValueError, match="path_or_xml must be a file path or the URDF XML text"):
        pyoptc.Model.from_urdf(3)
    assert np.all(m.copy_with(damping=np.float32(1.0)).damping == 1.0)  # numpy scalar
    z = np.zeros(2)
    with pytest.raises(ValueError, match="q must be real numbers, got complex numbers"):
        pyoptc.rnea(m, np.array([0.3 + 1j, 0]), z, z)
    with pytest.raises(ValueError, match="tau must be real numbers, got complex"):
        pyoptc.aba(m, z, z, [1j, 0])
    with pytest.raises(ValueError, match="q must be real numbers, got datetimes"):
        pyoptc.rnea(m, np.array(["2020-01-01", "2020-01-02"], "datetime64[D]"), z, z)
    with pytest.raises(ValueError, match="got a single number"):
        pyoptc.rnea(m, np.float64(0.3), z, z)
    with pytest.raises(ValueError, match="could not convert"):
        pyoptc.rnea(m, [object(), 1], z, z)


@pytest.mark.parametrize("name", ["q", "v", "a"])
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_nonfinite_inputs_rejected_with_the_argument_name(name, bad):
    m = pyoptc.Model.from_urdf(pyoptc.models.path("two_link_arm"))
    args = {"q": np.zeros(2), "v": np.zeros(2), "a": np.zeros(2)}
    args[name][1] = bad
    with pytest.raises(ValueError, match=rf"{name} contains a non-finite value .* at {name}\[1\]"):
        pyoptc.rnea(m, args["q"], args["v"], args["a"])


def test_nonfinite_inputs_of_other_entry_points_name_the_argument():
    m = pyoptc.Model.from_urdf(pyoptc.models.path("two_link_arm"))
    z = np.zeros(2)
    with pytest.raises(ValueError, match=r"tau contains a non-finite value \(inf at tau\[0\]\)"):
        pyoptc.aba(m, z, z, [np.inf, 0])
    frame = m.frame_names[-1]
    with pytest.raises(ValueError, match=rf"fext\['{frame}'\] contains a non-finite value"):
        pyoptc.rnea(m, z, z, z, {frame: [0, 0, np.nan, 0, 0, 0]})
    with pytest.raises(ValueError, match=r"q contains a non-finite value \(nan at q\[1, 0\]\)"):
        pyoptc.crba(m, np.array([[0, 0], [np.nan, 0]], ">f8"))
    with pytest.raises(ValueError, match="com contains a non-finite value"):
        pyoptc.ModelBuilder().add_link("l", parent="base", com=[0, np.nan, 0])
    with pytest.raises(ValueError, match="gravity contains a non-finite value"):
        m.copy_with(gravity=[0, 0, np.nan])


# =========================================================================== 4. quaternions


@pytest.mark.parametrize("scale", [1e200, 1e300, 3.0, 1e154, 1e-11])
def test_floating_base_quaternion_of_any_length(scale):
    """hardening/floating_base_huge_quaternion.py: entries > 1e154 were taken as the identity.
    Non-normalized quaternions are normalized (documented in the README); a norm below 1e-12
    counts as zero (an error)."""
    m = pyoptc.ModelBuilder(mass=1.0, inertia=np.eye(3)).build(floating_base=True)
    quat = np.array([0.3, -0.5, 0.1, 0.8])
    unit = np.r_[0.1, 0.2, 0.3, quat / np.linalg.norm(quat)]
    scaled = np.r_[0.1, 0.2, 0.3, quat * scale]
    with pytest.raises(ValueError, match=r"base quaternion q\[3:7\] = \[qx, qy, qz, qw\] is zero"):
        pyoptc.frame_pose(m, np.r_[unit[:3], quat * 1e-13], "base")
    expected = pyoptc.frame_pose(m, unit, "base")
    assert_close(pyoptc.frame_pose(m, scaled, "base"), expected, rtol=1e-14)
    assert_close(ps.frame_pose(m, scaled, "base"), expected, rtol=1e-14, what="CasADi twin")
    x = [0.1, 0.2, 0.3] + list(scaled[3:])
    with pytest.raises(ValueError, match="quaternion"):
        pyoptc.frame_pose(m, [0, 0, 0, 0, 0, 0, 0.0], "base")
    v = np.array([0.1, 0.0, 0.0, 0.0, 0.0, 0.5])
    assert_close(pyoptc.aba(m, x, v, np.zeros(6)), pyoptc.aba(m, unit, v, np.zeros(6)), rtol=1e-13)


# =========================================================================== 5. singular mass matrices


def floating_root_model(child_joint, root_mass=0.0, second_child=False):
    """A floating base whose root has `root_mass`, with one (or two) children carrying mass."""
    b = pyoptc.ModelBuilder("root", mass=root_mass, inertia=np.eye(3) * root_mass * 0.1)
    b.add_link("arm", parent="root", joint=child_joint, axis=[0, 0, 1], xyz=[0.2, 0, 0], mass=2.0,
               com=[0.3, 0.1, 0], inertia=np.diag([0.01, 0.02, 0.03]))
    if second_child:
        b.add_link("leg", parent="root", joint="revolute", axis=[1, 0, 0], xyz=[0, 0.2, 0], mass=1.0,
                   com=[0, 0.1, -0.3], inertia=np.diag([0.02, 0.01, 0.03]))
    return b.build(floating_base=True)


@pytest.mark.parametrize("child", ["revolute", "prismatic"])
def test_massless_floating_root_is_singular_on_both_sides(child):
    m = floating_root_model(child)
    rng = np.random.default_rng(2)
    q = np.r_[rng.normal(size=3), rng.normal(size=4), 0.4]
    v, tau = rng.normal(size=m.nv), rng.normal(size=m.nv)
    message = "singular mass matrix at joint 'root_joint'"
    with pytest.raises(ValueError, match=message):
        pyoptc.aba(m, q, v, tau)
    with pytest.raises(ValueError, match=message):
        check_mass_matrix(m, q)  # the CasADi recursion on numbers
    with pytest.raises(ValueError, match=message):
        pyoptc.simulate(m, q, dt=1e-3, steps=2)
    report = pyoptc.crosscheck(m, samples=2)
    assert report.passed, str(report)
    assert report["aba"].skipped.startswith("both refuse: " + message)
    assert report["aba (external forces)"].skipped.startswith("both refuse")


def test_nonsingular_variants_give_the_mass_matrix_solution():
    """A massless floating root with two non-parallel children, a tiny root mass, a massless
    intermediate body: finite answers equal to M^-1 (tau - h) in C++ and CasADi."""
    b = pyoptc.ModelBuilder("base")
    b.add_link("ghost", parent="base", joint="revolute", axis=[0, 0, 1], xyz=[0.1, 0, 0])  # massless
    b.add_link("arm", parent="ghost", joint="revolute", axis=[0, 1, 0], xyz=[0.3, 0, 0], mass=1.5,
               com=[0.2, 0, 0], inertia=np.diag([0.01, 0.02, 0.02]))
    models = [floating_root_model("revolute", second_child=True), floating_root_model("revolute", root_mass=1e-6),
              b.build()]
    rng = np.random.default_rng(4)
    for m in models:
        q = np.r_[rng.normal(size=3), rng.normal(size=4), rng.normal(size=m.nq - 7)] if m.floating_base \
            else rng.normal(size=m.nq)
        v, tau = rng.normal(size=m.nv), rng.normal(size=m.nv)
        a = pyoptc.aba(m, q, v, tau)
        M, h = pyoptc.crba(m, q), pyoptc.nonlinear_effects(m, q, v)
        cond = np.linalg.cond(M)
        assert_close(M @ a + h, tau, rtol=1e-15 * cond, what="M a + h = tau")
        check_mass_matrix(m, q)  # no error
        assert_close(ps.aba(m, q, v, tau), a, rtol=1e-15 * cond, what="CasADi aba")


def test_singularity_threshold_is_relative():
    """One relative threshold: a body whose own inertia is below SINGULAR_PIVOT_RATIO of the
    inertia its joint moves (a nearly massless body whose child joint spins about the same
    axis) is singular, however heavy the robot; above it the answer is finite."""
    def model(scale, tiny):
        b = pyoptc.ModelBuilder("base")
        b.add_link("small", parent="base", joint="revolute", axis=[0, 0, 1], xyz=[0.1, 0, 0], mass=tiny * scale,
                   inertia=np.eye(3) * tiny * scale)
        b.add_link("big", parent="small", joint="revolute", axis=[0, 0, 1], xyz=[0, 0, 0.1], mass=scale,
                   com=[0.5, 0, 0], inertia=np.eye(3) * scale)
        return b.build()

    for scale in [1e-6, 1.0, 1e6]:
        with pytest.raises(ValueError, match="singular mass matrix at joint 'base_to_small'"):
            pyoptc.aba(model(scale, 0.01 * SINGULAR_PIVOT_RATIO), [0.1, 0.2], [0, 0], [1, 1])
        with pytest.raises(ValueError, match="singular mass matrix at joint 'base_to_small'"):
            check_mass_matrix(model(scale, 0.01 * SINGULAR_PIVOT_RATIO), [0.1, 0.2])
        m = model(scale, 1e-8)  # near-singular: finite
        a = pyoptc.aba(m, [0.1, 0.2], [0, 0], [scale, scale])
        M, g = pyoptc.crba(m, [0.1, 0.2]), pyoptc.gravity(m, [0.1, 0.2])
        assert_close(a, np.linalg.solve(M, [scale - g[0], scale - g[1]]), rtol=1e-6)


# =========================================================================== 6. magnitudes


@pytest.mark.parametrize("mass, length", [(1e-6, 1e-3), (1e6, 1e3), (1e-9, 1.0), (1e3, 1e-4)])
def test_huge_and_tiny_magnitudes_match_pinocchio(mass, length, tmp_path):
    xml = ['<robot name="r"><link name="base"/>']
    for i in range(1, 4):
        I = mass * length**2
        xml.append(link_xml(f"l{i}", mass, (I, 2 * I, 2.5 * I, 0.1 * I, 0, 0), (length / 2, 0, 0)))
        xml.append(f'<joint name="j{i}" type="revolute"><parent link="{"base" if i == 1 else f"l{i-1}"}"/>'
                   f'<child link="l{i}"/><origin xyz="{length} 0 0" rpy="0.3 0 0"/><axis xyz="0 {i % 2} {1 - i % 2}"/>'
                   '<limit lower="-3" upper="3" effort="1" velocity="1"/></joint>')
    path = tmp_path / "scaled.urdf"
    path.write_text("".join(xml) + "</robot>")
    pair = make_pair(str(path), False, "scaled")
    rng = np.random.default_rng(7)
    q, v, a = pair.random_state(rng)
    qp, vp, ap = pair.q_to_pin(q), pair.v_to_pin(v), pair.v_to_pin(a)
    tau_pin = pair.v_from_pin(pin.rnea(pair.pin, pair.data, qp, vp, ap))
    tau = pyoptc.rnea(pair.model, q, v, a)
    assert np.linalg.norm(tau - tau_pin) <= 1e-9 * np.linalg.norm(tau_pin)
    acc = pyoptc.aba(pair.model, q, v, tau)
    assert np.linalg.norm(acc - a) <= 1e-8 * np.linalg.norm(a)


# =========================================================================== 7. documentation


def test_potential_energy_counts_the_fixed_root_link():
    """potential_energy includes the root link's mass (documented); Pinocchio's leaves it out."""
    assert "fixed root link" in pyoptc.potential_energy.__doc__ and "Pinocchio" in pyoptc.potential_energy.__doc__
    path = str(ROBOTS_DIR / "ur_description/urdf/ur5_robot.urdf")
    pair = make_pair(path, False, "ur5")
    m_root, h_root, _ = pair.model.root_inertia
    assert m_root > 0
    rng = np.random.default_rng(8)
    for _ in range(3):
        q = pair.random_q(rng)
        U_pin = pin.computePotentialEnergy(pair.pin, pair.data, pair.q_to_pin(q))
        # the root link is fixed to the world at the identity: its com is h / m in world coordinates
        assert_close(pyoptc.potential_energy(pair.model, q), U_pin - np.dot(pair.model.gravity, h_root))


def test_symbolic_aba_on_numbers_refuses_a_singular_mass_matrix_and_complex_input():
    """The plain CasADi function on numbers raises what the C++ aba raises (the same pivot rule)."""
    import pyoptc.symbolic as ps

    b = pyoptc.ModelBuilder()  # a massless floating root whose only child spins about one axis
    b.add_link("arm", parent="base", joint="revolute", axis=[0, 0, 1], mass=1.0, com=[0.3, 0, 0],
               inertia=np.diag([0.01, 0.01, 0.01]))
    m = b.build(floating_base=True)
    q = np.r_[0.0, 0, 0, 0, 0, 0, 1, 0.2]
    zero = np.zeros(m.nv)
    with pytest.raises(ValueError, match="singular mass matrix at joint") as cpp:
        pyoptc.aba(m, q, zero, zero)
    with pytest.raises(ValueError, match="singular mass matrix at joint") as sym:
        ps.aba(m, q, zero, zero)
    assert str(sym.value) == str(cpp.value)
    with pytest.raises(ValueError, match="complex"):
        ps.rnea(m, q.astype(complex) + 1j, zero, zero)
