"""``pyoptc plan ROBOT.urdf``: a minimum-effort point-to-point motion by direct collocation
(pyoptc.ocp), verified with the C++ core, saved (JSON + CSV), plotted and animated. It sets up the
problem from the command line and writes the files; it must not reach into the OCP's internals.

The solution JSON is :meth:`pyoptc.ocp.Solution.to_dict` (the plan and its robot, which ``pyoptc verify``
and ``pyoptc simulate`` read) plus ``"model"`` (the URDF's path, text and hash, the floating-base flag,
the locked joints: where the robot came from), ``"problem"`` (start, goal) and ``"verification"`` (the
C++ checks and their verdict). Exit status 1 when the solver fails or the plan fails its verification.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from .common import (Failure, Output, UsageError, configuration, is_terminal, json_option, load_model,
                     locked_joints, mesh_options, model_source, number, one_line, out_dir, visual_geometry,
                     write_json)
from ..ocp.methods import DEFAULT_METHOD, METHODS
from ..viz import plots



def register(subparsers, parents) -> None:
    p = subparsers.add_parser(
        "plan", parents=parents, help="plan a minimum-effort motion of a URDF robot (IPOPT)",
        description="Plan a motion from --start to --goal (a configuration, and/or a frame at a position) "
        "minimizing the integral of tau^T tau (+ --smoothness * a^T a), within the URDF's position, velocity and effort limits; "
        "verify it with the C++ core; write the solution (JSON, CSV), plots and an animation (GIF, HTML). "
        "Exit status 0 when solved, 1 when the solver fails, 2 on bad input.",
        epilog="Configurations (--start, --goal): 'neutral' (0 within the limits), 'random' (see --seed), "
        "'NAME=VALUE,...' (neutral with these joints set) or one number per moving joint [rad | m]. "
        "Example: pyoptc plan arm.urdf --start neutral --goal-frame tool --goal-xyz 0.4 0.3 0.5 --time 2")
    p.add_argument("urdf", help="URDF file")
    p.add_argument("--start", nargs="+", default=["neutral"], metavar="Q",
                   help="start configuration, at rest (default: neutral)")
    p.add_argument("--goal", nargs="+", metavar="Q", help="goal configuration, at rest")
    p.add_argument("--goal-frame", metavar="NAME", help="frame to bring to --goal-xyz (a URDF link)")
    p.add_argument("--goal-xyz", nargs=3, metavar=("X", "Y", "Z"), help="goal position of --goal-frame [m]")
    horizon = p.add_mutually_exclusive_group()
    horizon.add_argument("--time", metavar="T", default="2.0", help="duration [s] (default 2)")
    horizon.add_argument("--free-time", nargs=2, metavar=("TMIN", "TMAX"),
                         help="free duration in [TMIN, TMAX] s, with --time-weight * T added to the cost")
    p.add_argument("--time-weight", default="1.0", metavar="W", help="weight of T with --free-time (default 1)")
    p.add_argument("--smoothness", default="0.1", metavar="W",
                   help="weight of the integral of a^T a next to the effort (keeps light joints such as a wrist "
                   "roll from swinging freely; 0: minimum effort only; default 0.1)")
    p.add_argument("--method", choices=METHODS, default=DEFAULT_METHOD,
                   help=f"discretization (default {DEFAULT_METHOD}; multiple-shooting: exact contacts, its own interior point and SQP)")
    p.add_argument("-N", dest="N", default="50", metavar="N", help="number of intervals (default 50)")
    p.add_argument("--lock", action="append", metavar="JOINT=VALUE",
                   help="hold a joint at a position [rad | m] (repeatable)")
    p.add_argument("--seed", type=int, default=0, help="seed of 'random' configurations (default 0)")
    p.add_argument("--out", default="pyoptc-plan", metavar="DIR", help="output directory (default ./pyoptc-plan)")
    p.add_argument("--frames", type=int, default=30, help="GIF frames (default 30)")
    p.add_argument("--no-animation", action="store_true", help="skip the GIF and the HTML page")
    mesh_options(p)
    json_option(p)
    p.set_defaults(func=run)


def _integer(text: str, what: str, minimum: int) -> int:
    try:
        value = int(text)
    except ValueError:
        raise UsageError(f"{what}: {text!r} is not an integer") from None
    if value < minimum:
        raise UsageError(f"{what} must be >= {minimum}, got {value}")
    return value


def build_problem(args, model):
    """The pyoptc.ocp.Problem the options describe (UsageError/ValueError naming a bad option)."""
    from ..ocp import Problem

    N = _integer(args.N, "-N", 1)
    if args.free_time:
        t_min, t_max = (number(x, "--free-time") for x in args.free_time)
        if not 0 <= t_min <= t_max:
            raise UsageError(f"--free-time: need 0 <= TMIN <= TMAX, got {t_min:g} {t_max:g}")
        T = (t_min, t_max)
    else:
        T = number(args.time, "--time")
        if T <= 0:
            raise UsageError(f"--time must be > 0 s, got {T:g}")
    locks = locked_joints(args.lock, model)
    prob = Problem(model, N=N, T=T, locked_joints=locks)
    reduced = prob.reduced_model
    rng = np.random.default_rng(args.seed)
    q0 = configuration(args.start, reduced, "--start", rng)
    try:
        prob.start(q0)
    except ValueError as e:
        raise UsageError(f"--start: {e}; choose a start within the joint limits (pyoptc info shows them)") from None
    if args.goal_frame is None and args.goal_xyz is not None:
        raise UsageError("--goal-xyz needs --goal-frame NAME (the frame to bring there)")
    if args.goal_frame is not None and args.goal_xyz is None:
        raise UsageError("--goal-frame needs --goal-xyz X Y Z")
    if args.goal is None and args.goal_frame is None:
        raise UsageError("no goal: give --goal Q... and/or --goal-frame NAME --goal-xyz X Y Z")
    if args.goal_frame is not None and not model.has_frame(args.goal_frame):
        raise UsageError(f"--goal-frame: unknown frame {args.goal_frame!r}; frames: {', '.join(model.frame_names)}")
    qg = None if args.goal is None else configuration(args.goal, reduced, "--goal", rng)
    xyz = None if args.goal_xyz is None else np.array([number(x, "--goal-xyz") for x in args.goal_xyz])
    prob.goal(qg, frame=args.goal_frame, position=xyz)
    hints = prob.diagnose()
    if qg is not None:  # |q_goal - q_start| <= v_max T is necessary
        distance = np.abs(qg - q0)
        need = np.divide(distance, prob.bounds.v_max, out=np.zeros_like(distance), where=distance > 0)
        slow = np.flatnonzero(need > prob.t_max * (1 + 1e-9))
        hints += [f"{prob.joint_names[i]} must move {distance[i]:.4g} rad in {prob.t_max:g} s at most "
                  f"{prob.bounds.v_max[i]:.4g} rad/s: give a time of at least {need[i]:.3g} s" for i in slow]
    if hints:
        raise UsageError(f"the goal cannot be reached: {'; '.join(hints)}")
    prob.minimize_effort()
    smoothness = number(args.smoothness, "--smoothness")
    if smoothness < 0:
        raise UsageError(f"--smoothness must be >= 0, got {smoothness:g}")
    if smoothness > 0:
        prob.minimize_acceleration(smoothness)
    if prob.free_time:
        weight = number(args.time_weight, "--time-weight")
        if weight < 0:
            raise UsageError(f"--time-weight must be >= 0, got {weight:g}")
        prob.minimize_time(weight)
    return prob


def verify(sol) -> tuple[dict, str]:
    """The plan checked with the C++ core (Solution.verify) as (JSON-ready summary, one readable line).
    An open-loop rollout that diverges (an unstable motion without feedback) reports an infinite drift."""
    check = sol.verify()
    return ({"passed": check.passed, "failures": check.failures, "rnea_defect": check.rnea_defect,
             "defect": check.defect, "rollout_q_error": check.rollout_q_error,
             "rollout_v_error": check.rollout_v_error, "collocation_error": float(check.collocation_error.sum()),
             "bound_violation": check.bound_violation, "boundary_error": check.boundary_error,
             "between": {k: {"amount": e.amount, "relative": e.relative, "t": e.t, "where": e.where}
                         for k, e in check.between.items()}}, str(check))


def solution_document(sol, source: dict, check: dict | None = None) -> dict:
    """What ``solution.json`` holds (see the module docstring)."""
    goal = sol.goal
    problem = None
    if sol.start is not None:  # (a solve's own data; a loaded solution has none)
        problem = {"joint_names": sol.joint_names, "start_q": sol.start[0], "start_v": sol.start[1],
                   "goal_q": None if goal is None else goal.q,
                   "goal_frame": None if goal is None or goal.target is None else goal.target.frame,
                   "goal_position": None if goal is None or goal.target is None else goal.target.position}
    return {**sol.to_dict(), "model": source, "problem": problem,
            "verification": check}


def load_solution(path: str):
    """(Solution, document, full model, reduced model) of a solution JSON (``pyoptc plan``'s, or
    Solution.to_json's): the model is the one the file carries (pyoptc.ocp.Solution.from_json)."""
    from .._files import read_text
    from ..ocp import Solution
    from .common import model_from_source

    p = Path(path)
    if not p.is_file():
        raise UsageError(f"{path}: no such file (give a solution.json written by 'pyoptc plan' or Solution.to_json)")
    try:
        doc = json.loads(read_text(p, "solution file"))  # (a regular file of at most 64 MiB)
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise UsageError(f"{path}: not a JSON file ({e})") from None
    try:
        if isinstance(doc, dict) and "model" in doc:  # (the entry 'pyoptc plan' writes: data, checked as such)
            model_from_source(doc["model"])
        sol = Solution.from_dict(doc, base_dir=p.parent)
    except ValueError as e:
        raise UsageError(f"{path}: not a usable plan: {one_line(e)}") from None
    if sol.model is None:
        raise UsageError(f"{path}: the plan carries no model (save it with Solution.to_json or 'pyoptc plan')")
    return sol, doc, sol.full_model, sol.model


def goal_point(doc_problem: dict | None, model, q_final, effector: str) -> np.ndarray:
    """The goal to draw: the goal position if one was given, else the effector at the final configuration."""
    from .._core import frame_pose

    if doc_problem and doc_problem.get("goal_position") is not None:
        return np.asarray(doc_problem["goal_position"], dtype=float)
    return frame_pose(model, q_final, effector)[:3, 3]


def write_plan_files(sol, source: dict, check: dict | None, out: Path, *, effector: str | None, frames: int = 30,
                     animation: bool = True, progress: bool = False, title: str = "", geometry=None) -> dict[str, Path]:
    """solution.json, solution.csv, trajectory.png (q, v, tau vs limits), torques.png (decomposition),
    and motion.gif / motion.html in ``out`` (with the meshes of ``geometry``, a RobotGeometry, when given).
    Returns {what: path}."""
    from ..viz.animation import effector_frame
    from ..viz.html_viewer import efforts

    model = sol.model
    files = {"json": out / "solution.json", "csv": out / "solution.csv", "plot": out / "trajectory.png"}
    doc = solution_document(sol, source, check)
    write_json(files["json"], doc)
    sol.to_csv(files["csv"])
    sol.plot(files["plot"])
    if not sol.success:
        return files
    pts = sol.points()  # where the dynamics hold exactly (between them tau is interpolated)
    parts = plots.decompose(model, pts["q"], pts["v"], pts["a"], pts["contact_forces"])
    columns, names, units = efforts(model, sol.v_names)  # (the actuated joints, under their own names)
    limits = np.asarray(model.effort_limit)[columns]
    files["torques"] = plots.plot_decomposition(pts["t"], {k: x[:, columns] for k, x in parts.items()},
                                                pts["tau"][:, columns], names, out / "torques.png", limits, title, units)
    if animation:
        effector = effector or effector_frame(model)
        anim = sol.sample(np.linspace(0.0, sol.T, 121))
        goal = goal_point(doc["problem"], model, sol.q[-1], effector)
        files["gif"], files["html"] = plots.write_animation(
            sol.full_model, anim.t, sol.full_q(anim.q), pts["t"], pts["tau"][:, columns], names, out, "motion",
            effector=effector, goal=goal, title=title, frames=frames, progress=progress, effort_limit=limits,
            units=units, geometry=geometry, meshes=False if geometry is None else None)
    return files


def run(args) -> int:
    from ..viz.progress import solve_with_progress

    out = Output(args)
    if args.frames < 2:
        raise UsageError(f"--frames must be >= 2, got {args.frames}")
    model, xml = load_model(args.urdf)
    prob = build_problem(args, model)
    folder = out_dir(args.out)
    out.say(prob.describe())
    started = time.perf_counter()
    sol = solve_with_progress(prob, progress=out.chatty and is_terminal(), verbose=out.verbose, method=args.method)
    out.say(sol.summary())
    check = None
    if np.all(np.isfinite(sol.q)):
        check, text = verify(sol)
        out.say(f"verified with the C++ core: {text}")
    source = model_source(args.urdf, xml, locked=prob.locked_joints)
    files = write_plan_files(sol, source, check, folder, effector=args.goal_frame, frames=args.frames,
                             animation=not args.no_animation, progress=out.chatty and is_terminal(),
                             title=f"{Path(args.urdf).stem}", geometry=visual_geometry(args, args.urdf))
    out.say("wrote " + ", ".join(str(p) for p in files.values()))
    out.summary = {"success": sol.success, "status": sol.status, "message": sol.message, "cost": sol.cost,
                   "iterations": sol.iterations, "solve_time": sol.solve_time, "T": sol.T, "N": sol.N,
                   "method": sol.method, "joint_names": sol.joint_names,
                   "verification": check,
                   "files": {k: str(v) for k, v in files.items()}, "time": time.perf_counter() - started}
    out.finish()
    if not sol.success:
        what = "the plan fails its verification" if sol.status == "Verification_Failed" else "the solver did not succeed"
        raise Failure(f"{what}: {sol.status}: {sol.message} (the plan is in {files['json']})")
    return 0
