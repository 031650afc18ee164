"""Multiple shooting with exact contacts (``Problem.solve(method="multiple-shooting")``), for legged plans.

schedule (which feet are held over each interval, which touch down), step (the exact-contact Euler step and
its Jacobians), knots (the least-squares costs, rows and boxes of a knot), transcription (a spec's trajectories,
their gaps, the stage-wise Gauss-Newton QP, decoding into a Solution), sqp (the Gauss-Newton SQP on
pyoptc.solve_ocp_qp with a filter / l1-merit line search), interior (its interior point: one Newton step of the
barrier problem an iteration, pyoptc.OcpQpBarrierSystem), secant (the curvature Gauss-Newton leaves out, by a
structured secant per knot, for the interior point's tail). The method object is
pyoptc.ocp.methods.MultipleShooting. This package must not import the problem.
"""
from .interior import ShootingInteriorPoint
from .sqp import ShootingSQP
from .transcription import ShootingTranscription

__all__ = ["ShootingInteriorPoint", "ShootingSQP", "ShootingTranscription"]
