"""Speed of contact simulation (pyoptc.simulate with GroundContact) against MuJoCo, as ratios in one run (not a test).

    .venv/bin/python benchmarks/bench_contact.py [--repeat 7] [--steps 2000]

1. Solo12 standing on its four feet under joint PD at 1 kHz, 2000 steps in one pyoptc.simulate call, against
   MuJoCo's mj_step on the same robot: MuJoCo loads the same URDF (meshes stripped, fixed links kept as bodies),
   mujoco.MjSpec adds a free joint, a floor, a sphere of the same radius at each foot and position actuators
   with the same gains (kp, kv), elliptic friction cones, Euler at the same dt. Both start from the same state.
   Target: pyoptc / MuJoCo <= 1.0 (mj_step called from a Python loop, as users do; mujoco.rollout too when
   the package has it, for MuJoCo's own C loop).
2. A step with no active contact (the ground far below) against the contact-free simulator, same method and
   controller. Target: <= 1.2.
The contact models differ (pyoptc: hard contact, the exact Coulomb cone; MuJoCo: soft constraints), so the
states drift apart by millimetres; the rows report both base heights. Times are the best of --repeat
interleaved rounds; the machine is shared, so compare ratios from one run.
"""
from __future__ import annotations

import argparse
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

import pyoptc
from pyoptc.control import PD

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from robots import ROBOTS_DIR  # noqa: E402

SOLO = ROBOTS_DIR / "solo_description/robots/solo12.urdf"
FEET = ["FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT"]
DT, RADIUS, FRICTION, KP, KD = 1e-3, 0.01, 0.8, 5.0, 0.2
STANDING = {"HAA": 0.1, "HFE": 0.8, "KFE": -1.6}  # the SRDF's "standing", signs per leg below


def standing_pose(model) -> np.ndarray:
    """Solo12 standing, its foot spheres resting on the floor z = 0."""
    q = np.zeros(model.nq)
    q[6] = 1.0
    for leg in ("FL", "FR", "HL", "HR"):
        for joint, angle in STANDING.items():
            sign = (-1.0 if leg[1] == "R" else 1.0) if joint == "HAA" else (1.0 if leg[0] == "F" else -1.0)
            q[model.idx_q[model.joint_names.index(f"{leg}_{joint}")]] = sign * angle
    q[2] += RADIUS - min(pyoptc.frame_pose(model, q, f)[2, 3] for f in FEET)
    return q


def mujoco_solo(model, q0):
    """(mujoco, MjModel, MjData reset to q0, qpos0, ctrl0) for Solo12 as described above, or None."""
    try:
        import mujoco
    except ImportError:
        return None
    root = ET.parse(SOLO).getroot()
    for link in root.findall("link"):
        for tag in ("visual", "collision"):
            for element in link.findall(tag):
                link.remove(element)
    extension = ET.SubElement(root, "mujoco")
    ET.SubElement(extension, "compiler", fusestatic="false", discardvisual="true")
    spec = mujoco.MjSpec.from_string(ET.tostring(root, encoding="unicode"))
    spec.body("base_link").add_freejoint()
    friction = [FRICTION, 0.005, 0.0001]
    spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 1], friction=friction)
    for foot in FEET:
        spec.body(foot).add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[RADIUS, 0, 0], friction=friction, mass=0)
    for joint in spec.joints:
        if joint.type == mujoco.mjtJoint.mjJNT_HINGE:
            spec.add_actuator(name=joint.name, target=joint.name, trntype=mujoco.mjtTrn.mjTRN_JOINT).set_to_position(
                kp=KP, kv=KD)
    spec.option.timestep = DT
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    mm = spec.compile()
    md = mujoco.MjData(mm)
    qpos0 = np.zeros(mm.nq)  # MuJoCo's free joint: [x y z qw qx qy qz]
    qpos0[:3], qpos0[3], qpos0[4:7] = q0[:3], q0[6], q0[3:6]
    for j in range(1, mm.njnt):
        name = mujoco.mj_id2name(mm, mujoco.mjtObj.mjOBJ_JOINT, j)
        qpos0[mm.jnt_qposadr[j]] = q0[model.idx_q[model.joint_names.index(name)]]
    ctrl0 = np.array([q0[model.idx_q[model.joint_names.index(mujoco.mj_id2name(mm, mujoco.mjtObj.mjOBJ_ACTUATOR, i))]]
                      for i in range(mm.nu)])
    return mujoco, mm, md, qpos0, ctrl0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--steps", type=int, default=2000)
    args = ap.parse_args()
    steps = args.steps
    model = pyoptc.Model.from_urdf(str(SOLO), floating_base=True)
    q0 = standing_pose(model)
    controller = PD(model, q0, kp=KP, kd=KD)
    feet = pyoptc.GroundContact(FEET, radius=RADIUS, friction=FRICTION)
    far = pyoptc.GroundContact(FEET, radius=RADIUS, friction=FRICTION, height=-100.0)
    candidates = {
        "standing": lambda: pyoptc.simulate(model, q0, dt=DT, steps=steps, controller=controller, contacts=feet,
                                            energy=False),
        "no contact": lambda: pyoptc.simulate(model, q0, dt=DT, steps=steps, controller=controller, contacts=far,
                                              method="semi_implicit_euler", energy=False),
        "free": lambda: pyoptc.simulate(model, q0, dt=DT, steps=steps, controller=controller,
                                        method="semi_implicit_euler", energy=False),
        "no contact rk4": lambda: pyoptc.simulate(model, q0, dt=DT, steps=steps, controller=controller, contacts=far,
                                                  energy=False),
        "free rk4": lambda: pyoptc.simulate(model, q0, dt=DT, steps=steps, controller=controller, energy=False),
    }
    mj = mujoco_solo(model, q0)
    if mj is not None:
        mujoco, mm, md, qpos0, ctrl0 = mj

        def mj_loop():
            mujoco.mj_resetData(mm, md)
            md.qpos[:], md.ctrl[:] = qpos0, ctrl0
            for _ in range(steps):
                mujoco.mj_step(mm, md)

        candidates["mujoco"] = mj_loop
        try:
            from mujoco import rollout

            state0 = np.empty(mujoco.mj_stateSize(mm, mujoco.mjtState.mjSTATE_FULLPHYSICS))
            mujoco.mj_resetData(mm, md)
            md.qpos[:] = qpos0
            mujoco.mj_getState(mm, md, state0, mujoco.mjtState.mjSTATE_FULLPHYSICS)
            control = np.tile(ctrl0, (1, steps, 1))
            candidates["mujoco rollout"] = lambda: rollout.rollout(mm, md, state0[None], control)
        except (ImportError, AttributeError, TypeError):
            pass
    times = {k: np.inf for k in candidates}
    for _ in range(args.repeat):  # interleaved rounds: load changes hit all alike
        for name, run in candidates.items():
            t0 = time.perf_counter()
            run()
            times[name] = min(times[name], time.perf_counter() - t0)

    sim = candidates["standing"]()
    print(f"pyoptc contact simulation benchmark: Solo12 standing on 4 feet, {steps} steps at {1 / DT:g} Hz, "
          f"PD kp={KP}, kd={KD}, foot spheres r={RADIUS} m, mu={FRICTION}")
    print(f"{'':52s} {'time [ms]':>10s} {'us/step':>8s}  ratio")
    per = lambda t: t / steps * 1e6  # noqa: E731
    rows = [("pyoptc.simulate, standing (1 call)", times["standing"], "1.00")]
    if "mujoco" in times:
        rows.append((f"MuJoCo {mujoco.__version__} mj_step x {steps} (Python loop)", times["mujoco"],
                     f"pyoptc / MuJoCo = {times['standing'] / times['mujoco']:.2f}  <- target <= 1.0"))
    if "mujoco rollout" in times:
        rows.append(("MuJoCo rollout (its C loop)", times["mujoco rollout"],
                     f"pyoptc / MuJoCo = {times['standing'] / times['mujoco rollout']:.2f}"))
    rows += [("no active contact (ground far below), semi_implicit_euler", times["no contact"],
              f"/ contact-free = {times['no contact'] / times['free']:.2f}  <- target <= 1.2"),
             ("contact-free simulator, semi_implicit_euler", times["free"], ""),
             ("no active contact, rk4", times["no contact rk4"],
              f"/ contact-free = {times['no contact rk4'] / times['free rk4']:.2f}"),
             ("contact-free simulator, rk4", times["free rk4"], "")]
    for label, t, ratio in rows:
        print(f"{label:52s} {t * 1e3:10.3f} {per(t):8.2f}  {ratio}")
    heights = f"final base height: pyoptc {sim.q[-1, 2]:.4f} m"
    if mj is not None:
        candidates["mujoco"]()
        heights += f", MuJoCo {md.qpos[2]:.4f} m (soft contacts, which also creep)"
    print(heights + f"; vertical foot forces {sim.contact_forces[-1, :, 2].sum():.4f} N, "
          f"m g = {model.total_mass * 9.81:.4f} N")


if __name__ == "__main__":
    main()
