"""pyoptc: robot dynamics in C++ (RNEA, ABA, CRBA, kinematics on URDF trees), their CasADi
mirror, and trajectory optimization by direct collocation with IPOPT.

Conventions (sizes, units, floating base, spatial vector order) are in the README.
"""
from .cpu import check as _check_cpu

_check_cpu()  # (before _core is loaded: a build for another CPU raises ImportError, not SIGILL)
from ._core import (  # noqa: E402, F401
    ContactGeometry,
    GroundContact,
    Model,
    ModelBuilder,
    OperationalSpace,
    URDFError,
    aba,
    aba_derivatives,
    center_of_mass,
    centrifugal_coefficients,
    coriolis_coefficients,
    constrained_dynamics,
    coriolis_matrix,
    crba,
    difference,
    frame_jacobian,
    frame_pose,
    gravity,
    impulse_dynamics,
    integrate,
    joint_friction_torque,
    kinetic_energy,
    nonlinear_effects,
    operational_space,
    potential_energy,
    rnea,
    rnea_derivatives,
)
from .dh import DHJoint, model_from_dh  # noqa: F401
from .sampling import random_configuration  # noqa: F401
from .simulation import SimulationResult, simulate, simulate_batch  # noqa: F401
from . import control  # noqa: F401
from .analysis import TorqueDecomposition, torque_decomposition  # noqa: F401
from .crosscheck import crosscheck  # noqa: F401  (imports casadi only when it runs)

Model.from_dh = staticmethod(model_from_dh)

__version__ = "0.1.0"


def __getattr__(name):  # pyoptc.symbolic (the CasADi mirror) imports casadi: load it on first use
    if name == "symbolic":
        import importlib

        return importlib.import_module(".symbolic", __name__)
    raise AttributeError(f"module 'pyoptc' has no attribute {name!r}")
