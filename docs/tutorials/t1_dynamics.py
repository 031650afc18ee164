"""
Dynamics of a 7-joint arm, and three independent checks
=======================================================

Load a URDF, compute inverse dynamics (RNEA), the mass matrix (CRBA) and forward dynamics (ABA),
then check the numbers three ways: the identities between the algorithms, Pinocchio (an
independent implementation), and pyoptc's own CasADi mirror of every recursion.

Sizes: ``nq`` positions, ``nv`` velocities (``nq == nv`` for a fixed base); units SI
(rad, rad/s, N m).
"""

import matplotlib.pyplot as plt
import numpy as np

import pyoptc
from pyoptc import models

model = pyoptc.Model.from_urdf(models.path("arm7"))
print(model.nq, model.nv, model.joint_names, f"{model.total_mass:.2f} kg")

# %%
# Inverse and forward dynamics
# ----------------------------
# ``rnea`` gives the torques tau (nv,) [N m] that produce the acceleration a; ``aba`` inverts it,
# and ``crba`` gives M(q) (nv, nv), so that M a + h(q, v) = tau.

rng = np.random.default_rng(0)
q = pyoptc.random_configuration(model, rng)
v = rng.uniform(-1, 1, model.nv)
a = rng.uniform(-1, 1, model.nv)
tau = pyoptc.rnea(model, q, v, a)
M = pyoptc.crba(model, q)
h = pyoptc.nonlinear_effects(model, q, v)
print("tau [N m] =", np.round(tau, 3))
print("|aba(rnea(a)) - a|  =", np.abs(pyoptc.aba(model, q, v, tau) - a).max())
print("|M a + h - tau|     =", np.abs(M @ a + h - tau).max())
print("M symmetric, positive definite:", np.allclose(M, M.T), np.linalg.eigvalsh(M).min() > 0)
assert np.allclose(pyoptc.aba(model, q, v, tau), a, atol=1e-9)
assert np.allclose(M @ a + h, tau, atol=1e-9)

# %%
# Against Pinocchio
# -----------------
# Pinocchio reads the same URDF; the joint order is the same (depth-first, siblings by name).

import pinocchio as pin  # noqa: E402

pmodel = pin.buildModelFromUrdf(models.path("arm7"))
pdata = pmodel.createData()
print("rnea vs Pinocchio:", np.abs(pin.rnea(pmodel, pdata, q, v, a) - tau).max(), "N m")
print("crba vs Pinocchio:", np.abs(np.triu(pin.crba(pmodel, pdata, q)) - np.triu(M)).max())
print("aba  vs Pinocchio:", np.abs(pin.aba(pmodel, pdata, q, v, tau) - a).max(), "rad/s^2")
assert np.allclose(pin.rnea(pmodel, pdata, q, v, a), tau, atol=1e-9)

# %%
# Batches: many states in one call
# --------------------------------
# Inputs of shape (N, nq) are evaluated in C++ without the GIL. Here the gravity torque of the
# second joint as the second joint sweeps its range, the others at rest.

N = 200
Q = np.zeros((N, model.nq))
Q[:, 1] = np.linspace(model.lower_position_limit[1], model.upper_position_limit[1], N)
G = pyoptc.gravity(model, Q)  # (N, nv) [N m]
fig, ax = plt.subplots(figsize=(6, 3))
ax.plot(Q[:, 1], G[:, 1], label=model.joint_names[1])
ax.plot(Q[:, 1], G[:, 3], label=model.joint_names[3])
ax.set_xlabel(f"{model.joint_names[1]} [rad]")
ax.set_ylabel("gravity torque [N m]")
ax.legend()
fig.tight_layout()

# %%
# The C++ core against its CasADi mirror
# --------------------------------------
# ``pyoptc.crosscheck`` evaluates every algorithm on both sides (and Euler-Lagrange by automatic
# differentiation of the energy) at random states and compares them.

report = pyoptc.crosscheck(model, samples=3)
print(report)
assert report.passed
