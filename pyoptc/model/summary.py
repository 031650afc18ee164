"""A model in words: :func:`describe` (sizes, masses, the kinematic tree as the model sees it after fixed
joints are merged, each moving joint's type, axis and limits, frames, the warnings of loading, as JSON-ready
data), :func:`tree_lines` (that tree as text, one joint per line: what ``pyoptc info`` prints) and
:func:`html` (Jupyter's view of a Model). It reads the model's properties; it must not parse a URDF or
compute any dynamics.
"""
from __future__ import annotations

import html as _html

import numpy as np


def _fmt(x: float) -> str:
    return f"{x + 0.0:.4g}"  # (+ 0.0: no "-0")


def _limit(what: str, value: float, unit: str) -> str:
    # (0 is unspecified, as URDF parsers write it for a missing attribute, and as the OCP reads it)
    return f"{what} <= {_fmt(value)} {unit}" if np.isfinite(value) and value != 0 else f"{what} none"


def describe(model) -> dict:
    """JSON-ready description: sizes, mass, joints (name, type, axis, limits, child link, mass), frames.
    A revolute joint without position limits is "continuous" (as URDF calls it); a limit not given is inf
    here (None in --json), and "none" in the text, as is a 0 (or lower == upper), which URDF parsers write
    for a missing attribute and the OCP reads as unspecified."""
    names = list(model.joint_names)
    joints = []
    for i, body in enumerate(model.body_names):
        joint, kind = model.body_joint_names[i], model.body_joint_types[i]
        parent = model.body_parents[i]
        entry = {"name": joint, "type": kind, "child": body, "child_mass": model.frame_mass(body),
                 "parent": ("world" if model.floating_base else model.root_link) if parent < 0
                 else model.body_names[parent], "parent_index": parent,
                 "axis": (np.asarray(model.body_axes[i]) + 0.0).tolist()}
        if joint in names:
            k = names.index(joint)
            iq, iv = model.idx_q[k], model.idx_v[k]
            entry.update(velocity=float(model.velocity_limit[iv]), effort=float(model.effort_limit[iv]),
                         actuated=bool(model.actuated[iv]))
            if kind != "spherical":  # (a ball joint's q is a quaternion: no position limits)
                entry.update(lower=float(model.lower_position_limit[iq]), upper=float(model.upper_position_limit[iq]))
            if kind == "revolute" and not np.isfinite(entry["lower"]) and not np.isfinite(entry["upper"]):
                entry["type"] = "continuous"
        mimic = {m[0]: m[1:] for m in model.mimic_joints}
        if joint in mimic:
            entry["mimics"] = {"joint": mimic[joint][0], "multiplier": mimic[joint][1], "offset": mimic[joint][2]}
        entry["frames"] = [f for f in model.frame_names if f != body and model.frame_body(f) == i]
        joints.append(entry)
    return {"root": model.root_link, "root_frames": [f for f in model.frame_names if f != model.root_link
                                                     and model.frame_body(f) < 0],
            "nq": model.nq, "nv": model.nv, "floating_base": model.floating_base,
            "total_mass": model.total_mass, "gravity": np.asarray(model.gravity).tolist(),
            "joints": joints, "joint_names": names, "frames": list(model.frame_names),
            "warnings": list(model.warnings)}


def tree_lines(d: dict) -> list[str]:
    """The tree, one joint per line, children indented under their parent."""
    children: dict[int, list[tuple[int, dict]]] = {}
    for i, j in enumerate(d["joints"]):
        children.setdefault(j["parent_index"], []).append((i, j))
    root = "world (the free-flyer joint moves the root link)" if d["floating_base"] else f"{d['root']}  (root link)"
    lines = [root + (f"  frames: {', '.join(d['root_frames'])}" if d["root_frames"] else "")]

    def walk(body: int, indent: str) -> None:
        kids = children.get(body, [])
        for n, (i, j) in enumerate(kids):
            last = n == len(kids) - 1
            unit, force = ("m", "N") if j["type"] == "prismatic" else ("rad", "N m")
            limits = ""
            if "velocity" in j:  # (a ball joint has no position limits)
                lower, upper = j.get("lower", -np.inf), j.get("upper", np.inf)
                position = f"[{_fmt(lower)}, {_fmt(upper)}] {unit}" \
                    if (np.isfinite(lower) or np.isfinite(upper)) and lower != upper else "position limits none"
                effort = _limit("|tau|", j["effort"], force) if j["actuated"] else "passive (tau = 0)"
                limits = f"  {position}, {_limit('|v|', j['velocity'], unit + '/s')}, {effort}"
            if "mimics" in j:
                m = j["mimics"]
                limits = f"  = {m['multiplier']:g} x {m['joint']} + {m['offset']:g}"
            axis = ", axis [" + " ".join(_fmt(a) for a in j["axis"]) + "]" if any(j["axis"]) else ""
            frames = f"  frames: {', '.join(j['frames'])}" if j["frames"] else ""
            lines.append(f"{indent}{'└─' if last else '├─'} {j['name']} ({j['type']}{axis}){limits}"
                         f" -> {j['child']} ({j['child_mass']:.4g} kg){frames}")
            walk(i, indent + ("   " if last else "│  "))

    walk(-1, "")
    return lines


def text(model) -> str:
    """The header line, the tree, the frames and the warnings (what ``pyoptc info`` prints, without the file)."""
    d = describe(model)
    lines = [f"nq = {d['nq']}, nv = {d['nv']}, {len(d['joint_names'])} joints, total mass {d['total_mass']:.4g} kg, "
             f"gravity {d['gravity']} m/s^2", "", *tree_lines(d), "",
             f"frames ({len(d['frames'])}): {', '.join(d['frames'])}"]
    lines += ["warnings:", *(f"  {w}" for w in d["warnings"])] if d["warnings"] else ["warnings: none"]
    return "\n".join(lines)


def html(model) -> str:
    """Jupyter's view of a Model: :func:`text` as preformatted text."""
    return f"<pre>{_html.escape(text(model), quote=False)}</pre>"
