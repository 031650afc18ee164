"""The Solo12 jump of examples/legged_common.py written with crocoddyl (box-FDDP, contact models).

Run by benchmarks/bench_legged.py in crocoddyl's own virtual environment (crocoddyl's wheel pins
example-robot-data 5, pyoptc's environment has 6): writes the solution and its timing to an .npz
that bench_legged.py checks with pyoptc's C++ core, like pyoptc's own solutions.

    .venv-croc/bin/python benchmarks/croc_solo12_jump.py OUT.npz [--N 50] [--robots DIR]

The structure is crocoddyl's multi-contact formulation (its quadruped gait examples): a shooting
problem of Euler-integrated contact forward-dynamics action models (3D point contacts held by an
acceleration constraint with Baumgarte gains), a friction-cone residual under a quadratic-barrier
activation (a penalty: crocoddyl has no hard path constraints), an impulse model at touch-down
(an instantaneous velocity change) with foot-placement costs, and a terminal cost on the base.
The control is the joint torque, bounded by the URDF effort limits (box-FDDP). Costs (weights
chosen here, not crocoddyl's): effort integral |tau|^2 dt, 1e-3 integral sum |f|^2 dt, a posture
and velocity regularization (DDP needs one: no acceleration cost as in pyoptc's problem), the cone
penalty (1e3), the foot placement at landing (1e5) and the base goal at rest (1e5). The two
objectives differ: bench_legged.py compares the effort integral |tau|^2 dt of both motions.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import pinocchio as pin
import crocoddyl

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
from legged_common import JUMP_LENGTH, MU, in_contact, solo12_jump, standing_configuration  # noqa: E402


def build(N: int, robots=None):
    legged = solo12_jump(robots)
    rmodel = pin.buildModelFromUrdf(str(legged.urdf), pin.JointModelFreeFlyer())
    rdata = rmodel.createData()
    joints = [rmodel.names[i] for i in range(2, rmodel.njoints)]

    def foot_height(q, foot):
        pin.framesForwardKinematics(rmodel, rdata, q)
        return rdata.oMf[rmodel.getFrameId(foot)].translation[2]

    q0 = standing_configuration(legged, joints, foot_height)
    x0 = np.concatenate([q0, np.zeros(rmodel.nv)])
    pin.framesForwardKinematics(rmodel, rdata, q0)
    feet = {foot: rmodel.getFrameId(foot) for foot in legged.feet}
    foot0 = {foot: rdata.oMf[i].translation.copy() for foot, i in feet.items()}

    state = crocoddyl.StateMultibody(rmodel)
    actuation = crocoddyl.ActuationModelFloatingBase(state)
    nu = actuation.nu
    dt = legged.T / N
    # posture regularization: base orientation, joints and all velocities (base position free)
    weights = np.concatenate([[0.0] * 3, [10.0] * 3, [0.1] * (rmodel.nv - 6), [1.0] * rmodel.nv])
    posture = crocoddyl.CostModelResidual(
        state, crocoddyl.ActivationModelWeightedQuad(weights ** 2), crocoddyl.ResidualModelState(state, x0, nu))

    def contact_model(support, terminal=False, base_goal=None):
        contacts = crocoddyl.ContactModelMultiple(state, nu)
        costs = crocoddyl.CostModelSum(state, nu)
        for foot in support:
            contacts.addContact(foot, crocoddyl.ContactModel3D(
                state, feet[foot], np.zeros(3), pin.LOCAL_WORLD_ALIGNED, nu, np.array([0.0, 50.0])))
            cone = crocoddyl.FrictionCone(np.eye(3), MU, 4, False)
            costs.addCost(foot + "_cone", crocoddyl.CostModelResidual(
                state, crocoddyl.ActivationModelQuadraticBarrier(crocoddyl.ActivationBounds(cone.lb, cone.ub)),
                crocoddyl.ResidualModelContactFrictionCone(state, feet[foot], cone, nu, True)), 1e3)
            # 1e-3 integral |f|^2 dt (crocoddyl's cost is 1/2 w |r|^2)
            costs.addCost(foot + "_force", crocoddyl.CostModelResidual(
                state, crocoddyl.ResidualModelContactForce(state, feet[foot], pin.Force.Zero(), 3, nu, True)), 2e-3)
        costs.addCost("posture", posture, 1.0)
        if not terminal:  # effort: integral |tau|^2 dt
            costs.addCost("effort", crocoddyl.CostModelResidual(state, crocoddyl.ResidualModelControl(state, nu)), 2.0)
        if base_goal is not None:
            costs.addCost("base", crocoddyl.CostModelResidual(state, crocoddyl.ResidualModelFramePlacement(
                state, rmodel.getFrameId(legged.base), base_goal, nu)), 1e5)
            costs.addCost("rest", crocoddyl.CostModelResidual(state, crocoddyl.ActivationModelWeightedQuad(
                np.concatenate([np.zeros(rmodel.nv), np.ones(rmodel.nv)])),
                crocoddyl.ResidualModelState(state, x0, nu)), 1e5)
        dmodel = crocoddyl.DifferentialActionModelContactFwdDynamics(state, actuation, contacts, costs, 0.0, True)
        return crocoddyl.IntegratedActionModelEuler(dmodel, 0.0 if terminal else dt)

    def impulse_model():
        impulses = crocoddyl.ImpulseModelMultiple(state)
        costs = crocoddyl.CostModelSum(state, 0)
        for foot in legged.feet:
            impulses.addImpulse(foot, crocoddyl.ImpulseModel3D(state, feet[foot], pin.LOCAL_WORLD_ALIGNED))
            target = foot0[foot] + [JUMP_LENGTH, 0.0, 0.0]
            costs.addCost(foot + "_land", crocoddyl.CostModelResidual(
                state, crocoddyl.ResidualModelFrameTranslation(state, feet[foot], target, 0)), 1e5)
        costs.addCost("posture", crocoddyl.CostModelResidual(
            state, crocoddyl.ActivationModelWeightedQuad(weights ** 2), crocoddyl.ResidualModelState(state, x0, 0)), 1.0)
        return crocoddyl.ActionModelImpulseFwdDynamics(state, impulses, costs)

    t = np.arange(N) * dt
    # node k's controls and contact forces act on [t_k, t_k + dt]: a stance node if that interval is
    # in a contact phase (its midpoint is), as pyoptc's phases hold the collocation points inside
    stance = in_contact(legged, t + dt / 2)
    landing = next(k for k in range(1, N) if stance[k] and not stance[k - 1])
    goal = pin.SE3(np.eye(3), q0[:3] + [JUMP_LENGTH, 0.0, 0.0])
    models, times = [], []
    for k in range(N):
        if k == landing:
            models.append(impulse_model())
            times.append(t[k])
        models.append(contact_model(legged.feet if stance[k] else ()))
        times.append(t[k])
    terminal = contact_model(legged.feet, terminal=True, base_goal=goal)
    times.append(legged.T)
    problem = crocoddyl.ShootingProblem(x0, models, terminal)
    return legged, rmodel, joints, problem, np.array(times), landing, x0


def world_force(rmodel, rdata, data, foot) -> np.ndarray:
    """Force (3,) of a contact/impulse datum in world axes (crocoddyl's fext: at the parent joint,
    joint axes)."""
    joint = rmodel.frames[rmodel.getFrameId(foot)].parentJoint
    return rdata.oMi[joint].rotation @ data.fext.linear


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out", help="output .npz")
    parser.add_argument("--N", type=int, default=50)
    parser.add_argument("--max-iter", type=int, default=200)
    parser.add_argument("--robots", default=None, help="example-robot-data's robots folder (default: installed)")
    args = parser.parse_args(argv)

    t0 = time.perf_counter()
    legged, rmodel, joints, problem, times, landing, x0 = build(args.N, args.robots)
    solver = crocoddyl.SolverBoxFDDP(problem)
    solver.th_stop = 1e-9
    build_time = time.perf_counter() - t0
    xs = [x0] * (problem.T + 1)
    us = problem.quasiStatic([x0] * problem.T)
    t0 = time.perf_counter()
    converged = solver.solve(xs, us, args.max_iter, False)
    solve_time = time.perf_counter() - t0

    nq, nv = rmodel.nq, rmodel.nv
    rdata = rmodel.createData()
    K = len(solver.xs)
    q = np.array([x[:nq] for x in solver.xs])
    v = np.array([x[nq:] for x in solver.xs])
    a = np.full((K, nv), np.nan)
    tau = np.full((K, nv - 6), np.nan)
    forces = np.zeros((K, len(legged.feet), 3))
    impulse = np.zeros((len(legged.feet), 3))
    for k, (model, data) in enumerate(zip(problem.runningModels, problem.runningDatas)):
        pin.forwardKinematics(rmodel, rdata, q[k])
        if isinstance(model, crocoddyl.ActionModelImpulseFwdDynamics):
            for i, foot in enumerate(legged.feet):
                impulse[i] = world_force(rmodel, rdata, data.multibody.impulses.impulses[foot], foot)
            continue
        a[k] = data.differential.xout
        tau[k] = solver.us[k]
        for i, foot in enumerate(legged.feet):
            if foot in data.differential.multibody.contacts.contacts.todict():
                forces[k, i] = world_force(rmodel, rdata, data.differential.multibody.contacts.contacts[foot], foot)
    np.savez(args.out, t=times, q=q, v=v, a=a, tau=tau, forces=forces, impulse=impulse, impulse_node=landing,
             joints=np.array(joints), feet=np.array(legged.feet), build_time=build_time, solve_time=solve_time,
             iterations=solver.iter, cost=solver.cost, converged=converged, ffeas=solver.ffeas,
             stop=solver.stop, version=crocoddyl.__version__)
    print(f"crocoddyl {crocoddyl.__version__}: converged={converged} iter={solver.iter} cost={solver.cost:.6g} "
          f"gaps={solver.ffeas:.2e} build={build_time:.3f}s solve={solve_time:.3f}s")


if __name__ == "__main__":
    main()
