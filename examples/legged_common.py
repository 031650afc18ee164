"""The legged problems of the examples, the benchmark and the tests, defined once.

- Solo12 jump: the quadruped stands on its four feet (point contacts, friction mu = 0.7), pushes
  off, flies, and lands JUMP_LENGTH = 0.3 m further forward on four feet, at rest; timed as the
  examples (1 s) or as crocoddyl's createJumpingProblem in its quadrupedal_gaits example
  (:data:`CROCODDYL_GAITS`: 0.1 s on the ground, 0.4 s of flight, 0.09 s after landing).
- Solo12 trot: crocoddyl's createTrottingProblem timing (:data:`CROCODDYL_GAITS`): the diagonal
  pairs FR + HL then FL + HR swing in turn, four contact switches, the base TROT_ADVANCE ahead at rest.
- Talos squat: the humanoid stands on both soles (surface contacts), its upper body locked at the
  SRDF "half_sitting" posture, and lowers its base by SQUAT_DEPTH = 0.15 m, at rest at the end.

Robot files come from the installed ``example-robot-data`` (URDF + SRDF). The standing
configuration is the SRDF's named state, with the base lowered or raised so that the contact
frames (their origins) are exactly on the ground z = 0 — a contact phase at t = 0 needs it.

This module reads the robot data with the standard library and numpy only; pyoptc is imported
inside the functions that build pyoptc objects, so the crocoddyl side of
``benchmarks/bench_legged.py`` (its own virtual environment) imports it too.

Units: SI (m, s, rad, N). Configurations follow pyoptc's and Pinocchio's free-flyer convention
q = [x, y, z, qx, qy, qz, qw, joints], in the order of the names returned with them.
"""
from __future__ import annotations

import importlib.metadata
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

MU = 0.7              # friction coefficient of both problems
JUMP_LENGTH = 0.3     # [m] forward displacement of the Solo12 base
SQUAT_DEPTH = 0.15    # [m] how far the Talos base goes down

#: The settings of crocoddyl's quadrupedal_gaits example (examples/quadrupedal_gaits_fwddyn.py) for its
#: createJumpingProblem and createTrottingProblem, the step and height of the trot scaled to Solo12
#: (its legs are about half ANYmal's). Knots of dt = timeStep: jump 10 ground, 2 x 20 flying, then
#: 10 after the landing impulse (the last one terminal); trot 2 support, 25 swinging FR + HL, impulse,
#: 2 support, 25 swinging FL + HR, impulse, the terminal node on four feet.
CROCODDYL_GAITS = {
    "jump": {"jumpHeight": 0.15, "jumpLength": (JUMP_LENGTH, 0.0, 0.0), "timeStep": 1e-2, "groundKnots": 10,
             "flyingKnots": 20},
    "trot": {"stepLength": 0.1, "stepHeight": 0.05, "timeStep": 1e-2, "stepKnots": 25, "supportKnots": 2},
}
#: [m] the Solo12 base's advance over the trot: crocoddyl's first step is half a step length, the CoM
#: moves half the swinging feet's advance each step: (1/2 + 1) L / 2
TROT_ADVANCE = 0.75 * CROCODDYL_GAITS["trot"]["stepLength"]


@dataclass(frozen=True)
class Legged:
    """One legged problem: robot files, contacts and timing.

    urdf, srdf: paths; state: SRDF group_state name; feet: contact frames; kind: "point" or
    "surface"; T [s]; phases: the contact phases [(t0, t1), ...] [s] of every foot, or per foot
    (``foot_phases``, in the order of ``feet``: :meth:`phases_of`); base: the base frame; locked:
    joints held at their standing value (locked_joints).
    """
    name: str
    urdf: Path
    srdf: Path
    state: str
    feet: tuple[str, ...]
    kind: str
    T: float
    phases: tuple[tuple[float, float], ...]
    base: str
    locked: tuple[str, ...] = ()
    foot_phases: tuple = ()

    def phases_of(self, foot: str) -> tuple:
        """The contact phases [(t0, t1), ...] [s] of one foot."""
        return self.foot_phases[self.feet.index(foot)] if self.foot_phases else self.phases


def robots_dir(robots: Path | None = None) -> Path:
    """example-robot-data's robots folder (a cmeel wheel; or `robots` if given), or SystemExit saying
    what to install."""
    if robots is not None:
        return Path(robots)
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        raise SystemExit("example-robot-data is not installed: pip install example-robot-data") from None
    path = Path(dist.locate_file("cmeel.prefix/share/example-robot-data/robots"))
    if not path.is_dir():
        raise SystemExit(f"example-robot-data's robots not found at {path}")
    return path


def srdf_state(srdf: Path, state: str) -> dict[str, np.ndarray]:
    """{joint name: value(s)} of an SRDF <group_state name=state> (root_joint: 7 values)."""
    root = ET.parse(srdf).getroot()
    for group in root.iter("group_state"):
        if group.get("name") == state:
            return {j.get("name"): np.array(j.get("value").split(), dtype=float) for j in group.iter("joint")}
    raise ValueError(f"{srdf}: no group_state named {state!r}")


SOLO12_FEET = ("FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT")


def solo12_jump(robots: Path | None = None, timing: str = "example") -> Legged:
    """Solo12 jump. timing "example": stance [0, 0.4] s, flight 0.2 s, stance [0.6, 1.0] s (knot-aligned
    for N = 10, 20, 25, 40, 50); "crocoddyl": createJumpingProblem's, stance [0, 0.1] s, flight 0.4 s,
    stance [0.5, 0.59] s (N = 59: its 0.01 s knots). robots: example-robot-data's robots folder (default:
    the installed one)."""
    d = robots_dir(robots) / "solo_description"
    if timing == "crocoddyl":
        s = CROCODDYL_GAITS["jump"]
        dt, ground, flying = s["timeStep"], s["groundKnots"], 2 * s["flyingKnots"]
        T, phases = round((2 * ground + flying - 1) * dt, 9), ((0.0, ground * dt), (round((ground + flying) * dt, 9),
                                                                                  round((2 * ground + flying - 1) * dt, 9)))
    elif timing == "example":
        T, phases = 1.0, ((0.0, 0.4), (0.6, 1.0))
    else:
        raise ValueError(f"timing must be 'example' or 'crocoddyl', got {timing!r}")
    return Legged("solo12 jump", d / "robots" / "solo12.urdf", d / "srdf" / "solo.srdf", "standing",
                  SOLO12_FEET, "point", T, phases, "base_link")


def solo12_trot(robots: Path | None = None) -> Legged:
    """Solo12 trot, createTrottingProblem's timing (0.01 s knots): four feet [0, 0.02] s, FR + HL swing to
    0.27 s, four feet to 0.29 s, FL + HR swing to 0.54 s, four feet to T = 0.56 s (crocoddyl ends on its
    terminal node at 0.54 s; pyoptc puts a foot down at rest, which needs a phase after the touchdown)."""
    d = robots_dir(robots) / "solo_description"
    s = CROCODDYL_GAITS["trot"]
    dt, support, step = s["timeStep"], s["supportKnots"], s["stepKnots"]
    t1, t2, t3 = (round(x * dt, 9) for x in (support, support + step, 2 * support + step))
    t4, T = round((2 * support + 2 * step) * dt, 9), round((3 * support + 2 * step) * dt, 9)
    first, second = ((0.0, t1), (t2, T)), ((0.0, t3), (t4, T))  # FR + HL swing first, FL + HR second
    return Legged("solo12 trot", d / "robots" / "solo12.urdf", d / "srdf" / "solo.srdf", "standing",
                  SOLO12_FEET, "point", T, (), "base_link", (), (second, first, first, second))


def talos_squat(robots: Path | None = None) -> Legged:
    """Talos squat (talos_reduced.urdf): both soles on the ground for the whole T = 1.5 s; everything
    but the 12 leg joints locked."""
    d = robots_dir(robots) / "talos_data"
    urdf = d / "robots" / "talos_reduced.urdf"
    joints = [j.get("name") for j in ET.parse(urdf).getroot().findall("joint") if j.get("type") != "fixed"]
    locked = tuple(j for j in joints if not j.startswith("leg_"))
    return Legged("talos squat", urdf, d / "srdf" / "talos.srdf", "half_sitting",
                  ("left_sole_link", "right_sole_link"), "surface", 1.5, ((0.0, 1.5),), "base_link", locked)


def standing_configuration(legged: Legged, joint_names, foot_height) -> np.ndarray:
    """The SRDF standing q (nq,) for joints in `joint_names` order (a joint the SRDF does not list
    stays at 0), its base shifted vertically so that the lowest foot is at z = 0.

    foot_height(q, foot) -> z [m] of a contact frame: the caller's kinematics (pyoptc's or
    Pinocchio's), so both sides use the same q0 without one importing the other.
    """
    values = srdf_state(legged.srdf, legged.state)
    q = np.concatenate([values["root_joint"], [float(values.get(j, [0.0])[0]) for j in joint_names]])
    q[2] -= min(foot_height(q, foot) for foot in legged.feet)
    return q


def in_contact(legged: Legged, t, foot: str | None = None) -> np.ndarray:
    """Boolean array: t (K,) [s] inside a contact phase (closed intervals) of ``foot`` (None: of every foot,
    the problems whose feet share their phases)."""
    t = np.asarray(t, dtype=float)
    phases = legged.phases if foot is None else legged.phases_of(foot)
    return np.any([(t >= t0 - 1e-12) & (t <= t1 + 1e-12) for t0, t1 in phases], axis=0)


# ------------------------------------------------------------------ pyoptc side


def load(legged: Legged):
    """(pyoptc Model with a floating base, standing q0 (nq,) in its joint order)."""
    import pyoptc

    model = pyoptc.Model.from_urdf(str(legged.urdf), floating_base=True)
    q0 = standing_configuration(legged, model.joint_names,
                                lambda q, foot: pyoptc.frame_pose(model, q, foot)[2, 3])
    return model, q0


def crocoddyl_state_weights(nv: int):
    """(configuration weights, velocity weights) (nv,) each of crocoddyl's state regularization in its
    quadrupedal and bipedal examples (ResidualModelState under ActivationModelWeightedQuad of their squares):
    the base position free, its orientation 500, the joints 0.01 [1/rad]; the base velocity 10, the joint
    rates 1."""
    return (np.r_[[0.0] * 3, [500.0] * 3, [0.01] * (nv - 6)], np.r_[[10.0] * 6, [1.0] * (nv - 6)])


def regularize_state(prob, weight: float):
    """crocoddyl's state regularization of its examples on a legged Problem: 0.5 * weight * integral of
    |W (x (-) x0)|^2 dt (the 1/2 of its weighted quadratic activation; its examples' weight is 10), W
    :func:`crocoddyl_state_weights`, x0 the start at rest. Nothing if weight is 0. Returns prob."""
    if weight:
        w_q, w_v = crocoddyl_state_weights(prob.nv)
        prob.minimize_state_deviation(0.5 * weight, configuration_weights=w_q, velocity_weights=w_v)
    return prob


def jump_problem(N: int = 50, *, effort: float = 1e-2, forces: float = 1e-4, acceleration: float = 1e-3,
                 timing: str = "example", posture: float = 0.0):
    """The Solo12 jump as a pyoptc Problem: (problem, model, q0, legged); timing: see :func:`solo12_jump`.

    Cost: effort * integral |tau|^2 dt + forces * integral sum |f|^2 dt + acceleration * integral |a|^2
    dt (without the last, fast internal motions are nearly free and IPOPT creeps for hundreds of
    iterations), and with ``posture`` > 0 crocoddyl's state regularization (:func:`regularize_state`);
    goal: base at rest JUMP_LENGTH ahead, same height and orientation."""
    return _quadruped_problem(solo12_jump(timing=timing), N, [JUMP_LENGTH, 0.0, 0.0], effort, forces, acceleration,
                              posture)


def trot_problem(N: int = 56, *, effort: float = 1e-2, forces: float = 1e-4, acceleration: float = 1e-3,
                 posture: float = 0.0):
    """The Solo12 trot (:func:`solo12_trot`) as a pyoptc Problem: (problem, model, q0, legged); the cost of
    :func:`jump_problem`, the goal the base TROT_ADVANCE ahead at rest, same height and orientation (the feet
    land where the optimizer puts them)."""
    return _quadruped_problem(solo12_trot(), N, [TROT_ADVANCE, 0.0, 0.0], effort, forces, acceleration, posture)


def _quadruped_problem(legged: Legged, N: int, advance, effort: float, forces: float, acceleration: float,
                       posture: float):
    from pyoptc.ocp import Problem

    model, q0 = load(legged)
    prob = Problem(model, N=N, T=legged.T)
    prob.start(q0)
    for foot in legged.feet:
        prob.contact(foot, phases=list(legged.phases_of(foot)), kind=legged.kind, friction=MU)
    prob.goal(frame=legged.base, position=q0[:3] + advance, orientation=np.eye(3))
    prob.minimize_effort(effort)
    prob.minimize_contact_forces(forces)
    prob.minimize_acceleration(acceleration)
    regularize_state(prob, posture)
    return prob, model, q0, legged


def squat_problem(N: int = 40, *, effort: float = 1e-2, forces: float = 1e-6, acceleration: float = 1e-3,
                  posture: float = 0.0):
    """The Talos squat as a pyoptc Problem: (problem, model, q0, legged); upper body locked at
    half_sitting, goal: base SQUAT_DEPTH lower, same x, y and orientation, at rest. Cost as
    :func:`jump_problem` (the force weight smaller: Talos weighs ~93 kg)."""
    from pyoptc.ocp import Problem

    legged = talos_squat()
    model, q0 = load(legged)
    names = list(model.joint_names)
    locked = {j: float(q0[7 + names.index(j)]) for j in legged.locked}
    prob = Problem(model, N=N, T=legged.T, locked_joints=locked)
    prob.start(np.concatenate([q0[:7], [q0[7 + names.index(j)] for j in names if j not in locked]]))
    for foot in legged.feet:
        prob.contact(foot, phases=list(legged.phases), kind=legged.kind, friction=MU)
    prob.goal(frame=legged.base, position=q0[:3] - [0.0, 0.0, SQUAT_DEPTH], orientation=np.eye(3))
    prob.minimize_effort(effort)
    prob.minimize_contact_forces(forces)
    prob.minimize_acceleration(acceleration)
    regularize_state(prob, posture)
    return prob, model, q0, legged


# ------------------------------------------------------------------ solutions


def full_trajectory(model, prob, sol) -> dict:
    """A pyoptc Solution's knots on the FULL model: {t (K,), q (K, nq), v, a (K, nv), tau (K, nv - 6),
    forces {foot: (K, 3 | 6)}}; locked joints at their values and at rest, their torques NaN (not
    actuated: the weld holds them), the arguments of :func:`motion_quality`."""
    names = list(model.joint_names)
    free = [names.index(j) for j in prob.joint_names]
    cols = [6 + i for i in free]
    K = len(sol.t)
    q = np.array([prob.full_configuration(sol.q[k]) for k in range(K)], dtype=float)
    v, a = np.zeros((K, model.nv)), np.zeros((K, model.nv))
    v[:, :6], a[:, :6] = sol.v[:, :6], sol.a[:, :6]
    v[:, cols], a[:, cols] = sol.v[:, 6:], sol.a[:, 6:]
    tau = np.full((K, model.nv - 6), np.nan)
    tau[:, free] = sol.tau[:, 6:] if sol.tau.shape[1] == len(free) + 6 else sol.tau
    return dict(t=np.asarray(sol.t), q=q, v=v, a=a, tau=tau, forces=dict(sol.contact_forces))


def plot(sol, legged: Legged, path=None, mu: float = MU):
    """Figure: base height, each foot's tangential force |f_t| against mu f_z (the cone holds where
    |f_t| <= mu f_z), and the joint torques, against time, at every collocation point (knots and
    Hermite-Simpson midpoints: the forces may alternate between them). Saved to ``path`` if given;
    returns it."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9, 9), constrained_layout=True)
    height, cone, torque = fig.subplots(3, 1, sharex=True)
    pts = sol.points()
    t = pts["t"]
    height.plot(t, pts["q"][:, 2], ".-", ms=3)
    height.set_ylabel("base height z [m]")
    for t0, t1 in legged.phases:
        for ax in (height, cone, torque):
            ax.axvspan(t0, t1, color="0.9", zorder=0)
    for i, foot in enumerate(legged.feet):
        f = pts["contact_forces"][foot]
        cone.plot(t, np.linalg.norm(f[:, :2], axis=1), "-", color=f"C{i}", label=f"{foot} |f_t|")
        cone.plot(t, mu * f[:, 2], "--", color=f"C{i}", label=f"{foot} mu f_z")
    cone.set_ylabel("contact force [N]")
    cone.legend(fontsize=7, ncol=2)
    tau = pts["tau"][:, 6:] if pts["tau"].shape[1] == len(sol.joint_names) + 6 else pts["tau"]
    for j, joint in enumerate(sol.joint_names):
        torque.plot(t, tau[:, j], lw=1, label=joint)
    torque.set_ylabel("joint torque [N m]")
    torque.set_xlabel("t [s] (grey: contact phases)")
    torque.legend(fontsize=6, ncol=4)
    height.set_title(f"{legged.name}: {sol.form} form, N = {sol.N}, {sol.status}, cost {sol.cost:.4g}", fontsize=9)
    for ax in (height, cone, torque):
        ax.grid(alpha=0.3)
    if path is not None:
        fig.savefig(path, dpi=110)
    return fig


def run_example(legged_name: str, build_problem, default_N: int, argv=None) -> None:
    """The command line of examples/legged_*.py: build, solve, print status, cost, time and the
    verifications, save the plots and the animation to --out."""
    import argparse
    import time

    parser = argparse.ArgumentParser(description=f"{legged_name} with pyoptc.ocp (IPOPT)")
    parser.add_argument("--out", default=".", help="folder for the plots and the animation (created)")
    parser.add_argument("--N", type=int, default=default_N, help="collocation intervals")
    parser.add_argument("--form", default="inverse", choices=["inverse", "forward"], help="dynamics form")
    parser.add_argument("--compile", action="store_true", help="compile the NLP to C (cached)")
    parser.add_argument("--no-animation", action="store_true", help="skip the GIF and the HTML page")
    parser.add_argument("--verbose", action="store_true", help="show IPOPT's iteration log")
    parser.add_argument("--contact-constraints", default="knots", choices=["knots", "points"],
                        help="how a contact phase is held (Hermite-Simpson): at the knots with a velocity slack "
                             "(DIRCON, default) or by the position at every collocation point (for comparison)")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    stem = legged_name.lower().replace(" ", "_")

    prob, model, q0, legged = build_problem(args.N)
    print(prob.describe())
    started = time.perf_counter()
    sol = prob.solve(form=args.form, compile=args.compile, verbose=args.verbose,
                     contact_constraints=args.contact_constraints)
    wall = time.perf_counter() - started
    print(sol.summary())
    print(f"status {sol.status}, cost {sol.cost:.6g}, {sol.iterations} iterations; "
          f"wall time of prob.solve (build + solve): {wall:.2f} s (solve {sol.solve_time:.2f} s)")
    check = sol.verify()
    print(check)
    print(f"collocation error: largest entry {check.collocation_error.max():.3g}, sum {check.collocation_error.sum():.3g}")
    quality = motion_quality(model, legged, **full_trajectory(model, prob, sol))
    print("independent checks at the knots (C++ core, full model): " + ", ".join(
        f"{k} {v:.2e}" for k, v in quality.items() if k != "final_base"))
    print(f"base moved by {np.round(quality['final_base'] - q0[:3], 4).tolist()} m")
    paths = [out / f"{stem}.png", out / f"{stem}_joints.png"]
    plot(sol, legged, paths[0])
    sol.plot(paths[1])
    if not args.no_animation:
        paths += [sol.animate(out / f"{stem}.gif"), sol.to_html(out / f"{stem}.html")]
    print("saved: " + ", ".join(str(p) for p in paths))


# ------------------------------------------------------------------ independent checks


class PinocchioOracle:
    """Pinocchio's kinematics and inverse dynamics of a legged robot (its free-flyer model of the same
    URDF), on configurations in pyoptc's joint order (``joint_names``, the full model's): the independent
    check of :func:`motion_quality` (``oracle="pinocchio"``)."""

    def __init__(self, legged: Legged, joint_names):
        import pinocchio as pin

        self.pin = pin
        self.model = pin.buildModelFromUrdf(str(legged.urdf), pin.JointModelFreeFlyer())
        self.data = self.model.createData()
        names = list(joint_names)
        order = [self.model.names[j] for j in range(2, self.model.njoints)]
        self.q_index = np.r_[0:7, [7 + names.index(n) for n in order]]  # pin's q from pyoptc's
        self.v_index = np.r_[0:6, [6 + names.index(n) for n in order]]

    def frame_pose(self, q, frame: str) -> np.ndarray:
        """(K, 4, 4) world poses of a frame at configurations q (K, nq)."""
        pin, out = self.pin, []
        fid = self.model.getFrameId(frame)
        for qk in np.atleast_2d(q):
            pin.framesForwardKinematics(self.model, self.data, qk[self.q_index])
            out.append(self.data.oMf[fid].homogeneous)
        return np.array(out)

    def rnea(self, q, v, a, forces: dict) -> np.ndarray:
        """Pinocchio's rnea (nv,) in pyoptc's order with world wrenches {frame: [f; torque about the frame
        origin] (3 | 6,)} acting on the robot."""
        pin, model, data = self.pin, self.model, self.data
        qp = q[self.q_index]
        pin.framesForwardKinematics(model, data, qp)
        fext = pin.StdVec_Force()
        for _ in range(model.njoints):
            fext.append(pin.Force.Zero())
        for frame, w in forces.items():
            fid = model.getFrameId(frame)
            f = np.zeros(6)
            f[:len(w)] = w
            origin = data.oMf[fid].translation
            world = pin.Force(f[:3], f[3:] + np.cross(origin, f[:3]))  # about the world origin
            joint = model.frames[fid].parentJoint
            fext[joint] = fext[joint] + data.oMi[joint].actInv(world)
        tau = pin.rnea(model, data, qp, v[self.v_index], a[self.v_index], fext)
        out = np.empty(model.nv)
        out[self.v_index] = tau
        return out


def motion_quality(model, legged: Legged, t, q, v, a, tau, forces, *, mu: float = MU,
                   oracle: str = "pyoptc") -> dict:
    """Contact and dynamics quality of a legged trajectory at its knots, with pyoptc's C++ core
    (``oracle="pyoptc"``) or Pinocchio (``"pinocchio"``, :class:`PinocchioOracle`).

    t (K,) [s]; q (K, nq), v, a (K, nv) of the FULL model (pyoptc order, base velocity in the base
    frame); tau (K, nv - 6) joint torques [N m]; forces {foot: (K, 3) force or (K, 6) wrench
    [f; torque about the frame origin], world axes} acting on the robot at the contact frame.
    Knots with NaN in a (e.g. a last knot without acceleration) are skipped by the dynamics check,
    and so are NaN columns of tau (locked joints: the weld holds them, nothing to compare).

    Returns (all >= 0, worst over knots): dynamics = max |rnea(q, v, a, fext) - [0_6; tau]|
    [N | N m] (base rows included: the unactuated base must balance); dynamics_base = the same on
    the base rows only; slip = max horizontal drift of a foot from where its phase began [m];
    penetration = max depth below z = 0 of any foot at any knot [m]; lift = max |z| of a foot in
    contact [m]; cone = max(|f_t| - mu f_z, 0) [N]; unilateral = max(-f_z, 0) [N];
    force_in_flight = max |f| outside the phases [N]; effort = integral |tau|^2 dt (trapezoid)
    [N^2 m^2 s]; final_base = base position at the last knot (3,).
    """
    import pyoptc

    t, q, v, a, tau = (np.asarray(x, dtype=float) for x in (t, q, v, a, tau))
    if oracle == "pinocchio":
        check = PinocchioOracle(legged, model.joint_names)
        pose = {foot: check.frame_pose(q, foot) for foot in legged.feet}
    elif oracle == "pyoptc":
        pose = {foot: pyoptc.frame_pose(model, q, foot) for foot in legged.feet}  # (K, 4, 4)
    else:
        raise ValueError(f"oracle must be 'pyoptc' or 'pinocchio', got {oracle!r}")
    residual, base = 0.0, 0.0
    for k in range(len(t)):
        if not np.all(np.isfinite(a[k])):
            continue
        if oracle == "pinocchio":
            rnea = check.rnea(q[k], v[k], a[k], {foot: f[k] for foot, f in forces.items()})
        else:  # fext of pyoptc.rnea: wrench on the link at its origin, in its own axes (world -> local)
            fext = {}
            for foot, f in forces.items():
                R = pose[foot][k, :3, :3]
                w = np.zeros(6)
                w[:3] = R.T @ f[k, :3]
                if f.shape[1] == 6:
                    w[3:] = R.T @ f[k, 3:]
                fext[foot] = w
            rnea = pyoptc.rnea(model, q[k], v[k], a[k], fext=fext)
        r = rnea - np.concatenate([np.zeros(6), tau[k]])
        r = r[np.isfinite(r)]  # base rows always; joints whose torque is known
        residual, base = max(residual, np.abs(r).max()), max(base, np.abs(r[:6]).max())
    out = dict(dynamics=residual, dynamics_base=base, slip=0.0, penetration=0.0, lift=0.0, cone=0.0,
               unilateral=0.0, force_in_flight=0.0)
    for foot in legged.feet:
        p = pose[foot][:, :3, 3]
        f = forces[foot]
        contact = in_contact(legged, t, foot)
        out["penetration"] = max(out["penetration"], float(np.max(np.maximum(-p[:, 2], 0.0))))
        for t0, t1 in legged.phases_of(foot):
            inside = (t >= t0 - 1e-12) & (t <= t1 + 1e-12)
            if inside.any():
                drift = np.linalg.norm(p[inside, :2] - p[inside][0, :2], axis=1)
                out["slip"] = max(out["slip"], float(drift.max()))
                out["lift"] = max(out["lift"], float(np.abs(p[inside, 2]).max()))
        fc = f[contact]
        if len(fc):
            out["cone"] = max(out["cone"], float(np.max(np.linalg.norm(fc[:, :2], axis=1) - mu * fc[:, 2], initial=0)))
            out["unilateral"] = max(out["unilateral"], float(np.max(-fc[:, 2], initial=0.0)))
        if (~contact).any():
            out["force_in_flight"] = max(out["force_in_flight"], float(np.abs(f[~contact, :3]).max()))
    sq = np.sum(np.where(np.isfinite(tau), tau, 0.0) ** 2, axis=1)
    out["effort"] = float(np.sum(0.5 * (sq[1:] + sq[:-1]) * np.diff(t)))
    out["final_base"] = q[-1, :3].copy()
    return out
