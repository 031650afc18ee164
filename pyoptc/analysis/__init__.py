"""pyoptc.analysis: what the equations of motion of a robot say, computed from the C++ core: the
torque decomposition tau = G + M a + C v + friction + armature (torques), and the check that the C++
core and the CasADi mirror agree on every algorithm (consistency: ``crosscheck``). Reading only: it
must not change a model or import the OCP, studies or the CLI.
"""
from .consistency import CheckRow, CrosscheckReport, crosscheck, perturbed_mass_model
from .torques import PARTS, TorqueDecomposition, dof_names, torque_decomposition

__all__ = ["CheckRow", "CrosscheckReport", "PARTS", "TorqueDecomposition", "crosscheck", "dof_names",
           "perturbed_mass_model", "torque_decomposition"]
