"""Identities that must hold between pyoptc's own algorithms (no oracle needed).

Run on every robot of conftest.ROBOTS (fixed and floating base).
"""

import numpy as np
import pytest

import pyoptc
from oracles import assert_close, robot_pair
from robots import ROBOTS_DIR

N_STATES = 4


def states(pair, rng, n=N_STATES):
    return [pair.random_state(rng) for _ in range(n)]


def q_step(pair, q, v, h):
    """q moved by h along velocity v (a smooth curve whose tangent at h = 0 is v).

    Joints: q + h v. Floating base: position += h R v_lin (v_lin in the base frame),
    quaternion += h/2 quat * (omega, 0), renormalized."""
    q = q.copy()
    nb = 0
    if pair.floating:
        x, y, z, w = q[3:7]
        r = np.array([x, y, z])
        R = np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
            ]
        )
        omega = v[3:6]
        quat = q[3:7] + h * 0.5 * np.append(w * omega + np.cross(r, omega), -r @ omega)
        q[0:3] += h * R @ v[0:3]
        q[3:7] = quat / np.linalg.norm(quat)
        nb = 6
    for k in range(len(pair.model.joint_names)):
        iq, iv = pair.model.idx_q[k], pair.model.idx_v[k]
        if iv >= nb:  # one coordinate per movable joint
            q[iq] += h * v[iv]
    return q


# --------------------------------------------------------------------------- dynamics identities


def test_aba_inverts_rnea(pair, rng):
    for q, v, a in states(pair, rng):
        tau = pyoptc.rnea(pair.model, q, v, a)
        assert_close(pyoptc.aba(pair.model, q, v, tau), a, 1e-9, f"{pair.name} aba(rnea(a))")


def test_rnea_inverts_aba(pair, rng):
    for q, v, tau in states(pair, rng):
        a = pyoptc.aba(pair.model, q, v, tau)
        assert_close(pyoptc.rnea(pair.model, q, v, a), tau, 1e-9, f"{pair.name} rnea(aba(tau))")


def test_mass_matrix_and_bias(pair, rng):
    for q, v, a in states(pair, rng):
        M = pyoptc.crba(pair.model, q)
        h = pyoptc.nonlinear_effects(pair.model, q, v)
        assert_close(M @ a + h, pyoptc.rnea(pair.model, q, v, a), 1e-10, f"{pair.name} M a + h")
        assert_close(h, pyoptc.rnea(pair.model, q, v, np.zeros_like(v)), 1e-12, f"{pair.name} h")


def test_mass_matrix_symmetric_positive_definite(pair, rng):
    for q, _, _ in states(pair, rng):
        M = pyoptc.crba(pair.model, q)
        assert M.shape == (pair.model.nv, pair.model.nv)
        assert_close(M, M.T, 1e-14, f"{pair.name} M symmetric")
        np.linalg.cholesky(M)  # raises if not positive definite
        assert np.linalg.eigvalsh(M).min() > 0


def test_mass_matrix_columns_are_rnea_differences(pair, rng):
    """M e_i = rnea(q, v, e_i) - rnea(q, v, 0)."""
    q, v, _ = pair.random_state(rng)
    nv = pair.model.nv
    tau0 = pyoptc.rnea(pair.model, q, v, np.zeros(nv))
    cols = np.column_stack([pyoptc.rnea(pair.model, q, v, e) - tau0 for e in np.eye(nv)])
    assert_close(pyoptc.crba(pair.model, q), cols, 1e-10, f"{pair.name} M columns")


def test_gravity_is_rnea_at_rest(pair, rng):
    for q, _, _ in states(pair, rng):
        zero = np.zeros(pair.model.nv)
        assert_close(pyoptc.gravity(pair.model, q), pyoptc.rnea(pair.model, q, zero, zero), 1e-12, pair.name)


def test_quaternion_is_normalized(rng):
    """A scaled base quaternion gives the same results (README: it is normalized before use)."""
    pair = robot_pair("solo12")
    q, v, a = pair.random_state(rng)
    q2 = q.copy()
    q2[3:7] *= 3.7
    assert_close(pyoptc.rnea(pair.model, q2, v, a), pyoptc.rnea(pair.model, q, v, a), 1e-12, "rnea")
    assert_close(pyoptc.crba(pair.model, q2), pyoptc.crba(pair.model, q), 1e-12, "crba")


# --------------------------------------------------------------------------- batched calls


def test_batched_equals_single(pair, rng):
    model, nv, n = pair.model, pair.model.nv, 5
    Q, V, A = (np.array(x) for x in zip(*states(pair, rng, n)))
    cases = {
        "rnea": (pyoptc.rnea, (Q, V, A), (n, nv)),
        "aba": (pyoptc.aba, (Q, V, A), (n, nv)),
        "crba": (pyoptc.crba, (Q,), (n, nv, nv)),
        "gravity": (pyoptc.gravity, (Q,), (n, nv)),
        "nonlinear_effects": (pyoptc.nonlinear_effects, (Q, V), (n, nv)),
    }
    for name, (fn, args, shape) in cases.items():
        batch = fn(model, *args)
        assert batch.shape == shape, f"{pair.name} {name}: {batch.shape} != {shape}"
        for i in range(n):
            single = fn(model, *(x[i] for x in args))
            assert_close(batch[i], single, 1e-14, f"{pair.name} {name} row {i}")


def test_batched_single_row(rng):
    pair = robot_pair("panda")
    q, v, a = pair.random_state(rng)
    batch = pyoptc.rnea(pair.model, q[None], v[None], a[None])
    assert batch.shape == (1, pair.model.nv)
    assert_close(batch[0], pyoptc.rnea(pair.model, q, v, a), 1e-14, "rnea N=1")


# --------------------------------------------------------------------------- energy


def test_kinetic_energy_quadratic_form(pair, rng):
    for q, v, _ in states(pair, rng):
        M = pyoptc.crba(pair.model, q)
        assert_close(pyoptc.kinetic_energy(pair.model, q, v), 0.5 * v @ M @ v, 1e-10, pair.name)


def test_power_balance(pair, rng):
    """d/dt (T + U) = v . tau along the motion a = aba(q, v, tau) (no friction in aba).

    Central difference along q(h) = q_step(q, v, h), v(h) = v + h a; error O(h^2)."""
    model, h = pair.model, 1e-5

    def energy(q, v):
        return pyoptc.kinetic_energy(model, q, v) + pyoptc.potential_energy(model, q)

    for q, v, tau in states(pair, rng):
        a = pyoptc.aba(model, q, v, tau)
        dE = (energy(q_step(pair, q, v, h), v + h * a) - energy(q_step(pair, q, v, -h), v - h * a)) / (2 * h)
        scale = max(1.0, abs(energy(q, v)), np.abs(v) @ np.abs(tau))
        assert abs(dE - v @ tau) <= 1e-6 * scale, f"{pair.name}: dE/dt {dE} != v.tau {v @ tau}"


def test_potential_energy_gradient_is_gravity(pair, rng):
    """dU/dt along q_step(q, v) equals v . g(q)."""
    model, h = pair.model, 1e-5
    for q, v, _ in states(pair, rng, 2):
        U = lambda s: pyoptc.potential_energy(model, q_step(pair, q, v, s))
        dU = (U(h) - U(-h)) / (2 * h)
        g = pyoptc.gravity(model, q)
        assert abs(dU - v @ g) <= 1e-6 * max(1.0, np.abs(v) @ np.abs(g)), pair.name


def test_potential_energy_and_com(pair, rng):
    """U = -m_total g . com (all links included)."""
    for q, _, _ in states(pair, rng):
        com = pyoptc.center_of_mass(pair.model, q)
        expected = -pair.model.total_mass * np.asarray(pair.model.gravity) @ com
        assert_close(pyoptc.potential_energy(pair.model, q), expected, 1e-10, pair.name)


# --------------------------------------------------------------------------- kinematics


def test_frame_jacobian_is_pose_derivative(pair, rng):
    """Linear rows = d(origin)/dt, angular rows = omega with skew(omega) = dR/dt R^T."""
    model, h = pair.model, 1e-6
    q, v, _ = pair.random_state(rng)
    for link in pair.link_names()[:: max(1, len(pair.link_names()) // 8)]:
        Tp = pyoptc.frame_pose(model, q_step(pair, q, v, h), link)
        Tm = pyoptc.frame_pose(model, q_step(pair, q, v, -h), link)
        T = pyoptc.frame_pose(model, q, link)
        dT = (Tp - Tm) / (2 * h)
        W = dT[:3, :3] @ T[:3, :3].T
        twist = np.concatenate([dT[:3, 3], [W[2, 1], W[0, 2], W[1, 0]]])
        J = pyoptc.frame_jacobian(model, q, link)
        assert J.shape == (6, model.nv)
        assert_close(J @ v, twist, 1e-6, f"{pair.name} J v vs pose derivative, {link}")


def test_frame_pose_is_rigid_transform(pair, rng):
    q = pair.random_q(rng)
    for link in pair.link_names():
        T = pyoptc.frame_pose(pair.model, q, link)
        assert T.shape == (4, 4)
        assert_close(T[3], [0, 0, 0, 1], 0.0, link)
        assert_close(T[:3, :3] @ T[:3, :3].T, np.eye(3), 1e-13, link)
        assert np.linalg.det(T[:3, :3]) > 0


# --------------------------------------------------------------------------- input validation (README)


def test_bad_inputs_raise_value_error():
    pair = robot_pair("panda")
    model, nq, nv = pair.model, pair.model.nq, pair.model.nv
    q, v = np.zeros(nq), np.zeros(nv)
    with pytest.raises(ValueError):
        pyoptc.rnea(model, np.zeros(nq + 1), v, v)
    with pytest.raises(ValueError):
        pyoptc.aba(model, q, np.zeros(nv - 1), v)
    with pytest.raises(ValueError):
        pyoptc.crba(model, np.full(nq, np.nan))
    with pytest.raises(ValueError, match="no_such_link"):
        pyoptc.frame_pose(model, q, "no_such_link")
    with pytest.raises(ValueError, match="no_such_link"):
        pyoptc.rnea(model, q, v, v, fext={"no_such_link": np.zeros(6)})
    with pytest.raises(ValueError):
        pyoptc.rnea(model, np.zeros((3, nq)), np.zeros((2, nv)), np.zeros((3, nv)))


def test_bad_urdf_raises_urdf_error():
    assert issubclass(pyoptc.URDFError, ValueError)
    with pytest.raises(pyoptc.URDFError):
        pyoptc.Model.from_urdf("<robot name='broken'><link name='a'></robot>")
    negative_mass = """<robot name="r"><link name="base"/>
      <link name="l1"><inertial><mass value="-1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"""
    with pytest.raises(pyoptc.URDFError):
        pyoptc.Model.from_urdf(negative_mass)
    planar = negative_mass.replace('value="-1"', 'value="1"').replace('type="revolute"', 'type="planar"')
    with pytest.raises(pyoptc.URDFError, match="j1"):
        pyoptc.Model.from_urdf(planar)


def test_non_physical_inertia_warned():
    """The Allegro hand URDF has link inertias violating the triangle inequality (link_3.0:
    principal moments 2.3e-6 + 3.49e-6 < 7.27e-6): it loads, with a warning naming the link."""
    path = str(ROBOTS_DIR / "allegro_hand_description/urdf/allegro_right_hand.urdf")
    with pytest.warns(UserWarning, match="link_.*triangle"):
        pyoptc.Model.from_urdf(path)


# Every joint kind, each axis both as a coordinate unit vector and as its negative: crba projects
# a force column on a unit-vector S by reading one entry (crba.cpp) and on any other S by a dot
# product. Negating a joint's axis and its coordinate is the same robot, so M must come out with
# that joint's row and column negated.
JOINT_KINDS = [  # (joint, axis): unit-vector S, a negative one, an unaligned one
    ("revolute", [1, 0, 0]), ("continuous", [0, 1, 0]), ("revolute", [0, 0, 1]),
    ("prismatic", [1, 0, 0]), ("prismatic", [0, 0, 1]), ("revolute", [0.6, 0.0, 0.8]),
    ("prismatic", [0.0, 0.8, 0.6]), ("revolute", [0, 1, 0]),
]


def joint_kinds_model(floating, flip=None):
    """A branching tree with a joint of every kind; the axes of joints in `flip` negated."""
    rng = np.random.default_rng(7)
    b = pyoptc.ModelBuilder("base", mass=2.0, com=[0.01, 0.02, 0.03], inertia=np.diag([0.1, 0.2, 0.3]))
    for k, (joint, axis) in enumerate(JOINT_KINDS):
        parent = "base" if k in (0, 4) else f"l{k - 1}"  # two branches
        axis = -np.array(axis, float) if flip and k in flip else np.array(axis, float)
        R = np.linalg.qr(rng.normal(size=(3, 3)))[0]  # principal axes; moments 0.05-0.08 (physical)
        b.add_link(f"l{k}", parent, joint, axis=axis, xyz=rng.uniform(-0.3, 0.3, 3), rpy=rng.uniform(-1, 1, 3),
                   mass=rng.uniform(0.5, 2), com=rng.uniform(-0.1, 0.1, 3), inertia=R @ np.diag(rng.uniform(0.05, 0.08, 3)) @ R.T)
    return b.build(floating_base=floating)


def joint_index(model, k, attr):
    """idx_q or idx_v of the joint of link l<k> (ModelBuilder names it <parent>_to_l<k>)."""
    name = next(n for n in model.joint_names if n.endswith(f"_to_l{k}"))
    return getattr(model, attr)[model.joint_names.index(name)]


@pytest.mark.parametrize("floating", [False, True])
def test_crba_unit_axis_path_equals_general_path(floating, rng):
    plain = joint_kinds_model(floating)
    for flip in ([0, 2, 3, 4, 7], [1, 5, 6]):  # unit axes (read as -F[e]), then the continuous and unaligned
        flipped = joint_kinds_model(floating, flip)
        sign = np.ones(plain.nv)
        sign[[joint_index(plain, k, "idx_v") for k in flip]] = -1
        for _ in range(3):
            q = rng.uniform(-1, 1, plain.nq)
            if floating:
                q[3:7] /= np.linalg.norm(q[3:7])
            qf = q.copy()
            qf[[joint_index(plain, k, "idx_q") for k in flip]] *= -1
            M = pyoptc.crba(plain, q)
            assert_close(pyoptc.crba(flipped, qf), sign[:, None] * M * sign[None, :], 1e-9, f"flip {flip}")
            # and against the columns of M from rnea (no crba code): M e_k = rnea(q, 0, e_k) - g(q)
            g = pyoptc.gravity(plain, q)
            cols = np.array([pyoptc.rnea(plain, q, np.zeros(plain.nv), e) - g for e in np.eye(plain.nv)]).T
            assert_close(M, cols, 1e-9, "crba vs rnea columns")
