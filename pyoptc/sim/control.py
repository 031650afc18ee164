"""Joint-space controllers evaluated in C++ inside pyoptc.simulate (Lynch & Park, *Modern Robotics*,
ch. 11). Each class names a law and hands its gains and references to the C++ JointController; the
laws are the C++ core's, and this module must not compute a torque itself.

Passive joints (``model.actuated`` False) get no torque from any of them, nor does a floating base (its 6
coordinates have no motor: PD, PDGravity and PDFeedforward act on its joints, the position error taken as
q_ref (-) q, pyoptc.difference). Each holds a reference
sampled on the simulation's knots: q_ref (nq,) for a set point or
(steps + 1, nq) for a trajectory; v_ref and a_ref likewise (default zero). The controller
runs once per step (period dt) and holds its torque over the step. Gains kp, kd are scalars
or (nv,) arrays.
"""
from __future__ import annotations

from typing import Optional

import numpy as np
from numpy.typing import ArrayLike

from .._core import JointController, Model

__all__ = ["PD", "PDGravity", "ComputedTorque", "PDFeedforward"]


class PD(JointController):
    """tau = Kp (q_ref - q) + Kd (v_ref - v)  [N m]; kp [N m/rad], kd [N m s/rad]."""

    def __init__(self, model: Model, q_ref: ArrayLike, v_ref: Optional[ArrayLike] = None,
                 kp: ArrayLike = 100.0, kd: ArrayLike = 20.0):
        super().__init__("pd", model, q_ref, v_ref=v_ref, kp=kp, kd=kd)


class PDGravity(JointController):
    """Gravity compensation plus PD: tau = Kp e + Kd de + g(q), with g from `model`. On a floating base, the joint
    rows of g(q): what holds the joints if the base were held (the fixed robot's gravity under R^T g, R the base
    orientation); standing on contacts, the share of the weight the feet carry is not compensated."""

    def __init__(self, model: Model, q_ref: ArrayLike, v_ref: Optional[ArrayLike] = None,
                 kp: ArrayLike = 100.0, kd: ArrayLike = 20.0):
        super().__init__("pd_gravity", model, q_ref, v_ref=v_ref, kp=kp, kd=kd)


class ComputedTorque(JointController):
    """Computed torque (Lynch & Park, *Modern Robotics*, sec. 11.4): a* = a_ref + Kp (q_ref - q) + Kd (v_ref - v),
    tau = M(q) a* + h(q, v) from `model` — pass a different model than the simulated one to
    study model mismatch. kp [1/s^2], kd [1/s]; critically damped: kd = 2 sqrt(kp).
    Needs a motor on every joint: an underactuated model (model.actuated not all True), a floating
    base included, raises ValueError — use PDFeedforward with the planned torques instead (a contact-consistent
    computed torque would need the active contacts, which a joint controller does not know).
    """

    def __init__(self, model: Model, q_ref: ArrayLike, v_ref: Optional[ArrayLike] = None,
                 a_ref: Optional[ArrayLike] = None, kp: ArrayLike = 100.0, kd: Optional[ArrayLike] = None):
        if kd is None:
            kd = 2.0 * np.sqrt(np.asarray(kp, dtype=float))
        super().__init__("computed_torque", model, q_ref, v_ref=v_ref, a_ref=a_ref, kp=kp, kd=kd)


class PDFeedforward(JointController):
    """A planned torque plus PD around the planned motion: tau = tau_ref + Kp (q_ref - q) + Kd (v_ref - v)
    on the actuated joints (0 on passive ones): what executes a plan of an underactuated robot, whose
    passive joints computed torque cannot drive. kp [N m/rad], kd [N m s/rad]."""

    def __init__(self, model: Model, q_ref: ArrayLike, tau_ref: ArrayLike, v_ref: Optional[ArrayLike] = None,
                 kp: ArrayLike = 100.0, kd: ArrayLike = 20.0):
        super().__init__("pd_feedforward", model, q_ref, v_ref=v_ref, tau_ref=tau_ref, kp=kp, kd=kd)
