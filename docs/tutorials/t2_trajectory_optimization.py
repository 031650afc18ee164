"""
A trajectory optimization: a minimum-effort reach
=================================================

Plan a motion of the arm's tool from a start configuration to a point in space, with the joint
limits of the URDF, by direct collocation (Hermite-Simpson) solved with IPOPT; then verify the
plan with the C++ core, which did not take part in the solve.
"""

import matplotlib.pyplot as plt
import numpy as np

import pyoptc
from pyoptc import models
from pyoptc.ocp import Problem

model = pyoptc.Model.from_urdf(models.path("arm7"))
q0 = np.array([0.0, 0.5, 0.0, 1.3, 0.0, 0.9, 0.0])  # rad
print("tool starts at", np.round(pyoptc.frame_pose(model, q0, "tool")[:3, 3], 3), "m")

# %%
# The problem: N intervals over T seconds, at rest at both ends, the tool at a goal position;
# minimize the integral of tau^T tau plus a small acceleration term.

prob = Problem(model, N=30, T=2.0).start(q0).goal(frame="tool", position=[0.1, 0.55, 0.7])
sol = prob.minimize_effort().minimize_acceleration(1.0).solve(method="hermite-simpson")
print(sol.summary())
assert sol.success

# %%
# Verification in C++: the torques recomputed by RNEA from the plan's q, v, a, the bounds, the
# goal, and an open-loop simulation of the planned torques.

print(sol.verify())

# %%
# The plan, sampled at 100 Hz (between the knots by the method's own interpolation).

ref = sol.sample(np.linspace(0.0, sol.T, 201))
fig, axes = plt.subplots(1, 2, figsize=(9, 3))
axes[0].plot(ref.t, ref.q)
axes[0].set(xlabel="t [s]", ylabel="q [rad]")
axes[1].plot(ref.t, ref.tau)
axes[1].set(xlabel="t [s]", ylabel="tau [N m]")
fig.tight_layout()
tool = pyoptc.frame_pose(model, ref.q[-1], "tool")[:3, 3]
print("tool ends at", np.round(tool, 4), "m")
assert np.allclose(tool, [0.1, 0.55, 0.7], atol=1e-4)
