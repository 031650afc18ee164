"""``pyoptc demo`` (and ``bash run.sh demo``): the main job on a model the package ships, told step by
step; it strings public functions together and must not compute anything they do not.

1. cross-check every algorithm C++ vs CasADi on the 7-DOF human arm,
2. plan a minimum-effort reach of its hand to head level (Hermite-Simpson collocation, IPOPT),
3. verify the plan with the C++ core (RNEA defect, open-loop rollout, bounds),
4. execute it in the C++ simulator under computed torque whose model has every mass 10 % too
   high (a model error), and open loop for comparison,
5. decompose the planned torques into inertial, velocity-product and gravity terms,
6. write the pictures (trajectory, torques, tracking), the GIF and the interactive HTML page.

The robot and the decomposition are named once, in :func:`demo_robot` and
:data:`pyoptc.viz.plots.decompose`.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .common import (Failure, Output, shipped_source, is_terminal, json_option, model_from_source,  # noqa: F401
                     model_source, out_dir)
from ..viz import plots


@dataclass(frozen=True)
class DemoRobot:
    """What the demo plans: a model (``source``: how solution.json rebuilds it, see
    pyoptc.cli.common.model_source / shipped_source), a start configuration (nq,) [rad], a frame
    and its goal position (3,) [m], horizon T [s], N intervals."""

    name: str
    source: dict
    start: tuple
    frame: str
    goal: tuple
    T: float = 2.0
    N: int = 40
    smoothness: float = 1.0  # weight of the integral of a^T a next to the effort


def demo_robot() -> DemoRobot:
    """The demo's robot: the shipped 7-DOF human arm (pyoptc.models.human_arm, a 1.75 m, 75 kg
    subject), reaching from the arm in the lap (shoulder flexion 15 deg, abduction 10, rotation
    30, elbow 75, pronation 60) to head level in front (the hand 0.45 m ahead of the shoulder,
    0.05 m to the right, 0.2 m up): the first activity of daily living of an exoskeleton study
    (examples/exoskeleton_adl.py)."""
    deg = np.pi / 180
    return DemoRobot("human_arm", shipped_source("human_arm"),
                     start=tuple(float(x) * deg for x in (15, 10, 30, 75, 60, 0, 0)), frame="hand",
                     goal=(0.45, -0.05, 0.20), T=1.5, N=40)


def register(subparsers, parents) -> None:
    p = subparsers.add_parser(
        "demo", parents=parents, help="the main job on a shipped 7-DOF arm (under a minute)",
        description=__doc__.split("\n\n")[0] + ": cross-check, plan, verify, execute with a model error, "
        "decompose the torques, write pictures, a GIF and an HTML page.")
    p.add_argument("--out", default="pyoptc-demo", metavar="DIR", help="output directory (default ./pyoptc-demo)")
    p.add_argument("--mismatch", type=float, default=0.1,
                   help="relative mass error of the controller's model (default 0.1)")
    p.add_argument("--frames", type=int, default=30, help="GIF frames (default 30)")
    json_option(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from .._core import frame_pose
    from ..analysis.consistency import crosscheck
    from ..sim.simulation import simulate
    from ..ocp import Problem
    from ..viz.progress import solve_with_progress
    from .plan import verify, write_plan_files
    from .simulate import execute

    started = time.perf_counter()
    out = Output(args)
    terminal = out.chatty and is_terminal()
    folder = out_dir(args.out)
    robot = demo_robot()
    model, _ = model_from_source(robot.source)
    name = robot.name
    out.say(f"pyoptc demo on the shipped {model.nv}-DOF arm '{name}' ({model.total_mass:.1f} kg, "
            f"{robot.source.get('urdf_path') or robot.source.get('shipped')})")

    report = crosscheck(model, samples=3, seed=0)
    compared = [row for row in report.rows if not row.skipped]
    worst = max(row.max_rel for row in compared)
    out.say(f"\n[1] C++ and CasADi agree on {len(compared)} algorithms (RNEA, ABA, CRBA, kinematics, energy, "
            f"Euler-Lagrange): {'PASSED' if report.passed else 'FAILED'}, worst relative error {worst:.1e}")
    if not report.passed:
        raise Failure("the cross-check failed:\n" + str(report))

    prob = Problem(model, N=robot.N, T=robot.T).start(np.array(robot.start))
    prob.goal(frame=robot.frame, position=np.array(robot.goal)).minimize_effort()
    prob.minimize_acceleration(robot.smoothness)
    sol = solve_with_progress(prob, progress=terminal, verbose=out.verbose, method="hermite-simpson")
    out.say(f"\n[2] planned '{robot.frame}' to {list(robot.goal)} m in {robot.T:g} s, minimum effort (+ smoothness), "
            f"within the model's limits:", sol.summary())
    if not sol.success:
        raise Failure(f"planning failed: {sol.message}")

    check, _ = verify(sol)
    goal_error = check.get("boundary_error", {}).get("goal_position", float("nan"))
    excess = max(check.get("bound_violation", {"none": float("nan")}).values())
    out.say(f"\n[3] verified with the C++ core: RNEA defect {check['rnea_defect']:.1e} N m at "
            f"{len(sol.points()['t'])} collocation points, {robot.frame} {goal_error * 1e3:.1e} mm from the goal, "
            f"bounds exceeded by at most {excess:.1e}; an open-loop rollout drifts {check['rollout_q_error']:.2g} rad")

    _, wrong = model_from_source(robot.source, mass_scale=1.0 + args.mismatch)
    steps = round(sol.T / 1e-3)
    ref = sol.sample(np.linspace(0.0, sol.T, steps + 1))
    dt = sol.T / steps
    run_ct = execute(model, wrong, ref, sol.q[0], sol.v[0], dt, "computed-torque", 400.0, progress=terminal)
    try:
        open_loop = simulate(model, sol.q[0], sol.v[0], dt=dt, steps=steps, torque=ref.tau, interpolation="linear")
        err_ol = float(np.abs(open_loop.q - ref.q).max())
    except ValueError:  # the open-loop motion diverged
        err_ol = float("inf")
    err_ct = float(np.abs(run_ct.q - ref.q).max())
    tool_ct = frame_pose(model, run_ct.q[-1], robot.frame)[:3, 3]
    miss = float(np.linalg.norm(tool_ct - np.array(robot.goal)))
    out.say(f"\n[4] executed at 1 kHz in the C++ simulator, the controller's model {args.mismatch:+.0%} in every mass: "
            f"computed torque tracks within {err_ct:.1e} rad ({robot.frame} ends {miss * 1e3:.2g} mm from the goal); "
            f"the planned torques without feedback drift {err_ol:.2g} rad")

    pts = sol.points()
    parts = plots.decompose(model, pts["q"], pts["v"], pts["a"])
    peaks = {term: float(np.abs(value).max()) for term, value in parts.items()}
    rebuilt = float(np.abs(sum(parts.values()) - pts["tau"]).max())
    dynamic = sum(value for term, value in parts.items() if term != "gravity")
    gravity_wins = [name for j, name in enumerate(sol.joint_names)
                    if np.abs(parts["gravity"][:, j]).max() > np.abs(dynamic[:, j]).max()]
    out.say(f"\n[5] torque decomposition tau = M a + C v + g at the collocation points (the sum rebuilds tau to "
            f"{rebuilt:.1e} N m): peaks " + ", ".join(f"{k} {v:.3g}" for k, v in peaks.items()) + " N m; "
            f"gravity's peak exceeds that of the rest at {len(gravity_wins)} of {len(sol.joint_names)} joints "
            f"({', '.join(gravity_wins) or 'none'})")

    files = write_plan_files(sol, robot.source, check, folder, effector=robot.frame,
                             frames=args.frames, progress=terminal, title=f"{name}: planned reach")
    files["tracking"] = plots.plot_tracking(
        run_ct.t, run_ct.q, ref.q, run_ct.tau, sol.joint_names, folder / "tracking.png", np.asarray(model.effort_limit),
        title=f"computed torque, controller model {args.mismatch:+.0%} mass")
    elapsed = time.perf_counter() - started
    out.say("\n[6] wrote:", *(f"    {what:9s} {path}" for what, path in files.items()),
            f"\nopen {files.get('html')} in a browser (play, scrub, drag to rotate). Total {elapsed:.1f} s.")
    out.summary = {"model": name, "source": robot.source.get("urdf_path") or robot.source.get("shipped"), "crosscheck_passed": report.passed,
                   "crosscheck_worst_rel": worst, "success": sol.success, "cost": sol.cost,
                   "iterations": sol.iterations, "solve_time": sol.solve_time,
                   "verification": check, "mismatch": args.mismatch,
                   "tracking_error_computed_torque": err_ct, "tracking_error_open_loop": err_ol,
                   "tool_miss": miss, "torque_peaks": peaks, "decomposition_residual": rebuilt, "gravity_dominated_joints": gravity_wins,
                   "files": {k: str(v) for k, v in files.items()}, "time": elapsed}
    out.finish()
    return 0
