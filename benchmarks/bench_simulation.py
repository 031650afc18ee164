"""Speed of the C++ simulation (pyoptc.simulate) on the Panda, as ratios measured in one run (not a test).

    .venv/bin/python benchmarks/bench_simulation.py [--pin-bench /tmp/pin_bench] [--repeat 7]

One second at 1 kHz with RK4 = 1000 steps = 4000 ABA evaluations, compared with

- 4000 ABA evaluations in one batched pyoptc.aba call (N states, C++, GIL released): the per-call C++
  cost of the dynamics alone. Target: simulate / batched <= 1.1 (energy on). Also: record_every=10,
  and sensitivities=True (the Jacobians of the final state; open loop) against the plain rollout.
- Pinocchio's C++ aba time x 4000, from ../shared/bench's pin_bench (if built) on the model saved
  with saveToText.
- a Python loop doing the same RK4 with pin.aba (and with pyoptc.aba);
- MuJoCo: the same URDF (visual / collision stripped), RK4, timestep 1e-3, contacts and other
  constraints disabled, URDF damping zeroed; 1000 mj_step calls.

Two models: the Panda as shipped (9 dof: 7 arm joints + 2 prismatic fingers) and the 7-DOF arm
(fingers fixed). Times are the best of --repeat rounds; the machine is shared, so compare ratios.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

import pyoptc

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from robots import panda_urdf  # noqa: E402

DT, STEPS = 1e-3, 1000


def rk4_python(aba, q0, v0, tau):
    q, v = q0.copy(), v0.copy()
    h = DT
    for _ in range(STEPS):
        k1v = aba(q, v, tau)
        k2v = aba(q + 0.5 * h * v, v + 0.5 * h * k1v, tau)
        v2 = v + 0.5 * h * k1v
        k3v = aba(q + 0.5 * h * v2, v + 0.5 * h * k2v, tau)
        v3 = v + 0.5 * h * k2v
        k4v = aba(q + h * v3, v + h * k3v, tau)
        v4 = v + h * k3v
        q = q + h / 6 * (v + 2 * v2 + 2 * v3 + v4)
        v = v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
    return q, v


def pin_bench_aba_us(pm, binary: str) -> float | None:
    if not os.path.exists(binary):
        return None
    with tempfile.NamedTemporaryFile(suffix=".txt") as f:
        pm.saveToText(f.name)
        out = subprocess.run([binary, f.name, "100000"], capture_output=True, text=True).stdout
    for word in out.split():
        if word.startswith("aba_us="):
            return float(word.split("=")[1])
    return None


def mujoco_model(xml: str):
    try:
        import mujoco
    except ImportError:
        return None, None
    mm = mujoco.MjModel.from_xml_string(xml)
    mm.opt.timestep = DT
    mm.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    mm.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT | mujoco.mjtDisableBit.mjDSBL_CONSTRAINT
    mm.dof_damping[:] = 0.0  # pyoptc's model here has no friction either
    return mujoco, mm


def run(name: str, fix_fingers: bool, args, rng) -> list[tuple[str, float, str]]:
    xml = panda_urdf(fix_fingers, strip_geometry=True)
    model = pyoptc.Model.from_urdf(xml)
    pm = pin.buildModelFromXML(xml)
    pd = pm.createData()
    assert [pm.names[i] for i in range(1, pm.njoints)] == model.joint_names and pm.nq == model.nq
    nv = model.nv
    q0 = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8] + [0.02] * (nv - 7))
    v0 = 0.5 * rng.normal(size=nv)
    tau = np.zeros(nv)
    n_aba = 4 * STEPS

    Q = q0 + 0.3 * rng.normal(size=(n_aba, nv))
    V = rng.normal(size=(n_aba, nv))
    T = rng.normal(size=(n_aba, nv))
    mujoco, mm = mujoco_model(xml)
    candidates = {
        "simulate": lambda: pyoptc.simulate(model, q0, v0, dt=DT, steps=STEPS, method="rk4"),
        "simulate_noenergy": lambda: pyoptc.simulate(model, q0, v0, dt=DT, steps=STEPS, method="rk4", energy=False),
        "simulate_every10": lambda: pyoptc.simulate(model, q0, v0, dt=DT, steps=STEPS, method="rk4", record_every=10),
        "sensitivities": lambda: pyoptc.simulate(model, q0, v0, dt=DT, steps=STEPS, method="rk4", sensitivities=True),
        "batch": lambda: pyoptc.aba(model, Q, V, T),
        "batch1000": lambda: pyoptc.aba(model, Q[:STEPS], V[:STEPS], T[:STEPS]),
        "euler": lambda: pyoptc.simulate(model, q0, v0, dt=DT, steps=STEPS, method="euler"),
        "py_pin": lambda: rk4_python(lambda q, v, u: pin.aba(pm, pd, q, v, u), q0, v0, tau),
        "py_ours": lambda: rk4_python(lambda q, v, u: pyoptc.aba(model, q, v, u), q0, v0, tau),
    }
    if mm is not None:
        md = mujoco.MjData(mm)

        def mj():
            mujoco.mj_resetData(mm, md)
            md.qpos[:] = q0
            md.qvel[:] = v0
            for _ in range(STEPS):
                mujoco.mj_step(mm, md)

        candidates["mujoco"] = mj
    # interleaved rounds (one call of each per round), best of `repeat`: load changes hit all alike
    times = {k: np.inf for k in candidates}
    for _ in range(args.repeat):
        for k, f in candidates.items():
            t0 = time.perf_counter()
            f()
            times[k] = min(times[k], time.perf_counter() - t0)
    t_sim, t_batch = times["simulate"], times["batch"]
    recording = (times["euler"] - times["batch1000"]) / (STEPS + 1)  # euler = 1000 ABA + 1001 recorded knots

    rows = [("pyoptc.simulate rk4 (1 call)", t_sim, "1.00"),
            (f"pyoptc.aba batched, {n_aba} states", t_batch, f"{t_sim / t_batch:.2f}  <- target <= 1.1"),
            ("  pyoptc.simulate rk4, energy=False", times["simulate_noenergy"],
             f"{times['simulate_noenergy'] / t_batch:.2f}  (vs batched aba)"),
            ("  pyoptc.simulate rk4, record_every=10", times["simulate_every10"],
             f"{times['simulate_every10'] / t_batch:.2f}  (vs batched aba)"),
            ("  pyoptc.simulate rk4, sensitivities=True", times["sensitivities"],
             f"{times['sensitivities'] / t_sim:.2f}  (this / simulate)"),
            ("  pyoptc.simulate euler (1000 ABA + recording)", times["euler"], f"{t_sim / times['euler']:.2f}")]
    us = pin_bench_aba_us(pm, args.pin_bench)
    if us is not None:
        t_pin_cpp = us * 1e-6 * n_aba
        rows.append((f"pin_bench C++ aba x {n_aba} ({us:.2f} us)", t_pin_cpp, f"{t_sim / t_pin_cpp:.2f}"))
    else:
        rows.append((f"pin_bench not found at {args.pin_bench}", float("nan"), "-"))
    rows.append(("Python RK4 loop over pin.aba", times["py_pin"], f"{t_sim / times['py_pin']:.3f}"))
    rows.append(("Python RK4 loop over pyoptc.aba", times["py_ours"], f"{t_sim / times['py_ours']:.3f}"))
    if mm is not None:
        rows.append((f"MuJoCo {mujoco.__version__} mj_step x {STEPS} (RK4)", times["mujoco"], f"{t_sim / times['mujoco']:.2f}"))
    else:
        rows.append(("MuJoCo not installed", float("nan"), "-"))

    # the Python loop and the C++ simulation agree (same RK4, same step)
    q_py, _ = rk4_python(lambda q, v, u: pin.aba(pm, pd, q, v, u), q0, v0, tau)
    diff = np.abs(pyoptc.simulate(model, q0, v0, dt=DT, steps=STEPS).q[-1] - q_py).max()

    if mm is not None:
        candidates["mujoco"]()
        mj_diff = np.abs(md.qpos - pyoptc.simulate(model, q0, v0, dt=DT, steps=STEPS).q[-1]).max()
    else:
        mj_diff = float("nan")
    print(f"\n{name}: nq = nv = {nv}; 1 s at 1 kHz, RK4 ({n_aba} ABA evaluations)")
    print(f"{'':52s} {'time [ms]':>10s}  {'simulate / this'}")
    for label, t, ratio in rows:
        print(f"{label:52s} {t * 1e3:10.3f}  {ratio}")
    print(f"  per RK4 step: simulate {t_sim / STEPS * 1e6:.2f} us = 4 x {t_batch / n_aba * 1e6:.2f} us (batched ABA) "
          f"+ {(t_sim - t_batch) / STEPS * 1e6:.2f} us; recording one knot (a, tau, energy) ~ {recording * 1e6:.2f} us")
    print(f"  final q, |C++ simulate - Python pin RK4| = {diff:.1e};  |C++ simulate - MuJoCo| = {mj_diff:.1e}")
    return rows


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--pin-bench", default="/tmp/pin_bench", help="binary from ../shared/bench/build_pin_bench.sh")
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    print(f"pyoptc simulation benchmark (pinocchio {pin.__version__}, {os.cpu_count()} cpus)")
    run("Panda as shipped (7 arm joints + 2 prismatic fingers)", False, args, rng)
    run("Panda 7-DOF arm (fingers fixed)", True, args, rng)


if __name__ == "__main__":
    main()
