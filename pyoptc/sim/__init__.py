"""pyoptc.sim: running a robot forward in time in C++: ``simulate`` (one rollout) and
``simulate_batch`` (many rollouts in one call, a leading batch axis), the recorded
``SimulationResult`` (simulation), and the joint controllers evaluated inside the C++ stepping loop
(control, also public as ``pyoptc.control``). Python here checks arguments and packs results; the
stepping is the C++ core's. It must not import the OCP, studies or pictures.
"""
from . import control
from .simulation import METHODS, SimulationResult, simulate, simulate_batch

__all__ = ["METHODS", "SimulationResult", "control", "simulate", "simulate_batch"]
