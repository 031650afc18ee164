"""A robot's motion as a 3-D stick figure: the geometry (:func:`skeleton`, from pyoptc.frame_pose)
and a GIF of it (:func:`write_gif`, matplotlib + Pillow). The interactive page is
:mod:`pyoptc.viz.html_viewer`, drawn from the same :class:`Skeleton`. It draws the motion it is
given: it must not simulate or solve.

The figure has a point at the origin of every body frame (the frame of the joint that moves the
body, Featherstone's / the URDF's child-link frame) and of every other frame that is offset from
its body (fixed links such as a tool), and a segment from each to its parent; the end-effector's
path, the ground plane z = 0 and the goal are drawn with it. Lengths in m, times in s.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._core import Model, frame_pose


@dataclass
class Skeleton:
    """Stick-figure geometry at K time samples.

    t: (K,) [s]; points: (K, P, 3) world positions [m] of the frames ``names`` (P,);
    segments: (S, 2) indices into ``names`` (parent, child); effector: index of the end-effector
    point; goal: (3,) [m] or None; ground: the ground plane's height [m]; forces: contact forces drawn as
    arrows (pyoptc.viz.contact_forces.ContactArrows) or None."""

    t: np.ndarray
    points: np.ndarray
    names: list[str]
    segments: np.ndarray
    effector: int
    goal: np.ndarray | None = None
    ground: float = 0.0
    extra: dict = field(default_factory=dict)
    forces: object = None

    def bounds(self) -> tuple[np.ndarray, float]:
        """Centre (3,) and half-width [m] of a cube holding every point, the goal and the ground below."""
        pts = self.points.reshape(-1, 3)
        if self.goal is not None:
            pts = np.vstack([pts, self.goal])
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        lo[2] = min(lo[2], self.ground)
        centre = 0.5 * (lo + hi)
        return centre, max(0.5 * float(np.max(hi - lo)) * 1.1, 0.05)


def effector_frame(model: Model) -> str:
    """A default end effector: of the frames on the deepest body, the one farthest from that body's origin."""
    parents = model.body_parents
    depth = []
    for i in range(model.n_bodies):
        d, j = 0, i
        while j >= 0:
            d, j = d + 1, parents[j]
        depth.append(d)
    if not depth:
        return model.root_link
    deepest = int(np.argmax(depth))
    frames = [f for f in model.frame_names if model.frame_body(f) == deepest]
    return max(frames, key=lambda f: float(np.linalg.norm(model.frame_transform(f)[1])))


def skeleton(model: Model, t, q, effector: str | None = None, goal=None) -> Skeleton:
    """The stick figure of configurations q (K, nq) at times t (K,) [s].

    effector: frame whose path is drawn (default :func:`effector_frame`); goal: (3,) [m] or None."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    effector = effector or effector_frame(model)
    if not model.has_frame(effector):
        raise ValueError(f"unknown frame {effector!r}; frames: {', '.join(model.frame_names)}")
    bodies = list(model.body_names)
    names = [model.root_link] + bodies
    parent = [-1] + [p + 1 for p in model.body_parents]  # index into names; body -1 is the root link
    for frame in model.frame_names:
        if frame in names:
            continue
        body = model.frame_body(frame)
        if frame == effector or np.linalg.norm(model.frame_transform(frame)[1]) > 1e-9:
            names.append(frame)
            parent.append(body + 1)
    if effector not in names:  # an effector at its body's origin
        effector = bodies[model.frame_body(effector)] if model.frame_body(effector) >= 0 else model.root_link
    points = np.stack([frame_pose(model, q, name)[:, :3, 3] for name in names], axis=1)
    segments = np.array([(p, c) for c, p in enumerate(parent) if p >= 0], dtype=int).reshape(-1, 2)
    return Skeleton(np.asarray(t, dtype=float).ravel(), points, names, segments, names.index(effector),
                    None if goal is None else np.asarray(goal, dtype=float).ravel(),
                    ground=min(0.0, float(points[..., 2].min())))


def write_gif(sk: Skeleton, path: str | Path, *, frames: int = 30, size: int = 400, title: str = "",
              progress: bool = False) -> Path:
    """Write the motion as an animated GIF of ``frames`` frames (evenly spaced in time, played in
    real time, looping) of ``size`` x ``size`` pixels. Returns the path."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from PIL import Image

    index = np.unique(np.linspace(0, len(sk.t) - 1, max(2, frames)).round().astype(int))
    dpi = 100
    fig = Figure(figsize=(size / dpi, size / dpi), dpi=dpi)
    canvas = FigureCanvasAgg(fig)
    ax = fig.add_axes([0, 0, 1, 1], projection="3d")
    centre, half = sk.bounds()
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x [m]", fontsize=7), ax.set_ylabel("y [m]", fontsize=7), ax.set_zlabel("z [m]", fontsize=7)
    ax.tick_params(labelsize=6)
    ax.view_init(elev=20, azim=-60)
    g = np.linspace(-half, half, 2)
    gx, gy = np.meshgrid(centre[0] + g, centre[1] + g)
    ax.plot_surface(gx, gy, np.full_like(gx, sk.ground), color="0.85", alpha=0.5, linewidth=0)
    path_line, = ax.plot([], [], [], color="C1", lw=1.2, label="end-effector path")
    if sk.goal is not None:
        ax.scatter(*sk.goal, color="C3", marker="*", s=90, label="goal")
    links = [ax.plot([], [], [], color="C0", lw=3, solid_capstyle="round")[0] for _ in sk.segments]
    joints, = ax.plot([], [], [], "o", color="k", ms=3)
    tips = None if sk.forces is None else sk.forces.tips(half)
    arrows = [] if tips is None else [ax.plot([], [], [], color="C2", lw=2)[0] for _ in sk.forces.frames]
    if arrows:
        arrows[0].set_label(f"contact force (longest {sk.forces.largest:.3g} N)")
    label = ax.text2D(0.03, 0.95, "", transform=ax.transAxes, fontsize=8)
    ax.legend(loc="lower right", fontsize=7)
    images = []
    bar = _bar(len(index), "GIF frames", progress)
    for k in index:
        P = sk.points[k]
        for line, (i, j) in zip(links, sk.segments):
            line.set_data_3d(P[[i, j], 0], P[[i, j], 1], P[[i, j], 2])
        joints.set_data_3d(P[:, 0], P[:, 1], P[:, 2])
        for c, arrow in enumerate(arrows):
            A, B = sk.forces.at[k, c], tips[k, c]
            arrow.set_data_3d([A[0], B[0]], [A[1], B[1]], [A[2], B[2]])
        trail = sk.points[: k + 1, sk.effector]
        path_line.set_data_3d(trail[:, 0], trail[:, 1], trail[:, 2])
        label.set_text(f"{title}  t = {sk.t[k]:.2f} s".strip())
        canvas.draw()
        images.append(Image.fromarray(np.asarray(canvas.buffer_rgba())[..., :3]).convert("P", palette=Image.ADAPTIVE))
        bar.update()
    bar.close()
    duration = max(20, int(round(1000 * (sk.t[-1] - sk.t[0]) / max(len(index) - 1, 1))))
    path = Path(path)
    images[0].save(path, save_all=True, append_images=images[1:], duration=duration, loop=0)
    return path


def _bar(total: int, what: str, enabled: bool):
    """A tqdm bar when ``enabled`` (a terminal), else a no-op with the same methods."""
    if enabled:
        from tqdm import tqdm

        return tqdm(total=total, desc=what, unit="frame", leave=False)

    class _Quiet:
        def update(self, n=1):
            pass

        def close(self):
            pass

    return _Quiet()


def solution_skeleton(sol, samples: int = 121, effector: str | None = None) -> Skeleton:
    """The stick figure of a pyoptc.ocp Solution at ``samples`` times of its interpolation, drawn on the model
    the problem was given (locked joints as the fixed joints they are, each link where the tree puts it);
    the effector and the goal drawn are the goal's frame and position when the problem had one, else
    :func:`effector_frame` and where it ends."""
    if sol.model is None:
        raise ValueError("drawing a solution needs its model (Solution.from_json(path, model=...))")
    goal = sol.goal
    target = None if goal is None else goal.target
    if effector is None and target is not None:
        effector = target.frame
    effector = effector or effector_frame(sol.model)
    s = sol.sample(np.linspace(0.0, sol.T, samples))
    point = target.position if target is not None and target.position is not None else None
    if point is None:
        point = frame_pose(sol.model, s.q[-1], effector)[:3, 3]
    return skeleton(sol.full_model, s.t, sol.full_q(s.q), effector=effector, goal=point)


def solution_gif(sol, path: str | Path, *, frames: int = 30, size: int = 400, effector: str | None = None,
                 progress: bool = False) -> Path:
    """:func:`write_gif` of a Solution (see :func:`solution_skeleton`; a contact plan with its ground and
    forces, :func:`plan_skeleton`). Returns the path."""
    return write_gif(plan_skeleton(sol, solution_skeleton(sol, effector=effector)), path, frames=frames, size=size,
                     title=f"{sol.method}, N = {sol.N}", progress=progress)


def plan_skeleton(sol, sk: Skeleton) -> Skeleton:
    """``sk`` (a Solution's stick figure) with the plan's contact forces and its ground at the contacts' height
    (the lowest, if they differ); ``sk`` itself for a plan without contacts."""
    if not sol.contacts:
        return sk
    from .contact_forces import plan_arrows, with_contact_forces

    return with_contact_forces(sk, plan_arrows(sol, sol.model, sk.t), min(c.height for c in sol.contacts))
