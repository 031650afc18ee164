"""A self-contained interactive HTML page of a motion: the 3-D stick figure of
:mod:`pyoptc.viz.animation` and its meshes and obstacles (play/pause, a time slider, drag to rotate,
scroll to zoom) beside the joint-torque plots with their limits. One file, inline JavaScript and
data, no network access: the template is ``viewer_template.html`` next to this module. The meshes
are drawn with WebGL by the page's own few lines (flat-shaded triangles, an orthographic view, no
library), each mesh embedded once (base64 float32 vertices, uint32 faces; at most ``max_faces``
triangles in all, PAGE_FACES by default: about 2.5 MB) and each part's world pose at every frame
(base64 float32, 3 x 4 rows), computed in Python: the page does no kinematics. Without WebGL the page
draws the stick figure and says so. It writes one file from the data it is given and must not
compute dynamics or read other files.

Open ``page.html?t=0.5`` (a fraction of the duration) or ``page.html?frame=K`` to start paused there;
``&drag=DX,DY`` then rotates the view as a mouse drag of (DX, DY) pixels would (the same handlers).
"""
from __future__ import annotations

import base64
import html
import json
from pathlib import Path

import numpy as np

from . import meshes as parts_of
from .animation import Skeleton

#: Triangles in all that a page embeds (about 24 bytes each once encoded: ~2.5 MB).
PAGE_FACES = 100_000

_TEMPLATE = Path(__file__).with_name("viewer_template.html")


def _rounded(x, digits: int = 5):
    """Nested lists of floats rounded to ``digits`` decimals (mm/µs resolution keeps the page small);
    non-finite values become null."""
    a = np.asarray(x, dtype=float)
    out = np.round(a, digits).tolist()
    if np.all(np.isfinite(a)):
        return out

    def clean(v):
        if isinstance(v, list):
            return [clean(w) for w in v]
        return v if np.isfinite(v) else None

    return clean(out)


def _base64(a, dtype: str) -> str:
    return base64.b64encode(np.ascontiguousarray(a, dtype=dtype).tobytes()).decode("ascii")


def parts_data(parts, max_faces: int = PAGE_FACES) -> tuple[list, list]:
    """(meshes, parts) of the page: each distinct mesh once, {v: base64 float32 (V, 3) [m], f: base64 uint32
    (F, 3), faces: F}, decimated to ``max_faces`` triangles in all; each part {name, link (null for an
    obstacle), mesh (index), color RGBA, frames (K, or 1 for a fixed obstacle), poses: base64 float32
    (frames, 3, 4), the top rows of its world pose}."""
    meshes, index, out = [], {}, []
    for p in parts_of.decimated(parts, max_faces):
        if id(p.vertices) not in index:
            index[id(p.vertices)] = len(meshes)
            meshes.append({"v": _base64(p.vertices, "<f4"), "f": _base64(p.faces, "<u4"), "faces": len(p.faces)})
        out.append({"name": p.name, "link": p.link, "mesh": index[id(p.vertices)],
                    "color": [round(float(c), 4) for c in p.color], "frames": len(p.poses),
                    "poses": _base64(p.poses[:, :3, :], "<f4")})
    return meshes, out


def page_data(sk: Skeleton, torque_t, torque, joint_names, effort_limit=None, title: str = "", units=None,
              max_faces: int = PAGE_FACES) -> dict:
    """The page's data: the skeleton (t (K,), points (K, P, 3), segments, effector, goal, ground, forces (null
    or {at, tip: (K, C, 3) the arrows' ends [m], largest [N]}), view centre and half-width, meshes and parts
    (:func:`parts_data`)) and the torques (t (M,), tau (M, n) [N m | N], joint_names (n,), units (n,) "N m"
    or "N" (default "N m"), limits (n,) or null)."""
    centre, half = sk.bounds()
    torque = np.atleast_2d(np.asarray(torque, dtype=float))
    if torque.shape[1] != len(joint_names):
        raise ValueError(f"the torques have {torque.shape[1]} columns but {len(joint_names)} names are given")
    units = ["N m"] * len(joint_names) if units is None else list(units)
    limits = None if effort_limit is None else np.asarray(effort_limit, dtype=float)
    meshes, parts = parts_data(sk.parts, max_faces)
    return {
        "title": title, "t": _rounded(sk.t), "points": _rounded(sk.points), "names": list(sk.names),
        "segments": np.asarray(sk.segments).tolist(), "effector": int(sk.effector),
        "goal": None if sk.goal is None else _rounded(sk.goal), "ground": float(sk.ground),
        "centre": _rounded(centre), "half": float(half), "meshes": meshes, "parts": parts,
        "forces": None if sk.forces is None else {"at": _rounded(sk.forces.at), "tip": _rounded(sk.forces.tips(half)),
                                                  "largest": sk.forces.largest},
        "torque": {"t": _rounded(torque_t), "tau": _rounded(torque, 7), "joint_names": list(joint_names), "units": units,
                   "limits": [None if limits is None or not np.isfinite(x) or x <= 0 else float(x)
                              for x in (limits if limits is not None else [None] * torque.shape[1])]},
    }


def write_html(sk: Skeleton, path: str | Path, torque_t, torque, joint_names, effort_limit=None,
               title: str = "pyoptc motion", units=None, max_faces: int = PAGE_FACES) -> Path:
    """Write the page (see the module docstring). torque_t (M,) [s], torque (M, n), joint_names (n,),
    effort_limit (n,) (inf or 0: none drawn), units (n,) "N m" | "N" (by joint type: :func:`efforts`);
    the skeleton's parts decimated to ``max_faces`` triangles in all. Returns the path."""
    data = page_data(sk, torque_t, torque, joint_names, effort_limit, title, units, max_faces)
    text = json.dumps(data, separators=(",", ":")).replace("</", "<\\/")  # no "</script>" inside the data
    page = _TEMPLATE.read_text().replace("__TITLE__", html.escape(title)).replace("__DATA__", text)
    path = Path(path)
    path.write_text(page)
    return path


def efforts(model, names) -> tuple[np.ndarray, list[str], list[str]]:
    """The actuated coordinates among ``names`` (a plan's v_names: a floating base's 6 first, then its joints):
    (their column indices, their names, their units "N m" for a revolute joint and "N" for a prismatic one)."""
    types = dict(zip(model.body_joint_names, model.body_joint_types))
    actuated = np.asarray(model.actuated, dtype=bool)
    columns = np.flatnonzero(actuated[:len(names)])
    return (columns, [names[c] for c in columns],
            ["N" if types.get(names[c]) == "prismatic" else "N m" for c in columns])


def solution_page(sol, path: str | Path, *, effector: str | None = None, title: str | None = None,
                  max_faces: int = PAGE_FACES, **drawn) -> Path:
    """The page of a pyoptc.ocp Solution: its motion (:func:`pyoptc.viz.animation.solution_skeleton`, which
    takes ``drawn``: geometry=, obstacles=, meshes=) and the torques of its actuated joints at the
    collocation points against the effort limits of its bounds (a floating base's rows, which no motor
    drives, and passive joints left out). Returns the path."""
    from .animation import plan_skeleton, solution_skeleton

    pts = sol.points()
    columns, names, units = efforts(sol.model, sol.v_names)
    limits = sol.bounds.tau_max[columns] if sol.bounds is not None else None
    return write_html(plan_skeleton(sol, solution_skeleton(sol, effector=effector, **drawn)), path, pts["t"],
                      pts["tau"][:, columns], names, limits, title=title or f"{sol.method}, N = {sol.N}, cost {sol.cost:.4g}",
                      units=units, max_faces=max_faces)
