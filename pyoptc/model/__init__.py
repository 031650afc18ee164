"""pyoptc.model: building and changing robot models, beside the C++ loader (``Model.from_urdf``,
``ModelBuilder``): Craig's Denavit-Hartenberg tables (dh), random configurations within the limits
(configurations), joints locked at given positions and the way back to full configurations
(locking), MuJoCo's MJCF files read through MuJoCo's compiler and the maps to its coordinates (mjcf),
a model built again from another's parameters with scaled masses (rebuild), edits of
URDF text such as a payload (urdf_text). The robots shipped with pyoptc are their own package,
:mod:`pyoptc.models`. These modules build and copy models from their parameters; they
must not run a dynamics algorithm, and must not import the simulator, the OCP or anything else
above ``pyoptc._core``.
"""
from .configurations import random_configuration
from .dh import DHJoint, dh_transform, model_from_dh
from .mjcf import model_from_mjcf
from .locking import check_locked_joints, free_joint_mask, full_configuration, lock_joints
from .rebuild import scale_masses
from .urdf_text import urdf_text, with_link_mass_scaled, with_payload

__all__ = ["DHJoint", "check_locked_joints", "dh_transform", "free_joint_mask", "full_configuration", "lock_joints",
           "model_from_dh", "model_from_mjcf", "random_configuration", "scale_masses", "urdf_text", "with_link_mass_scaled",
           "with_payload"]
