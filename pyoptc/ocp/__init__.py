"""Trajectory optimization by direct collocation on pyoptc's CasADi dynamics, solved with IPOPT.

    from pyoptc.ocp import Problem
    prob = Problem(model, N=50, T=1.5)          # or T=(t_min, t_max): free final time
    prob.start(q0)                              # at rest unless v0= is given
    prob.goal(q1)                               # or prob.goal(frame="panda_hand", position=[x, y, z])
    prob.minimize_effort()                      # + prob.minimize_time(w), minimize_acceleration, ...
    sol = prob.solve()                          # Hermite-Simpson, inverse form; or e.g.
    sol = prob.solve(method="trapezoidal", form="forward", N=100)
    sol.success, sol.status, sol.cost, sol.iterations, sol.solve_time
    sol.t, sol.q, sol.v, sol.a, sol.tau, sol.sample(t), sol.verify(), sol.plot("out.png")

    # a floating base (legged robots): contacts carry it
    prob.contact("FL_FOOT", phases=[(0.0, 0.4), (0.6, 1.0)], kind="point", friction=0.7)
    sol.contact_forces["FL_FOOT"]               # (N+1, 3) world frame [N]

Modules, in the one direction data flows: spec (the value types of a problem: bounds, targets,
goals, costs, contacts, the Collocation choice), collocation (the methods' formulas), base (the
floating base's Lie-group step and quaternion formulas), dynamics (the CasADi
functions from pyoptc.symbolic), reduction (locking joints), solution (the result as plain data:
sampling, verification with the C++ core, plots, files), guess (IPOPT's starting point), nlp
(block-structured assembly of the NLP and its derivatives), transcription (the NLP and IPOPT; it
returns the Solution), problem (the description; it hands itself to a transcription);
serialization (a problem as data: prob.to_dict(), Problem.from_dict, JSON and YAML files).
"""
from .dynamics import RobotDynamics
from .problem import Problem
from ..model.locking import reduce_model
from .solution import Sample, Solution, Verification
from .spec import Bounds, Collocation, Contact
from .transcription import Transcription

__all__ = ["Problem", "Collocation", "Contact", "Solution", "Sample", "Verification", "Bounds", "RobotDynamics",
           "Transcription", "reduce_model"]
