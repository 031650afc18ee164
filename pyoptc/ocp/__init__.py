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

    # the pipeline the call above runs, one way (nothing downstream calls upstream):
    spec = prob.spec()                          # checks + diagnosis; a frozen, picklable ProblemSpec
    tr = Transcription(spec, HermiteSimpson(50))        # the NLP, stage by stage (tr.stages)
    sol = tr.solve(spec, solver=IpoptSolver({"tol": 1e-8}))   # a Solver backend -> Solution(spec, trajectory, stats)

Modules, in the one direction data flows:
  spec (the value types and ProblemSpec; the leaf), rotations (quaternion arithmetic, numpy or CasADi),
  methods/ (Discretization: Trapezoidal, HermiteSimpson: points, defects, quadrature, interpolation,
  control points, Lie-group step, contact-holding scheme; Collocation, the user's choice), floating_base
  (the configuration layout and the orientation's Lie-group step), dynamics (RobotDynamics: the CasADi
  model from pyoptc.symbolic), checks (input validation), contacts (the contact model in every place:
  definition, NLP rows, bounds, guess, C++ checks, hints), diagnosis (hints before a solve), trajectory
  (Trajectory and Sample: values), solver (the Solver seam, Arguments, Stats), ipopt (IpoptSolver),
  verification and plot (a Solution checked with the C++ core, drawn), solution (Solution(spec,
  trajectory, stats): plain data, files), guess (the starting point), nlp (block-structured assembly and
  its derivatives), compiled (C blocks cached per robot), stages (IndexMap, the stage structure), pieces
  (dynamics, defects, path, between, boundary and cost pieces), violations (why a solve failed, in
  words), transcription (spec + method -> NLP; decodes a solver's result), serialization (a problem as
  data), problem (the user's builder; Problem.spec() and Problem.solve()). Locking joints: pyoptc.model.locking.
The modules of the package must not import this one (they import each other's defining modules).
"""
from ..model.locking import reduce_model
from .dynamics import RobotDynamics
from .fatrop import FatropSolver
from .ipopt import IpoptSolver
from .methods import Collocation, Discretization, HermiteSimpson, Trapezoidal
from .problem import Problem
from .solution import Sample, Solution, Verification
from .solver import Arguments, Solver, Stats
from .spec import Bounds, Contact, ProblemSpec
from .stages import Stage
from .trajectory import Trajectory
from .transcription import Transcription

__all__ = ["Arguments", "Bounds", "Collocation", "Contact", "Discretization", "FatropSolver", "HermiteSimpson",
           "IpoptSolver", "Problem", "ProblemSpec", "RobotDynamics", "Sample", "Solution", "Solver", "Stage", "Stats",
           "Trajectory", "Transcription", "Trapezoidal", "Verification", "reduce_model"]
