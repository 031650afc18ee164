"""Valid but odd URDFs load and give the right numbers: the files of tests/data/odd_*.urdf (a single
link, massless links on fixed joints, inertial origins with rpy, unnormalized axes, continuous and
prismatic joints, trees with rpy origins, a world root link, mimic joints) against Pinocchio on the
same text; inertias and axes within round-off (iCub); geometry defects ignored with one warning
each; the triangle inequality warned about; a big file in bounded time; console_bridge logging
from other threads.
"""
from __future__ import annotations

import math
import re
import threading
import time
import warnings

import numpy as np
import pinocchio as pin
import pytest

import pyoptc
from messages import all_of, word
from oracles import assert_close, make_pair, pair_of
from robots import DATA, ROBOTS_DIR
from urdfs import chain_xml, joint, link, robot


def _load(name, **kw):
    return pyoptc.Model.from_urdf(str(DATA / name), **kw)


def _xml(name):
    return (DATA / name).read_text()


def _sym(M):
    return np.triu(M) + np.triu(M, 1).T


def assert_matches_pinocchio(model, xml, frames=(), n_states=3, seed=0, tol=1e-9):
    pm = pin.buildModelFromXML(xml)
    pd = pm.createData()
    mp = pair_of(model, pm)
    rng = np.random.default_rng(seed)
    for _ in range(n_states):
        q = rng.uniform(-1.0, 1.0, model.nq)
        v = rng.uniform(-1.0, 1.0, model.nv)
        a = rng.uniform(-1.0, 1.0, model.nv)
        qp, vp, ap = mp.q_to_pin(q), mp.v_to_pin(v), mp.v_to_pin(a)
        tau = np.asarray(pyoptc.rnea(model, q, v, a))
        tau_p = pin.rnea(pm, pd, qp, vp, ap).copy()
        np.testing.assert_allclose(tau[mp.pin_order], tau_p, rtol=tol, atol=tol, err_msg="rnea")
        acc = np.asarray(pyoptc.aba(model, q, v, tau))
        np.testing.assert_allclose(acc, a, rtol=1e-7, atol=1e-7, err_msg="aba(rnea(a)) != a")
        acc_p = pin.aba(pm, pd, qp, vp, tau_p).copy()
        np.testing.assert_allclose(acc[mp.pin_order], acc_p, rtol=1e-7, atol=1e-7, err_msg="aba")
        M = np.asarray(pyoptc.crba(model, q))
        M_p = _sym(pin.crba(pm, pd, qp).copy())
        np.testing.assert_allclose(M[np.ix_(mp.pin_order, mp.pin_order)], M_p, rtol=tol, atol=tol,
                                   err_msg="crba")
        np.testing.assert_allclose(M, M.T, atol=1e-12)
        ke = pyoptc.kinetic_energy(model, q, v)
        np.testing.assert_allclose(ke, pin.computeKineticEnergy(pm, pd, qp, vp), rtol=tol, atol=tol)
        pin.forwardKinematics(pm, pd, qp)
        pin.updateFramePlacements(pm, pd)
        pin.computeJointJacobians(pm, pd, qp)
        for f in frames:
            fid = pm.getFrameId(f, pin.FrameType.BODY)
            assert fid < len(pm.frames), f
            T = np.asarray(pyoptc.frame_pose(model, q, f))
            np.testing.assert_allclose(T, pd.oMf[fid].homogeneous, atol=1e-10, err_msg=f"pose {f}")
            J = np.asarray(pyoptc.frame_jacobian(model, q, f))
            J_p = pin.getFrameJacobian(pm, pd, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            np.testing.assert_allclose(J[:, mp.pin_order], J_p, atol=1e-10, err_msg=f"jacobian {f}")
        # centre of mass of all bodies including the fixed root link (pinocchio's
        # centerOfMass leaves out the universe body, so sum it up by hand)
        mtot, mc = 0.0, np.zeros(3)
        for i in range(pm.njoints):
            Y = pm.inertias[i]
            mtot += Y.mass
            mc += Y.mass * pd.oMi[i].act(Y.lever)
        np.testing.assert_allclose(pyoptc.center_of_mass(model, q), mc / mtot, atol=1e-10)
        np.testing.assert_allclose(model.total_mass, mtot, rtol=1e-12)
    return pm, mp


def test_odd_single_link_no_joints():
    m = _load("odd_single_link.urdf")
    assert m.nq == 0 and m.nv == 0
    assert list(m.joint_names) == []
    assert "only_link" in m.frame_names
    e = np.zeros(0)
    tau = pyoptc.rnea(m, e, e, e)
    assert isinstance(tau, np.ndarray) and tau.shape == (0,)
    assert pyoptc.aba(m, e, e, e).shape == (0,)
    assert np.asarray(pyoptc.crba(m, e)).shape == (0, 0)
    assert pyoptc.gravity(m, e).shape == (0,)
    assert pyoptc.nonlinear_effects(m, e, e).shape == (0,)
    np.testing.assert_allclose(pyoptc.frame_pose(m, e, "only_link"), np.eye(4), atol=1e-15)
    assert np.asarray(pyoptc.frame_jacobian(m, e, "only_link")).shape == (6, 0)
    assert m.total_mass == pytest.approx(2.5)
    assert m.frame_mass("only_link") == pytest.approx(2.5)
    np.testing.assert_allclose(pyoptc.center_of_mass(m, e), [0.1, 0.2, 0.3], atol=1e-14)
    assert pyoptc.kinetic_energy(m, e, e) == pytest.approx(0.0, abs=1e-15)
    assert pyoptc.potential_energy(m, e) == pytest.approx(2.5 * 9.81 * 0.3, rel=1e-12)
    # batched with zero columns
    Z = np.zeros((4, 0))
    assert np.asarray(pyoptc.rnea(m, Z, Z, Z)).shape == (4, 0)
    assert np.asarray(pyoptc.crba(m, Z)).shape == (4, 0, 0)
    # wrong size is still an error for an empty model
    with pytest.raises(ValueError, match=all_of(word("q"), r"\b0\b")):
        pyoptc.rnea(m, np.zeros(1), e, e)


def test_odd_single_link_floating_base():
    m = _load("odd_single_link.urdf", floating_base=True)
    assert m.nq == 7 and m.nv == 6
    q = np.array([0, 0, 0, 0, 0, 0, 1.0])
    g = pyoptc.gravity(m, q)
    # holding a free body: the base wrench is m*g upwards (plus the moment of the COM offset)
    assert g[2] == pytest.approx(2.5 * 9.81, rel=1e-10)


def test_odd_massless_links_on_fixed_joints():
    m = _load("odd_massless_fixed.urdf")
    assert m.nq == 2 and m.nv == 2
    assert sorted(m.joint_names) == ["elbow", "shoulder"]
    for f in ("base_link", "mount", "arm", "tool_frame", "sensor", "forearm", "tip"):
        assert f in m.frame_names, f
    for f in ("mount", "tool_frame", "sensor", "tip"):
        assert m.frame_mass(f) == 0.0
    assert m.frame_mass("arm") == pytest.approx(1.2)
    assert m.total_mass == pytest.approx(5.0)
    assert_matches_pinocchio(m, _xml("odd_massless_fixed.urdf"),
                             frames=("mount", "tool_frame", "sensor", "tip", "forearm"))


def _massless_warnings(xml, **kw):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        m = pyoptc.Model.from_urdf(xml, **kw)
    texts = [str(w.message) for w in caught if "massless" in str(w.message) or "no link has a mass" in str(w.message)]
    assert texts == [w for w in m.warnings if w in texts]  # (the same texts on the model)
    return m, texts


def test_a_joint_moving_only_massless_links_is_warned_at_load():
    """A joint whose subtree has no mass has a zero column in M (aba refuses it): the load warns once, naming
    the topmost such joint and every link it moves; massless links on fixed joints of a massive body (and a
    static massless link, nv = 0) are fine and not warned about."""
    xml = robot(link("base"), link("arm"), joint("shoulder", "base", "arm"),
                link("ghost", massless=True), joint("wrist", "arm", "ghost", axis="0 1 0"),
                link("ghost_tip", massless=True), joint("tip", "ghost", "ghost_tip", axis="1 0 0"),
                link("ghost_pad", massless=True), joint("pad", "ghost_tip", "ghost_pad", jtype="fixed"))
    m, texts = _massless_warnings(xml)
    assert len(texts) == 1, texts
    assert re.search(all_of("joint 'wrist'", "'ghost'", "'ghost_tip'", "'ghost_pad'", "massless"), texts[0])
    assert "'arm'" not in texts[0] and "'shoulder'" not in texts[0]
    with pytest.raises(ValueError, match="singular"):  # (what the warning announces)
        pyoptc.aba(m, np.zeros(3), np.zeros(3), np.zeros(3))
    assert _massless_warnings(_xml("odd_massless_fixed.urdf"))[1] == []
    assert _massless_warnings(str(DATA / "geometry" / "plane_implicit.urdf"))[1] == []


def test_a_massless_mimic_joint_of_a_massive_one_is_not_warned_about():
    """A massless finger that mimics a massive one moves with it (M = G^T M_tree G is regular): the tree's
    warning is dropped with mimic=True, kept without (the finger is then its own, singular, coordinate)."""
    xml = robot(link("base"), link("finger_a"), joint("a", "base", "finger_a"),
                link("finger_b", massless=True),
                joint("b", "base", "finger_b", extra='<mimic joint="a" multiplier="-1" offset="0"/>'))
    independent, texts = _massless_warnings(xml)
    assert len(texts) == 1 and "joint 'b' moves only massless links ('finger_b')" in texts[0], texts
    coupled, texts = _massless_warnings(xml, mimic=True)
    assert texts == [] and coupled.nv == 1
    assert np.isfinite(pyoptc.aba(coupled, np.zeros(1), np.zeros(1), np.ones(1))).all()
    with pytest.raises(ValueError, match="singular"):
        pyoptc.aba(independent, np.zeros(2), np.zeros(2), np.ones(2))


@pytest.mark.parametrize("floating_base", [False, True])
def test_a_urdf_without_inertials_is_warned_at_load(floating_base):
    xml = robot(link("base", massless=True), link("a", massless=True), joint("j", "base", "a", jtype="continuous"))
    m, texts = _massless_warnings(xml, floating_base=floating_base)
    assert m.total_mass == 0.0
    assert len(texts) == 1 and re.search(all_of("no link has a mass", "<inertial>"), texts[0]), texts


def test_odd_inertial_origin_with_rpy():
    m = _load("odd_inertial_rpy.urdf")
    assert m.nq == 3
    assert_matches_pinocchio(m, _xml("odd_inertial_rpy.urdf"), frames=("link3",))


def test_odd_unnormalized_axis_is_normalized():
    xml = _xml("odd_axis_unnormalized.urdf")
    xml_n = (xml.replace('xyz="0 0 2"', 'xyz="0 0 1"')
                .replace('xyz="0 3 4"', 'xyz="0 0.6 0.8"')
                .replace('xyz="2 0 0"', 'xyz="1 0 0"'))
    assert xml_n.count('xyz="0 0 1"') == 1 and 'xyz="2 0 0"' not in xml_n
    m = pyoptc.Model.from_urdf(xml)
    mn = pyoptc.Model.from_urdf(xml_n)
    assert list(m.joint_names) == list(mn.joint_names)
    rng = np.random.default_rng(3)
    for _ in range(3):
        q, v, a = (rng.uniform(-1, 1, 3) for _ in range(3))
        np.testing.assert_allclose(pyoptc.rnea(m, q, v, a), pyoptc.rnea(mn, q, v, a), atol=1e-12)
        np.testing.assert_allclose(pyoptc.crba(m, q), pyoptc.crba(mn, q), atol=1e-12)
        np.testing.assert_allclose(pyoptc.frame_pose(m, q, "link3"),
                                   pyoptc.frame_pose(mn, q, "link3"), atol=1e-12)
        np.testing.assert_allclose(pyoptc.frame_jacobian(m, q, "link3"),
                                   pyoptc.frame_jacobian(mn, q, "link3"), atol=1e-12)
    assert_matches_pinocchio(m, xml_n, frames=("link2", "link3"))


def test_odd_continuous_joint():
    m = _load("odd_continuous.urdf")
    assert m.nq == 3 and m.nv == 3  # one angle per continuous joint (pinocchio has cos/sin)
    k = list(m.joint_names).index("wheel_joint")
    iq = int(m.idx_q[k])
    assert m.lower_position_limit[iq] == -np.inf
    assert m.upper_position_limit[iq] == np.inf
    j = list(m.joint_names).index("arm_joint")
    assert m.lower_position_limit[int(m.idx_q[j])] == pytest.approx(-1.5)
    q = np.array([0.3, -0.2, 1.1])
    v = np.array([0.5, 0.1, -0.4])
    a = np.array([0.2, -0.3, 0.7])
    q2 = q.copy()
    q2[iq] += 2 * math.pi
    np.testing.assert_allclose(pyoptc.rnea(m, q2, v, a), pyoptc.rnea(m, q, v, a), atol=1e-10)
    assert_matches_pinocchio(m, _xml("odd_continuous.urdf"), frames=("wheel", "spinner"))


def test_odd_prismatic_joint():
    m = _load("odd_prismatic.urdf")
    assert m.nq == 3
    k = list(m.joint_names).index("slider")
    iq, iv = int(m.idx_q[k]), int(m.idx_v[k])
    assert m.lower_position_limit[iq] == pytest.approx(-0.5)
    assert m.upper_position_limit[iq] == pytest.approx(0.5)
    assert m.effort_limit[iv] == pytest.approx(200.0)
    assert m.velocity_limit[iv] == pytest.approx(1.5)
    rng = np.random.default_rng(7)
    for _ in range(3):
        # a vertical slider holds the weight of everything above it, in any configuration
        q = rng.uniform(-0.4, 0.4, 3)
        assert pyoptc.gravity(m, q)[iv] == pytest.approx((2.0 + 0.5 + 0.2) * 9.81, rel=1e-10)
    # moving the slider translates the frames above it vertically, one to one
    q0 = np.zeros(3)
    q1 = q0.copy()
    q1[iq] = 0.25
    d = pyoptc.frame_pose(m, q1, "slider2_link")[:3, 3] - pyoptc.frame_pose(m, q0, "slider2_link")[:3, 3]
    np.testing.assert_allclose(d, [0, 0, 0.25], atol=1e-12)
    assert_matches_pinocchio(m, _xml("odd_prismatic.urdf"),
                             frames=("carriage", "pendulum", "slider2_link"))


def test_odd_tree_with_rpy_origins():
    m = _load("odd_tree.urdf")
    assert m.nq == 6 and m.nv == 6
    assert sorted(m.joint_names) == sorted(
        ["neck", "l_shoulder", "l_elbow", "r_shoulder", "r_elbow", "r_wrist"])
    pm, mp = assert_matches_pinocchio(m, _xml("odd_tree.urdf"),
                                      frames=("head", "l_lower", "l_hand", "r_lower", "r_hand"))
    # branches are independent in the mass matrix
    M = pyoptc.crba(m, np.full(6, 0.3))
    names = list(m.joint_names)
    iv = {n: int(m.idx_v[names.index(n)]) for n in names}
    for a_ in ("l_shoulder", "l_elbow"):
        for b_ in ("r_shoulder", "r_elbow", "r_wrist", "neck"):
            assert M[iv[a_], iv[b_]] == 0.0


def test_odd_tree_external_wrenches_match_pinocchio():
    """fext {link: wrench in the link frame} == pinocchio fext in the joint frame."""
    xml = _xml("odd_tree.urdf")
    m = pyoptc.Model.from_urdf(xml)
    pm = pin.buildModelFromXML(xml)
    pd = pm.createData()
    mp = pair_of(m, pm)
    rng = np.random.default_rng(11)
    q, v, a = (rng.uniform(-1, 1, 6) for _ in range(3))
    w_lower = np.array([1.0, -2.0, 0.5, 0.1, 0.3, -0.2])
    w_head = np.array([0.0, 3.0, -1.0, 0.2, 0.0, 0.4])
    w_hand = np.array([-1.5, 0.5, 2.0, -0.3, 0.1, 0.05])
    fext = {"l_lower": w_lower, "head": w_head, "l_hand": w_hand}
    tau = np.asarray(pyoptc.rnea(m, q, v, a, fext=fext))
    fp = [pin.Force.Zero() for _ in range(pm.njoints)]
    fp[pm.getJointId("l_elbow")] += pin.Force(w_lower)
    fp[pm.getJointId("neck")] += pin.Force(w_head)
    fr = pm.frames[pm.getFrameId("l_hand", pin.FrameType.BODY)]
    fp[fr.parentJoint] += fr.placement.act(pin.Force(w_hand))
    tau_p = pin.rnea(pm, pd, mp.q_to_pin(q), mp.v_to_pin(v), mp.v_to_pin(a), fp).copy()
    np.testing.assert_allclose(tau[mp.pin_order], tau_p, atol=1e-9)
    acc = pyoptc.aba(m, q, v, tau, fext=fext)
    np.testing.assert_allclose(acc, a, atol=1e-8)


def test_odd_world_root_link():
    m = _load("odd_world_root.urdf")
    assert m.nq == 2 and m.nv == 2
    assert "world" in m.frame_names and "base_link" in m.frame_names
    assert m.frame_mass("world") == 0.0
    T = np.asarray(pyoptc.frame_pose(m, np.zeros(2), "base_link"))
    c, s = math.cos(0.7), math.sin(0.7)
    expect = np.array([[c, -s, 0, 0.5], [s, c, 0, -0.2], [0, 0, 1, 1.0], [0, 0, 0, 1]])
    np.testing.assert_allclose(T, expect, atol=1e-12)
    np.testing.assert_allclose(pyoptc.frame_pose(m, np.zeros(2), "world"), np.eye(4), atol=1e-15)
    assert m.total_mass == pytest.approx(6.6)
    assert_matches_pinocchio(m, _xml("odd_world_root.urdf"), frames=("base_link", "link1", "link2"))


def test_odd_mimic_joints_are_independent():
    m = _load("odd_mimic.urdf")
    assert m.nq == 2 and m.nv == 2
    assert sorted(m.joint_names) == ["finger_left_joint", "finger_right_joint"]
    names = list(m.joint_names)
    kr = int(m.idx_q[names.index("finger_right_joint")])
    q = np.array([0.3, 0.3])
    q2 = q.copy()
    q2[kr] = -0.5  # not what the mimic relation would impose: must be honoured as given
    p1 = pyoptc.frame_pose(m, q, "finger_right")
    p2 = pyoptc.frame_pose(m, q2, "finger_right")
    assert not np.allclose(p1, p2)
    assert_matches_pinocchio(m, _xml("odd_mimic.urdf"), frames=("finger_left", "finger_right"))


TRIANGLE_URDF = """<robot name="tri"><link name="base"/>
<joint name="j1" type="revolute"><parent link="base"/><child link="odd_body"/><axis xyz="0 0 1"/>
<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
<link name="odd_body"><inertial><mass value="1"/>
<inertia ixx="0.3" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link></robot>"""


def test_triangle_inequality_warns_and_loads():
    """Principal moments violating I1 + I2 >= I3 (common in CAD exports, e.g. the Allegro hand)
    load with a UserWarning naming the link; the dynamics stay well posed (M > 0)."""
    with pytest.warns(UserWarning, match=r"(?i)odd_body.*triangle inequality"):
        model = pyoptc.Model.from_urdf(TRIANGLE_URDF)
    assert any("odd_body" in w for w in model.warnings)
    assert pyoptc.crba(model, [0.2])[0, 0] == pytest.approx(0.1)  # izz about the axis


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


def test_several_megabyte_urdf_loads_in_bounded_time():
    xml = chain_xml(8000, geometry=True)
    assert len(xml) > 4e6
    m = pyoptc.Model.from_urdf(xml)  # (its load time is measured by benchmarks/bench_scale.py, not asserted)
    assert m.nv == 8000 and len(m.frame_names) == 8001
