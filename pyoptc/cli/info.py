"""``pyoptc info ROBOT.urdf``: the kinematic tree as the model sees it (after fixed joints are
merged), its sizes, masses, frames and the warnings of loading. It reads the model's properties
and prints; it must not parse the URDF itself."""
from __future__ import annotations

import numpy as np

from .common import Output, json_option, load_model


def register(subparsers, parents) -> None:
    p = subparsers.add_parser(
        "info", parents=parents, help="print a URDF's tree, sizes, masses and frames",
        description="Load a URDF and print its tree (joint name, type, axis, limits, child link and its mass), "
        "nq / nv, the total mass, the frames and the warnings of loading.")
    p.add_argument("urdf", help="URDF file")
    p.add_argument("--floating-base", action="store_true", help="add a free-flyer root joint")
    json_option(p)
    p.set_defaults(func=run)


def _fmt(x: float) -> str:
    return f"{x:.4g}"  # inf / -inf where unbounded


def describe(model) -> dict:
    """JSON-ready description: sizes, mass, joints (name, type, axis, limits, child link, mass), frames."""
    names = list(model.joint_names)
    joints = []
    for i, body in enumerate(model.body_names):
        joint, kind = model.body_joint_names[i], model.body_joint_types[i]
        parent = model.body_parents[i]
        entry = {"name": joint, "type": kind, "child": body, "child_mass": model.frame_mass(body),
                 "parent": ("world" if model.floating_base else model.root_link) if parent < 0
                 else model.body_names[parent], "parent_index": parent,
                 "axis": np.asarray(model.body_axes[i]).tolist()}
        if joint in names:
            k = names.index(joint)
            iq, iv = model.idx_q[k], model.idx_v[k]
            entry.update(velocity=float(model.velocity_limit[iv]), effort=float(model.effort_limit[iv]))
            if kind != "spherical":  # (a ball joint's q is a quaternion: no position limits)
                entry.update(lower=float(model.lower_position_limit[iq]), upper=float(model.upper_position_limit[iq]))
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
            unit = "m" if j["type"] == "prismatic" else "rad"
            limits = ""
            if "lower" in j:
                limits = (f"  [{_fmt(j['lower'])}, {_fmt(j['upper'])}] {unit}, |v| <= {_fmt(j['velocity'])}, "
                          f"|tau| <= {_fmt(j['effort'])}")
            if "mimics" in j:
                m = j["mimics"]
                limits = f"  = {m['multiplier']:g} x {m['joint']} + {m['offset']:g}"
            axis = ", axis [" + " ".join(f"{a:.3g}" for a in j["axis"]) + "]" if any(j["axis"]) else ""
            frames = f"  frames: {', '.join(j['frames'])}" if j["frames"] else ""
            lines.append(f"{indent}{'└─' if last else '├─'} {j['name']} ({j['type']}{axis}){limits}"
                         f" -> {j['child']} ({j['child_mass']:.4g} kg){frames}")
            walk(i, indent + ("   " if last else "│  "))

    walk(-1, "")
    return lines


def run(args) -> int:
    out = Output(args)
    model, _ = load_model(args.urdf, args.floating_base)
    d = describe(model)
    out.say(f"{args.urdf}: nq = {d['nq']}, nv = {d['nv']}, {len(d['joint_names'])} joints, "
            f"total mass {d['total_mass']:.4g} kg, gravity {d['gravity']} m/s^2", "")
    out.say(*tree_lines(d))
    out.say("", f"frames ({len(d['frames'])}): {', '.join(d['frames'])}")
    if d["warnings"]:
        out.say("warnings:", *(f"  {w}" for w in d["warnings"]))
    else:
        out.say("warnings: none")
    out.summary = {"urdf": args.urdf, **d}
    out.finish()
    return 0
