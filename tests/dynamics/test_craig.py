"""Craig's two-link planar arm (Introduction to Robotics, 3rd ed., eq. 6.58).

Point masses m1, m2 at the distal ends of links of lengths l1, l2; both joints revolute
about z; gravity g along -y in the plane of motion. The expected values are the
textbook closed forms, independent of pyoptc.
"""

import numpy as np
import pytest

import pyoptc
from oracles import assert_close
from craig import (CRAIG_URDF, G, L1, L2, M1, M2, craig_builder_model, craig_mass_matrix, craig_poses, craig_tau,
                   craig_tip_jacobian, translation)

RTOL = 1e-12


@pytest.fixture(scope="module")
def builder_model():
    return craig_builder_model()


@pytest.fixture(scope="module")
def urdf_model():
    return pyoptc.Model.from_urdf(CRAIG_URDF, gravity=[0, -G, 0])


def random_states(n=8, seed=6):
    rng = np.random.default_rng(seed)
    return [(rng.uniform(-np.pi, np.pi, 2), rng.normal(size=2) * 2, rng.normal(size=2) * 3) for _ in range(n)]


# --------------------------------------------------------------------------- builder model


def test_builder_model_basics(builder_model):
    assert (builder_model.nq, builder_model.nv) == (2, 2)
    assert builder_model.total_mass == pytest.approx(M1 + M2, rel=1e-15)
    assert_close(builder_model.gravity, [0, -G, 0], 0.0, "gravity")


@pytest.mark.parametrize("which", ["builder", "urdf"])
def test_rnea_closed_form(which, builder_model, urdf_model):
    model = builder_model if which == "builder" else urdf_model
    for q, v, a in random_states():
        assert_close(pyoptc.rnea(model, q, v, a), craig_tau(q, v, a), RTOL, f"{which} tau at q={q}")


@pytest.mark.parametrize("which", ["builder", "urdf"])
def test_mass_matrix_gravity_closed_form(which, builder_model, urdf_model):
    model = builder_model if which == "builder" else urdf_model
    for q, v, _ in random_states():
        assert_close(pyoptc.crba(model, q), craig_mass_matrix(q), RTOL, "M")
        assert_close(pyoptc.gravity(model, q), craig_tau(q, [0, 0], [0, 0]), RTOL, "g")
        assert_close(pyoptc.nonlinear_effects(model, q, v), craig_tau(q, v, [0, 0]), RTOL, "h")
        tau = craig_tau(q, v, [0.3, -0.8])
        assert_close(pyoptc.aba(model, q, v, tau), [0.3, -0.8], 1e-10, "aba")


@pytest.mark.parametrize("which", ["builder", "urdf"])
def test_energy_closed_form(which, builder_model, urdf_model):
    model = builder_model if which == "builder" else urdf_model
    for q, v, _ in random_states():
        t1, t12 = q[0], q[0] + q[1]
        y1 = L1 * np.sin(t1)
        y2 = y1 + L2 * np.sin(t12)
        assert pyoptc.potential_energy(model, q) == pytest.approx(G * (M1 * y1 + M2 * y2), rel=RTOL, abs=RTOL)
        # point-mass velocities
        v1 = L1 * v[0] * np.array([-np.sin(t1), np.cos(t1)])
        v2 = v1 + L2 * (v[0] + v[1]) * np.array([-np.sin(t12), np.cos(t12)])
        T = 0.5 * M1 * v1 @ v1 + 0.5 * M2 * v2 @ v2
        assert pyoptc.kinetic_energy(model, q, v) == pytest.approx(T, rel=RTOL, abs=RTOL)
        x1 = L1 * np.cos(t1)
        x2 = x1 + L2 * np.cos(t12)
        com = np.array([M1 * x1 + M2 * x2, M1 * y1 + M2 * y2, 0]) / (M1 + M2)
        assert_close(pyoptc.center_of_mass(model, q), com, RTOL, "com")


def test_urdf_frames_closed_form(urdf_model):
    for q, _, _ in random_states():
        for link, T in craig_poses(q).items():
            assert_close(pyoptc.frame_pose(urdf_model, q, link), T, RTOL, f"pose {link}")
        assert_close(pyoptc.frame_jacobian(urdf_model, q, "tip"), craig_tip_jacobian(q), RTOL, "J tip")


def test_builder_frames_closed_form(builder_model):
    for q, _, _ in random_states():
        poses = craig_poses(q)
        for link in ("link1", "link2"):
            assert_close(pyoptc.frame_pose(builder_model, q, link), poses[link], RTOL, f"pose {link}")


def test_urdf_matches_builder(builder_model, urdf_model):
    assert list(urdf_model.joint_names) == ["joint1", "joint2"]
    for q, v, a in random_states(seed=11):
        assert_close(pyoptc.rnea(urdf_model, q, v, a), pyoptc.rnea(builder_model, q, v, a), RTOL, "rnea")


def test_external_force_at_tip(urdf_model):
    """A world force F at the tip: tau = rnea - J_lin^T F (fext given in the tip frame)."""
    rng = np.random.default_rng(2)
    for q, v, a in random_states(4):
        F = np.array([*rng.normal(size=2), 0.0])
        R = craig_poses(q)["tip"][:3, :3]
        wrench = np.concatenate([R.T @ F, np.zeros(3)])  # force in the tip frame, at the tip origin
        expected = craig_tau(q, v, a) - craig_tip_jacobian(q)[:3].T @ F
        got = pyoptc.rnea(urdf_model, q, v, a, fext={"tip": wrench})
        assert_close(got, expected, RTOL, "tau with tip force")


# --------------------------------------------------------------------------- Model.from_dh


def craig_dh_rows():
    """Craig's modified DH table of the planar arm: (alpha_{i-1}, a_{i-1}, d_i, theta_i)."""
    zero = np.zeros((3, 3))
    return [
        pyoptc.DHJoint(0.0, 0.0, 0.0, 0.0, mass=M1, com=[L1, 0, 0], inertia=zero),
        pyoptc.DHJoint(0.0, L1, 0.0, 0.0, mass=M2, com=[L2, 0, 0], inertia=zero),
    ]


@pytest.fixture(scope="module")
def dh_model():
    return pyoptc.Model.from_dh(craig_dh_rows(), tool=translation(L2), gravity=[0, -G, 0])


def test_dh_matches_urdf(dh_model, urdf_model):
    assert (dh_model.nq, dh_model.nv) == (2, 2)
    for q, v, a in random_states(seed=21):
        assert_close(pyoptc.rnea(dh_model, q, v, a), pyoptc.rnea(urdf_model, q, v, a), RTOL, "rnea dh vs urdf")
        assert_close(pyoptc.rnea(dh_model, q, v, a), craig_tau(q, v, a), RTOL, "rnea dh vs closed form")
        for dh_frame, urdf_frame in [("link1", "link1"), ("link2", "link2"), ("tool", "tip")]:
            assert_close(
                pyoptc.frame_pose(dh_model, q, dh_frame),
                pyoptc.frame_pose(urdf_model, q, urdf_frame),
                RTOL,
                f"pose {dh_frame}",
            )
        assert_close(pyoptc.frame_pose(dh_model, q, "tool"), craig_poses(q)["tip"], RTOL, "tool closed form")


def test_dh_plain_tuples_are_massless_revolute():
    model = pyoptc.Model.from_dh([(0, 0, 0, 0), (0, L1, 0, 0)], tool=translation(L2))
    assert (model.nq, model.nv) == (2, 2)
    assert model.total_mass == 0.0
    q = np.array([0.4, -1.1])
    assert_close(pyoptc.frame_pose(model, q, "tool"), craig_poses(q)["tip"], RTOL, "tool")


# PUMA 560 in Craig's modified DH convention (Introduction to Robotics, 3rd ed., fig. 3.21):
# (alpha_{i-1}, a_{i-1}, d_i, theta_i)
PUMA_A2, PUMA_A3, PUMA_D3, PUMA_D4 = 0.4318, 0.0203, 0.15005, 0.4318
PUMA_DH = [
    (0.0, 0.0, 0.0, 0.0),
    (-np.pi / 2, 0.0, 0.0, 0.0),
    (0.0, PUMA_A2, PUMA_D3, 0.0),
    (-np.pi / 2, PUMA_A3, PUMA_D4, 0.0),
    (np.pi / 2, 0.0, 0.0, 0.0),
    (-np.pi / 2, 0.0, 0.0, 0.0),
]


def rot_x(angle):
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def puma_inertials(rng):
    """Random physical inertials per link: mass, com, inertia about com (rotated diagonal)."""
    out = []
    for _ in PUMA_DH:
        principal = rng.uniform(0.5, 1.0, 3)
        principal = np.array([principal[0] + principal[1], principal[1] + principal[2], principal[0] + principal[2]])
        Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        out.append((rng.uniform(0.5, 5.0), rng.normal(size=3) * 0.2, 0.1 * Q @ np.diag(principal) @ Q.T))
    return out


def puma_urdf(inertials):
    """The same arm as a URDF. RotX(alpha) TransX(a) RotZ(theta) TransZ(d) = origin * RotZ(q)
    with origin xyz = (a, -d sin(alpha), d cos(alpha)), rpy = (alpha, 0, 0) (theta_i = 0)."""
    r = lambda x: repr(float(x))  # noqa: E731  (plain float text for urdfdom)
    parts = ['<robot name="puma"><link name="base"/>']
    for i, ((alpha, a, d, _), (m, c, I)) in enumerate(zip(PUMA_DH, inertials), start=1):
        parent = "base" if i == 1 else f"link{i - 1}"
        parts.append(
            f'<link name="link{i}"><inertial><origin xyz="{r(c[0])} {r(c[1])} {r(c[2])}"/><mass value="{r(m)}"/>'
            f'<inertia ixx="{r(I[0, 0])}" ixy="{r(I[0, 1])}" ixz="{r(I[0, 2])}" iyy="{r(I[1, 1])}" '
            f'iyz="{r(I[1, 2])}" izz="{r(I[2, 2])}"/></inertial></link>'
            f'<joint name="joint{i}" type="revolute"><parent link="{parent}"/><child link="link{i}"/>'
            f'<origin xyz="{r(a)} {r(-d * np.sin(alpha))} {r(d * np.cos(alpha))}" rpy="{r(alpha)} 0 0"/>'
            f'<axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="100" velocity="5"/></joint>'
        )
    parts.append("</robot>")
    return "".join(parts)


def test_dh_puma_against_pinocchio():
    """from_dh on a spatial arm, against Pinocchio loading the equivalent URDF, and the
    frame poses against the product of elementary transforms."""
    import pinocchio as pin

    rng = np.random.default_rng(560)
    inertials = puma_inertials(rng)
    rows = [
        pyoptc.DHJoint(alpha, a, d, theta, mass=m, com=c, inertia=I)
        for (alpha, a, d, theta), (m, c, I) in zip(PUMA_DH, inertials)
    ]
    model = pyoptc.Model.from_dh(rows)
    pm = pin.buildModelFromXML(puma_urdf(inertials))
    data = pm.createData()
    assert pm.nv == model.nv == 6
    for _ in range(5):
        q, v, a = rng.uniform(-3, 3, 6), rng.normal(size=6), rng.normal(size=6)
        assert_close(pyoptc.rnea(model, q, v, a), pin.rnea(pm, data, q, v, a), 1e-9, "puma rnea")
        T = np.eye(4)
        for i, (alpha, a_, d, theta) in enumerate(PUMA_DH):
            step = np.eye(4)
            step[:3, :3] = rot_x(alpha)
            T = T @ step @ translation(a_) @ _rot_z4(theta + q[i]) @ translation(0, 0, d)
            assert_close(pyoptc.frame_pose(model, q, f"link{i + 1}"), T, 1e-12, f"puma pose link{i + 1}")


def _rot_z4(angle):
    T = np.eye(4)
    c, s = np.cos(angle), np.sin(angle)
    T[:2, :2] = [[c, -s], [s, c]]
    return T
