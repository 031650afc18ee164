"""A Solution as data: the dict :meth:`pyoptc.ocp.Solution.to_json` writes, and reading one back, checked.

The dict holds the trajectory (every point's values), the solve's results, what it was solved for
(bounds, start, goal, waypoints, contacts, locked joints: pyoptc.ocp.serialization's entries) and the
robot itself as ``"robot": {"model": Model.to_state()}`` (the model the problem was given; the solved
one is it with the locked joints fixed), so that a file is a complete plan: ``Solution.from_json(path)``,
``pyoptc verify`` and ``pyoptc simulate`` need nothing else. A file may come from someone else: reading
it never runs code (the robot is a model state or URDF text, read by pyoptc.ocp.serialization's
robot reader, never a function to call), and every entry is checked against the model (sizes, names,
the grid of the times) with a ValueError naming the entry; whether the plan is any good is for
verify() to say. It must not import the problem or the transcription.
"""
from __future__ import annotations

import math

import numpy as np

from ..model.locking import lock_joints
from .floating_base import coordinate_names
from .methods import Collocation, discretization
from .serialization import file_number, robot_model, targets_from_data, targets_to_data
from .solver import Stats
from .spec import ProblemSpec
from .trajectory import Trajectory

ARRAYS = ("t", "q", "v", "a", "tau", "t_mid", "q_mid", "v_mid", "a_mid", "tau_mid", "velocity_slack_mid")


def to_dict(sol) -> dict:
    """The JSON-ready dict of a Solution (see the module docstring)."""
    arrays = {name: getattr(sol, name) for name in ARRAYS}
    robot = None if sol.full_model is None else {"model": sol.full_model.to_state()}
    return {"method": sol.method, "N": sol.N, "form": sol.form, "success": sol.success,
            "status": sol.status, "message": sol.message, "iterations": sol.iterations,
            "solve_time": sol.solve_time, "build_time": sol.build_time, "cost": sol.cost,
            "cost_terms": sol.cost_terms, "cost_weights": sol.cost_weights, "T": sol.T,
            "joint_names": sol.joint_names, "locked_joints": sol.locked_joints, "timing": sol.timing,
            "floating_base": sol.floating_base, "ball_joints": list(sol.spec.ball_joints),
            "passive_joints": sol.passive_joints, "warnings": sol.warnings,
            "contact_constraints": sol.contact_constraints,
            **targets_to_data(sol.bounds, sol.start, sol.goal, sol.waypoints, sol.contacts),
            "contact_forces": {k: v.tolist() for k, v in sol.contact_forces.items()},
            "contact_forces_mid": None if sol.contact_forces_mid is None else
            {k: v.tolist() for k, v in sol.contact_forces_mid.items()},
            **{k: None if v is None else v.tolist() for k, v in arrays.items()},
            "robot": robot}


def _number(x, what: str) -> float:
    """A float from a file: a number, null or "nan" / "inf" / "-inf" (NaN for null)."""
    return file_number(x, what, null_is_nan=True)


def _array(x, what: str, shape: tuple) -> np.ndarray:
    """A float array of ``shape`` from nested lists (null entries NaN), or ValueError naming ``what``."""
    def entry(e):
        if isinstance(e, list):
            return [entry(f) for f in e]
        return _number(e, what)

    if not isinstance(x, list):
        raise ValueError(f"{what}: expected a list of numbers, got {type(x).__name__}")
    try:
        a = np.array(entry(x), dtype=float)
    except ValueError as error:
        raise ValueError(f"{what}: not an array of numbers ({error})") from None
    if a.shape != shape:
        raise ValueError(f"{what}: expected shape {shape}, got {a.shape}")
    return a


def _model(d: dict, model, base_dir):
    """(full model or None, the model solved on): ``model`` as given (the solved one), else the file's robot
    with its locked joints fixed, else the "model" entry of files of earlier versions (URDF text only)."""
    locked = d.get("locked_joints") or {}
    if not isinstance(locked, dict):
        raise ValueError("locked_joints: expected a dict {joint: position}")
    if model is not None:
        return None, model
    source = d.get("robot")
    if source is None and isinstance(d.get("model"), dict) and "urdf_xml" in d["model"]:  # (pyoptc plan's, earlier)
        source = {"urdf": d["model"]["urdf_xml"], "floating_base": bool(d["model"].get("floating_base", False))}
    if source is None:
        return None, None
    full = robot_model(source, base_dir)
    return full, lock_joints(full, locked)


def from_dict(cls, d: dict, model=None, base_dir=None):
    """A ``cls`` (Solution) from :func:`to_dict`'s data, checked (see the module docstring). ``model``: the
    model the plan was solved on (default: the file's robot)."""
    if not isinstance(d, dict):
        raise ValueError(f"not a solution: expected a JSON object, got {type(d).__name__}")
    missing = [k for k in ("method", "T", "t", "q", "v", "a", "tau", "joint_names", "success", "status") if k not in d]
    if missing:
        raise ValueError(f"not a pyoptc solution: missing {', '.join(missing)}")
    if not isinstance(d["t"], list) or len(d["t"]) < 2:
        raise ValueError("t: expected the N + 1 >= 2 times of the knots")
    N = len(d["t"]) - 1
    if d.get("N", N) != N:
        raise ValueError(f"N = {d.get('N')!r} but t has {len(d['t'])} knots")
    form = d.get("form", d.get("dynamics"))  # (files written before the rename say "dynamics")
    collocation = Collocation(d["method"], N, form)  # (validates them)
    method = discretization(collocation.method, N, d.get("contact_constraints") or "knots")
    floating = d.get("floating_base", False)
    if not isinstance(floating, bool):
        raise ValueError("floating_base: expected true or false")
    names = d["joint_names"]
    if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
        raise ValueError("joint_names: expected a list of names")
    balls = d.get("ball_joints") or []  # (absent from earlier files: none)
    if not isinstance(balls, list) or not all(isinstance(n, str) and n in names for n in balls):
        raise ValueError(f"ball_joints: expected a list of names in joint_names, got {balls!r}")
    full, reduced = _model(d, model, base_dir)
    q_names, v_names = coordinate_names(names, floating, balls)
    if reduced is not None:
        kinds = dict(zip(reduced.body_joint_names, reduced.body_joint_types))
        moving = [j for j in reduced.joint_names if kinds.get(j) != "free_flyer"]
        model_balls = [j for j in moving if kinds.get(j) == "spherical"]
        if bool(reduced.floating_base) != floating or moving != names or model_balls != balls:
            raise ValueError(f"the plan's joints {names} (floating base: {floating}, ball joints: {balls}) are not "
                             f"those of its model {moving} (floating base: {bool(reduced.floating_base)}, ball "
                             f"joints: {model_balls})")
    nq, nv = len(q_names), len(v_names)
    T = _number(d["T"], "T")
    if not T > 0 and not math.isnan(T):
        raise ValueError(f"T must be > 0 s, got {T:g}")
    arrays = {"t": _array(d["t"], "t", (N + 1,))}
    for name, n in (("q", nq), ("v", nv), ("a", nv), ("tau", nv)):
        arrays[name] = _array(d[name], name, (N + 1, n))
    interior = bool(method.interior)
    for name, n in (("t_mid", None), ("q_mid", nq), ("v_mid", nv), ("a_mid", nv), ("tau_mid", nv)):
        if interior:
            arrays[name] = _array(d.get(name), name, (N,) if n is None else (N, n))
        elif d.get(name) is not None:
            raise ValueError(f"{name}: the {method.name} method has no interior points")
    slack = d.get("velocity_slack_mid")  # (absent from earlier files: none)
    arrays["velocity_slack_mid"] = None if slack is None else _array(slack, "velocity_slack_mid", (N, nv))
    if np.isfinite(T):
        grid = np.linspace(0.0, T, N + 1)
        mid = (np.arange(N) + 0.5) * T / N
        if np.abs(arrays["t"] - grid).max() > 1e-9 * T or interior and np.abs(arrays["t_mid"] - mid).max() > 1e-9 * T:
            raise ValueError(f"t: the times are not the uniform grid of T = {T:g} s with N = {N} intervals")
    targets = targets_from_data(d, nq, nv, T if np.isfinite(T) else 1e300)
    contacts = targets["contacts"]
    frames = [c.frame for c in contacts]
    if reduced is not None:
        unknown = [f for f in frames if not reduced.has_frame(f)]
        if unknown:
            raise ValueError(f"contacts: unknown frame(s) {unknown} of the model")
    forces, forces_mid = d.get("contact_forces") or {}, d.get("contact_forces_mid")
    if not isinstance(forces, dict) or sorted(forces) != sorted(frames):
        raise ValueError(f"contact_forces: expected one entry per contact {frames}")
    size = {c.frame: c.size for c in contacts}
    contact_forces = {k: _array(v, f"contact_forces {k}", (N + 1, size[k])) for k, v in forces.items()}
    if interior and frames:
        if not isinstance(forces_mid, dict) or sorted(forces_mid) != sorted(frames):
            raise ValueError(f"contact_forces_mid: expected one entry per contact {frames}")
        forces_mid = {k: _array(v, f"contact_forces_mid {k}", (N, size[k])) for k, v in forces_mid.items()}
    elif interior:
        forces_mid = {}
    else:
        forces_mid = None
    weights = d.get("cost_weights") or {}
    if not isinstance(weights, dict):
        raise ValueError("cost_weights: expected a dict")
    cost_weights = {str(k): _number(v, f"cost_weights {k}") for k, v in weights.items()}
    spec = ProblemSpec(
        model=full if full is not None else reduced, reduced_model=reduced, joint_names=names, q_names=q_names,
        v_names=v_names, floating_base=floating, t_min=T, t_max=T, bounds=targets["bounds"],
        q0=None if targets["start"] is None else targets["start"][0],
        v0=None if targets["start"] is None else targets["start"][1], goal=targets.get("goal"),
        waypoints=targets["waypoints"], contacts=contacts, cost_weights=cost_weights,
        locked_joints=d.get("locked_joints") or {}, passive_joints=tuple(d.get("passive_joints") or ()),
        ball_joints=tuple(balls), actuated=None if reduced is None else np.asarray(reduced.actuated, dtype=bool))
    trajectory = Trajectory(method=method, form=collocation.form, T=T, **arrays, contact_forces=contact_forces,
                            contact_forces_mid=forces_mid)
    terms = d.get("cost_terms") or {}
    if not isinstance(terms, dict):
        raise ValueError("cost_terms: expected a dict")
    iterations = d.get("iterations", 0)
    stats = Stats(success=d["success"] is True, status=str(d["status"]), message=str(d.get("message", "")),
                  iterations=iterations if isinstance(iterations, int) else 0,
                  solve_time=_number(d.get("solve_time"), "solve_time"),
                  build_time=_number(d.get("build_time"), "build_time"), cost=_number(d.get("cost"), "cost"),
                  cost_terms={str(k): _number(v, f"cost_terms {k}") for k, v in terms.items()},
                  cost_weights=cost_weights)
    warnings = d.get("warnings") or []
    return cls(spec, trajectory, stats, warnings=[str(w) for w in warnings] if isinstance(warnings, list) else [])
