"""pyoptc: robot dynamics in C++ (RNEA, ABA, CRBA, kinematics on URDF trees), their CasADi
mirror, and trajectory optimization by direct collocation with IPOPT.

Conventions (sizes, units, floating base, spatial vector order) are in docs/conventions.md. The
package is laid out by concept (model, sim, analysis, symbolic, ocp, studies, viz, cli); this file only
re-exports their public names from the modules that define them (and loads casadi's parts
lazily) and must hold no logic of its own; no module of the package imports it (each imports
from the defining module, e.g. ``from .._core import Model``).
"""
from ._cpu import load_core as _load_core

# The build of the core this CPU runs (pyoptc/_isa/<build>/), as pyoptc._core: a build for another CPU
# raises ImportError, not SIGILL
_core = _load_core(__path__)
from ._core import (  # noqa: E402, F401
    ContactGeometry,
    GroundContact,
    Model,
    ModelBuilder,
    OcpQpBarrierSystem,
    OperationalSpace,
    URDFError,
    aba,
    aba_derivatives,
    center_of_mass,
    centrifugal_coefficients,
    centroidal_momentum,
    centroidal_momentum_matrix,
    centroidal_momentum_rate,
    com_jacobian,
    constrained_dynamics,
    constrained_dynamics_derivatives,
    coriolis_coefficients,
    coriolis_matrix,
    crba,
    difference,
    difference_derivatives,
    frame_acceleration,
    frame_jacobian,
    frame_pose,
    frame_velocity,
    gravity,
    impulse_dynamics,
    impulse_dynamics_derivatives,
    integrate,
    integrate_derivatives,
    joint_friction_torque,
    kinetic_energy,
    nonlinear_effects,
    ocp_qp_barrier_step,
    operational_space,
    potential_energy,
    rnea,
    rnea_derivatives,
    shooting_rollout,
    shooting_step,
    shooting_step_derivatives,
    solve_ocp_qp,
)
from ._version import __version__  # noqa: E402, F401
from .model.dh import DHJoint, model_from_dh  # noqa: E402, F401
from .model import mjcf  # noqa: E402, F401  (pyoptc.mjcf: Model.from_mjcf and the qpos / qvel maps)
from .model.configurations import random_configuration  # noqa: E402, F401
from .model.locking import lock_joints  # noqa: E402, F401
from .model.rebuild import scale_masses  # noqa: E402, F401
from .model import summary as _summary  # noqa: E402
from .model import geometry_source as _geometry_source  # noqa: E402
from .sim.simulation import SimulationResult, simulate, simulate_batch  # noqa: E402, F401
from .sim import control  # noqa: E402, F401  (pyoptc.control: the controllers' public name)
from .analysis.torques import TorqueDecomposition, torque_decomposition  # noqa: E402, F401
from .analysis.consistency import crosscheck  # noqa: E402, F401  (imports casadi only when it runs)
from . import _moved  # noqa: E402

Model.from_dh = staticmethod(model_from_dh)
Model.from_mjcf = staticmethod(mjcf.model_from_mjcf)
Model._repr_html_ = _summary.html  # (Jupyter: the tree, limits and warnings)
_geometry_source.install()  # (Model.from_urdf(..., package_dirs=), model.collision_geometry / visual_geometry)

import sys as _sys  # noqa: E402

_sys.modules.setdefault(__name__ + ".control", control)  # (import pyoptc.control, as before the move)
_moved.install()


def __getattr__(name):
    # pyoptc.symbolic (the CasADi mirror) and pyoptc.ocp import casadi, pyoptc.geometry coal: loaded on first use
    if name in ("symbolic", "ocp", "geometry"):  # (geometry: trimesh and coal on first use)
        import importlib

        return importlib.import_module(f".{name}", __name__)
    stand_in = _moved.moved(name)  # an old module path (pyoptc.batch, pyoptc.simulation, ...): warns on use
    if stand_in is not None:
        return stand_in
    raise AttributeError(f"module 'pyoptc' has no attribute {name!r}")
