"""
What the muscles of a human arm do: the torque decomposition
============================================================

The shipped 7-joint human arm (de Leva's segment parameters for a 1.75 m, 75 kg subject) plans a
reach from the lap to head level; the planned joint torques are then split into the parts an
exoskeleton designer needs: gravity, inertial (M a) and Coriolis/centrifugal (C v).
"""

import matplotlib.pyplot as plt
import numpy as np

import pyoptc
from pyoptc.models import human_arm
from pyoptc.ocp import Problem

arm = human_arm(height=1.75, mass=75.0)
print(arm.joint_names)
print(f"arm mass {arm.total_mass:.2f} kg")

# %%
# A minimum-effort reach of the hand frame, from the arm in the lap (shoulder flexion 15 deg,
# abduction 10, rotation 30, elbow 75, pronation 60) to head level in front (0.45 m ahead of the
# shoulder, 0.05 m to the right, 0.2 m up), in 1.5 s, with a small acceleration cost for a smooth
# motion: the demo's plan.

deg = np.pi / 180
q0 = np.array([15, 10, 30, 75, 60, 0, 0]) * deg
prob = Problem(arm, N=40, T=1.5).start(q0).goal(frame="hand", position=[0.45, -0.05, 0.20])
prob.minimize_effort().minimize_acceleration(1.0)
sol = prob.solve(method="hermite-simpson")
print(sol.summary())
assert sol.success

# %%
# The decomposition of tau = M(q) a + C(q, v) v + g(q) along the plan, per joint [N m]: peaks and
# RMS of each part. The parts add up to the total torque.

parts = pyoptc.torque_decomposition(arm, sol.sample(np.linspace(0, sol.T, 121)))
print(parts.table())
total = parts.gravity + parts.inertial + parts.coriolis + parts.friction + parts.armature
assert np.allclose(total, parts.total, atol=1e-9)

shoulder = 1  # (the second joint: flexion at the shoulder)
fig, ax = plt.subplots(figsize=(6, 3))
for name in ("gravity", "inertial", "coriolis"):
    ax.plot(parts.t, getattr(parts, name)[:, shoulder], label=name)
ax.plot(parts.t, parts.total[:, shoulder], "k", label="total")
ax.set(xlabel="t [s]", ylabel=f"{arm.joint_names[shoulder]} torque [N m]")
ax.legend()
fig.tight_layout()
