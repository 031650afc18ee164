"""pyoptc: robot dynamics in C++ (RNEA, ABA, CRBA, kinematics on URDF trees), their CasADi
mirror, and trajectory optimization by direct collocation with IPOPT.

Conventions (sizes, units, floating base, spatial vector order) are in the README.
"""
from ._core import (  # noqa: F401
    Model,
    ModelBuilder,
    URDFError,
    aba,
    center_of_mass,
    crba,
    frame_jacobian,
    frame_pose,
    gravity,
    kinetic_energy,
    nonlinear_effects,
    potential_energy,
    rnea,
)
from .dh import DHJoint, model_from_dh  # noqa: F401

Model.from_dh = staticmethod(model_from_dh)

__version__ = "0.1.0"
