"""
A simulation under feedback control, with a model error
=======================================================

Track a smooth joint-space motion with the computed-torque controller, whose model has every
mass 10 % too high, and with a PD controller of the same bandwidth; the simulator (RK4 at 1 kHz) and
the controllers run in C++.
"""

import matplotlib.pyplot as plt
import numpy as np

import pyoptc
from pyoptc import models
from pyoptc.control import PD, ComputedTorque

model = pyoptc.Model.from_urdf(models.path("arm7"))
wrong = pyoptc.scale_masses(model, 1.1)  # the controller's model: every link 10 % heavier

# %%
# The reference: a quintic from q0 to q1 in T seconds (at rest at both ends), sampled at the
# simulator's knots; q (steps + 1, nq) [rad], v [rad/s], a [rad/s^2].

dt, T = 1e-3, 1.5
steps = int(round(T / dt))
t = np.linspace(0.0, T, steps + 1)
q0 = np.zeros(model.nq)
q1 = np.array([0.6, 0.8, -0.4, 1.2, 0.3, 0.5, 0.0])
s = t / T
blend = 10 * s**3 - 15 * s**4 + 6 * s**5
blend_d = (30 * s**2 - 60 * s**3 + 30 * s**4) / T
blend_dd = (60 * s - 180 * s**2 + 120 * s**3) / T**2
q_ref = q0 + np.outer(blend, q1 - q0)
v_ref = np.outer(blend_d, q1 - q0)
a_ref = np.outer(blend_dd, q1 - q0)

# %%
# Two closed loops from the same start.

kp = 400.0  # computed torque: [1/s^2], kd = 2 sqrt(kp) (critically damped) by default
runs = {
    "computed torque (masses +10 %)": ComputedTorque(wrong, q_ref, v_ref, a_ref, kp=kp),
    # a PD of the same bandwidth per joint, without the model's dynamics: gains scaled by the
    # joint's inertia M_ii(q0) [kg m^2] (kp [N m/rad], kd [N m s/rad])
    "PD": PD(model, q_ref, v_ref, kp=kp * np.diag(pyoptc.crba(model, q0)),
             kd=2 * np.sqrt(kp) * np.diag(pyoptc.crba(model, q0))),
}
fig, ax = plt.subplots(figsize=(6, 3))
for name, controller in runs.items():
    run = pyoptc.simulate(model, q0, np.zeros(model.nv), dt=dt, steps=steps, controller=controller)
    error = np.abs(run.q - q_ref).max(axis=1)
    print(f"{name}: largest tracking error {error.max():.2e} rad, peak torque {np.abs(run.tau).max():.1f} N m")
    ax.semilogy(run.t, error + 1e-12, label=name)
ax.set(xlabel="t [s]", ylabel="max |q - q_ref| [rad]")
ax.legend()
fig.tight_layout()

# %%
# The energy balance of the simulator itself: with no torque and no friction the total energy
# (kinetic + potential) [J] of a falling arm stays constant up to RK4's error.

fall = pyoptc.simulate(model, q1, np.zeros(model.nv), dt=dt, steps=1000)
print("energy drift over 1 s of free fall:", abs(fall.energy[-1] - fall.energy[0]), "J")
assert abs(fall.energy[-1] - fall.energy[0]) < 1e-6 * max(1.0, abs(fall.energy[0]))
