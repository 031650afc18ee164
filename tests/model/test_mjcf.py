"""Model.from_mjcf against MuJoCo itself: rnea = mj_inverse and crba = mj_fullM (contacts, constraints,
limits, springs, dampers, gravity compensation and fluid forces off in the MuJoCo model), body and site
frames = MuJoCo's xpos / xmat and site_xpos / site_xmat, on the test MJCFs of tests/data/mjcf (each
feature) and on the MJCF models that gymnasium and mujoco ship. Limits, efforts and friction are
compared with MuJoCo's compiled arrays or with numbers worked out from the XML text; what is left out
must be named in a warning.
"""

import glob
import os
import warnings

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

import pyoptc  # noqa: E402
from pyoptc import mjcf  # noqa: E402
from oracles import assert_close  # noqa: E402
from robots import DATA  # noqa: E402

MJCF = DATA / "mjcf"
RTOL = 1e-9


def shipped_models():
    """The MJCF robots gymnasium ships (when installed)."""
    try:
        import gymnasium
    except ImportError:
        return []
    folder = os.path.join(os.path.dirname(gymnasium.__file__), "envs", "mujoco", "assets")
    return sorted(glob.glob(os.path.join(folder, "*.xml")))


MODELS = [str(MJCF / "arm_features.xml"), str(MJCF / "floating_features.xml"), str(MJCF / "ball_features.xml")] + \
    shipped_models()


def oracle(path):
    """MuJoCo's model of the file with everything pyoptc's rnea leaves out switched off."""
    m = mujoco.MjModel.from_xml_path(path)
    for flag in ("CONTACT", "CONSTRAINT", "LIMIT", "EQUALITY", "FRICTIONLOSS", "SPRING", "DAMPER"):
        m.opt.disableflags |= int(getattr(mujoco.mjtDisableBit, f"mjDSBL_{flag}"))
    m.opt.density = m.opt.viscosity = 0.0
    m.opt.wind[:] = 0.0
    m.body_gravcomp[:] = 0.0
    return m, mujoco.MjData(m)


def load(path, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # (what is left out is tested below)
        return pyoptc.Model.from_mjcf(path, **kwargs)


def random_state(model, rng):
    q = pyoptc.random_configuration(model, rng)
    return q, rng.normal(size=model.nv), rng.normal(size=model.nv)


def mujoco_velocity_map(model, q):
    """T with qvel = T v (the free joint's linear velocity rotated to the world frame), from the quaternion."""
    T = np.eye(model.nv)
    if model.floating_base:
        x, y, z, w = q[3:7] / np.linalg.norm(q[3:7])
        T[:3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    return T


@pytest.mark.parametrize("path", MODELS, ids=os.path.basename)
def test_dynamics_and_frames_equal_mujoco(path, rng):
    model = load(path)
    m, d = oracle(path)
    assert (model.nq, model.nv) == (m.nq, m.nv)
    for _ in range(4):
        q, v, a = random_state(model, rng)
        d.qpos[:] = mjcf.to_mujoco_qpos(model, q)
        d.qvel[:] = mjcf.to_mujoco_qvel(model, q, v)
        d.qacc[:] = mjcf.to_mujoco_qacc(model, q, v, a)
        mujoco.mj_inverse(m, d)
        name = os.path.basename(path)
        assert_close(mjcf.to_mujoco_qfrc(model, q, pyoptc.rnea(model, q, v, a)), d.qfrc_inverse, RTOL, f"{name} rnea")
        M = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, M)
        Tinv = np.linalg.inv(mujoco_velocity_map(model, q))
        assert_close(Tinv.T @ pyoptc.crba(model, q) @ Tinv, M, RTOL, f"{name} crba")  # v = T^-1 qvel
        for b in range(1, m.nbody):
            if model.has_frame(m.body(b).name):
                T = pyoptc.frame_pose(model, q, m.body(b).name)
                assert_close(T[:3, 3], d.xpos[b], 1e-12, f"{name} body {m.body(b).name} position")
                assert_close(T[:3, :3], d.xmat[b].reshape(3, 3), 1e-12, f"{name} body {m.body(b).name} rotation")
        for s in range(m.nsite):
            if m.site(s).name and model.has_frame(m.site(s).name):
                T = pyoptc.frame_pose(model, q, m.site(s).name)
                assert_close(T[:3, 3], d.site_xpos[s], 1e-12, f"{name} site {m.site(s).name}")
                assert_close(T[:3, :3], d.site_xmat[s].reshape(3, 3), 1e-12, f"{name} site {m.site(s).name}")


def test_damping_equals_mujoco_dampers(rng):
    """With joint_friction on (and no Coulomb friction), rnea adds the damping b v that MuJoCo's passive
    dampers subtract: rnea = mj_inverse with dampers on."""
    path = str(MJCF / "arm_features.xml")
    model = load(path, joint_friction=True).copy_with(friction=0.0)
    m, d = oracle(path)
    m.opt.disableflags &= ~int(mujoco.mjtDisableBit.mjDSBL_DAMPER)
    q, v, a = random_state(model, rng)
    d.qpos[:], d.qvel[:], d.qacc[:] = q, v, a
    mujoco.mj_inverse(m, d)
    assert_close(pyoptc.rnea(model, q, v, a), d.qfrc_inverse, RTOL, "damped rnea")


def test_parameters_read_from_the_file():
    model = load(str(MJCF / "arm_features.xml"))
    m = mujoco.MjModel.from_xml_path(str(MJCF / "arm_features.xml"))
    assert model.joint_names == ["pan", "lift", "w_slide", "w_roll", "w_pitch", "tip"]
    np.testing.assert_allclose(model.gravity, [0.3, -0.2, -9.7])
    deg = np.pi / 180
    np.testing.assert_allclose(model.lower_position_limit, [-170 * deg, -90 * deg, -0.05, -np.inf, -np.inf, -np.inf])
    np.testing.assert_allclose(model.upper_position_limit, [170 * deg, 120 * deg, 0.1, np.inf, np.inf, np.inf])
    # |gear| x the motor's ctrlrange; a position servo's forcerange; a motor without ctrlrange unlimited;
    # 10 x 1 capped by actuatorfrcrange 4; the joint with no actuator passive
    np.testing.assert_array_equal(model.effort_limit, [50, 60, 20, np.inf, 4, np.inf])
    np.testing.assert_array_equal(model.actuated, [True, True, True, True, True, False])
    np.testing.assert_allclose(model.armature, [0.02, 0.02, 0.1, 0.02, 0.02, 0.02])
    np.testing.assert_allclose(model.damping, [0.3, 0.3, 0.3, 0.3, 0.0, 0.3])
    np.testing.assert_allclose(model.friction, m.dof_frictionloss)
    assert model.limits_source == "MJCF" and not model.joint_friction
    assert {"world", "base", "shoulder", "upper", "wrist", "passive_tip", "tool"} <= set(model.frame_names)
    assert model.frame_body("base") == -1  # welded to the world
    assert model.total_mass == pytest.approx(float(np.sum(m.body_mass)), rel=1e-12)


def test_a_free_object_beside_the_robot_needs_root():
    robot = (MJCF / "floating_features.xml").read_text()
    scene = robot.replace('<body name="pedestal"', '<body name="ball" pos="1 1 1"><freejoint/><geom type="sphere" '
                          'size="0.1"/></body>\n    <body name="pedestal"')
    with pytest.raises(ValueError, match=r"2 free bodies \('ball', 'torso'\).*root="):
        pyoptc.Model.from_mjcf(scene)
    with pytest.warns(UserWarning, match="left out with root='torso': the moving bodies of ball"):
        model = pyoptc.Model.from_mjcf(scene, root="torso")
    assert model.floating_base and model.nv == load(str(MJCF / "floating_features.xml")).nv
    with pytest.raises(ValueError, match="root 'nope' is not a top-level body"):
        pyoptc.Model.from_mjcf(scene, root="nope")


def test_what_is_left_out_is_named():
    with pytest.warns(UserWarning) as record:
        model = pyoptc.Model.from_mjcf(str(MJCF / "left_out.xml"))
    text = "\n".join(str(w.message) for w in record)
    for fragment in ("tendon(s) left out ('cable')", "equality constraint(s) left out ('couple')",
                     "flex (deformable or composite) object(s) left out", "'cloth'", "springs (stiffness) left out on j1",
                     "gravity compensation (gravcomp) left out on a", "fluid forces", "'pull' (a tendon transmission)"):
        assert fragment in text, fragment
    assert model.joint_names == ["j1", "j2"]  # the flex's vertex bodies are not joints of the robot
    assert set(model.warnings) == {str(w.message) for w in record}


def test_coordinate_maps_round_trip(rng):
    model = load(str(MJCF / "floating_features.xml"))
    q, v, a = random_state(model, rng)
    qpos = mjcf.to_mujoco_qpos(model, q)
    np.testing.assert_array_equal(qpos[3:7], [q[6], q[3], q[4], q[5]])
    np.testing.assert_array_equal(mjcf.from_mujoco_qpos(model, qpos), q)
    assert_close(mjcf.from_mujoco_qvel(model, q, mjcf.to_mujoco_qvel(model, q, v)), v, 1e-14, "qvel")
    assert_close(mjcf.from_mujoco_qfrc(model, q, mjcf.to_mujoco_qfrc(model, q, v)), v, 1e-14, "qfrc")
    Q = np.stack([q, q])
    assert mjcf.to_mujoco_qpos(model, Q).shape == (2, model.nq)
    assert mjcf.to_mujoco_qvel(model, Q, np.stack([v, a])).shape == (2, model.nv)
    with pytest.raises(ValueError, match="shape"):
        mjcf.to_mujoco_qpos(model, q[:-1])


@pytest.mark.parametrize("source, message", [
    ("/nonexistent/robot.xml", "not found"),
    ("/dev/zero", "not a regular file"),
    ("<mujoco><worldbody><body><joint type='hinge'/></body></mujoco>", "refused by MuJoCo's compiler"),
    (3.5, "must be a file path or the MJCF XML text"),
])
def test_bad_input(source, message):
    with pytest.raises(ValueError, match=message):
        pyoptc.Model.from_mjcf(source)
