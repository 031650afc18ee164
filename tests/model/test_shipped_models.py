"""The models shipped in pyoptc/models are right: closed forms of Craig's two-link arm with
distributed link inertia (the rigid-rod generalization of eq. 6.58)."""
import numpy as np
import pytest

import pyoptc
from pyoptc import models as shipped

L1, M1, C1, I1 = 1.0, 2.0, 0.5, 0.1669  # length, mass, com distance, inertia about com (axis)
M2, C2, I2 = 1.5, 0.4, 0.0801
G = 9.81


def closed_form_tau(q, v, a):
    """Two-link planar arm with link inertias (Lynch & Park eq. 8.9 form)."""
    c2, s2 = np.cos(q[1]), np.sin(q[1])
    m11 = I1 + I2 + M1 * C1**2 + M2 * (L1**2 + C2**2 + 2 * L1 * C2 * c2)
    m12 = I2 + M2 * (C2**2 + L1 * C2 * c2)
    m22 = I2 + M2 * C2**2
    h = M2 * L1 * C2 * s2
    g1 = (M1 * C1 + M2 * L1) * G * np.cos(q[0]) + M2 * C2 * G * np.cos(q[0] + q[1])
    g2 = M2 * C2 * G * np.cos(q[0] + q[1])
    tau1 = m11 * a[0] + m12 * a[1] - h * (2 * v[0] * v[1] + v[1] ** 2) + g1
    tau2 = m12 * a[0] + m22 * a[1] + h * v[0] ** 2 + g2
    return np.array([tau1, tau2])


def test_available_and_unknown():
    assert "two_link_arm" in shipped.available()
    with pytest.raises(ValueError, match="unknown shipped model 'nope'"):
        shipped.path("nope")


def test_two_link_arm_closed_form():
    model = pyoptc.Model.from_urdf(shipped.path("two_link_arm"))
    assert model.joint_names == ["shoulder", "elbow"]
    rng = np.random.default_rng(3)
    for _ in range(10):
        q, v, a = rng.uniform(-2, 2, 2), rng.normal(size=2), rng.normal(size=2)
        np.testing.assert_allclose(pyoptc.rnea(model, q, v, a), closed_form_tau(q, v, a), rtol=1e-12, atol=1e-12)
    q = np.array([0.3, 0.4])  # positive angles lift the tool
    tip = pyoptc.frame_pose(model, q, "tool")[:3, 3]
    np.testing.assert_allclose(tip, [np.cos(0.3) + 0.8 * np.cos(0.7), 0.0, np.sin(0.3) + 0.8 * np.sin(0.7)], atol=1e-14)


def test_two_link_arm_friction_from_urdf():
    model = pyoptc.Model.from_urdf(shipped.path("two_link_arm"), joint_friction=True)
    np.testing.assert_array_equal(model.damping, [0.1, 0.05])
    np.testing.assert_array_equal(model.friction, [0.05, 0.02])
    q, v, a = np.array([0.1, 0.2]), np.array([0.7, -0.4]), np.zeros(2)
    rigid = closed_form_tau(q, v, a)
    np.testing.assert_allclose(pyoptc.rnea(model, q, v, a),
                               rigid + model.damping * v + model.friction * np.sign(v), rtol=1e-12)


def test_arm7_inertias_are_the_documented_cylinders_and_dynamics_match_pinocchio():
    """arm7.urdf: each link a solid cylinder (L, r, m) as its header says, I = m (3 r^2 + L^2) / 12
    (x, y), m r^2 / 2 (z), centre of mass at L / 2; RNEA and CRBA equal Pinocchio's on the same file."""
    import xml.etree.ElementTree as ET

    import pinocchio as pin

    path = shipped.path("arm7")
    table = {"base_link": (0.15, 0.10, 5.0), "link1": (0.19, 0.07, 4.0), "link2": (0.21, 0.07, 4.0),
             "link3": (0.19, 0.06, 3.0), "link4": (0.21, 0.06, 2.7), "link5": (0.19, 0.05, 1.7),
             "link6": (0.08, 0.05, 1.8), "link7": (0.05, 0.04, 0.3)}
    for link in ET.parse(path).getroot().iter("link"):
        if link.get("name") not in table:
            continue
        L, r, m = table[link.get("name")]
        inertia = link.find("inertial/inertia").attrib
        assert float(link.find("inertial/mass").get("value")) == m
        assert float(inertia["ixx"]) == pytest.approx(m * (3 * r * r + L * L) / 12, rel=1e-5)
        assert float(inertia["iyy"]) == float(inertia["ixx"])
        assert float(inertia["izz"]) == pytest.approx(m * r * r / 2, rel=1e-5)
        assert link.find("inertial/origin").get("xyz") == f"0 0 {L / 2:g}"
    model = pyoptc.Model.from_urdf(path)
    assert model.nv == 7 and model.total_mass == pytest.approx(sum(m for _, _, m in table.values()))
    pm = pin.buildModelFromUrdf(path)
    data = pm.createData()
    assert list(pm.names)[1:] == list(model.joint_names)
    rng = np.random.default_rng(1)
    for _ in range(3):
        q, v, a = pyoptc.random_configuration(model, rng), rng.normal(size=7), rng.normal(size=7)
        assert np.allclose(pyoptc.rnea(model, q, v, a), pin.rnea(pm, data, q, v, a), rtol=1e-10, atol=1e-10)
        assert np.allclose(pyoptc.crba(model, q), pin.crba(pm, data, q), rtol=1e-10, atol=1e-12)
