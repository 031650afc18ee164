"""Held frames shared by the tests of the constrained dynamics and of their derivatives: the contact sets of
Solo12 and Talos, Pinocchio's rigid constraints for a set, and a free box held at its four corners (a redundant
set). No test logic here."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from oracles import make_pair

SOLO_FEET = ["FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT"]
TALOS_SOLES = ["left_sole_link", "right_sole_link"]


def pin_contacts(pair, frames, kind, data=None):
    """Pinocchio's RigidConstraintModels (CONTACT_3D | 6D, LOCAL_WORLD_ALIGNED) of the frames, initialized with
    data (default pair.data)."""
    models, datas = pin.StdVec_RigidConstraintModel(), pin.StdVec_RigidConstraintData()
    kind_pin = pin.ContactType.CONTACT_3D if kind == "point" else pin.ContactType.CONTACT_6D
    for name in frames:
        frame = pair.pin.frames[pair.frame_id(name)]
        cm = pin.RigidConstraintModel(kind_pin, pair.pin, frame.parentJoint, frame.placement, pin.LOCAL_WORLD_ALIGNED)
        models.append(cm)
        datas.append(cm.createData())
    pin.initConstraintDynamics(pair.pin, pair.data if data is None else data, models, datas)
    return models, datas


def box_pair(tmp_path):
    """A free box with a frame at each of its four bottom corners (point contacts on one rigid body)."""
    corners = "".join(f'<link name="c{i}"/><joint name="j{i}" type="fixed"><parent link="box"/><child link="c{i}"/>'
                      f'<origin xyz="{x} {y} -0.05"/></joint>'
                      for i, (x, y) in enumerate([(0.1, 0.1), (-0.1, 0.1), (-0.1, -0.1), (0.1, -0.1)]))
    path = tmp_path / "box.urdf"
    path.write_text('<robot name="box"><link name="box"><inertial><origin xyz="0.01 0 0"/><mass value="2.0"/>'
                    '<inertia ixx="0.02" iyy="0.03" izz="0.04" ixy="0.001" ixz="0" iyz="0"/></inertial></link>'
                    f"{corners}</robot>")
    return make_pair(str(path), True, "box")


def pin_rnea_with_forces(pair, q, v, a, forces: dict):
    """Pinocchio's RNEA (pyoptc's coordinates in and out) with world-frame forces {frame: f (3,) [N] or wrench
    (6,) [N, N m] about the frame's origin} acting at the frames: the torques M a + h - sum J^T f."""
    pm, data = pair.pin, pair.data
    qp = pair.q_to_pin(q)
    pin.forwardKinematics(pm, data, qp)
    pin.updateFramePlacements(pm, data)
    fext = [pin.Force.Zero() for _ in range(pm.njoints)]
    for name, f in forces.items():
        frame = pm.frames[pm.getFrameId(name)]
        p = data.oMf[pm.getFrameId(name)].translation
        torque = np.cross(p, f[:3]) + (f[3:6] if len(f) == 6 else 0.0)
        world = pin.Force(f[:3], torque)  # the force at p, as a spatial force about the world origin
        fext[frame.parentJoint] += data.oMi[frame.parentJoint].actInv(world)
    return pair.v_from_pin(pin.rnea(pm, data, qp, pair.v_to_pin(v), pair.v_to_pin(a), fext))
