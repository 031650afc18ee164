"""The legged tasks of benchmarks/bench_legged.py written with crocoddyl, in crocoddyl's own environment.

    .venv-croc/bin/python benchmarks/croc_legged.py TASK OUT.npz [--repeat R] [--robots DIR]

TASK: "jump" — crocoddyl's own SimpleQuadrupedalGaitProblem.createJumpingProblem on Solo12, with the
setting of crocoddyl's quadrupedal_gaits example (jump height 0.15 m, length [0.3, 0, 0] m, time step
0.01 s, 10 ground knots, 20 + 20 flying knots: 61 knots, 0.6 s); "trot" — its createTrottingProblem
(step 0.1 m, height 0.05 m, 0.01 s, 25 step knots, 2 support knots: four contact switches, 0.56 s);
"squat" — Talos (talos_reduced, the upper body locked at half_sitting, as in examples/legged_common.py)
lowering its base by 0.15 m in 1.5 s on both soles (6D contacts), 40 knots, written here with
crocoddyl's action models (crocoddyl has no squat example). Each is solved with crocoddyl's FDDP from
its usual warm start (xs = x0 everywhere, us = problem.quasiStatic), as its examples do, ``repeat``
times on a fresh solver (the solve times of every repeat are written; the first one's trajectory).

The .npz holds the knots (t, q, v, a = the differential model's acceleration, tau, world contact
forces or wrenches about the frame origin), the build and solve times and iterations, which
bench_legged.py checks with Pinocchio in pyoptc's environment (crocoddyl's wheel needs pin 4.0.0 and
example-robot-data 5: with pin 4.1.0 its ShootingProblem raises MemoryError). This script imports
crocoddyl and Pinocchio only (and examples/legged_common.py, which needs only numpy).
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import pinocchio as pin
import crocoddyl
from crocoddyl.utils.quadruped import SimpleQuadrupedalGaitProblem

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
import legged_common as lc  # noqa: E402


def _standing(legged, rmodel):
    """pyoptc's standing q0 (the SRDF state, feet on z = 0) for a Pinocchio model."""
    rdata = rmodel.createData()
    joints = [rmodel.names[i] for i in range(2, rmodel.njoints)]

    def foot_height(q, foot):
        pin.framesForwardKinematics(rmodel, rdata, q)
        return rdata.oMf[rmodel.getFrameId(foot)].translation[2]

    return lc.standing_configuration(legged, joints, foot_height), joints


def quadruped(task: str, robots=None):
    """(legged, rmodel, problem): crocoddyl's own jumping or trotting problem on Solo12."""
    legged = lc.solo12_jump(robots) if task == "jump" else lc.solo12_trot(robots)
    rmodel = pin.buildModelFromUrdf(str(legged.urdf), pin.JointModelFreeFlyer())
    q0, joints = _standing(legged, rmodel)
    rmodel.referenceConfigurations["standing"] = q0.copy()  # (the gait problem's regularization reference)
    x0 = np.concatenate([q0, np.zeros(rmodel.nv)])
    FL, FR, HL, HR = legged.feet
    gait = SimpleQuadrupedalGaitProblem(rmodel, FL, FR, HL, HR)  # (lf, rf, lh, rh)
    s = lc.CROCODDYL_GAITS[task]
    if task == "jump":
        problem = gait.createJumpingProblem(x0, s["jumpHeight"], list(s["jumpLength"]), s["timeStep"],
                                            s["groundKnots"], s["flyingKnots"])
    else:
        problem = gait.createTrottingProblem(x0, s["stepLength"], s["stepHeight"], s["timeStep"],
                                             s["stepKnots"], s["supportKnots"])
    return legged, rmodel, joints, problem


def squat(robots=None, N: int = 40):
    """(legged, rmodel, problem): the Talos squat with crocoddyl's 6D contact forward dynamics."""
    legged = lc.talos_squat(robots)
    full = pin.buildModelFromUrdf(str(legged.urdf), pin.JointModelFreeFlyer())
    q_full, names = _standing(legged, full)
    lock = [full.getJointId(j) for j in legged.locked]
    rmodel = pin.buildReducedModel(full, lock, q_full)
    keep = [i for i, j in enumerate(names) if j not in legged.locked]
    q0 = np.concatenate([q_full[:7], q_full[7:][keep]])
    joints = [rmodel.names[i] for i in range(2, rmodel.njoints)]
    x0 = np.concatenate([q0, np.zeros(rmodel.nv)])
    state = crocoddyl.StateMultibody(rmodel)
    actuation = crocoddyl.ActuationModelFloatingBase(state)
    nu = actuation.nu
    rdata = rmodel.createData()
    pin.framesForwardKinematics(rmodel, rdata, q0)
    base = rmodel.getFrameId(legged.base)
    goal = pin.SE3(np.eye(3), rdata.oMf[base].translation - [0.0, 0.0, lc.SQUAT_DEPTH])
    dt = legged.T / N

    def model(terminal: bool):
        contacts = crocoddyl.ContactModelMultiple(state, nu)
        costs = crocoddyl.CostModelSum(state, nu)
        for foot in legged.feet:
            frame = rmodel.getFrameId(foot)
            contacts.addContact(foot, crocoddyl.ContactModel6D(
                state, frame, rdata.oMf[frame], pin.LOCAL_WORLD_ALIGNED, nu, np.array([0.0, 50.0])))
            cone = crocoddyl.WrenchCone(np.eye(3), lc.MU, np.array([0.1, 0.05]), 4, False)
            costs.addCost(foot + "_cone", crocoddyl.CostModelResidual(
                state, crocoddyl.ActivationModelQuadraticBarrier(crocoddyl.ActivationBounds(cone.lb, cone.ub)),
                crocoddyl.ResidualModelContactWrenchCone(state, frame, cone, nu, True)), 1e1)
        weights = np.concatenate([[0.0] * 3, [500.0] * 3, [0.01] * (rmodel.nv - 6), [10.0] * 6,
                                  [1.0] * (rmodel.nv - 6)])
        costs.addCost("state", crocoddyl.CostModelResidual(
            state, crocoddyl.ActivationModelWeightedQuad(weights ** 2), crocoddyl.ResidualModelState(state, x0, nu)),
            1e1)
        if terminal:
            costs.addCost("base", crocoddyl.CostModelResidual(
                state, crocoddyl.ResidualModelFramePlacement(state, base, goal, nu)), 1e6)
            costs.addCost("rest", crocoddyl.CostModelResidual(state, crocoddyl.ActivationModelWeightedQuad(
                np.concatenate([np.zeros(rmodel.nv), np.ones(rmodel.nv)])),
                crocoddyl.ResidualModelState(state, x0, nu)), 1e6)
        else:
            costs.addCost("control", crocoddyl.CostModelResidual(state, crocoddyl.ResidualModelControl(state, nu)),
                          1e-3)
        differential = crocoddyl.DifferentialActionModelContactFwdDynamics(state, actuation, contacts, costs, 0.0,
                                                                           True)
        return crocoddyl.IntegratedActionModelEuler(differential, 0.0 if terminal else dt)

    problem = crocoddyl.ShootingProblem(x0, [model(False) for _ in range(N)], model(True))
    return legged, rmodel, joints, problem


def world_wrench(rmodel, rdata, force: pin.Force, frame: int) -> np.ndarray:
    """[f; torque about the frame origin] (6,) in world axes of a contact datum's fext (at the parent
    joint, its axes)."""
    joint = rmodel.frames[frame].parentJoint
    w = rdata.oMi[joint].act(force)  # world axes, about the world origin
    p = rdata.oMf[frame].translation
    return np.concatenate([w.linear, w.angular - np.cross(p, w.linear)])


def knots(legged, rmodel, problem, solver) -> dict:
    """The solution's knots: t, q, v, a (the differential model's acceleration; NaN at impulse and
    terminal nodes), tau, world forces (K, feet, 3 | 6), impulse (node index or -1 per node)."""
    nq, nv = rmodel.nq, rmodel.nv
    rdata = rmodel.createData()
    K = len(solver.xs)
    size = 6 if legged.kind == "surface" else 3
    q = np.array([x[:nq] for x in solver.xs])
    v = np.array([x[nq:] for x in solver.xs])
    a = np.full((K, nv), np.nan)
    tau = np.full((K, nv - 6), np.nan)
    forces = np.zeros((K, len(legged.feet), size))
    impulse = np.zeros(K, dtype=bool)
    t = np.zeros(K)
    for k, (model, data) in enumerate(zip(problem.runningModels, problem.runningDatas)):
        pin.forwardKinematics(rmodel, rdata, q[k])
        pin.updateFramePlacements(rmodel, rdata)
        if isinstance(model, crocoddyl.ActionModelImpulseFwdDynamics):
            impulse[k] = True
            t[k + 1] = t[k]
            continue
        t[k + 1] = t[k] + model.dt
        a[k] = data.differential.xout
        tau[k] = solver.us[k]
        held = data.differential.multibody.contacts.contacts.todict()
        for i, foot in enumerate(legged.feet):
            for name in (foot, foot + "_contact"):  # (the gait problems name a contact "<frame>_contact")
                if name in held:
                    forces[k, i] = world_wrench(rmodel, rdata, held[name].fext, rmodel.getFrameId(foot))[:size]
    return dict(t=t, q=q, v=v, a=a, tau=tau, forces=forces, impulse=impulse)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("task", choices=["jump", "trot", "squat"])
    parser.add_argument("out", help="output .npz")
    parser.add_argument("--repeat", type=int, default=5, help="solves on fresh solvers (times of each)")
    parser.add_argument("--max-iter", type=int, default=100, help="FDDP iterations (crocoddyl's examples: 100)")
    parser.add_argument("--N", type=int, default=40, help="knots of the squat")
    parser.add_argument("--robots", default=None, help="example-robot-data's robots folder (default: installed)")
    args = parser.parse_args(argv)

    builds, solves, iterations, per_iteration = [], [], [], []
    first = None
    for _ in range(max(1, args.repeat)):
        started = time.perf_counter()
        legged, rmodel, joints, problem = squat(args.robots, args.N) if args.task == "squat" else \
            quadruped(args.task, args.robots)
        solver = crocoddyl.SolverFDDP(problem)
        builds.append(time.perf_counter() - started)
        x0 = problem.x0
        xs = [x0] * (problem.T + 1)
        us = problem.quasiStatic([x0] * problem.T)
        started = time.perf_counter()
        converged = solver.solve(xs, us, args.max_iter, False)
        solves.append(time.perf_counter() - started)
        iterations.append(solver.iter)
        per_iteration.append(solves[-1] / max(solver.iter, 1))
        if first is None:
            first = dict(knots(legged, rmodel, problem, solver), converged=converged, cost=solver.cost,
                         ffeas=solver.ffeas, stop=solver.stop)
    np.savez(args.out, **first, joints=np.array(joints), feet=np.array(legged.feet), build_times=np.array(builds),
             solve_times=np.array(solves), iterations=np.array(iterations), version=crocoddyl.__version__)
    print(f"crocoddyl {crocoddyl.__version__} {args.task}: converged={first['converged']} iterations={iterations} "
          f"cost={first['cost']:.6g} gaps={first['ffeas']:.2e} solve={np.round(solves, 4).tolist()} s "
          f"({np.median(per_iteration) * 1e3:.1f} ms an iteration)")


if __name__ == "__main__":
    main()
