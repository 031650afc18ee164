"""
A study: one plan per payload, on worker processes or Dask
==========================================================

The same reach of the two-link arm planned for a range of payload masses at its tip: one
optimization per mass, solved by ``pyoptc.studies.solve_many`` on an executor (here in this
process; a process pool or a Dask cluster take the same call), with every result written to a
result folder that a re-run resumes.
"""

import tempfile

import matplotlib.pyplot as plt
import numpy as np

import pyoptc
from pyoptc import models
from pyoptc.model import with_payload
from pyoptc.ocp import Problem
from pyoptc.studies import SerialExecutor, load_rows, solve_many

urdf = open(models.path("two_link_arm")).read()
base = pyoptc.Model.from_urdf(urdf)
tip = base.frame_names[-1]
print(base.joint_names, "tip frame:", tip)

# %%
# One problem per payload mass [kg], held at the tip: start at rest hanging down, end at rest
# with the arm raised, in 1.5 s, minimum effort (the torque limits of the URDF hold).

masses = np.linspace(0.0, 1.0, 5)
problems, ids = [], []
for m in masses:
    model = pyoptc.Model.from_urdf(with_payload(urdf, tip, mass=float(m)))
    prob = Problem(model, N=15, T=1.5).start(np.zeros(model.nq)).goal(q=[1.2, 0.6]).minimize_effort()
    problems.append(prob)
    ids.append(f"payload_{m:.1f}")

out = tempfile.mkdtemp(prefix="pyoptc-study-")
results = list(solve_many(problems, ids=ids, out=out, params=[{"payload": m} for m in masses],
                          executor=SerialExecutor(), progress=False))
for r in results:
    print(r.id, r.status, f"cost {r.cost:.3f}")
assert all(r.success for r in results)

# %%
# The result folder holds one row per problem (``rows/<id>.json``, all of them in ``results.csv``)
# and each plan as JSON (``solutions/<id>.json``), with the C++ verification's residuals. Each cost
# is a local optimum of its own problem (IPOPT): neighbouring payloads may settle in different
# motions, so the curve need not be monotonic.

rows = sorted(load_rows(out), key=lambda row: row["params"]["payload"])
cost = [row["cost"] for row in rows]
fig, ax = plt.subplots(figsize=(5, 3))
ax.plot([row["params"]["payload"] for row in rows], cost, "o-")
ax.set(xlabel="payload [kg]", ylabel="effort cost [N^2 m^2 s]")
fig.tight_layout()
print("largest RNEA defect of the plans [N m]:", max(row["rnea_defect"] for row in rows))
assert len(rows) == len(masses) and max(row["rnea_defect"] for row in rows) < 1e-6
