"""pyoptc demo on the shipped two-link arm: model summary, dynamics, and the identities that
say the numbers are right.  Run: bash run.sh demo"""
import time

import numpy as np

import pyoptc
from pyoptc import models


def main() -> None:
    model = pyoptc.Model.from_urdf(models.path("two_link_arm"))
    print(f"{model}  joints={model.joint_names}  mass={model.total_mass:.2f} kg")
    q = np.array([0.3, -0.7])
    v = np.array([1.0, 0.5])
    a = np.array([-0.2, 0.4])
    tau = pyoptc.rnea(model, q, v, a)
    print("tau = rnea(q, v, a)       =", tau, "N m")
    print("M(q)                      =", pyoptc.crba(model, q).round(4).tolist())
    print("g(q)                      =", pyoptc.gravity(model, q))
    print("tool pose                 =\n", pyoptc.frame_pose(model, q, "tool").round(4))
    print("|aba(q, v, tau) - a|      =", np.abs(pyoptc.aba(model, q, v, tau) - a).max())

    rng = np.random.default_rng(0)
    N = 100_000
    Q, V, A = rng.uniform(-np.pi, np.pi, (N, 2)), rng.normal(size=(N, 2)), rng.normal(size=(N, 2))
    t0 = time.perf_counter()
    T = pyoptc.rnea(model, Q, V, A)
    t1 = time.perf_counter()
    err = np.abs(pyoptc.aba(model, Q, V, T) - A).max()
    print(f"batched rnea: {N} states in {1e3 * (t1 - t0):.1f} ms; max |aba(rnea(a)) - a| = {err:.1e}")


if __name__ == "__main__":
    main()
