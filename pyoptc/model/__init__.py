"""pyoptc.model: building and changing robot models, beside the C++ loader (``Model.from_urdf``,
``ModelBuilder``): Craig's Denavit-Hartenberg tables (dh), random configurations within the limits
(configurations), joints locked at given positions (locking) and the robots shipped with pyoptc
(shipped: URDF files and the human arm built by code). These modules build and copy models from
their parameters; they must not run a dynamics algorithm, and must not import the simulator, the
OCP or anything else above ``pyoptc._core``.
"""
from .configurations import random_configuration
from .dh import DHJoint, dh_transform, model_from_dh
from .locking import full_configuration

__all__ = ["DHJoint", "dh_transform", "full_configuration", "model_from_dh", "random_configuration"]
