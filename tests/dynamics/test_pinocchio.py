"""pyoptc against Pinocchio on example-robot-data URDFs (same URDF, same state, compare).

Every expected value here comes from Pinocchio or from the URDF text, never from pyoptc.
"""

import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest

import pyoptc
from oracles import assert_close, make_pair, robot_pair, urdf_link_masses
from robots import ROBOTS_DIR

N_STATES = 4
RTOL = 1e-9


def states(pair, rng, n=N_STATES):
    return [pair.random_state(rng) for _ in range(n)]


def random_wrenches(pair, rng, n=3):
    links = rng.choice(pair.link_names(), size=n, replace=False)
    return {str(link): rng.normal(size=6) for link in links}


def root_inertia(pair):
    """Inertia Pinocchio keeps on the universe (the fixed root link + fixed children): mass, com in world."""
    inertia = pair.pin.inertias[0]
    return inertia.mass, np.array(inertia.lever)


# --------------------------------------------------------------------------- model


def test_structure(pair):
    model, pm = pair.model, pair.pin
    assert model.nq == pm.nq - sum(1 for j in pm.joints[1:] if j.nq == 2)  # one angle per continuous
    assert model.nv == pm.nv
    assert model.floating_base == pair.floating
    pin_joints = {pm.names[i] for i in range(1, pm.njoints)} - {"root_joint"}
    assert pin_joints <= set(model.joint_names)
    assert len(set(model.joint_names) - pin_joints) <= (1 if pair.floating else 0)
    assert len(model.idx_q) == len(model.idx_v) == len(model.joint_names)
    assert set(pair.link_names()) <= set(model.frame_names)


def urdf_depth_first_joints(path):
    """Movable joints of a URDF, depth-first from the root link, siblings sorted by joint name
    (urdfdom's order, the one Pinocchio uses too)."""
    root = ET.parse(path).getroot()
    joints = list(root.findall("joint"))
    children = {}
    for j in joints:
        children.setdefault(j.find("parent").get("link"), []).append(j)
    for siblings in children.values():
        siblings.sort(key=lambda j: j.get("name"))
    child_links = {j.find("child").get("link") for j in joints}
    (base,) = [link.get("name") for link in root.findall("link") if link.get("name") not in child_links]
    order = []

    def visit(link):
        for j in children.get(link, []):
            if j.get("type") != "fixed":
                order.append(j.get("name"))
            visit(j.find("child").get("link"))

    visit(base)
    return order


def test_joint_order_depth_first(pair):
    """README: joint order is depth-first over the URDF tree, siblings sorted by joint name."""
    names = [n for n in pair.model.joint_names if pair.pin.existJointName(n) and n != "root_joint"]
    expected = urdf_depth_first_joints(pair.path)
    first = next((i for i, (a, b) in enumerate(zip(names, expected)) if a != b), None)
    assert names == expected, (
        f"{pair.name}: joint order differs from depth-first/sorted-sibling order at index {first}: "
        f"got {names[first:first + 3]}, expected {expected[first:first + 3]}"
    )
    if pair.floating:
        assert min(pair.model.idx_q[k] for k, n in enumerate(pair.model.joint_names) if n in names) == 7


def test_masses(pair):
    masses = urdf_link_masses(pair.path)
    assert pair.model.total_mass == pytest.approx(sum(masses.values()), rel=1e-12)
    pin_total = sum(pair.pin.inertias[i].mass for i in range(pair.pin.njoints))
    assert pair.model.total_mass == pytest.approx(pin_total, rel=1e-12)
    for link, mass in masses.items():
        assert pair.model.frame_mass(link) == pytest.approx(mass, rel=1e-12, abs=1e-300), link


def test_limits_and_dynamics_params(pair):
    model, pm = pair.model, pair.pin
    for k, name in enumerate(model.joint_names):
        if not pm.existJointName(name) or name == "root_joint":
            continue
        jid = pm.getJointId(name)
        iq, iv, jq, jv = model.idx_q[k], model.idx_v[k], pm.idx_qs[jid], pm.idx_vs[jid]
        if pm.joints[jid].nq == 2:  # continuous: no position limits
            assert model.lower_position_limit[iq] == -np.inf, name
            assert model.upper_position_limit[iq] == np.inf, name
        else:
            assert model.lower_position_limit[iq] == pytest.approx(pm.lowerPositionLimit[jq]), name
            assert model.upper_position_limit[iq] == pytest.approx(pm.upperPositionLimit[jq]), name
        assert model.velocity_limit[iv] == pytest.approx(pm.velocityLimit[jv]), name
        assert model.effort_limit[iv] == pytest.approx(pm.effortLimit[jv]), name
        assert model.damping[iv] == pytest.approx(pm.damping[jv]), name
        assert model.friction[iv] == pytest.approx(pm.friction[jv]), name


# --------------------------------------------------------------------------- dynamics


def test_rnea(pair, rng):
    for q, v, a in states(pair, rng):
        expected = pin.rnea(pair.pin, pair.data, pair.q_to_pin(q), pair.v_to_pin(v), pair.v_to_pin(a))
        assert_close(pyoptc.rnea(pair.model, q, v, a), pair.v_from_pin(expected), RTOL, f"{pair.name} rnea")


def test_aba(pair, rng):
    for q, v, tau in states(pair, rng):
        expected = pin.aba(pair.pin, pair.data, pair.q_to_pin(q), pair.v_to_pin(v), pair.v_to_pin(tau))
        assert_close(pyoptc.aba(pair.model, q, v, tau), pair.v_from_pin(expected), RTOL, f"{pair.name} aba")


def test_crba(pair, rng):
    for q, _, _ in states(pair, rng):
        upper = np.triu(pin.crba(pair.pin, pair.data, pair.q_to_pin(q)))  # Pinocchio fills the upper part
        expected = pair.v_from_pin(upper + np.triu(upper, 1).T, axes=(0, 1))
        assert_close(pyoptc.crba(pair.model, q), expected, RTOL, f"{pair.name} crba")


def test_joint_angles_far_out_and_at_quadrant_boundaries(pair, rng):
    """Revolute angles beyond 1000 rad (cos_sin hands them to libm), near multiples of pi/2 (its
    quadrant switch) and ordinary ones, mixed in one q: rnea, aba and crba against Pinocchio."""
    revolute = [iq for iq, t in zip(pair.model.body_idx_q, pair.model.body_joint_types) if t == "revolute"]
    kinds = [lambda: rng.uniform(1e3, 1e5) * rng.choice([-1, 1]),
             lambda: rng.integers(-40, 41) * np.pi / 2 + rng.choice([0.0, 1e-12, -3e-9]),
             lambda: rng.uniform(-999.0, 999.0)]
    for _ in range(3):
        q, v, a = pair.random_state(rng)
        for n, iq in enumerate(revolute):
            q[iq] = kinds[(n + _) % 3]()
        qp, vp, ap = pair.q_to_pin(q), pair.v_to_pin(v), pair.v_to_pin(a)
        tau = pin.rnea(pair.pin, pair.data, qp, vp, ap)
        assert_close(pyoptc.rnea(pair.model, q, v, a), pair.v_from_pin(tau), RTOL, f"{pair.name} rnea")
        expected = pin.aba(pair.pin, pair.data, qp, vp, tau)
        assert_close(pyoptc.aba(pair.model, q, v, pair.v_from_pin(tau)), pair.v_from_pin(expected), RTOL, f"{pair.name} aba")
        upper = np.triu(pin.crba(pair.pin, pair.data, qp))
        expected = pair.v_from_pin(upper + np.triu(upper, 1).T, axes=(0, 1))
        assert_close(pyoptc.crba(pair.model, q), expected, RTOL, f"{pair.name} crba")


def test_unaligned_revolute_axes(rng):
    """iCub (floating base) has revolute joints about axes that are not coordinate axes (Pinocchio's
    RevoluteUnaligned): the general S . F projection of crba, beside its unit-vector reads."""
    pair = make_pair(str(ROBOTS_DIR / "icub_description/robots/icub.urdf"), True, "icub")
    assert any(j.shortname() == "JointModelRevoluteUnaligned" for j in pair.pin.joints)
    for q, v, a in states(pair, rng):
        qp, vp, ap = pair.q_to_pin(q), pair.v_to_pin(v), pair.v_to_pin(a)
        upper = np.triu(pin.crba(pair.pin, pair.data, qp))
        expected = pair.v_from_pin(upper + np.triu(upper, 1).T, axes=(0, 1))
        assert_close(pyoptc.crba(pair.model, q), expected, RTOL, "icub crba")
        assert_close(pyoptc.rnea(pair.model, q, v, a), pair.v_from_pin(pin.rnea(pair.pin, pair.data, qp, vp, ap)),
                     RTOL, "icub rnea")
        assert_close(pyoptc.aba(pair.model, q, v, a), pair.v_from_pin(pin.aba(pair.pin, pair.data, qp, vp, ap)),
                     RTOL, "icub aba")


def test_gravity(pair, rng):
    for q, _, _ in states(pair, rng):
        expected = pin.computeGeneralizedGravity(pair.pin, pair.data, pair.q_to_pin(q))
        assert_close(pyoptc.gravity(pair.model, q), pair.v_from_pin(expected), RTOL, f"{pair.name} gravity")


def test_nonlinear_effects(pair, rng):
    for q, v, _ in states(pair, rng):
        expected = pin.nonLinearEffects(pair.pin, pair.data, pair.q_to_pin(q), pair.v_to_pin(v))
        assert_close(
            pyoptc.nonlinear_effects(pair.model, q, v), pair.v_from_pin(expected), RTOL, f"{pair.name} nle"
        )


def test_rnea_external_forces(pair, rng):
    for q, v, a in states(pair, rng):
        wrenches = random_wrenches(pair, rng)
        fext = pair.fext_to_pin(wrenches)
        expected = pin.rnea(pair.pin, pair.data, pair.q_to_pin(q), pair.v_to_pin(v), pair.v_to_pin(a), fext)
        got = pyoptc.rnea(pair.model, q, v, a, fext=wrenches)
        assert_close(got, pair.v_from_pin(expected), RTOL, f"{pair.name} rnea fext on {list(wrenches)}")


def test_aba_external_forces(pair, rng):
    for q, v, tau in states(pair, rng):
        wrenches = random_wrenches(pair, rng)
        fext = pair.fext_to_pin(wrenches)
        expected = pin.aba(pair.pin, pair.data, pair.q_to_pin(q), pair.v_to_pin(v), pair.v_to_pin(tau), fext)
        got = pyoptc.aba(pair.model, q, v, tau, fext=wrenches)
        assert_close(got, pair.v_from_pin(expected), RTOL, f"{pair.name} aba fext on {list(wrenches)}")


# --------------------------------------------------------------------------- kinematics


def test_frame_pose(pair, rng):
    for q, _, _ in states(pair, rng):
        pin.framesForwardKinematics(pair.pin, pair.data, pair.q_to_pin(q))
        for link in pair.link_names():
            expected = pair.data.oMf[pair.frame_id(link)].homogeneous
            assert_close(pyoptc.frame_pose(pair.model, q, link), expected, RTOL, f"{pair.name} pose {link}")


def test_frame_jacobian(pair, rng):
    for q, _, _ in states(pair, rng):
        qp = pair.q_to_pin(q)
        for link in pair.link_names():
            jac = pin.computeFrameJacobian(pair.pin, pair.data, qp, pair.frame_id(link), pin.LOCAL_WORLD_ALIGNED)
            expected = pair.v_from_pin(jac, axes=(1,))
            assert_close(pyoptc.frame_jacobian(pair.model, q, link), expected, RTOL, f"{pair.name} J {link}")


# --------------------------------------------------------------------------- energy, com


def test_kinetic_energy(pair, rng):
    for q, v, _ in states(pair, rng):
        expected = pin.computeKineticEnergy(pair.pin, pair.data, pair.q_to_pin(q), pair.v_to_pin(v))
        assert_close(pyoptc.kinetic_energy(pair.model, q, v), expected, RTOL, f"{pair.name} kinetic")


def test_potential_energy(pair, rng):
    m0, c0 = root_inertia(pair)  # Pinocchio leaves the fixed root link out; pyoptc counts all links
    g = np.array(pair.pin.gravity.linear)
    for q, _, _ in states(pair, rng):
        expected = pin.computePotentialEnergy(pair.pin, pair.data, pair.q_to_pin(q)) - m0 * g @ c0
        assert_close(pyoptc.potential_energy(pair.model, q), expected, RTOL, f"{pair.name} potential")


def test_center_of_mass(pair, rng):
    m0, c0 = root_inertia(pair)
    m_rest = sum(pair.pin.inertias[i].mass for i in range(1, pair.pin.njoints))
    for q, _, _ in states(pair, rng):
        com_rest = pin.centerOfMass(pair.pin, pair.data, pair.q_to_pin(q))
        expected = (m_rest * com_rest + m0 * c0) / (m_rest + m0)
        assert_close(pyoptc.center_of_mass(pair.model, q), expected, RTOL, f"{pair.name} com")


# --------------------------------------------------------------------------- other gravity


def test_custom_gravity(rng):
    """Gravity given at load time is used (compared with Pinocchio set to the same vector)."""
    pair = robot_pair("panda")  # reused for its name maps only
    g = np.array([1.5, -2.0, -7.0])
    model = pyoptc.Model.from_urdf(pair.path, gravity=g)
    assert_close(model.gravity, g, 0.0, "gravity")
    pm = pin.buildModelFromUrdf(pair.path)
    pm.gravity.linear = g
    data = pm.createData()
    for q, v, a in states(pair, rng):
        expected = pin.rnea(pm, data, pair.q_to_pin(q), pair.v_to_pin(v), pair.v_to_pin(a))
        assert_close(pyoptc.rnea(model, q, v, a), pair.v_from_pin(expected), RTOL, "rnea, custom gravity")


def test_urdf_string_equals_file(rng):
    """from_urdf accepts the XML text as well as the path."""
    pair = robot_pair("ur5")
    with open(pair.path) as f:
        model = pyoptc.Model.from_urdf(f.read())
    assert list(model.joint_names) == list(pair.model.joint_names)
    for q, v, a in states(pair, rng):
        expected = pin.rnea(pair.pin, pair.data, pair.q_to_pin(q), pair.v_to_pin(v), pair.v_to_pin(a))
        assert_close(pyoptc.rnea(model, q, v, a), pair.v_from_pin(expected), RTOL, "rnea from XML string")
