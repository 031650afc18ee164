"""``pyoptc simulate SOLUTION.json``: execute a saved plan in the C++ simulator (RK4, one
controller step every dt) and report how well it is tracked. It reads the file, runs pyoptc.simulate
and writes the report; it must not step the dynamics itself.

The simulated robot is the plan's model; with ``--mismatch E`` the controller's model has every
link's mass and inertia scaled by (1 + E) (a model error the feedback has to absorb).
Controllers: ``computed-torque`` (tau = M(q)(a_ref + Kp e + Kd de) + h(q, v), from the
controller's model), ``pd`` (gravity compensation from the controller's model plus PD on the
plan: PDGravity, with Kp = kp m_j and Kd = 2 sqrt(kp) m_j, m_j the joint's smallest effective
inertia 1 / (M^-1)_jj along the plan, so that kp [1/s^2] means about the same for both), ``open-loop`` (the planned tau(t), no feedback).
A contact plan runs in the contact simulator instead (pyoptc.cli.simulate_contacts: ``pd-feedforward``).
"""
from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from ..model.locking import lock_joints
from ..model.rebuild import scale_masses
from .common import (Failure, Output, UsageError, finish, is_terminal, json_option, mesh_options, number, one_line,
                     out_dir, source_urdf, visual_geometry)
from ..viz import plots

CONTROLLERS = ("computed-torque", "pd", "open-loop")
CHUNK = 2000  # steps per C++ call when a progress bar is shown


def register(subparsers, parents) -> None:
    p = subparsers.add_parser(
        "simulate", parents=parents, help="execute a saved plan in the C++ simulator",
        description="Execute the plan of a solution.json written by 'pyoptc plan' in the C++ simulator "
        "(RK4) under a controller, report the tracking error, write plots and the animation. "
        "Exit status 0 on success, 1 if the simulation diverges or --max-error is exceeded, 2 on bad input.")
    p.add_argument("solution", help="solution.json written by 'pyoptc plan'")
    p.add_argument("--controller", choices=CONTROLLERS + ("pd-feedforward",), default=None,
                   help="feedback law (default computed-torque; a contact plan: pd-feedforward, the planned torques "
                   "plus joint PD in the contact simulator, its only one)")
    p.add_argument("--dt", default="1e-3", help="control period and integration step [s] (default 1e-3)")
    p.add_argument("--mismatch", default="0", metavar="E",
                   help="relative mass/inertia error of the controller's model, e.g. 0.1 (default 0)")
    p.add_argument("--kp", default=None, help="stiffness [1/s^2] (default 400, a contact plan 2500; damping "
                   "critical: 2 sqrt(kp); pd scales both by each joint's effective inertia)")
    p.add_argument("--max-error", default=None, metavar="RAD",
                   help="fail (exit status 1) when max |q - q_plan| exceeds this (a contact plan: when the base "
                   "ends farther than this [m] from the plan's end)")
    p.add_argument("--out", default=None, metavar="DIR", help="output directory (default: the solution's)")
    p.add_argument("--frames", type=int, default=30, help="GIF frames (default 30)")
    p.add_argument("--no-animation", action="store_true", help="skip the GIF and the HTML page")
    mesh_options(p)
    json_option(p)
    p.set_defaults(func=run)


def torque_source(controller: str, model, ref, kp: float, k0: int = 0, k1: int | None = None):
    """(controller, torque table) for steps k0..k1 of the reference ``ref`` (a Sample on the step grid)."""
    from .._core import crba
    from ..sim.control import ComputedTorque, PDGravity

    s = slice(k0, None if k1 is None else k1 + 1)
    if controller == "computed-torque":
        return ComputedTorque(model, ref.q[s], ref.v[s], ref.a[s], kp=kp), None
    if controller == "pd":
        # each joint's smallest effective inertia 1 / (M^-1)_jj along the plan: the same kp [1/s^2]
        # per joint as computed torque where the joints decouple, and a stable digital loop where not
        M = crba(model, ref.q[:: max(1, len(ref.q) // 50)])
        inertia = (1.0 / np.diagonal(np.linalg.inv(M), axis1=1, axis2=2)).min(axis=0)
        return PDGravity(model, ref.q[s], ref.v[s], kp=kp * inertia, kd=2.0 * math.sqrt(kp) * inertia), None
    return None, ref.tau[s]


def execute(plant, controller_model, ref, q0, v0, dt: float, controller: str, kp: float, progress: bool = False):
    """Simulate ``plant`` from (q0, v0) for len(ref.t) - 1 steps of dt under ``controller``. With
    ``progress``, in chunks of CHUNK steps under a tqdm bar (the same steps: the references are
    indexed by step). Returns the SimulationResult (concatenated)."""
    from ..sim.simulation import SimulationResult, simulate

    steps = len(ref.t) - 1
    if not progress or steps <= CHUNK:
        ctrl, torque = torque_source(controller, controller_model, ref, kp)
        try:
            return simulate(plant, q0, v0, dt=dt, steps=steps, controller=ctrl, torque=torque,
                            interpolation="linear", method="rk4")
        except ValueError as e:  # the inputs are checked: this is the simulation failing
            raise Failure(f"{one_line(e)} (or lower --kp)") from None
    from tqdm import tqdm

    pieces, q, v = [], q0, v0
    with tqdm(total=steps, desc="simulating", unit="step", leave=False) as bar:
        for k0 in range(0, steps, CHUNK):
            k1 = min(k0 + CHUNK, steps)
            ctrl, torque = torque_source(controller, controller_model, ref, kp, k0, k1)
            try:
                run = simulate(plant, q, v, dt=dt, steps=k1 - k0, controller=ctrl, torque=torque,
                               interpolation="linear", method="rk4")
            except ValueError as e:
                raise Failure(f"{one_line(e)} (or lower --kp)") from None
            pieces.append(run)
            q, v = run.q[-1], run.v[-1]
            bar.update(k1 - k0)
    cat = lambda name: np.concatenate([getattr(p, name)[:-1] for p in pieces] + [getattr(pieces[-1], name)[-1:]])  # noqa: E731
    return SimulationResult(t=np.arange(steps + 1) * dt, q=cat("q"), v=cat("v"), a=cat("a"), tau=cat("tau"),
                            energy=cat("energy"), method="rk4")


def run(args) -> int:
    from .plan import goal_point, load_solution

    out = Output(args)
    dt = number(args.dt, "--dt")
    mismatch = number(args.mismatch, "--mismatch")
    if dt <= 0:
        raise UsageError(f"--dt must be > 0 s, got {dt:g}")
    if mismatch <= -1:
        raise UsageError(f"--mismatch must be > -1 (masses scaled by 1 + E), got {mismatch:g}")
    kp = None if args.kp is None else number(args.kp, "--kp")
    if kp is not None and kp <= 0:
        raise UsageError(f"--kp must be > 0, got {kp:g}")
    max_error = None if args.max_error is None else number(args.max_error, "--max-error")
    sol, doc, full, plant = load_solution(args.solution)
    if not sol.success:
        raise UsageError(f"{args.solution}: the plan was not solved ({sol.status}); simulate a solved plan")
    geometry = visual_geometry(args, source_urdf(doc.get("model")))  # (None with --no-animation)
    if sol.contacts:
        from .simulate_contacts import run_contact_plan

        if dt > sol.T:
            raise UsageError(f"--dt {dt:g} s is longer than the plan ({sol.T:g} s)")
        return run_contact_plan(args, out, sol, plant, out_dir(args.out or str(Path(args.solution).parent)), dt, kp,
                                max_error, geometry)
    if args.controller == "pd-feedforward":
        raise UsageError("--controller pd-feedforward is for contact plans; this plan has none (use computed-torque, "
                         "pd or open-loop)")
    args.controller = args.controller or "computed-torque"
    kp = 400.0 if kp is None else kp
    if dt > sol.T:
        raise UsageError(f"--dt {dt:g} s is longer than the plan ({sol.T:g} s)")
    folder = out_dir(args.out or str(Path(args.solution).parent))
    controller_model = lock_joints(scale_masses(full, 1.0 + mismatch), sol.locked_joints) if mismatch else plant
    steps = max(1, round(sol.T / dt))
    dt = sol.T / steps
    ref = sol.sample(np.linspace(0.0, sol.T, steps + 1))
    out.say(f"executing the {sol.T:g} s plan of {args.solution}: {args.controller} every {dt * 1e3:g} ms, "
            f"controller model masses x {1 + mismatch:g}")
    started = time.perf_counter()
    run_ = execute(plant, controller_model, ref, sol.q[0], sol.v[0], dt, args.controller, kp,
                   progress=out.chatty and is_terminal())
    elapsed = time.perf_counter() - started
    finite = bool(np.all(np.isfinite(run_.q)))
    error = np.abs(run_.q - ref.q)
    max_err = float(error.max()) if finite else math.inf
    tau_max = np.asarray(plant.effort_limit)
    over = np.abs(run_.tau) - np.where(tau_max > 0, tau_max, np.inf)
    stem = f"simulation_{args.controller}"
    summary = {"controller": args.controller, "dt": dt, "steps": steps, "mismatch": mismatch, "kp": kp,
               "finite": finite, "max_tracking_error": max_err, "final_tracking_error": float(error[-1].max()),
               "rms_tracking_error": float(np.sqrt(np.mean(error ** 2))) if finite else math.inf,
               "max_effort_excess": float(max(over.max(), 0.0)) if finite else math.inf,
               "wall_time": elapsed}
    effector = (doc.get("problem") or {}).get("goal_frame")
    from ..viz.animation import effector_frame
    from ..viz.html_viewer import efforts
    from .._core import frame_pose

    effector = effector or effector_frame(plant)
    goal = goal_point(doc.get("problem"), plant, sol.q[-1], effector)
    if finite:
        summary["final_effector_error"] = float(np.linalg.norm(frame_pose(plant, run_.q[-1], effector)[:3, 3] - goal))
    out.say(f"max |q - q_plan| = {max_err:.3g} rad (final {summary['final_tracking_error']:.3g}, "
            f"rms {summary['rms_tracking_error']:.3g}); {effector} ends "
            f"{summary.get('final_effector_error', math.inf) * 1e3:.3g} mm from the goal; "
            f"effort above the limits by {summary['max_effort_excess']:.3g} N m; {elapsed * 1e3:.0f} ms in C++")
    files = {}
    if finite:
        files["plot"] = plots.plot_tracking(run_.t, run_.q, ref.q, run_.tau, sol.joint_names, folder / f"{stem}.png",
                                               tau_max, title=f"{args.controller}, model error {mismatch:+.0%}")
        if not args.no_animation:
            idx = np.unique(np.linspace(0, steps, min(steps + 1, 121)).round().astype(int))
            columns, names, units = efforts(plant, sol.v_names)
            files["gif"], files["html"] = plots.write_animation(
                full, run_.t[idx], sol.full_q(run_.q[idx]), run_.t, run_.tau[:, columns], names, folder, stem,
                effector=effector, goal=goal, title=f"executed: {args.controller}", frames=args.frames,
                progress=out.chatty and is_terminal(), effort_limit=tau_max[columns], units=units,
                geometry=geometry, meshes=False if geometry is None else None)
    finish(out, summary, files, finite)
    if max_error is not None and max_err > max_error:
        raise Failure(f"max |q - q_plan| = {max_err:.3g} rad exceeds --max-error {max_error:g}")
    return 0
