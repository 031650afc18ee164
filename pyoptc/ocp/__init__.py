"""Trajectory optimization by direct collocation on pyoptc's CasADi dynamics, solved with IPOPT.

    from pyoptc.ocp import Problem
    prob = Problem(model, N=50, T=1.5)          # or T=(t_min, t_max): free final time
    prob.start(q0)                              # at rest unless v0= is given
    prob.goal(q1)                               # or prob.goal(frame="panda_hand", position=[x, y, z])
    prob.minimize_effort()                      # + prob.minimize_time(w), minimize_acceleration, ...
    sol = prob.solve(method="hermite-simpson", dynamics="forward")   # or "trapezoidal", "inverse"
    sol.success, sol.status, sol.cost, sol.iterations, sol.solve_time
    sol.t, sol.q, sol.v, sol.a, sol.tau, sol.sample(t), sol.verify(), sol.plot("out.png")

Modules: problem (the description), collocation (the methods' formulas), transcription (the
NLP and IPOPT), nlp (block-structured assembly of the NLP and its derivatives), solution
(sampling, verification with the C++ core, plots, files), dynamics (the CasADi functions from
pyoptc.symbolic), reduction (locking joints).
"""
from .dynamics import RobotDynamics
from .problem import Bounds, Problem
from .reduction import reduce_model
from .solution import Sample, Solution, Verification
from .transcription import Transcription

__all__ = ["Problem", "Solution", "Sample", "Verification", "Bounds", "RobotDynamics", "Transcription",
           "reduce_model"]
