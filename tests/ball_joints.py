"""A small robot with ball joints built by code twice, as a pyoptc model and as a Pinocchio model with
JointModelSpherical (the oracle of tests/dynamics/test_spherical.py and of the configuration derivatives): a
torso (free flyer or welded), a leg of ball - revolute - ball joints, an arm of ball - prismatic joints. No test
logic here."""

import numpy as np
import pinocchio as pin

import pyoptc


def rpy_pose(xyz, rpy):
    T = np.eye(4)
    T[:3, :3] = pin.rpy.rpyToMatrix(*rpy)
    T[:3, 3] = xyz
    return T


# name, parent, joint, axis, origin (xyz, rpy), mass, com, inertia diagonal (rotated by rpy 0.3 0.2 0.1)
LINKS = [
    ("torso", None, None, None, None, 5.0, [0.0, 0.0, 0.1], [0.2, 0.15, 0.1]),
    ("thigh", "torso", "spherical", None, ([0.1, -0.05, -0.1], [0.2, -0.3, 0.1]), 1.5, [0.01, 0.0, -0.15],
     [0.03, 0.031, 0.005]),
    ("shin", "thigh", "revolute", [0.0, 1.0, 0.0], ([0.0, 0.0, -0.3], [0.0, 0.0, 0.0]), 1.0, [0.0, 0.01, -0.12],
     [0.02, 0.021, 0.003]),
    ("foot", "shin", "spherical", None, ([0.0, 0.0, -0.28], [0.1, 0.0, -0.2]), 0.4, [0.03, 0.0, -0.02],
     [0.001, 0.002, 0.0025]),
    ("arm", "torso", "spherical", None, ([0.0, 0.2, 0.3], [0.0, 0.0, 0.0]), 0.8, [0.0, 0.1, 0.0],
     [0.004, 0.001, 0.004]),
    ("hand", "arm", "prismatic", [0.0, 0.6, 0.8], ([0.0, 0.25, 0.0], [0.0, 0.5, 0.0]), 0.3, [0.0, 0.02, 0.0],
     [0.0002, 0.0003, 0.0004]),
]


def inertia(diagonal):
    R = pin.rpy.rpyToMatrix(0.3, 0.2, 0.1)
    return R @ np.diag(diagonal) @ R.T


def models(floating):
    """(pyoptc model, Pinocchio model) of LINKS, the first on a free flyer or welded to the world."""
    _, _, _, _, _, m0, c0, I0 = LINKS[0]
    b = pyoptc.ModelBuilder("torso", mass=m0, com=c0, inertia=inertia(I0))
    pm = pin.Model()
    joint_of = {}
    if floating:
        joint_of["torso"] = pm.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "root_joint")
        pm.appendBodyToJoint(joint_of["torso"], pin.Inertia(m0, np.array(c0), inertia(I0)), pin.SE3.Identity())
    else:
        joint_of["torso"] = 0
        pm.appendBodyToJoint(0, pin.Inertia(m0, np.array(c0), inertia(I0)), pin.SE3.Identity())
    pm.addBodyFrame("torso", joint_of["torso"], pin.SE3.Identity(), 0)
    for name, parent, joint, axis, (xyz, rpy), mass, com, diag in LINKS[1:]:
        T = rpy_pose(xyz, rpy)
        b.add_link(name, parent, joint=joint, axis=axis if axis else [0, 0, 1], origin=T, mass=mass, com=com,
                   inertia=inertia(diag), joint_name=f"{name}_joint")
        jm = {"spherical": pin.JointModelSpherical, "revolute": pin.JointModelRY,
              "prismatic": lambda: pin.JointModelPrismaticUnaligned(np.array(axis) / np.linalg.norm(axis))}[joint]()
        jid = pm.addJoint(joint_of[parent], jm, pin.SE3(T[:3, :3], T[:3, 3]), f"{name}_joint")
        pm.appendBodyToJoint(jid, pin.Inertia(mass, np.array(com), inertia(diag)), pin.SE3.Identity())
        pm.addJointFrame(jid, pm.getFrameId(parent))
        pm.addBodyFrame(name, jid, pin.SE3.Identity(), pm.getFrameId(f"{name}_joint"))
        joint_of[name] = jid
    return b.build(floating_base=floating), pm
