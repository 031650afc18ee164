"""A Problem as data: plain dicts (numbers, strings, lists) that JSON and YAML files hold.

    d = prob.to_dict();  prob2 = Problem.from_dict(d)      # prob2.to_dict() == d
    prob.to_json("p.json");  Problem.from_json("p.json")    # also to_yaml / from_yaml (PyYAML)

The description holds everything a solve depends on: the robot (every parameter of the C++
model, ``Model.to_state()``: tree, inertias, limits, friction and armature with their switches,
gravity, floating base), locked joints, the discretization (N, method, form), the horizon T
(a number, or [t_min, t_max] for a free final time), start, goal, waypoints, bounds, the weights
of the built-in cost terms and ``solver_options``; contacts as ``contacts: [{frame, phases: [[t0, t1],
...], kind, friction, normal, height}]`` and the reference rotation of the base-orientation cost as
``base_reference`` (3x3 rows); the state-deviation cost's reference as ``state_reference: {q,
configuration_weights, velocity_weights}``. Arrays are lists in ``prob.joint_names`` order,
SI units; a frame orientation is a 3x3 rotation matrix (rows). inf and NaN, which JSON lacks,
are written as the strings "inf", "-inf", "nan" (read back by float()).

Custom costs and path constraints are CasADi functions, not data: ``to_dict`` raises a
ValueError naming the term (pickle the Problem instead; casadi.Function pickles). Collision
avoidance is data: ``collision: [{kind: avoid, name, margin, max_spheres, obstacles: {name: shape}},
{kind: self_collision, name, margin, max_spheres, disable: [[link, link], ...]}]`` (shapes as
``Shape.to_dict`` writes them), on the model's own geometry (the model state's ``geometry``, or
the URDF of ``robot: {urdf: ...}``); an obstacle in a file is a primitive, never a mesh (a file
reference: refused by name), and what is read goes through ``prob.avoid`` / ``avoid_self_collision``
(at most MAX_OBSTACLES obstacles per entry).

A description is data that may come from someone else: reading one runs no code and loads no
library. The solver options that reach the compiler, the loader or the file system (``compile``,
``cache_dir``, IPOPT's file and library names: pyoptc.ocp.trusted) are refused in it with a
ValueError, and ``to_dict`` leaves them out (they stay on the Problem; pickling keeps them).
Files are read as bounded data (pyoptc._files: regular files of at most 64 MiB by default; YAML
aliases may not expand a document beyond 1 000 000 nodes).

A hand-written description may give the robot by its source instead of its parameters:
``robot: {urdf: PATH_OR_XML, floating_base: false, gravity: [0, 0, -9.81], joint_friction: false,
coulomb_smoothing: 0, damping: ..., friction: ..., armature: ...}`` (a relative PATH is relative
to the file's folder, or to ``base_dir``).

This module imports no other part of :mod:`pyoptc.ocp` than spec, methods, trusted and collision
(the Problem class is passed in); it must not import the problem, the transcription or the solution.
"""
from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np

from .._core import Model
from .._files import bounded_json, bounded_yaml, read_text
from ..geometry.shapes import SHAPES, shape_from_dict
from .collision import collision_constraints
from .methods import DEFAULT_METHOD, check_contact_constraints
from .spec import COST_TERMS, Bounds, Contact, FrameTarget, Goal, Waypoint
from .trusted import refuse_from_file, without_trusted_only

FORMAT = "pyoptc.ocp.Problem"
VERSION = 1
#: Keys of ``Problem.solver_options``: IPOPT options and the transcription options of Problem.solve
#: (pyoptc.ocp.transcription.Transcription; contact_constraints: "knots" or "points", how a contact
#: phase is held, pyoptc.ocp.methods.CONTACT_CONSTRAINTS).
SOLVER_OPTIONS = ("ipopt", "hessian", "expand", "use_map", "compile", "cache_dir", "map_parallelization",
                  "enforce_between", "contact_constraints")
_KEYS = ("format", "version", "robot", "locked_joints", "N", "method", "form", "T", "start", "goal", "waypoints",
         "bounds", "costs", "solver_options", "contacts", "base_reference", "state_reference",
         "collision")
_CONTACT_KEYS = ("frame", "phases", "kind", "friction", "normal", "height")
_BOUNDS = ("q_min", "q_max", "v_max", "tau_max")
_ROBOT_SOURCE_KEYS = ("urdf", "package_dirs", "floating_base", "gravity", "joint_friction", "coulomb_smoothing",
                      "damping", "friction", "armature")
_COLLISION_KEYS = {"avoid": ("kind", "name", "margin", "max_spheres", "obstacles"),
                   "self_collision": ("kind", "name", "margin", "max_spheres", "disable")}
#: Obstacles of one avoid entry of a file, at most (each adds a row per sphere and collocation point).
MAX_OBSTACLES = 1000


# --------------------------------------------------------------------------- to data

def _list(x) -> list | None:
    return None if x is None else np.asarray(x, dtype=float).tolist()


def _target(target) -> dict:
    if target is None:
        return {}
    out = {"frame": target.frame}
    if target.position is not None:
        out["position"] = _list(target.position)
    if target.rotation is not None:
        out["orientation"] = _list(target.rotation)
    return out


def check_solver_options(options) -> dict:
    """A copy of ``options`` ({"ipopt": {...}, "hessian": ..., ...}), or ValueError naming an unknown key
    or a bad value of contact_constraints (the allowed ones) or enforce_between."""
    if not isinstance(options, dict):
        raise ValueError(f"solver_options must be a dict, got {type(options).__name__}")
    unknown = sorted(set(options) - set(SOLVER_OPTIONS))
    if unknown:
        raise ValueError(f"unknown solver option(s) {unknown}; known: {', '.join(SOLVER_OPTIONS)}")
    if "ipopt" in options and not isinstance(options["ipopt"], dict):
        raise ValueError("solver_options['ipopt'] must be a dict of IPOPT options")
    if "contact_constraints" in options:
        try:
            check_contact_constraints(options["contact_constraints"])
        except ValueError as error:
            raise ValueError(f"solver_options: {error}") from None
    enforce = options.get("enforce_between", 0)
    if isinstance(enforce, bool) or not isinstance(enforce, (int, np.integer)) or enforce < 0:
        raise ValueError(f"solver_options: enforce_between must be an integer >= 0 (points per interval), "
                         f"got {enforce!r}")
    out = dict(options)
    if "ipopt" in out:
        out["ipopt"] = dict(out["ipopt"])
    if out.get("cache_dir") is not None:
        out["cache_dir"] = os.fspath(out["cache_dir"])
    return out



def to_dict(prob) -> dict:
    """The description of ``prob`` as plain data (see the module docstring)."""
    collision = collision_constraints(prob.path_constraints)
    custom = [f"cost {c.name!r}" for c in prob.custom_costs] + \
             [f"path constraint {c.name!r}" for c in prob.path_constraints if c not in collision]
    if custom:
        raise ValueError(f"the problem has a custom {custom[0]} (a CasADi function, not data), so it cannot be "
                         f"written as a description{' (also: ' + ', '.join(custom[1:]) + ')' if custom[1:] else ''}; "
                         "pickle the Problem instead (casadi.Function pickles), or build that term after from_dict")
    return {
        "format": FORMAT, "version": VERSION,
        "robot": {"model": prob.model.to_state()},
        "locked_joints": dict(prob.locked_joints),
        "N": prob.collocation.N, "method": prob.collocation.method, "form": prob.collocation.form,
        "T": [prob.t_min, prob.t_max] if prob.free_time else prob.t_max,
        **targets_to_data(prob.bounds, None if prob.q0 is None else (prob.q0, prob.v0), prob.goal_spec,
                          prob.waypoints, prob.contacts),
        "costs": dict(prob.cost_weights),
        "solver_options": without_trusted_only(check_solver_options(prob.solver_options)),
        "base_reference": _list(prob.base_reference),
        "state_reference": None if prob.state_reference is None else
        {"q": _list(prob.state_reference.q), "configuration_weights": _list(prob.state_reference.configuration_weights),
         "velocity_weights": _list(prob.state_reference.velocity_weights)},
        "collision": [_collision_to_data(c) for c in collision],
    }


def _collision_to_data(c) -> dict:
    args = c.arguments
    if not args["own_geometry"]:
        raise ValueError(f"{c.name}: it was given geometry=, which a description cannot hold; load the model "
                         "with Model.from_urdf(path, package_dirs=[...]) and leave geometry= out (the model's "
                         "collision geometry is written with the model)")
    out = {k: args[k] for k in _COLLISION_KEYS[args["kind"]] if k not in ("obstacles", "disable")}
    if args["kind"] == "avoid":
        out["obstacles"] = {name: shape.to_dict() for name, shape in args["obstacles"].items()}
    else:
        out["disable"] = [list(p) for p in args["disable"]]
    return out


def targets_to_data(bounds, start, goal, waypoints, contacts) -> dict:
    """The entries "start", "goal", "waypoints", "bounds" and "contacts" of a description, from the
    pyoptc.ocp.spec values (Bounds, (q0, v0), Goal, [Waypoint], [Contact]; None where there is none).
    A Solution writes them too (pyoptc.ocp.solution), and reads them back with :func:`targets_from_data`."""
    return {
        "start": None if start is None else {"q": _list(start[0]), "v": _list(start[1])},
        "goal": None if goal is None else {
            "q": _list(goal.q), **_target(goal.target),
            "final_velocity": "free" if goal.v is None else _list(goal.v)},
        "waypoints": [{"fraction": wp.fraction, "q": _list(wp.q), **_target(wp.target)} for wp in waypoints],
        "bounds": None if bounds is None else {"q_min": _list(bounds.q_min), "q_max": _list(bounds.q_max),
                                                "v_max": _list(bounds.v_max), "tau_max": _list(bounds.tau_max)},
        "contacts": [{"frame": c.frame, "phases": [list(p) for p in c.phases], "kind": c.kind, "friction": c.friction,
                      "normal": _list(c.normal), "height": c.height} for c in contacts],
    }


# --------------------------------------------------------------------------- from data

def _robot(d, base_dir) -> Model:
    if not isinstance(d, dict):
        raise ValueError(f"robot: expected a dict ({{model: ...}} or {{urdf: ...}}), got {type(d).__name__}")
    if "model" in d:
        if len(d) != 1:
            raise ValueError(f"robot: 'model' (the parameters) comes alone, got also {sorted(set(d) - {'model'})}")
        return Model.from_state(d["model"])
    unknown = sorted(set(d) - set(_ROBOT_SOURCE_KEYS))
    if "urdf" not in d or unknown:
        raise ValueError(f"robot: give model: (parameters) or urdf: (a path or URDF text) with options "
                         f"{', '.join(_ROBOT_SOURCE_KEYS[1:])}; unknown keys: {unknown}")
    source = str(d["urdf"])
    if "<robot" not in source and base_dir is not None and not os.path.isabs(source):
        source = str(Path(base_dir) / source)
    dirs = d.get("package_dirs") or []
    if not isinstance(dirs, list) or not all(isinstance(p, str) for p in dirs):
        raise ValueError(f"robot: package_dirs must be a list of folders, got {dirs!r:.80}")
    dirs = [p if base_dir is None or os.path.isabs(p) else str(Path(base_dir) / p) for p in dirs]
    model = Model.from_urdf(source, floating_base=bool(d.get("floating_base", False)), gravity=d.get("gravity"),
                            package_dirs=dirs)
    options = {k: d[k] for k in ("joint_friction", "coulomb_smoothing", "damping", "friction", "armature") if k in d}
    return model.copy_with(**options) if options else model


def robot_model(d, base_dir=None) -> Model:
    """The Model of a description's ``robot`` entry ({model: state} or {urdf: ..., options}); a Solution's file
    holds one too (pyoptc.ocp.solution_file)."""
    return _robot(d, base_dir)


def _array(x, what):
    try:
        return None if x is None else np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{what}: not a list of numbers: {x!r:.80}") from None


def _target_args(d: dict, what: str) -> dict:
    return {"frame": d.get("frame"), "position": _array(d.get("position"), f"{what} position"),
            "orientation": _array(d.get("orientation"), f"{what} orientation")}


def _frame_target(d: dict, what: str) -> FrameTarget | None:
    args = _target_args(d, what)
    if args["frame"] is None:
        return None
    return FrameTarget(args["frame"], args["position"], args["orientation"])


def targets_from_data(d: dict, nq: int | None = None, nv: int | None = None, T: float = 1e300) -> dict:
    """The spec values written by :func:`targets_to_data`, as keyword arguments of a Solution: bounds,
    start, goal, waypoints, contacts (entries that are absent read as none). With nq and nv the sizes
    are checked; every entry is checked for its type (ValueError naming it), and the contacts as
    Problem.contact checks them, their phases within [0, T] (a file may come from someone else; a Problem's
    description goes through the Problem's own checks instead: :func:`from_dict`)."""
    def sized(x, what, n, shape=None):
        a = _array(x, what)
        if a is not None and n is not None and a.shape != (shape or (n,)):
            raise ValueError(f"{what}: expected shape {shape or (n,)}, got {a.shape}")
        return a

    def entry(x, what):
        if x is not None and not isinstance(x, dict):
            raise ValueError(f"{what}: expected a dict, got {type(x).__name__}")
        return x

    def target(x, what):
        t = _frame_target(x, what)
        if t is not None and (not isinstance(t.frame, str) or (t.position is not None and t.position.shape != (3,))
                              or (t.rotation is not None and t.rotation.shape != (3, 3))):
            raise ValueError(f"{what}: a frame target is a frame name, a position (3,) and a rotation (3, 3)")
        return t

    b, start, goal = entry(d.get("bounds"), "bounds"), entry(d.get("start"), "start"), entry(d.get("goal"), "goal")
    sizes = {"q_min": nq, "q_max": nq, "v_max": nv, "tau_max": nv}
    out = {"bounds": None if b is None else Bounds(*(sized(b.get(k), f"bounds {k}", sizes[k]) for k in _BOUNDS)),
           "start": None if start is None else (sized(start.get("q"), "start q", nq),
                                                sized(start.get("v"), "start v", nv))}
    if out["bounds"] is not None and any(x is None for x in vars(out["bounds"]).values()):
        raise ValueError("bounds: give q_min, q_max, v_max and tau_max")
    if out["start"] is not None and any(x is None for x in out["start"]):
        raise ValueError("start: give q and v")
    if goal is not None:
        v = goal.get("final_velocity")
        out["goal"] = Goal(sized(goal.get("q"), "goal q", nq), target(goal, "goal"),
                           None if v == "free" else sized(v, "goal final_velocity", nv))
    waypoints = d.get("waypoints") or []
    if not isinstance(waypoints, list):
        raise ValueError("waypoints: expected a list")
    out["waypoints"] = []
    for i, wp in enumerate(waypoints):
        wp = entry(wp, f"waypoint {i}")
        fraction = float(_array(wp.get("fraction"), f"waypoint {i} fraction"))
        if not 0.0 <= fraction <= 1.0:
            raise ValueError(f"waypoint {i}: fraction must be in [0, 1], got {fraction:g}")
        out["waypoints"].append(Waypoint(fraction, sized(wp.get("q"), f"waypoint {i} q", nq),
                                         target(wp, f"waypoint {i}")))
    contacts = d.get("contacts") or []
    if not isinstance(contacts, list):
        raise ValueError("contacts: expected a list")
    out["contacts"] = [_contact(entry(c, f"contact {i}"), i, T) for i, c in enumerate(contacts)]
    if len({c.frame for c in out["contacts"]}) != len(out["contacts"]):
        raise ValueError("contacts: a frame has one contact (all its phases in one entry)")
    return out


def _contact(c: dict, i: int, T: float) -> Contact:
    """A Contact of a file's entry, checked as pyoptc.ocp.contacts.make_contact checks one (its frame is
    checked against the model by the caller)."""
    from .contacts import make_contact

    if "frame" not in c or "phases" not in c:
        raise ValueError(f"contact {i}: needs frame and phases")
    return make_contact(None, c["frame"], c["phases"], kind=c.get("kind", "point"), friction=c.get("friction", 1.0),
                        normal=_array(c.get("normal", [0.0, 0.0, 1.0]), f"contact {i} normal"),
                        height=c.get("height", 0.0), T=T, free_time=False)


def _keys(d, allowed, what):
    if not isinstance(d, dict):
        raise ValueError(f"{what}: expected a dict, got {type(d).__name__}")
    unknown = sorted(set(d) - set(allowed))
    if unknown:
        raise ValueError(f"{what}: unknown key(s) {unknown}; known: {', '.join(allowed)}")


def file_number(x, what: str, *, null_is_nan: bool = False) -> float:
    """float(x) for a number of a file (or its string spelling, "inf", "nan"; null read as NaN where
    ``null_is_nan``), else ValueError naming the entry ``what``."""
    if x is None and null_is_nan:
        return math.nan
    if isinstance(x, bool) or not isinstance(x, (int, float, str)):
        raise ValueError(f"{what}: expected a number, got {x!r:.40}")
    try:
        return float(x)
    except ValueError:
        raise ValueError(f"{what}: expected a number, got {x!r:.40}") from None


def from_dict(cls, d: dict, base_dir=None):
    """A ``cls`` (Problem) from :func:`to_dict`'s data; ValueError naming a bad or unknown entry (a
    description may come from someone else: an entry of the wrong kind that a check below does not name
    is still a ValueError, never a TypeError or KeyError)."""
    try:
        return _from_dict(cls, d, base_dir)
    except (TypeError, KeyError, IndexError, AttributeError) as error:
        raise ValueError(f"problem description: an entry of the wrong kind ({type(error).__name__}: "
                         f"{str(error)[:200]})") from None


def _from_dict(cls, d: dict, base_dir=None):
    import warnings

    _keys(d, _KEYS, "problem description")
    if d.get("format", FORMAT) != FORMAT or d.get("version", VERSION) != VERSION:
        raise ValueError(f"not a {FORMAT} description of version {VERSION}: format {d.get('format')!r}, "
                         f"version {d.get('version')!r}")
    for key in ("robot", "N", "T"):
        if key not in d:
            raise ValueError(f"problem description: missing {key!r}")
    model = _robot(d["robot"], base_dir)
    T = d["T"]
    T = [file_number(t, "T") for t in T] if isinstance(T, (list, tuple)) else file_number(T, "T")
    with warnings.catch_warnings():  # bounds of the description replace the URDF's: no notes about those
        if d.get("bounds"):
            warnings.filterwarnings("ignore", message="URDF .* read as unspecified")
        prob = cls(model, d["N"], T, locked_joints=d.get("locked_joints") or {},
                   method=d.get("method", DEFAULT_METHOD), form=d.get("form", "inverse"))
    if d.get("bounds"):
        _keys(d["bounds"], ("q_min", "q_max", "v_max", "tau_max"), "bounds")
        prob.set_bounds(**{k: _array(v, f"bounds {k}") for k, v in d["bounds"].items()})
    if d.get("start") is not None:
        _keys(d["start"], ("q", "v"), "start")
        prob.start(_array(d["start"].get("q"), "start q"), _array(d["start"].get("v"), "start v"))
    goal = d.get("goal")
    if goal is not None:
        _keys(goal, ("q", "frame", "position", "orientation", "final_velocity"), "goal")
        v = goal.get("final_velocity", "zero")
        prob.goal(_array(goal.get("q"), "goal q"), **_target_args(goal, "goal"),
                  final_velocity=v if isinstance(v, str) else _array(v, "goal final_velocity"))
    for i, wp in enumerate(d.get("waypoints") or []):
        _keys(wp, ("fraction", "q", "frame", "position", "orientation"), f"waypoint {i}")
        prob.waypoint(wp.get("fraction"), _array(wp.get("q"), f"waypoint {i} q"), **_target_args(wp, f"waypoint {i}"))
    for i, c in enumerate(d.get("contacts") or []):
        _keys(c, _CONTACT_KEYS, f"contact {i}")
        if "frame" not in c or "phases" not in c:
            raise ValueError(f"contact {i}: needs frame and phases")
        prob.contact(c["frame"], c["phases"], **{k: c[k] for k in _CONTACT_KEYS[2:] if k in c})
    costs = d.get("costs") or {}
    _keys(costs, tuple(COST_TERMS), "costs")
    for term, weight in costs.items():
        if term == "base_orientation":
            prob.minimize_base_orientation(file_number(weight, "costs base_orientation"),
                                           _array(d.get("base_reference"), "base_reference"))
        elif term == "state_deviation":
            ref = d.get("state_reference")
            if not isinstance(ref, dict):
                raise ValueError("costs state_deviation: needs state_reference: {q, configuration_weights, "
                                 "velocity_weights}")
            _keys(ref, ("q", "configuration_weights", "velocity_weights"), "state_reference")
            prob.minimize_state_deviation(
                file_number(weight, "costs state_deviation"), reference=_array(ref.get("q"), "state_reference q"),
                **{k: _array(ref[k], f"state_reference {k}") for k in ("configuration_weights", "velocity_weights")
                   if k in ref})
        else:
            getattr(prob, f"minimize_{term}")(file_number(weight, f"costs {term}"))
    collision = d.get("collision") or []
    if not isinstance(collision, list):
        raise ValueError("collision: expected a list of avoid / self_collision entries")
    for i, c in enumerate(collision):
        _collision_from_data(prob, c, i)
    options = check_solver_options(d.get("solver_options") or {})
    refuse_from_file(options)  # (compile, cache_dir, IPOPT's files: the caller's choice, not the file's)
    prob.solver_options = options
    return prob


def _collision_from_data(prob, c, i: int) -> None:
    """prob.avoid / avoid_self_collision of a description's collision entry (checked as the API checks them)."""
    kind = c.get("kind") if isinstance(c, dict) else None
    if kind not in _COLLISION_KEYS:
        raise ValueError(f"collision {i}: kind must be one of {sorted(_COLLISION_KEYS)}, got {kind!r:.40}")
    _keys(c, _COLLISION_KEYS[kind], f"collision {i}")
    args = {"margin": file_number(c.get("margin", 0.02 if kind == "avoid" else 0.01), f"collision {i} margin"),
            "max_spheres": c.get("max_spheres", 4)}
    if "name" in c:
        args["name"] = c["name"]
    if kind == "self_collision":
        disable = c.get("disable") or []
        if not isinstance(disable, list) or not all(
                isinstance(p, list) and len(p) == 2 and all(isinstance(x, str) for x in p) for p in disable):
            raise ValueError(f"collision {i}: disable must be a list of [link, link] pairs")
        prob.avoid_self_collision(disable=[tuple(p) for p in disable], **args)
        return
    obstacles = c.get("obstacles")
    if not isinstance(obstacles, dict) or not obstacles:
        raise ValueError(f"collision {i}: obstacles must be a mapping name -> shape, with at least one")
    if len(obstacles) > MAX_OBSTACLES:
        raise ValueError(f"collision {i}: {len(obstacles)} obstacles, more than the {MAX_OBSTACLES} a file may hold")
    shapes = {}
    for name, shape in obstacles.items():
        if not isinstance(shape, dict) or shape.get("type") not in SHAPES:
            raise ValueError(f"collision {i} obstacle {name!r:.40}: a shape is a mapping with type one of "
                             f"{sorted(set(SHAPES) - {'mesh'})}")
        if shape["type"] == "mesh":
            raise ValueError(f"collision {i} obstacle {name!r:.40}: a mesh (a file reference) is not accepted in a "
                             "description: plans avoid primitives (cover the mesh by boxes, or use its bounding box)")
        try:
            shapes[str(name)] = shape_from_dict(shape)
        except ValueError as error:
            raise ValueError(f"collision {i} obstacle {name!r:.40}: {error}") from None
    prob.avoid(shapes, **args)


# --------------------------------------------------------------------------- files

def _portable(x):
    """Non-finite floats as strings (JSON has no inf / NaN); numpy scalars as Python numbers."""
    if isinstance(x, dict):
        return {k: _portable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_portable(v) for v in x]
    if isinstance(x, (float, np.floating)):
        x = float(x)
        return x if math.isfinite(x) else ("nan" if math.isnan(x) else ("inf" if x > 0 else "-inf"))
    if isinstance(x, np.integer):
        return int(x)
    return x


def dumps(d: dict, fmt: str) -> str:
    """``d`` as JSON or YAML text."""
    if fmt == "json":
        return json.dumps(_portable(d), indent=1, allow_nan=False)
    if fmt == "yaml":
        import yaml

        return yaml.safe_dump(_portable(d), sort_keys=False, default_flow_style=None, width=120)
    raise ValueError(f"unknown format {fmt!r}: json or yaml")


def loads(text: str, fmt: str) -> dict:
    """The dict of JSON or YAML text (bounded: pyoptc._files.bounded_json / bounded_yaml)."""
    if fmt == "json":
        d = bounded_json(text)
    elif fmt == "yaml":
        d = bounded_yaml(text)
    else:
        raise ValueError(f"unknown format {fmt!r}: json or yaml")
    if not isinstance(d, dict):
        raise ValueError(f"the {fmt.upper()} text is not a mapping (got {type(d).__name__})")
    return d


def read(path, fmt: str, max_bytes: int | None = None) -> dict:
    """The dict of a JSON or YAML file: a regular file of at most ``max_bytes`` (default 64 MiB)."""
    return loads(read_text(path, f"{fmt.upper()} file", max_bytes), fmt)


def write_text(path, text: str) -> None:
    """Write ``text`` to ``path`` atomically (a temporary file in the same folder, then os.replace)."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def pickle_state(prob) -> dict:
    """What pickling a Problem keeps: everything but the caches (transcriptions, CasADi dynamics),
    which are rebuilt on first use."""
    return {k: v for k, v in prob.__dict__.items() if k not in ("_dynamics", "_transcriptions")}
