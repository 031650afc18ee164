"""Joint friction (twin of cpp/include/pyoptc/friction.hpp): viscous b v plus Coulomb c sign(v),
or the smooth Coulomb c tanh(v / eps) when model.coulomb_smoothing = eps > 0. It builds
expressions only and must not call the C++ core."""

from __future__ import annotations

import math

import casadi as cs

from . import algebra as al


def friction_torque(model, k, vk):
    """Friction torque [N m or N] of velocity coordinate k at joint velocity vk; 0 when disabled."""
    if not model.joint_friction:
        return 0.0
    eps = model.coulomb_smoothing
    if al.is_number(vk):
        coulomb = math.tanh(vk / eps) if eps > 0 else float((vk > 0) - (vk < 0))
    else:
        coulomb = cs.tanh(vk / eps) if eps > 0 else cs.sign(vk)
    return al.add(al.mul(model.damping[k], vk), al.mul(model.friction[k], coulomb))
