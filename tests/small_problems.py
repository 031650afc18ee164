"""Small trajectory-optimization problems for the batch and serialization tests (fast to solve)."""
from __future__ import annotations

import numpy as np

import pyoptc
from pyoptc.ocp import Problem


def arm(mass: float = 1.0, joints: int = 2, friction: bool = False) -> pyoptc.Model:
    """A planar arm of `joints` revolute joints about y (links 0.3 m, point masses at their ends), gravity -z."""
    b = pyoptc.ModelBuilder("base")
    parent = "base"
    for j in range(joints):
        b.add_link(f"link{j}", parent, joint="revolute", axis=[0, 1, 0], xyz=[0, 0, 0.3 if j else 0.0],
                   mass=mass, com=[0, 0, 0.3], inertia=np.diag([1e-3, 1e-3, 1e-3]), lower=-3, upper=3,
                   velocity=20, effort=50, damping=0.05, friction=0.1)
        parent = f"link{j}"
    b.add_link("tip", parent, xyz=[0, 0, 0.3])
    model = b.build()
    if friction:
        model = model.copy_with(joint_friction=True, coulomb_smoothing=0.05, armature=0.01)
    return model


def reach(goal: float = 1.0, mass: float = 1.0, N: int = 10, T: float = 1.0) -> Problem:
    """Two-joint arm from rest at 0 to rest at (goal, -goal / 2) [rad] with minimum effort."""
    prob = Problem(arm(mass), N=N, T=T)
    return prob.start([0.0, 0.0]).goal([goal, -0.5 * goal]).minimize_effort()
