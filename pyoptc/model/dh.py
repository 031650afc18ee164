"""Models from a table of Craig's modified Denavit-Hartenberg parameters (Craig, *Introduction to
Robotics*, 3rd ed., sec. 3.4), built with the C++ ``ModelBuilder``; a table in, a Model out, and it
must not evaluate dynamics."""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from .._core import Model, ModelBuilder


@dataclass(frozen=True)
class DHJoint:
    """One row of a modified-DH table (Craig): frame i relative to frame i-1 is
    RotX(alpha) · TransX(a) · RotZ(theta) · TransZ(d).

    alpha = alpha_{i-1} [rad], a = a_{i-1} [m], d = d_i [m], theta = theta_i [rad].
    joint: "revolute" (q adds to theta) or "prismatic" (q adds to d); the joint axis is z_i.
    mass [kg], com (3,) [m] and inertia (3, 3) [kg m^2, about the com] are in frame i.
    """

    alpha: float
    a: float
    d: float
    theta: float
    joint: str = "revolute"
    mass: float = 0.0
    com: Sequence[float] = (0.0, 0.0, 0.0)
    inertia: Sequence[Sequence[float]] = field(default_factory=lambda: np.zeros((3, 3)))
    name: str | None = None
    lower: float = -math.inf
    upper: float = math.inf
    velocity: float = math.inf
    effort: float = math.inf
    damping: float = 0.0
    friction: float = 0.0


def dh_transform(alpha: float, a: float, d: float, theta: float) -> np.ndarray:
    """(4, 4) RotX(alpha) TransX(a) RotZ(theta) TransZ(d), Craig's eq. (3.6)."""
    ca, sa, ct, st = math.cos(alpha), math.sin(alpha), math.cos(theta), math.sin(theta)
    return np.array(
        [
            [ct, -st, 0.0, a],
            [st * ca, ct * ca, -sa, -sa * d],
            [st * sa, ct * sa, ca, ca * d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def model_from_dh(
    joints: Sequence[DHJoint | Sequence[float]],
    base: str = "base",
    tool: np.ndarray | None = None,
    floating_base: bool = False,
    gravity: Sequence[float] | None = None,
) -> Model:
    """Build a serial-chain Model from Craig's modified DH parameters.

    joints: DHJoint rows, or plain (alpha, a, d, theta) tuples (revolute, massless).
    Links are named "link1".."linkn" and joints "joint1".."jointn" unless a row names them
    (a row's name names its link; the joint is "joint_<name>").
    tool: optional (4, 4) pose of a frame "tool" in the last link frame.
    Joint i rotates (revolute) or slides (prismatic) along z_i; q = 0 is the table's theta / d.
    """
    builder = ModelBuilder(base)
    parent = base
    for i, row in enumerate(joints, start=1):
        j = row if isinstance(row, DHJoint) else DHJoint(*row)
        if j.joint not in ("revolute", "prismatic"):
            raise ValueError(f"DH row {i}: joint must be 'revolute' or 'prismatic', got {j.joint!r}")
        link = j.name or f"link{i}"
        builder.add_link(
            link, parent, joint=j.joint, axis=[0.0, 0.0, 1.0],
            origin=dh_transform(j.alpha, j.a, j.d, j.theta),
            mass=j.mass, com=j.com, inertia=j.inertia,
            joint_name=f"joint_{j.name}" if j.name else f"joint{i}",
            lower=j.lower, upper=j.upper, velocity=j.velocity, effort=j.effort,
            damping=j.damping, friction=j.friction,
        )
        parent = link
    if tool is not None:
        builder.add_link("tool", parent, joint="fixed", origin=tool)
    return builder.build(floating_base=floating_base, gravity=gravity)
