"""``pyoptc simulate`` of a contact plan (a solution.json whose plan has contacts): the plan executed in the
contact simulator by Solution.track's law (pyoptc.ocp.contact_tracking: the planned torques plus joint PD, the
ground of the plan), its deviations from the plan reported (where the base ends against the plan's end, the
touchdown and liftoff times, slip), a plot and the animation with the ground and the contact forces. It reads
what pyoptc.cli.simulate loaded and writes the report; it must not step the dynamics itself.
"""
from __future__ import annotations

import math

import numpy as np

from .common import Failure, UsageError, finish, is_terminal, one_line

CONTROLLER = "pd-feedforward"


def run_contact_plan(args, out, sol, plant, folder, dt: float, kp: float | None, max_error: float | None,
                     geometry=None) -> int:
    """Execute the contact plan ``sol`` on ``plant`` every dt [s]; kp [1/s^2] (None: CONTACT_KP); max_error [m]:
    fail (Failure, exit status 1) when the base ends farther than this from the plan's end."""
    from ..ocp.contact_tracking import CONTACT_KP, track_contacts

    if args.controller not in (None, CONTROLLER):
        raise UsageError(f"a contact plan is executed by --controller {CONTROLLER} (the planned torques plus joint PD: "
                         f"its floating base has no motor), not {args.controller}")
    if float(args.mismatch) != 0.0:
        raise UsageError("--mismatch changes the controller's model; the controller of a contact plan uses none "
                         "(the planned torques plus PD): leave it at 0")
    kp = CONTACT_KP if kp is None else kp
    out.say(f"executing the {sol.T:g} s contact plan in the contact simulator: planned torques + joint PD "
            f"(kp {kp:g} 1/s^2) every {dt * 1e3:g} ms, the ground of the plan")
    try:
        run = track_contacts(sol, plant, dt=dt, kp=kp)
    except ValueError as e:  # the plan's ground cannot be represented, or the simulation failed
        raise Failure(one_line(e)) from None
    d = run.deviations
    finite = bool(np.all(np.isfinite(run.q)))
    landing = float(np.linalg.norm(d.landing)) if d.landing is not None and finite else math.inf
    summary = {"controller": CONTROLLER, "dt": float(run.t[1] - run.t[0]), "steps": len(run.t) - 1, "kp": kp,
               "finite": finite, "landing_error": landing,
               "landing": None if d.landing is None else [float(x) for x in d.landing],
               "max_base_position_error": None if d.base_position is None else
               float(np.linalg.norm(d.base_position, axis=1).max()),
               "max_base_orientation_error": None if d.base_orientation is None else float(d.base_orientation.max()),
               "touchdown": {f: [[float(a), float(b)] for a, b in v] for f, v in d.touchdown.items()},
               "liftoff": {f: [[float(a), float(b)] for a, b in v] for f, v in d.liftoff.items()},
               "foot_landing": {f: [float(x) for x in v] for f, v in d.foot_landing.items()},
               "slip": {f: float(v) for f, v in d.slip.items()},
               "unplanned_contact": {f: float(v) for f, v in d.unplanned_contact.items()}}
    out.say(str(d))
    files = {}
    if finite:
        files["plot"] = plot_contact_run(sol, run, folder / "simulation_contacts.png")
        if not args.no_animation:
            files["gif"], files["html"] = animate_contact_run(sol, plant, run, folder, "simulation_contacts",
                                                              args.frames, out.chatty and is_terminal(), geometry)
    finish(out, summary, files, finite)
    if max_error is not None and landing > max_error:
        raise Failure(f"the base ends {landing:.3g} m from the plan's end, more than --max-error {max_error:g}")
    return 0


def plot_contact_run(sol, run, path):
    """Figure: the base position executed against planned, each contact's normal force, the joint torques."""
    from matplotlib.figure import Figure

    ref = sol.sample(run.t)
    fig = Figure(figsize=(9, 9), constrained_layout=True)
    base, force, torque = fig.subplots(3, 1, sharex=True)
    if sol.floating_base:
        for i, axis in enumerate("xyz"):
            base.plot(run.t, run.q[:, i], color=f"C{i}", label=f"{axis} executed")
            base.plot(run.t, ref.q[:, i], "--", color=f"C{i}", label=f"{axis} planned")
        base.set_ylabel("base position [m]")
        base.legend(fontsize=7, ncol=3)
    planned = {c.frame: c for c in sol.contacts}
    for c, frame in enumerate(run.contacts.frames):
        force.plot(run.t, run.contact_forces[:, c, 2], color=f"C{c}", label=f"{frame} executed")
        if frame in planned:  # (0 outside its phases: the interpolation across a phase's end is no force)
            inside = np.array([planned[frame].active(t, 1e-9 * sol.T) for t in run.t])
            force.plot(run.t, np.where(inside, ref.contact_forces[frame][:, 2], 0.0), "--", color=f"C{c}", lw=0.8,
                       label=f"{frame} planned")
    force.set_ylabel("normal force f_z [N]")
    force.legend(fontsize=7, ncol=2)
    torque.plot(run.t, run.tau[:, 6 if sol.floating_base else 0:], lw=0.8)  # (a floating base has no motor)
    torque.set_ylabel("joint torque [N m | N]")
    torque.set_xlabel("t [s]")
    for ax in (base, force, torque):
        ax.grid(alpha=0.3)
    fig.savefig(path, dpi=110)
    return path


def animate_contact_run(sol, plant, run, folder, stem: str, frames: int, progress: bool, geometry=None):
    """The executed motion as ``<stem>.gif`` and ``<stem>.html``, with the ground and the contact forces (and the
    meshes of ``geometry``, a RobotGeometry, when given)."""
    from ..viz.animation import effector_frame, skeleton, write_gif
    from ..viz.contact_forces import run_arrows, with_contact_forces
    from ..viz.html_viewer import write_html

    idx = np.unique(np.linspace(0, len(run.t) - 1, min(len(run.t), 121)).round().astype(int))
    sk = skeleton(plant, run.t[idx], run.q[idx], effector=effector_frame(plant), geometry=geometry,
                  meshes=False if geometry is None else None)
    sk = with_contact_forces(sk, run_arrows(plant, run, run.contacts.frames, idx), run.contacts.height)
    title = "executed in the contact simulator"
    gif = write_gif(sk, folder / f"{stem}.gif", frames=frames, title=title, progress=progress)
    first = 6 if sol.floating_base else 0  # (a floating base's 6 coordinates have no motor)
    page = write_html(sk, folder / f"{stem}.html", run.t, run.tau[:, first:], list(sol.joint_names),
                      np.asarray(plant.effort_limit)[first:], title=title)
    return gif, page
