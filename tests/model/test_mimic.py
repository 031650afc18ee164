"""Mimic joints (URDF <mimic>, Model.with_mimic): one coordinate for the pair in every algorithm.

Oracles: Pinocchio's own mimic models (buildModelFromUrdf(..., mimic=True): rnea, crba) where it
builds them, and everywhere Pinocchio's model of the same URDF with every joint independent, mapped
by G (q_full = offset + G q, from the URDF's multipliers and offsets, read here from the XML): the
dynamics are G^T (full dynamics) G, the Jacobians J_full G, the poses those of q_full. Identities:
aba inverts rnea, the energy of a free motion is constant, the CasADi twin equals the C++ side.
"""

import pickle
import warnings
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest

import pyoptc
from oracles import assert_close, pair_of
from robots import DATA, ROBOTS_DIR

GRIPPER = str(DATA / "mimic_gripper.urdf")
REAL = {"panda": ("panda_description/urdf/panda.urdf", False), "baxter": ("baxter_description/urdf/baxter.urdf", False),
        "tiago_pro": ("tiago_pro_description/robots/tiago_pro.urdf", False),
        "pr2": ("pr2_description/urdf/pr2.urdf", False)}
RTOL = 1e-10


def load(path, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return pyoptc.Model.from_urdf(path, mimic=True, **kwargs)


def urdf_mimic(path):
    """{joint: (mimicked, multiplier, offset)} from the URDF text (defaults 1 and 0)."""
    out = {}
    for j in ET.parse(path).getroot().iter("joint"):
        mimic = j.find("mimic")
        if mimic is not None and j.get("type") != "fixed":
            out[j.get("name")] = (mimic.get("joint"), float(mimic.get("multiplier", 1)), float(mimic.get("offset", 0)))
    return out


class FullOracle:
    """Pinocchio's model of the URDF with every joint independent, and G, offset from the URDF's tags."""

    def __init__(self, model, path, floating=False):
        self.model = model
        pm = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer()) if floating else pin.buildModelFromUrdf(path)
        self.pm, self.pd = pm, pm.createData()
        mimic = urdf_mimic(path)
        names = list(model.joint_names)
        # resolve chains: q_j = k q_root + o
        def resolve(j):
            if j not in mimic:
                return j, 1.0, 0.0
            root, k, o = resolve(mimic[j][0])
            return root, mimic[j][1] * k, mimic[j][1] * o + mimic[j][2]
        self.G, self.offset = np.zeros((pm.nv, model.nv)), np.zeros(pm.nq)
        self.pin_q = {}
        for jid in range(1, pm.njoints):
            name = pm.names[jid]
            root, k, o = resolve(name)
            r = names.index(root)
            assert pm.nvs[jid] == 1, "1-dof joints only in these files"
            self.G[pm.idx_vs[jid], model.idx_v[r]] = k
            self.pin_q[pm.idx_qs[jid]] = (model.idx_q[r], k, o, pm.nqs[jid])

    def q(self, q):
        out = np.zeros(self.pm.nq)
        for jq, (iq, k, o, nq) in self.pin_q.items():
            angle = o + k * q[iq]
            out[jq: jq + nq] = (np.cos(angle), np.sin(angle)) if nq == 2 else angle  # (a continuous joint: cos, sin)
        return out


def random_state(model, rng):
    return pyoptc.random_configuration(model, rng), rng.normal(size=model.nv), rng.normal(size=model.nv)


@pytest.mark.parametrize("robot", list(REAL) + ["gripper"])
def test_dynamics_are_the_full_ones_mapped(robot, rng):
    path = GRIPPER if robot == "gripper" else str(ROBOTS_DIR / REAL[robot][0])
    model = load(path)
    o = FullOracle(model, path)
    assert model.nv == o.pm.nv - len(urdf_mimic(path))
    G = o.G
    for _ in range(3):
        q, v, a = random_state(model, rng)
        qf, vf, af = o.q(q), G @ v, G @ a
        assert_close(pyoptc.rnea(model, q, v, a), G.T @ pin.rnea(o.pm, o.pd, qf, vf, af), RTOL, "rnea")
        M = pin.crba(o.pm, o.pd, qf)
        M = np.triu(M) + np.triu(M, 1).T
        assert_close(pyoptc.crba(model, q), G.T @ M @ G, RTOL, "crba")
        assert_close(pyoptc.aba(model, q, v, pyoptc.rnea(model, q, v, a)), a, 1e-9, "aba inverts rnea")
        dq, dv, _ = pin.computeRNEADerivatives(o.pm, o.pd, qf, vf, af)
        mq, mv = pyoptc.rnea_derivatives(model, q, v, a)
        assert_close(mq, G.T @ dq @ G, RTOL, "dtau/dq")
        assert_close(mv, G.T @ dv @ G, RTOL, "dtau/dv")
        pin.forwardKinematics(o.pm, o.pd, qf, vf, af)
        pin.updateFramePlacements(o.pm, o.pd)
        pin.computeJointJacobians(o.pm, o.pd, qf)
        for link in [f.name for f in o.pm.frames if f.type == pin.BODY][-3:]:
            fid = o.pm.getFrameId(link, pin.BODY)
            assert_close(pyoptc.frame_pose(model, q, link), o.pd.oMf[fid].homogeneous, 1e-12, f"{link} pose")
            J = pin.getFrameJacobian(o.pm, o.pd, fid, pin.LOCAL_WORLD_ALIGNED)
            assert_close(pyoptc.frame_jacobian(model, q, link), J @ G, RTOL, f"{link} jacobian")
            assert_close(pyoptc.frame_velocity(model, q, v, link, "world"),
                         pin.getFrameVelocity(o.pm, o.pd, fid, pin.WORLD).vector, RTOL, f"{link} velocity")


@pytest.mark.parametrize("robot", list(REAL))
def test_equal_to_pinocchio_mimic_models(robot, rng):
    path = str(ROBOTS_DIR / REAL[robot][0])
    model = load(path)
    P = pair_of(model, pin.buildModelFromUrdf(path, mimic=True), robot, path)
    for _ in range(3):
        q, v, a = P.random_state(rng)
        qp = P.q_to_pin(q)
        assert_close(pyoptc.rnea(model, q, v, a), P.v_from_pin(pin.rnea(P.pin, P.data, qp, P.v_to_pin(v), P.v_to_pin(a))),
                     RTOL, "rnea")
        M = pin.crba(P.pin, P.data, qp)
        assert_close(pyoptc.crba(model, q), P.v_from_pin(np.triu(M) + np.triu(M, 1).T, axes=(0, 1)), RTOL, "crba")


def test_the_gripper_model():
    model = load(GRIPPER)
    assert model.joint_names == ["wrist", "finger_a_joint"]
    assert model.mimic_joints == [("finger_b_joint", "finger_a_joint", -1.0, 0.005),
                                  ("knuckle_joint", "wrist", 0.5, 0.1), ("tip_joint", "knuckle_joint", 2.0, 0.0)]
    # wrist in [-2, 2], knuckle 0.5 q + 0.1 in [-1, 1], tip q + 0.2 (the chain) in [-1.5, 1.5]
    np.testing.assert_allclose(model.lower_position_limit, [-1.7, 0.0])
    np.testing.assert_allclose(model.upper_position_limit, [1.3, 0.04])
    np.testing.assert_allclose(model.velocity_limit, [2.0, 0.2])  # the tip: |1| x q_dot <= 2
    np.testing.assert_array_equal(model.effort_limit, [10, 20])
    assert model.tree.nv == 5 and model.tree.joint_names == ["wrist", "finger_a_joint", "finger_b_joint",
                                                             "knuckle_joint", "tip_joint"]


def test_free_motion_and_the_simulator(rng):
    model = load(GRIPPER).copy_with(gravity=[0, 0, 0])
    q, v, _ = random_state(model, rng)
    run = pyoptc.simulate(model, q, v, dt=1e-3, steps=200)
    assert run.q.shape == (201, 2)
    assert abs(run.energy[-1] - run.energy[0]) < 1e-9 * abs(run.energy[0])
    T = pyoptc.kinetic_energy(model, q, v)
    assert_close(T, 0.5 * v @ pyoptc.crba(model, q) @ v, 1e-12, "kinetic energy")


def test_the_casadi_twin_agrees():
    report = pyoptc.crosscheck(load(GRIPPER), samples=2, seed=3)
    assert report.passed, str(report)


def test_state_copies_locking_and_frames(rng):
    model = load(GRIPPER)
    q, v, a = random_state(model, rng)
    for copy in (pickle.loads(pickle.dumps(model)), pyoptc.Model.from_state(model.to_state())):
        assert copy.mimic_joints == model.mimic_joints
        np.testing.assert_array_equal(pyoptc.rnea(copy, q, v, a), pyoptc.rnea(model, q, v, a))
    damped = model.copy_with(damping=[0.3, 0.0], joint_friction=True)
    np.testing.assert_allclose(damped.damping, [0.3, 0.0])
    assert_close(pyoptc.rnea(damped, q, v, a) - pyoptc.rnea(model, q, v, a), [0.3 * v[0], 0.0], 1e-12, "damping")
    locked = pyoptc.lock_joints(model, {"wrist": 0.4})  # the knuckle and the tip lock with it
    assert locked.joint_names == ["finger_a_joint"] and locked.mimic_joints == [
        ("finger_b_joint", "finger_a_joint", -1.0, 0.005)]
    q_full = np.array([0.4, q[1]])
    assert_close(pyoptc.frame_pose(locked, q[1:], "tool"), pyoptc.frame_pose(model, q_full, "tool"), 1e-12, "locked")
    framed = model.add_frame("grasp", "tool", xyz=[0.01, 0, 0])
    assert framed.mimic_joints == model.mimic_joints and framed.has_frame("grasp")
    heavier = pyoptc.scale_masses(model, 2.0)
    assert_close(pyoptc.crba(heavier, q), 2.0 * pyoptc.crba(model, q), 1e-12, "scaled masses")


def test_default_is_independent_with_a_warning():
    with pytest.warns(UserWarning, match="joint 'finger_b_joint' mimics 'finger_a_joint'.*mimic=True"):
        model = pyoptc.Model.from_urdf(GRIPPER)
    assert model.nv == 5 and not model.mimic_joints and model.tree is None


def test_with_mimic_on_a_built_model(rng):
    b = pyoptc.ModelBuilder()
    b.add_link("l1", "base", joint="revolute", axis=[0, 0, 1], mass=1.0, com=[0.1, 0, 0], inertia=np.eye(3) * 1e-3)
    b.add_link("l2", "l1", joint="revolute", axis=[0, 1, 0], xyz=[0.2, 0, 0], mass=0.5, com=[0.1, 0, 0],
               inertia=np.eye(3) * 1e-3)
    full = b.build()
    coupled = full.with_mimic({"l1_to_l2": ("base_to_l1", 2.0, 0.3)})
    q, v, a = np.array([0.7]), np.array([-0.4]), np.array([1.1])
    G = np.array([[1.0], [2.0]])
    qf = np.array([0.7, 2.0 * 0.7 + 0.3])
    assert_close(pyoptc.rnea(coupled, q, v, a), G.T @ pyoptc.rnea(full, qf, G @ v, G @ a), 1e-12, "rnea")
    assert_close(pyoptc.crba(coupled, q), G.T @ pyoptc.crba(full, qf) @ G, 1e-12, "crba")


@pytest.mark.parametrize("mimic, message", [
    ({"finger_b_joint": "nope"}, "the joint it mimics, 'nope', is not a joint"),
    ({"nope": "wrist"}, "mimic joint 'nope': not a joint"),
    ({"wrist": "finger_a_joint", "finger_a_joint": "wrist"}, "cycle"),
    ({"wrist": "wrist"}, "cycle|itself"),
    ({"finger_b_joint": ("finger_a_joint", 0.0, 0.0)}, "multiplier must be finite and non-zero"),
    ({"finger_b_joint": ("finger_a_joint", float("nan"), 0.0)}, "multiplier"),
])
def test_bad_mimic_joints(mimic, message):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        full = pyoptc.Model.from_urdf(GRIPPER)
    with pytest.raises(ValueError, match=message):
        full.with_mimic(mimic)


def test_a_mimic_cycle_in_a_urdf_is_refused():
    text = open(GRIPPER).read().replace('<limit lower="-2" upper="2" effort="10" velocity="3"/>',
                                        '<limit lower="-2" upper="2" effort="10" velocity="3"/><mimic joint="tip_joint"/>')
    with pytest.raises(ValueError, match="cycle"):
        pyoptc.Model.from_urdf(text, mimic=True)
    unknown = open(GRIPPER).read().replace('<mimic joint="finger_a_joint"', '<mimic joint="no_such_joint"')
    with pytest.raises(ValueError, match="no_such_joint"):
        pyoptc.Model.from_urdf(unknown, mimic=True)
