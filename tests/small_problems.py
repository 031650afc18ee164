"""Small trajectory-optimization problems shared by the tests (fast to solve)."""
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


def hopper(leg_effort=200.0):
    """A floating body (1 kg) on a prismatic leg (0.2 kg) ending in a 'foot' frame: the smallest robot that can push."""
    b = pyoptc.ModelBuilder("body", mass=1.0, com=[0, 0, 0], inertia=np.diag([0.01, 0.01, 0.01]))
    b.add_link("leg", "body", joint="prismatic", axis=[0, 0, -1], mass=0.2, com=[0, 0, 0],
               inertia=np.diag([1e-3, 1e-3, 1e-3]), lower=-0.1, upper=0.2, effort=leg_effort, velocity=10.0)
    b.add_link("foot", "leg", joint="fixed", xyz=[0.0, 0.0, -0.3])
    return b.build(floating_base=True, gravity=[0.0, 0.0, -9.81])
