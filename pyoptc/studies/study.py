"""A study: a base problem and a sweep over named parameters, in a YAML (or JSON) file. It turns the
file into problem descriptions (pyoptc.ocp.Problem.from_dict checks each); reading a study is
parsing only, and it must not solve (pyoptc.studies.solve_many does) or read files other than the
study's own robots.

    problem:                      # a Problem description (see pyoptc.ocp.serialization)
      robot:
        example_robot_data: panda_description/urdf/panda.urdf   # or urdf: PATH (relative to this file)
        payload: {link: panda_hand, mass: 0.0, com: [0, 0, 0.1]} # optional: a mass fixed to a link
      locked_joints: {panda_finger_joint1: 0.0, panda_finger_joint2: 0.0}
      N: 20
      T: 1.0
      start: {q: [0, -0.785, 0, -2.356, 0, 1.571, 0.785]}
      goal: {frame: panda_hand, position: [0.5, 0.0, 0.4]}
      costs: {effort: 1.0}
    sweep:
      product:                    # every combination of these values (cartesian product) ...
        robot.payload.mass: [0.0, 1.0, 2.0]
        goal.position: [[0.5, 0.0, 0.4], [0.4, 0.3, 0.5]]
      list:                       # ... crossed with each of these combinations (optional)
        - {T: 1.0}
        - {T: 1.5, N: 30}

A parameter is a dotted path into the problem description (an integer indexes a list:
``start.q.0``); its value replaces what the base problem has there (or adds it). Problem i has
id ``"0000"``-style (its position, zero-padded), and its parameter values go into the results
table (pyoptc.studies.solve_many). ``pyoptc study STUDY.yaml --out DIR`` runs a study.

A study file is data (it may come from someone else): it is read bounded (pyoptc._files: a regular
file of at most 64 MiB, YAML aliases counted), its sweep is counted before any combination is built
(at most ``MAX_COMBINATIONS`` = 100 000 unless ``Study.load(path, max_combinations=N)`` allows more:
an API choice, never the file's), and each problem goes through Problem.from_dict's checks, which
refuse the solver options that reach the compiler, the loader or the file system (pyoptc.ocp.trusted).

Robot sources a study adds to a problem description's ``robot:`` (resolved to ``urdf:`` here):
``example_robot_data: PATH`` (a file of the installed example-robot-data package's robots/
folder) and ``payload: {link, mass [kg], com (3,) [m] in the link frame, inertia (3, 3) [kg m^2]
about the com, default 0}``, a link fixed to ``link`` (for URDF robots).
"""
from __future__ import annotations

import copy
import importlib.metadata
import itertools
import math
from dataclasses import dataclass
from pathlib import Path

from .._files import read_text
from ..model.urdf_text import with_payload
from ..ocp.problem import Problem
from ..ocp.serialization import read


def example_robot_data_path(subpath: str) -> Path:
    """A file of the installed example-robot-data package's robots/ folder (a cmeel wheel)."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        raise ValueError("robot: example_robot_data needs the package: pip install example-robot-data") from None
    path = Path(dist.locate_file(f"cmeel.prefix/share/example-robot-data/robots/{subpath}"))
    if not path.is_file():
        raise ValueError(f"robot: example_robot_data: no file {subpath!r} in {path.parent.parent}")
    return path


def _resolve_robot(robot: dict, base_dir: Path) -> dict:
    """The robot entry with example_robot_data / payload turned into urdf: text."""
    robot = dict(robot)
    if "example_robot_data" in robot:
        if "urdf" in robot:
            raise ValueError("robot: give urdf: or example_robot_data:, not both")
        robot["urdf"] = str(example_robot_data_path(robot.pop("example_robot_data")))
    payload = robot.pop("payload", None)
    if payload is not None:
        if "urdf" not in robot:
            raise ValueError("robot: payload: needs a URDF robot (urdf: or example_robot_data:)")
        if not isinstance(payload, dict) or "link" not in payload or "mass" not in payload:
            raise ValueError(f"robot: payload: expected {{link, mass, [com], [inertia]}}, got {payload!r}")
        unknown = sorted(set(payload) - {"link", "mass", "com", "inertia"})
        if unknown:
            raise ValueError(f"robot: payload: unknown key(s) {unknown}")
        source = str(robot["urdf"])
        if "<robot" not in source:
            path = Path(source) if Path(source).is_absolute() else base_dir / source
            source = read_text(path, "robot: urdf")
        robot["urdf"] = with_payload(source, payload["link"], payload["mass"], payload.get("com", (0, 0, 0)),
                                          payload.get("inertia"))
    return robot


def set_parameter(d: dict, name: str, value) -> None:
    """d[a][b][...] = value for the dotted name "a.b...." (integers index lists; missing dicts are made)."""
    keys = name.split(".")
    node = d
    for i, key in enumerate(keys):
        last = i == len(keys) - 1
        if isinstance(node, list):
            try:
                index = int(key)
                node[index]
            except (ValueError, IndexError):
                raise ValueError(f"sweep parameter {name!r}: {'.'.join(keys[:i])} is a list of {len(node)}, "
                                 f"{key!r} is not an index of it") from None
            if last:
                node[index] = value
            else:
                node = node[index]
        elif isinstance(node, dict):
            if last:
                node[key] = value
            else:
                if node.get(key) is None:
                    node[key] = {}
                node = node[key]
        else:
            raise ValueError(f"sweep parameter {name!r}: {'.'.join(keys[:i])} holds a {type(node).__name__} value, "
                             "not a dict or list")


#: Most combinations a sweep may have unless the caller allows more (Study.from_dict / load(max_combinations=)).
MAX_COMBINATIONS = 100_000


@dataclass
class Study:
    """A base problem description and the parameter combinations of its sweep."""

    problem: dict
    combinations: list[dict]
    base_dir: Path = Path(".")

    @classmethod
    def from_dict(cls, d: dict, base_dir=".", *, max_combinations: int = MAX_COMBINATIONS) -> "Study":
        """The study of a parsed study file; ValueError naming a bad entry, or a sweep of more than
        ``max_combinations`` combinations (counted before any is built)."""
        if not isinstance(d, dict) or "problem" not in d:
            raise ValueError("a study has a 'problem:' (a problem description) and a 'sweep:'")
        unknown = sorted(set(d) - {"problem", "sweep"})
        if unknown:
            raise ValueError(f"study: unknown key(s) {unknown}; known: problem, sweep")
        sweep = d.get("sweep") or {}
        if not isinstance(sweep, dict) or sorted(set(sweep) - {"product", "list"}):
            raise ValueError("sweep: expected {product: {name: [values]}, list: [{name: value}, ...]}")
        product = sweep.get("product") or {}
        if not isinstance(product, dict) or not all(isinstance(v, list) and v for v in product.values()):
            raise ValueError("sweep product: each parameter needs a non-empty list of values")
        listed = sweep.get("list") or [{}]
        if not isinstance(listed, list) or not all(isinstance(c, dict) for c in listed):
            raise ValueError("sweep list: expected a list of {name: value} mappings")
        names = list(product)
        count = len(listed) * math.prod(len(v) for v in product.values())
        if count > max_combinations:
            sizes = " x ".join(str(len(v)) for v in product.values()) + (f" x {len(listed)} listed" if sweep.get("list") else "")
            raise ValueError(f"sweep: {count} combinations ({sizes}), more than the limit of {max_combinations} "
                             "(Study.load(path, max_combinations=N) allows more)")
        combos = [{**extra, **dict(zip(names, values))} for extra in listed
                  for values in itertools.product(*product.values())]
        return cls(d["problem"], combos, Path(base_dir))

    @classmethod
    def load(cls, path, *, max_combinations: int = MAX_COMBINATIONS, max_bytes: int | None = None) -> "Study":
        """Read a study from a .yaml/.yml or .json file (a regular file of at most ``max_bytes``, default
        64 MiB; a sweep of at most ``max_combinations``)."""
        path = Path(path)
        fmt = "json" if path.suffix.lower() == ".json" else "yaml"
        return cls.from_dict(read(path, fmt, max_bytes), base_dir=path.parent, max_combinations=max_combinations)

    def __len__(self) -> int:
        return len(self.combinations)

    def description(self, index: int) -> dict:
        """The problem description of combination ``index`` (robot sources resolved)."""
        d = copy.deepcopy(self.problem)
        for name, value in self.combinations[index].items():
            set_parameter(d, name, copy.deepcopy(value))
        if isinstance(d.get("robot"), dict):
            d["robot"] = _resolve_robot(d["robot"], self.base_dir)
        return d

    def problems(self) -> tuple[list[str], list[Problem], list[dict]]:
        """(ids, problems, swept parameters) of every combination."""
        width = max(4, len(str(len(self) - 1)))
        ids, problems = [], []
        for i in range(len(self)):
            try:
                problems.append(Problem.from_dict(self.description(i), base_dir=self.base_dir))
            except ValueError as error:
                raise ValueError(f"study problem {i} ({self.combinations[i]}): {error}") from None
            ids.append(f"{i:0{width}d}")
        return ids, problems, [dict(c) for c in self.combinations]
