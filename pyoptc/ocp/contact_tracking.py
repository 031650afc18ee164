"""Executing a contact plan in the contact simulator: :func:`track_contacts` (what ``Solution.track()`` does
for a plan with contacts) and the deviations of the run from the plan (:class:`PlanDeviations`).

The plan's torques are the feedforward and joint PD holds the planned joint motion
(pyoptc.sim.control.PDFeedforward: the base gets nothing, it has no motor); the robot meets the ground
through pyoptc.GroundContact at the plan's contact frames with the plan's friction, so where it lands,
when its feet touch and whether they slip come out of the contact dynamics, not from the plan. It reads
a Solution and runs pyoptc.simulate; it must not import the problem or the transcription, nor judge
the plan (that is :mod:`pyoptc.ocp.verification`).
"""
from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from .._core import GroundContact, crba, frame_pose
from ..sim.control import PDFeedforward
from ..sim.simulation import CONTACT_METHODS, SimulationResult, simulate
from .spec import POINT
from .verification import model_of


#: Default stiffness [1/s^2] of the joint PD executing a contact plan (natural frequency 50 rad/s; at 1 kHz,
#: omega dt = 0.05): stiffer than a fixed-base plan's 400 because nothing but the legs holds the base. The
#: Solo12 jump of examples/legged_common.py ends 10.8 mm (N = 50) and 49 mm (N = 20) from its planned end
#: with kp = 400, 3.2 mm and 24 mm with 2500 (dt = 1e-3; most of the rest is the plan's own error between
#: its collocation points, which joint feedback cannot remove from the base).
CONTACT_KP = 2500.0


@dataclass(frozen=True)
class PlanDeviations:
    """How an executed contact plan departs from the plan, on the run's knots t (K,) [s].

    base_position (K, 3): executed minus planned base position [m], world axes (None without a
        floating base); base_orientation (K,): the angle of the rotation from the planned to the
        executed base orientation [rad] (None without a floating base);
    landing (3,): base_position at the last knot [m] (where the robot ends up against the plan's
        end; None without a floating base);
    touchdown {frame: [(t_planned, t_executed), ...]}: each planned touchdown (a phase starting
        after t = 0) and the first knot at which the executed contact pushes in the window of that
        phase (NaN: it never touched) [s]; liftoff likewise for each phase ending before T (the
        knot after the last one pushing);
    foot_landing {frame: [d, ...]}: per planned touchdown, the horizontal distance [m] between where
        the frame touched down and where the plan puts it at its planned touchdown;
    slip {frame: s}: the largest horizontal distance [m] of the frame, at the knots where it pushes,
        from where it was when its executed stance began (0 when it never moves while pushing);
    unplanned_contact {frame: seconds}: time the frame pushed while the plan has it in the air (outside its
    phases: an early touchdown, a late liftoff, a stumble in flight).
    A phase's window, where its touchdown and liftoff are looked for, reaches halfway to the neighbouring
    phases (or to 0 and T).
    """

    t: np.ndarray
    base_position: np.ndarray | None
    base_orientation: np.ndarray | None
    landing: np.ndarray | None
    touchdown: dict
    liftoff: dict
    foot_landing: dict
    slip: dict
    unplanned_contact: dict

    def __str__(self) -> str:
        lines = []
        if self.base_position is not None:
            lines.append(f"base: max |position error| {np.linalg.norm(self.base_position, axis=1).max() * 1e3:.1f} mm, "
                         f"max orientation error {np.degrees(self.base_orientation.max()):.2f} deg, lands "
                         f"{np.linalg.norm(self.landing) * 1e3:.1f} mm from the planned end "
                         f"({', '.join(f'{x * 1e3:+.1f}' for x in self.landing)} mm)")
        for frame in self.slip:
            touch = ", ".join(f"{te - tp:+.3f} s" for tp, te in self.touchdown[frame])
            leave = ", ".join(f"{te - tp:+.3f} s" for tp, te in self.liftoff[frame])
            land = ", ".join(f"{d * 1e3:.1f} mm" for d in self.foot_landing[frame])
            lines.append(f"{frame}: touchdown {touch or 'none planned'}, liftoff {leave or 'none planned'}, "
                         f"lands {land or '-'} from the plan, slip {self.slip[frame] * 1e3:.1f} mm, "
                         f"unplanned contact {self.unplanned_contact[frame]:.3f} s")
        return "\n".join(lines)


@dataclass(frozen=True)
class ContactRun(SimulationResult):
    """A contact plan executed by :func:`track_contacts`: the simulation (t, q, v, a, tau, energy,
    contact_forces (K, S, 3) [N] and contact_active (K, S) of the GroundContact's frames in order:
    see pyoptc.SimulationResult), the contact geometry it ran with, and its ``deviations`` from the plan."""

    contacts: GroundContact | None = None
    deviations: PlanDeviations | None = None


def plan_ground(sol) -> GroundContact:
    """The GroundContact of a plan: its contact frames (points, radius 0: the plan holds the frame
    origins on the plane), its friction and height. ValueError for what the ground cannot represent:
    surface contacts, a normal other than +z, different frictions or heights."""
    contacts = sol.contacts
    if not contacts:
        raise ValueError("the plan has no contacts")
    surface = [c.frame for c in contacts if c.kind != POINT]
    if surface:
        raise ValueError(f"track(): surface contacts ({', '.join(surface)}) need the sole's shape, which the plan does "
                         "not have: pass contacts=pyoptc.GroundContact([...]) with frames at the sole's corners")
    tilted = [c.frame for c in contacts if not np.allclose(c.normal, (0.0, 0.0, 1.0), atol=1e-12)]
    if tilted:
        raise ValueError(f"track(): the contacts of {', '.join(tilted)} are on a tilted plane; pyoptc.GroundContact "
                         "is the ground z >= height (tilt the gravity of the model instead: Model.copy_with)")
    for what in ("friction", "height"):
        values = {getattr(c, what) for c in contacts}
        if len(values) > 1:
            raise ValueError(f"track(): the contacts have different {what} ({', '.join(f'{x:g}' for x in sorted(values))}); "
                             f"one GroundContact has one: pass contacts=pyoptc.GroundContact([...], {what}=...)")
    return GroundContact([c.frame for c in contacts], radius=0.0, friction=contacts[0].friction,
                         height=contacts[0].height)


def track(sol, model=None, dt: float = 1e-3, kp=None, kd=None, method: str = "rk4", saturate: bool = False,
          controller: str = "auto", contacts: GroundContact | None = None) -> ContactRun:
    """Solution.track() of a plan with contacts: :func:`track_contacts` on ``model`` (default: the one the
    plan was solved on), kp default CONTACT_KP; controller "auto" or "pd-feedforward" (the base has no
    motor: computed torque cannot drive it)."""
    if controller not in ("auto", "pd-feedforward"):
        raise ValueError(f"a contact plan is executed by controller='pd-feedforward' (its floating base has no motor "
                         f"for computed torque), got {controller!r}")
    return track_contacts(sol, model_of(sol, model), dt, CONTACT_KP if kp is None else kp, kd, method, saturate,
                          contacts)


def track_contacts(sol, model, dt: float = 1e-3, kp=CONTACT_KP, kd=None, method: str = "rk4", saturate: bool = False,
                   contacts: GroundContact | None = None) -> ContactRun:
    """Execute a contact plan: the planned torques tau_ref(t) as feedforward plus joint PD around the
    planned motion, tau = tau_ref + M0 (Kp (q_ref (-) q) + Kd (v_ref - v)) on the actuated joints (M0 the
    diagonal of M(q_start), so kp keeps its 1/s^2 meaning; the base gets nothing), in pyoptc.simulate with
    ``contacts`` (default :func:`plan_ground`: the plan's frames, friction and height), the reference
    sampled from the plan every dt [s] from the planned start. method: the integrator of the steps
    without contact (one of pyoptc.sim.simulation.CONTACT_METHODS). Returns a :class:`ContactRun` (the run
    with its contact forces, and its :class:`PlanDeviations`); ValueError when the ground cannot represent
    the plan's contacts (see plan_ground) or the simulation fails."""
    if method not in CONTACT_METHODS:
        raise ValueError(f"track() of a contact plan: method must be one of {', '.join(CONTACT_METHODS)}, got {method!r}")
    ground = plan_ground(sol) if contacts is None else contacts
    if not isinstance(ground, GroundContact):
        raise ValueError(f"contacts must be a pyoptc.GroundContact, got {type(ground).__name__}")
    steps = max(1, round(sol.T / dt))
    ref = sol.sample(np.linspace(0.0, sol.T, steps + 1))
    kp = np.asarray(kp, dtype=float)
    kd = 2.0 * np.sqrt(kp) if kd is None else np.asarray(kd, dtype=float)
    scale = np.diag(crba(model, sol.q[0]))
    law = PDFeedforward(model, ref.q, ref.tau, v_ref=ref.v, kp=scale * kp, kd=scale * kd)
    run = simulate(model, sol.q[0], sol.v[0], dt=sol.T / steps, steps=steps, controller=law, method=method,
                   saturate=saturate, contacts=ground)
    deviations = plan_deviations(sol, model, run, ref, ground.frames)
    return ContactRun(**{f.name: getattr(run, f.name) for f in fields(SimulationResult)}, contacts=ground,
                      deviations=deviations)


def _angle_between(qa: np.ndarray, qb: np.ndarray) -> np.ndarray:
    """Angle [rad] of the rotation between unit quaternions (rows [x, y, z, w]): 2 acos |<qa, qb>|."""
    dot = np.abs(np.sum(qa * qb, axis=-1)) / (np.linalg.norm(qa, axis=-1) * np.linalg.norm(qb, axis=-1))
    return 2.0 * np.arccos(np.clip(dot, -1.0, 1.0))


def _windows(phases, T: float) -> list[tuple[float, float]]:
    """Each phase's window: halfway to the neighbouring phases, or to 0 and T."""
    spans = sorted(phases)
    out = []
    for i, (t0, t1) in enumerate(spans):
        lo = 0.0 if i == 0 else 0.5 * (spans[i - 1][1] + t0)
        hi = T if i == len(spans) - 1 else 0.5 * (t1 + spans[i + 1][0])
        out.append((lo, hi))
    return out


def plan_deviations(sol, model, run: SimulationResult, ref, frames) -> PlanDeviations:
    """The :class:`PlanDeviations` of ``run`` from the plan ``sol`` sampled at the run's knots (``ref``);
    frames: the run's contact slots (the phases of a frame the plan has no contact for are empty)."""
    t, T = run.t, sol.T
    tol = 0.5 * (t[1] - t[0]) if len(t) > 1 else 0.0
    base = base_orientation = landing = None
    if sol.floating_base:
        base = run.q[:, :3] - ref.q[:, :3]
        base_orientation = _angle_between(run.q[:, 3:7], ref.q[:, 3:7])
        landing = base[-1].copy()
    phases = {c.frame: sorted(c.phases) for c in sol.contacts}
    touchdown, liftoff, foot_landing, slip, unplanned = {}, {}, {}, {}, {}
    for s, frame in enumerate(frames):
        active = run.contact_active[:, s]
        p_run = frame_pose(model, run.q, frame)[:, :3, 3]
        touchdown[frame], liftoff[frame], foot_landing[frame] = [], [], []
        planned = np.zeros(len(t), dtype=bool)
        slip[frame] = 0.0
        for (t0, t1), (lo, hi) in zip(phases.get(frame, []), _windows(phases.get(frame, []), T)):
            inside = (t >= lo - tol) & (t <= hi + tol)
            planned |= (t >= t0 - tol) & (t <= t1 + tol)
            pushing = np.flatnonzero(inside & active)
            if t0 > tol:
                t_touch = t[pushing[0]] if len(pushing) else np.nan
                touchdown[frame].append((t0, t_touch))
                p_plan = frame_pose(model, sol.sample(t0).q, frame)[:2, 3]
                foot_landing[frame].append(float(np.linalg.norm(p_run[pushing[0], :2] - p_plan))
                                           if len(pushing) else np.nan)
            if t1 < T - tol:
                liftoff[frame].append((t1, t[min(pushing[-1] + 1, len(t) - 1)] if len(pushing) else np.nan))
            if len(pushing):
                drift = np.linalg.norm(p_run[pushing, :2] - p_run[pushing[0], :2], axis=1)
                slip[frame] = max(slip[frame], float(drift.max()))
        step = t[1] - t[0] if len(t) > 1 else 0.0
        unplanned[frame] = float(np.count_nonzero(active & ~planned) * step)
    return PlanDeviations(t, base, base_orientation, landing, touchdown, liftoff, foot_landing, slip, unplanned)
