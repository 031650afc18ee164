"""A robot's motion as a 3-D stick figure and its meshes: the geometry (:func:`skeleton`, from
pyoptc.frame_pose; the visual meshes and the obstacles as :mod:`pyoptc.viz.meshes` parts) and a GIF
of it (:func:`write_gif`, matplotlib + Pillow). The interactive page is
:mod:`pyoptc.viz.html_viewer`, drawn from the same :class:`Skeleton`. It draws the motion it is
given: it must not simulate or solve.

The figure has a point at the origin of every body frame (the frame of the joint that moves the
body, Featherstone's / the URDF's child-link frame) and of every other frame that is offset from
its body (fixed links such as a tool), and a segment from each to its parent; the end-effector's
path, the ground plane z = 0 and the goal are drawn with it. When the robot has visual geometry
the meshes are drawn instead of the stick figure (``meshes=False``: the stick figure only).
Lengths in m, times in s.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

import warnings

import numpy as np

from .._core import Model, frame_pose
from ..geometry.shapes import HalfSpace
from . import meshes as parts_of

#: Triangles in all drawn in a GIF frame (matplotlib sorts and fills each one: keep it small).
GIF_FACES = 4000


@dataclass
class Skeleton:
    """Stick-figure geometry at K time samples.

    t: (K,) [s]; points: (K, P, 3) world positions [m] of the frames ``names`` (P,);
    segments: (S, 2) indices into ``names`` (parent, child); effector: index of the end-effector
    point; goal: (3,) [m] or None; ground: the ground plane's height [m]; forces: contact forces drawn as
    arrows (pyoptc.viz.contact_forces.ContactArrows) or None; parts: the robot's meshes (poses at the K
    times) and the obstacles (one pose), pyoptc.viz.meshes.Part."""

    t: np.ndarray
    points: np.ndarray
    names: list[str]
    segments: np.ndarray
    effector: int
    goal: np.ndarray | None = None
    ground: float = 0.0
    extra: dict = field(default_factory=dict)
    forces: object = None
    parts: tuple = ()

    @property
    def robot_parts(self) -> list:
        """The parts that move with the robot (its meshes)."""
        return [p for p in self.parts if p.link is not None]

    def bounds(self) -> tuple[np.ndarray, float]:
        """Centre (3,) and half-width [m] of a cube holding every point, the goal, the parts (but a half-space's
        plane) and the ground below."""
        pts = self.points.reshape(-1, 3)
        if self.goal is not None:
            pts = np.vstack([pts, self.goal])
        corners = [p.corners().reshape(-1, 3) for p in self.parts if p.bounded]
        pts = np.vstack([pts, *corners])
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


def skeleton(model: Model, t, q, effector: str | None = None, goal=None, *, geometry=None, obstacles=None,
             meshes: bool | None = None) -> Skeleton:
    """The stick figure of configurations q (K, nq) at times t (K,) [s], with the robot's meshes and the obstacles.

    effector: frame whose path is drawn (default :func:`effector_frame`); goal: (3,) [m] or None;
    geometry: a pyoptc.geometry RobotGeometry whose visual elements are drawn (default: the model's
    ``visual_geometry`` if it has one); obstacles: pyoptc.geometry shapes placed in the world (a list or
    a dict name -> shape); meshes: False draws the stick figure only, True warns when there is no
    geometry to draw, None (default) draws what there is."""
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
    sk = Skeleton(np.asarray(t, dtype=float).ravel(), points, names, segments, names.index(effector),
                  None if goal is None else np.asarray(goal, dtype=float).ravel(),
                  ground=min(0.0, float(points[..., 2].min())))
    return with_parts(sk, model, q, geometry, obstacles, meshes)


def with_parts(sk: Skeleton, model: Model, q, geometry=None, obstacles=None, meshes: bool | None = None) -> Skeleton:
    """``sk`` (the figure of q (K, nq)) with the meshes of ``geometry`` and the ``obstacles`` (see :func:`skeleton`);
    the half-spaces' planes sized by the view of everything else."""
    if meshes is not False and geometry is None:
        geometry = getattr(model, "visual_geometry", None)
    robot = []
    if meshes is not False and geometry is not None:
        robot = parts_of.robot_parts(model, geometry, q)
    if meshes and not robot:
        warnings.warn("viewer: no visual geometry to draw (give geometry=pyoptc.geometry.load_geometry(urdf, "
                      "package_dirs=[...])); drawing the stick figure", UserWarning, stacklevel=3)
    items = parts_of.obstacle_items(obstacles)
    solids = [(n, s) for n, s in items if not isinstance(s, HalfSpace)]
    sk = dataclasses.replace(sk, parts=tuple(robot + parts_of.obstacle_parts(solids)))
    planes = [(n, s) for n, s in items if isinstance(s, HalfSpace)]
    if planes:
        sk = dataclasses.replace(sk, parts=sk.parts + tuple(parts_of.obstacle_parts(planes, *sk.bounds())))
    return sk


def write_gif(sk: Skeleton, path: str | Path, *, frames: int = 30, size: int = 400, title: str = "",
              progress: bool = False, max_faces: int = GIF_FACES) -> Path:
    """Write the motion as an animated GIF of ``frames`` frames (evenly spaced in time, played in
    real time, looping) of ``size`` x ``size`` pixels, the parts decimated to ``max_faces`` triangles
    in all. Returns the path."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection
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
    ax.plot_surface(gx, gy, np.full_like(gx, sk.ground), color="0.85", alpha=0.5, linewidth=0, zorder=0)
    path_line, = ax.plot([], [], [], color="C1", lw=1.2, label="end-effector path")
    if sk.goal is not None:
        ax.scatter(*sk.goal, color="C3", marker="*", s=90, label="goal")
    parts = parts_of.decimated(sk.parts, max_faces)
    light = _towards_viewer(elev=20, azim=-60)
    # matplotlib orders whole collections by depth, then the polygons within one: the ground, the half-spaces'
    # planes (which cover the view), then the solids, sorted together, then the lines
    ax.computed_zorder = not parts
    planes = [p for p in parts if not p.bounded]
    parts = [p for p in parts if p.bounded]
    if planes:
        triangles, colors = shaded_triangles(planes, 0, light)
        ax.add_collection3d(Poly3DCollection(triangles, facecolors=colors, linewidths=0, zorder=0.5))
    solids = Poly3DCollection([], linewidths=0, zorder=1)
    ax.add_collection3d(solids)
    stick = not sk.robot_parts  # the meshes hide the figure: drawn without it
    links = [ax.plot([], [], [], color="C0", lw=3, solid_capstyle="round")[0] for _ in sk.segments] if stick else []
    joints, = ax.plot([], [], [], "o", color="k", ms=3 if stick else 0)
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
        if parts:
            triangles, colors = shaded_triangles(parts, k, light)
            solids.set_verts(triangles)
            solids.set_facecolor(colors)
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


def _towards_viewer(elev: float, azim: float) -> np.ndarray:
    """The unit vector from the scene towards matplotlib's camera at (elev, azim) [deg], raised a little:
    the light."""
    e, a = np.radians(elev), np.radians(azim)
    d = np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e) + 0.5])
    return d / np.linalg.norm(d)


def shaded_triangles(parts, k: int, light) -> tuple[np.ndarray, np.ndarray]:
    """The parts' triangles (T, 3, 3) in the world at time index k and their colours (T, 4), Lambert-shaded
    (0.45 + 0.55 |n . light|: two-sided, a decimated mesh's winding is not trusted)."""
    triangles, colors = [], []
    for p in parts:
        pose = p.poses[min(k, len(p.poses) - 1)]
        world = p.vertices @ pose[:3, :3].T + pose[:3, 3]
        tri = world[p.faces]
        n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
        shade = 0.45 + 0.55 * np.abs(n @ light)
        rgba = np.tile(np.asarray(p.color, dtype=float), (len(tri), 1))
        rgba[:, :3] *= shade[:, None]
        triangles.append(tri), colors.append(rgba)
    if not triangles:
        return np.zeros((0, 3, 3)), np.zeros((0, 4))
    return np.concatenate(triangles), np.concatenate(colors)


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


def solution_skeleton(sol, samples: int = 121, effector: str | None = None, *, geometry=None, obstacles=None,
                      meshes: bool | None = None) -> Skeleton:
    """The stick figure of a pyoptc.ocp Solution at ``samples`` times of its interpolation, drawn on the model
    the problem was given (locked joints as the fixed joints they are, each link where the tree puts it);
    the effector and the goal drawn are the goal's frame and position when the problem had one, else
    :func:`effector_frame` and where it ends. The meshes of ``geometry`` (default: the model's
    ``visual_geometry``, else the geometry of the plan's ``avoid`` constraints), the plan's obstacles and
    ``obstacles`` are drawn with it (see :func:`skeleton`)."""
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
    if geometry is None and meshes is not False:
        geometry = parts_of.geometry_of(sol)
    obstacles = parts_of.obstacles_of(sol) + parts_of.obstacle_items(obstacles)
    return skeleton(sol.full_model, s.t, sol.full_q(s.q), effector=effector, goal=point, geometry=geometry,
                    obstacles=obstacles, meshes=meshes)


def solution_gif(sol, path: str | Path, *, frames: int = 30, size: int = 400, effector: str | None = None,
                 progress: bool = False, **drawn) -> Path:
    """:func:`write_gif` of a Solution (see :func:`solution_skeleton`, which takes ``drawn``: geometry=,
    obstacles=, meshes=; a contact plan with its ground and forces, :func:`plan_skeleton`). Returns the path."""
    return write_gif(plan_skeleton(sol, solution_skeleton(sol, effector=effector, **drawn)), path, frames=frames,
                     size=size, title=f"{sol.method}, N = {sol.N}", progress=progress)


def plan_skeleton(sol, sk: Skeleton) -> Skeleton:
    """``sk`` (a Solution's stick figure) with the plan's contact forces and its ground at the contacts' height
    (the lowest, if they differ); ``sk`` itself for a plan without contacts."""
    if not sol.contacts:
        return sk
    from .contact_forces import plan_arrows, with_contact_forces

    return with_contact_forces(sk, plan_arrows(sol, sol.model, sk.t), min(c.height for c in sol.contacts))
