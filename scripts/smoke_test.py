"""Smoke test of an installed pyoptc (a wheel in a fresh venv; scripts/test_wheel.sh): load a URDF,
the three dynamics algorithms against the identities that tie them, a simulation, a pickle and the
URDF parser's error, and then which shared libraries the process loaded. Run from outside the
source tree.   python scripts/smoke_test.py [--bundled]
  --bundled  also fail unless every urdfdom / console_bridge / tinyxml library loaded comes from the
             wheel (site-packages/pyoptc.libs, or pyoptc/_libs for pip-built urdfdom), none from the system
"""
from __future__ import annotations

import pickle
import sys
from pathlib import Path

import numpy as np

import pyoptc
from pyoptc import models

here = Path(pyoptc.__file__).resolve().parent
wheel = "--bundled" in sys.argv
assert not wheel or "site-packages" in str(here), f"pyoptc imported from {here}, not from an installation"
core = Path(pyoptc._core.__file__)
print(f"pyoptc {pyoptc.__version__} from {here}; core build {core.parent.name}: {core.name}")

model = pyoptc.Model.from_urdf(models.path("arm7"))
rng = np.random.default_rng(0)
q = pyoptc.random_configuration(model, rng)
v, a = rng.normal(size=(2, model.nv))
tau = pyoptc.rnea(model, q, v, a)
M = pyoptc.crba(model, q)
h = pyoptc.nonlinear_effects(model, q, v)
assert np.allclose(pyoptc.aba(model, q, v, tau), a, rtol=0, atol=1e-9), "ABA(RNEA(a)) != a"
assert np.allclose(M @ a + h, tau, rtol=0, atol=1e-9), "M a + h != tau"
assert np.allclose(M, M.T) and np.linalg.eigvalsh(M).min() > 0, "M not symmetric positive definite"
sim = pyoptc.simulate(model, q, np.zeros(model.nv), dt=1e-3, steps=500, method="rk4")
assert sim.q.shape == (501, model.nq) and np.isfinite(sim.q).all()
copy = pickle.loads(pickle.dumps(model))
assert type(copy).__module__ == "pyoptc._core" and np.array_equal(pyoptc.rnea(copy, q, v, a), tau)
try:
    pyoptc.Model.from_urdf("<robot name='r'><link name='a'/><joint name='j' type='revolute'/></robot>")
except pyoptc.URDFError as error:  # (urdfdom's parser ran and its refusal came back as an exception)
    print(f"bad URDF refused: {str(error)[:80]}")
else:
    raise AssertionError("a broken URDF was accepted")

maps = Path("/proc/self/maps")
libs = sorted({line.split()[-1] for line in maps.read_text().splitlines() if ".so" in line.split()[-1]}) \
    if maps.exists() else []
urdf_libs = [p for p in libs if any(k in Path(p).name for k in ("urdfdom", "console_bridge", "tinyxml"))]
print("urdfdom & co. loaded from:", *urdf_libs, sep="\n  ")
if wheel:
    assert urdf_libs, "no urdfdom library loaded: cannot tell where it came from"
    # (auditwheel's copies of system libraries go to site-packages/pyoptc.libs; a build with pip's cmeel
    # urdfdom & co. installs them into the package itself, pyoptc/_libs: both come with the wheel)
    bundled = (here.parent / "pyoptc.libs", here / "_libs")
    outside = [p for p in urdf_libs if Path(p).resolve().parent not in bundled]
    assert not outside, f"libraries from outside the wheel: {outside}"
print("smoke test passed")
